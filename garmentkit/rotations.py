"""Rotations from matrices that are nearly rotations (averages, cross-covariances)."""

import numpy as np


def nearest_rotation(matrix: np.ndarray) -> np.ndarray:
    """The rotation closest to a (3, 3) matrix (an average of rotations), by SVD."""
    u, _, vt = np.linalg.svd(matrix)
    d = np.sign(np.linalg.det(u @ vt))
    return u @ np.diag([1.0, 1.0, d]) @ vt


def best_rotation(points: np.ndarray, onto: np.ndarray) -> np.ndarray:
    """The (3, 3) rotation R that best maps the centred ``points`` (N, 3) onto the centred ``onto``
    (N, 3): least squares (Kabsch), ``R @ (p - mean(p))`` nearest ``q - mean(q)``."""
    return nearest_rotation((onto - onto.mean(0)).T @ (points - points.mean(0)))
