"""Gaussian colour models over Lab pixels (8-bit OpenCV Lab: L, a, b in 0..255)."""

from dataclasses import dataclass

import numpy as np
from scipy.cluster.vq import kmeans2

#: Added to every covariance's diagonal (Lab units squared): a floor for flat-coloured regions.
COV_FLOOR = 9.0


@dataclass
class Gaussian:
    """One colour cluster; ``count`` is the number of pixels it was fitted on."""

    mean: np.ndarray
    cov: np.ndarray
    count: int

    def distance2(self, pixels: np.ndarray) -> np.ndarray:
        """Squared Mahalanobis distance of (N, 3) pixels."""
        return _mahalanobis2(pixels, self.mean, self.cov)

    def chroma_distance2(self, pixels: np.ndarray) -> np.ndarray:
        """Squared Mahalanobis distance of (N, 3) pixels over (a, b) only, ignoring lightness."""
        return _mahalanobis2(pixels[:, 1:], self.mean[1:], self.cov[1:, 1:])

    def log_likelihood(self, pixels: np.ndarray) -> np.ndarray:
        """Log density of (N, 3) pixels, up to a constant shared by all models."""
        return -0.5 * (self.distance2(pixels) + float(np.log(np.linalg.det(self.cov))))


def _mahalanobis2(pixels: np.ndarray, mean: np.ndarray, cov: np.ndarray) -> np.ndarray:
    whiten = np.linalg.cholesky(np.linalg.inv(cov)).astype(np.float32)  # inv(cov) = W W^T
    diff = pixels.astype(np.float32) - mean.astype(np.float32)
    return np.square(diff @ whiten).sum(axis=1)


def fit(samples: np.ndarray, prior: Gaussian | None = None, trim: float = 2.5) -> Gaussian | None:
    """A robust Gaussian of (N, 3) samples (outliers beyond ``trim`` robust deviations dropped),
    blended with ``prior`` as if it were ``prior.count`` extra pixels; None without data or prior."""
    samples = samples.astype(np.float64)
    if len(samples) >= 10:
        centre = np.median(samples, axis=0)
        spread = np.maximum(1.4826 * np.median(np.abs(samples - centre), axis=0), 2.0)
        samples = samples[(np.abs(samples - centre) / spread < trim).all(axis=1)]
    n = len(samples)
    if prior is None and n < 10:
        return None
    weight = 0 if prior is None else prior.count
    prior_mean = np.zeros(3) if prior is None else prior.mean
    mean = (samples.sum(axis=0) + weight * prior_mean) / (n + weight)
    scatter = (samples - mean).T @ (samples - mean)
    if prior is not None:
        scatter += weight * (prior.cov + np.outer(prior.mean - mean, prior.mean - mean))
    return Gaussian(mean, scatter / (n + weight) + np.eye(3) * COV_FLOOR, n)


def clusters(samples: np.ndarray, k: int, min_share: float = 0.1) -> list[Gaussian]:
    """Up to ``k`` Gaussians from k-means of (N, 3) samples; clusters under ``min_share`` dropped."""
    if len(samples) < 10 * k:
        single = fit(samples)
        return [single] if single is not None else []
    # k-means++ from a fixed seed: the same clusters for the same photo
    _, labels = kmeans2(samples.astype(np.float64), k, iter=20, minit="++", seed=np.random.default_rng(0))
    found = []
    for c in range(k):
        members = samples[labels == c]
        model = fit(members, trim=3.0) if len(members) >= max(10, min_share * len(samples)) else None
        if model is not None:
            found.append(model)
    return found
