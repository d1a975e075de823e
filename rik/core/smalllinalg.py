"""Batched inverses and smallest eigenvalues of small symmetric matrices (m = task dimension).

numpy's LAPACK gufuncs pay a per-matrix overhead that dominates for 2×2 and 3×3 matrices;
closed forms over the batch are several times faster. Other sizes fall back to numpy.
Both functions expect symmetric matrices (JJᵀ + γI in the Newton algorithm).
"""
from __future__ import annotations

import numpy as np


def _entries3(G):
    return (G[..., 0, 0], G[..., 0, 1], G[..., 0, 2], G[..., 1, 1], G[..., 1, 2], G[..., 2, 2])


def inverse(G):
    """Inverse of each symmetric (m, m) matrix in G (..., m, m), by cofactors for m ≤ 3."""
    return inverse_and_det(G)[0]


def inverse_and_det(G):
    """(inverse, determinant) of each symmetric (m, m) matrix in G.

    A singular matrix (determinant exactly 0) gets an inverse of infs and NaNs without a
    warning: the caller screens the determinant and replaces those rows (the damped inverse).
    """
    with np.errstate(divide="ignore", invalid="ignore"):
        return _inverse_and_det(G)


def _inverse_and_det(G):
    m = G.shape[-1]
    if m == 2:
        a, b, d = G[..., 0, 0], G[..., 0, 1], G[..., 1, 1]
        det = a * d - b * b
        adj = np.stack([d, -b, -b, a], -1).reshape(G.shape)
        return adj / det[..., None, None], det
    if m == 3:
        a, b, c, d, e, f = _entries3(G)
        A, B, C = d * f - e * e, c * e - b * f, b * e - c * d
        D, E, F = a * f - c * c, b * c - a * e, a * d - b * b
        det = a * A + b * B + c * C
        adj = np.stack([A, B, C, B, D, E, C, E, F], -1).reshape(G.shape)
        return adj / det[..., None, None], det
    det = np.linalg.det(G)
    try:
        return np.linalg.inv(G), det
    except np.linalg.LinAlgError:  # an exactly singular matrix in the batch (m > 3)
        inv = np.full(G.shape, np.nan)
        regular = det != 0  # LAPACK's LU met no zero pivot: those matrices invert
        inv[regular] = np.linalg.inv(G[regular])
        return inv, det


def smallest_eigenvalue(G):
    """Smallest eigenvalue of each symmetric (m, m) matrix in G; closed forms for m ≤ 3."""
    m = G.shape[-1]
    if m == 2:
        half = 0.5 * (G[..., 0, 0] + G[..., 1, 1])
        diff = 0.5 * (G[..., 0, 0] - G[..., 1, 1])
        return half - np.sqrt(diff * diff + G[..., 0, 1] ** 2)
    if m == 3:
        # the trigonometric solution of the characteristic cubic (O. K. Smith, 1961)
        a, b, c, d, e, f = _entries3(G)
        q = (a + d + f) / 3.0
        a, d, f = a - q, d - q, f - q
        p = np.sqrt((a * a + d * d + f * f + 2.0 * (b * b + c * c + e * e)) / 6.0)
        det = a * (d * f - e * e) - b * (b * f - c * e) + c * (b * e - c * d)
        safe = np.where(p > 0, p, 1.0)
        r = np.clip(det / (2.0 * safe ** 3), -1.0, 1.0)
        return np.where(p > 0, q + 2.0 * p * np.cos(np.arccos(r) / 3.0 + 2.0 * np.pi / 3.0), q)
    return np.linalg.eigvalsh(G)[..., 0]
