"""Batched linear algebra for interface problems: truncated-SVD pseudo-inverse and diagnostics.

The interface matrix of an FBS problem (``B Y B^T`` and its relatives) is often singular by
construction (extended interfaces, kinematically tied DOFs) or ill-conditioned near resonances.
A plain ``numpy.linalg.pinv`` keeps singular values down to ~1e-15 of the largest, so round-off
in the null directions is amplified by 1e15 and exact data come out 1e-3 wrong.

Cutoff (documented, relative): singular values ``s_i < rcond * s_max`` are discarded, line by
line. The default ``DEFAULT_RCOND = 1e-9`` sits six orders above double round-off (~1e-15 after
a few products) and below the spread of physical singular values of well-scaled interfaces.
Mixing translations (m) and rotations (rad) can spread physical singular values further; scale
such DOFs to comparable units or pass a smaller ``rcond``. ``rank=r`` instead keeps exactly the
``r`` largest singular values on every line (Otte's SVD truncation, Eq 87-89).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .errors import FBSError

__all__ = ["DEFAULT_RCOND", "Diagnostics", "truncated_pinv", "solve_interface"]

DEFAULT_RCOND = 1e-9


@dataclass(frozen=True)
class Diagnostics:
    """Per-line conditioning of an interface problem.

    Attributes
    ----------
    singular_values : (n_freq, k) float
        Singular values of the interface matrix, descending.
    rank : (n_freq,) int
        Number of singular values retained by the truncation.
    condition_number : (n_freq,) float
        ``s_max / s_min`` over all singular values (``inf`` when ``s_min == 0``): how far the
        interface problem is from singular, before any truncation.
    rcond : float or None
        Relative cutoff used; None when the problem was solved by LU factorisation.
    """

    singular_values: np.ndarray
    rank: np.ndarray
    condition_number: np.ndarray
    rcond: float | None


def _check_truncation(rcond: float | None, rank: int | None) -> None:
    if rcond is not None and not (0.0 <= rcond < 1.0):
        raise FBSError(f"rcond must lie in [0, 1); got {rcond!r}")
    if rank is not None and (not isinstance(rank, (int, np.integer)) or rank < 1):
        raise FBSError(f"rank must be a positive integer; got {rank!r}")


def truncated_pinv(
    A: np.ndarray, *, rcond: float = DEFAULT_RCOND, rank: int | None = None
) -> tuple[np.ndarray, Diagnostics]:
    """Moore-Penrose pseudo-inverse of each ``A[k]`` with a relative singular-value cutoff.

    Parameters
    ----------
    A : (n_freq, m, n) complex
    rcond : float
        Singular values below ``rcond * s_max`` of the same line are treated as zero.
    rank : int, optional
        Keep exactly this many singular values instead (must not exceed ``min(m, n)``).

    Returns
    -------
    pinv : (n_freq, n, m) complex
    diagnostics : Diagnostics
    """
    _check_truncation(rcond, rank)
    U, s, Vh = np.linalg.svd(A, full_matrices=False)
    keep = _keep_mask(s, rcond, rank)
    inv_s = np.where(keep, 1.0 / np.where(keep, s, 1.0), 0.0)
    pinv = np.einsum("kji,kj,klj->kil", Vh.conj(), inv_s, U.conj(), optimize=True)
    return pinv, _diagnostics(s, keep, rcond)


def _keep_mask(s: np.ndarray, rcond: float | None, rank: int | None) -> np.ndarray:
    if rank is not None:
        if rank > s.shape[-1]:
            raise FBSError(f"rank={rank} exceeds the interface size {s.shape[-1]}")
        keep = np.zeros(s.shape, dtype=bool)
        keep[..., :rank] = True
        return keep & (s > 0)
    return s > (rcond or 0.0) * s[..., :1]


def _diagnostics(s: np.ndarray, keep: np.ndarray, rcond: float | None) -> Diagnostics:
    with np.errstate(divide="ignore"):
        cond = np.where(s[:, -1] > 0, s[:, 0] / np.where(s[:, -1] > 0, s[:, -1], 1.0), np.inf)
    return Diagnostics(s, keep.sum(axis=-1), cond, rcond)


def solve_interface(
    G: np.ndarray,
    rhs: np.ndarray,
    *,
    rcond: float | None = DEFAULT_RCOND,
    rank: int | None = None,
    diagnostics: bool = False,
) -> tuple[np.ndarray, Diagnostics | None]:
    """``G^+ rhs`` for every frequency line, with ``G`` of shape (n_freq, m, n).

    ``rcond=None`` (and no ``rank``) solves by LU, which needs square non-singular ``G`` and is
    the fastest path; otherwise the truncated SVD of `truncated_pinv` is applied.
    """
    _check_truncation(rcond, rank)
    if rcond is None and rank is None:
        if G.shape[-1] != G.shape[-2]:
            raise FBSError(
                f"rcond=None needs a square interface matrix; got {G.shape[-2]}x{G.shape[-1]}"
            )
        x = np.linalg.solve(G, rhs)
        info = None
        if diagnostics:
            s = np.linalg.svd(G, compute_uv=False)
            info = _diagnostics(s, np.ones(s.shape, dtype=bool), None)
        return x, info
    U, s, Vh = np.linalg.svd(G, full_matrices=False)
    keep = _keep_mask(s, rcond, rank)
    inv_s = np.where(keep, 1.0 / np.where(keep, s, 1.0), 0.0)
    # x = V diag(inv_s) U^H rhs, evaluated right to left so no (n x m) pinv is formed.
    y = np.matmul(np.swapaxes(U.conj(), -1, -2), rhs) * inv_s[:, :, None]
    x = np.matmul(np.swapaxes(Vh.conj(), -1, -2), y)
    return x, (_diagnostics(s, keep, rcond) if diagnostics else None)
