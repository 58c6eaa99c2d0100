"""Conditioning aids for measured FRF matrices before (de)coupling (seed §2.1.3.8).

* `dcd_filter` - Carne's DeComposition Data filter (Eq 90-93): removes the negative
  eigenvalues of the dissipative part of a driving-point FRF matrix.
* `symmetrize` - Leuridan's principal-component symmetrisation of reciprocal pairs (Eq 82).
* Per-line condition numbers come with ``return_diagnostics=True`` on `couple`/`decouple`.

Sign convention: with ``e^{+j omega t}`` (used throughout `fbs`) a passive system has
``-Im(receptance) >= 0``, ``Re(mobility) >= 0`` and ``Im(accelerance) >= 0`` (positive
semi-definite matrices). Carne writes ``e^{-j omega t}``, where the same condition reads
``Im(Y) >= 0``; `dcd_filter` enforces it in whichever quantity the FRF carries.
"""

from __future__ import annotations

import numpy as np

from .errors import ShapeError
from .frf import FRF

__all__ = ["dcd_filter", "symmetrize", "dissipative_part"]


def _square(frf: FRF, name: str) -> FRF:
    if set(frf.outputs) != set(frf.inputs):
        raise ShapeError(
            f"{name} needs a square FRF with the same output and input DOFs; "
            f"got outputs {list(frf.outputs)}, inputs {list(frf.inputs)}"
        )
    return frf.select(frf.outputs, frf.outputs)


def dissipative_part(frf: FRF) -> np.ndarray:
    """The part that passivity makes positive semi-definite (real, symmetrised), per line."""
    sq = _square(frf, "dissipative_part")
    H = sq.H
    part = {"receptance": -H.imag, "mobility": H.real, "accelerance": H.imag}[sq.quantity]
    return 0.5 * (part + np.swapaxes(part, 1, 2))


def dcd_filter(frf: FRF) -> FRF:
    """Carne's DCD filter: clip negative eigenvalues of the dissipative part to zero (Eq 92-93).

    The other part (real part of a receptance or accelerance, imaginary of a mobility) is kept
    as measured. Returns the filtered FRF with outputs and inputs in output order.
    """
    sq = _square(frf, "dcd_filter")
    lam, psi = np.linalg.eigh(dissipative_part(sq))
    filtered = np.einsum("fim,fm,fjm->fij", psi, np.clip(lam, 0.0, None), psi, optimize=True)
    H = sq.H
    if sq.quantity == "receptance":
        new = H.real - 1j * filtered
    elif sq.quantity == "accelerance":
        new = H.real + 1j * filtered
    else:
        new = filtered + 1j * H.imag
    return sq.replace(H=new)


def symmetrize(frf: FRF) -> FRF:
    """Leuridan's symmetrisation: replace each reciprocal pair by its principal component.

    For each pair ``(y_ij, y_ji)`` the (n_freq x 2) matrix ``X = [y_ij, y_ji]`` is reduced to
    its rank-one principal component ``X v v^H`` (v the dominant right singular vector), and
    both FRFs become the mean of its two columns. When the pair is reciprocal up to noise,
    ``v ~ [1, 1]/sqrt(2)`` and this is Eq 82, ``y_ij = y_ji = y'/sqrt(2)`` with ``y' = X v``.
    Diagonal FRFs are unchanged.
    """
    sq = _square(frf, "symmetrize")
    H = np.array(sq.H)
    n = H.shape[1]
    for i in range(n):
        for j in range(i + 1, n):
            X = np.stack([H[:, i, j], H[:, j, i]], axis=1)
            _, _, Vh = np.linalg.svd(X, full_matrices=False)
            v = Vh[0].conj()
            rank_one = (X @ v)[:, None] * v.conj()[None, :]
            y = rank_one.mean(axis=1)
            H[:, i, j] = H[:, j, i] = y
    return sq.replace(H=H)
