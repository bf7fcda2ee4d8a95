"""A linear basis of garment deformations ΔM (PCA of synthetic samples) for CRNet's ``basis`` head.

``ΔM ≈ mean + coefficients @ basis`` with ΔM flattened to (M*3,) in (x, y, z) vertex order. The
rows of ``basis`` are orthogonal principal directions, each scaled by the standard deviation of its
coefficient over the fitted samples, so the coefficients of training data have unit variance (the
network regresses O(1) numbers and a coefficient-space L2 is already normalised).
"""

from typing import NamedTuple

import numpy as np
import torch


class DeformationBasis(NamedTuple):
    """A fitted basis; a tuple, so ``mean, basis, ratio = fit_deformation_basis(...)`` works."""

    mean: np.ndarray  # (M*3,) float32
    basis: np.ndarray  # (k, M*3) float32, orthogonal rows of norm = coefficient std
    explained_variance_ratio: np.ndarray  # (k,) share of the fitted samples' total variance


#: Components whose spread is below this share of the first one's (rank-deficient data) keep this
#: spread, so that their rows stay non-zero and projecting onto them stays finite.
MIN_RELATIVE_STD = 1e-4


def _principal_directions(centred: torch.Tensor, k: int, seed: int) -> tuple[torch.Tensor, torch.Tensor]:
    """Top ``k`` orthonormal principal directions (k, D) of centred rows (n, D) and all (n,)
    squared singular values, descending, from the eigenvectors of the n x n Gram matrix (exact, and
    a few times faster than an SVD of the rows for n << D). Beyond the data's rank the set is
    completed with orthonormal directions off its span (seeded)."""
    eigenvalues, vectors = torch.linalg.eigh(centred @ centred.T)
    eigenvalues, vectors = eigenvalues.flip(0).clamp(min=0), vectors.flip(1)
    rank = int((eigenvalues > eigenvalues[0] * 1e-12).sum()) if eigenvalues[0] > 0 else 0
    found = min(rank, k)
    directions = (vectors[:, :found].T @ centred) / eigenvalues[:found].sqrt()[:, None]
    if found < k:
        extra = torch.randn(k - found, centred.shape[1], generator=torch.Generator().manual_seed(seed), dtype=centred.dtype)
        completed, _ = torch.linalg.qr(torch.cat([directions, extra]).T)
        directions = torch.cat([directions, completed[:, found:].T])
    return directions, eigenvalues


def fit_deformation_basis(deltas: np.ndarray, k: int, max_samples: int = 2000, seed: int = 0) -> DeformationBasis:
    """PCA of ``deltas`` (N, M, 3), exact, on at most ``max_samples`` of them (a random subsample
    drawn with ``seed``); deterministic (each component's largest entry is positive)."""
    deltas = np.asarray(deltas, dtype=np.float64).reshape(len(deltas), -1)
    if len(deltas) > max_samples:
        deltas = deltas[np.sort(np.random.default_rng(seed).choice(len(deltas), max_samples, replace=False))]
    if not 1 <= k <= min(deltas.shape):
        raise ValueError(f"k={k} components need at least {k} samples (after subsampling) of at least {k} values")
    mean = deltas.mean(axis=0)
    directions, squared = _principal_directions(torch.from_numpy(deltas - mean), k, seed)
    largest = directions.abs().argmax(dim=1)
    directions = directions * torch.sign(directions[torch.arange(k), largest])[:, None]
    variance = squared / max(len(deltas) - 1, 1)
    total = variance.sum()
    ratio = variance[:k] / total if total > 0 else torch.zeros(k, dtype=variance.dtype)
    std = variance[:k].sqrt()
    std = std.clamp(min=float(std[0]) * MIN_RELATIVE_STD) if std[0] > 0 else torch.ones_like(std)
    return DeformationBasis(mean.astype(np.float32), (directions * std[:, None]).numpy().astype(np.float32),
                            ratio.numpy().astype(np.float32))


def coefficients(delta: torch.Tensor, mean: torch.Tensor, basis: torch.Tensor) -> torch.Tensor:
    """(B, k) least-squares coefficients of ΔM (B, M, 3) or (B, M*3) in an orthogonal-row basis."""
    return (delta.reshape(len(delta), -1) - mean) @ basis.T / (basis * basis).sum(dim=1)


def reconstruct(coefficients: torch.Tensor, mean: torch.Tensor, basis: torch.Tensor) -> torch.Tensor:
    """(B, M, 3) ΔM = mean + coefficients @ basis."""
    return (mean + coefficients @ basis).reshape(len(coefficients), -1, 3)
