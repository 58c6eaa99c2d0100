"""Random damped M, C, K subsystems sharing an interface, for exact round-trip tests."""

from __future__ import annotations

import numpy as np

import fbs
from fbs.analytic import mck_receptance


def _spd(rng, n, scale, spread=0.5):
    R = rng.standard_normal((n, n))
    return scale * (np.eye(n) + spread * R @ R.T / n)


def random_pair(seed: int, n_a: int, n_c: int, n_b: int, n_freq: int = 200):
    """Subsystems A (a + c DOFs), B (c + b DOFs) and their assembly C, as exact receptances.

    The physical assembly adds the matrices on the shared DOFs (primal assembly in the physical
    domain), so C is the exact coupling of A and B.
    """
    rng = np.random.default_rng(seed)
    a = [f"a{i}:z" for i in range(n_a)]
    c = [f"c{i}:{d}" for i in range(n_c) for d in "z"][:n_c]
    b = [f"b{i}:z" for i in range(n_b)]
    dofs_a, dofs_b = a + c, c + b
    mats = {}
    for name, n in (("A", len(dofs_a)), ("B", len(dofs_b))):
        M = _spd(rng, n, 1.0)
        K = _spd(rng, n, (2 * np.pi * 20.0) ** 2)
        C = 0.02 * K / (2 * np.pi * 20.0) + _spd(rng, n, 2.0)  # non-proportional damping
        mats[name] = (M, C, K)
    labels_c = a + c + b
    n = len(labels_c)
    M_c, C_c, K_c = (np.zeros((n, n)) for _ in range(3))
    ia = [labels_c.index(l) for l in dofs_a]
    ib = [labels_c.index(l) for l in dofs_b]
    for idx, (M, C, K) in ((ia, mats["A"]), (ib, mats["B"])):
        M_c[np.ix_(idx, idx)] += M
        C_c[np.ix_(idx, idx)] += C
        K_c[np.ix_(idx, idx)] += K
    f = np.linspace(1.0, 100.0, n_freq)
    A = mck_receptance(f, *mats["A"], dofs_a)
    B = mck_receptance(f, *mats["B"], dofs_b)
    Cfrf = mck_receptance(f, M_c, C_c, K_c, labels_c)
    return A, B, Cfrf, c


def rel_error(got: fbs.FRF, want: fbs.FRF) -> float:
    """Max over lines of ||got - want||_F / ||want||_F, after aligning labels."""
    g = got.select(want.outputs, want.inputs).H
    num = np.linalg.norm(g - want.H, axis=(1, 2))
    den = np.linalg.norm(want.H, axis=(1, 2))
    return float(np.max(num / den))
