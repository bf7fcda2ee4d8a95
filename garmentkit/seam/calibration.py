"""Fit the keypoint calibration: the body model's keypoints moved to where the detector puts them
on synthetic photos (``seam.photos``).

Each calibrated keypoint is a fixed affine combination of the body's keypoints, ``W @ X`` with rows
summing to 1: its own keypoint plus a few neighbours. Under a weak-perspective camera an affine
combination of 3D points projects to the same combination of their projections, so ``W`` fitted on
2D renders (detected vs projected keypoints) holds in 3D for every view. ``body2d.body_keypoints_3d``
applies it; ``scripts/calibrate_keypoints.py`` writes the weights to ``garmentkit/keypoint_calibration.py``.
"""

import numpy as np

from garmentkit.body2d import KEYPOINT_NAMES


def _neighbours(name: str) -> list[str]:
    """Body keypoints whose offsets from ``name`` may move it (same limb, the other side's twin)."""
    if name == "nose":
        return ["left_eye", "right_eye", "left_ear", "right_ear", "left_shoulder", "right_shoulder"]
    side, other = ("left", "right") if name.startswith("left") else ("right", "left")
    part = name.split("_", 1)[1]
    table = {
        "eye": ["*_ear", "#_eye", "nose"], "ear": ["*_eye", "#_ear", "nose", "*_shoulder"],
        "shoulder": ["#_shoulder", "*_elbow", "*_hip", "nose"], "elbow": ["*_shoulder", "*_wrist"],
        "wrist": ["*_elbow"], "hip": ["#_hip", "*_shoulder", "*_knee"], "knee": ["*_hip", "*_ankle", "#_knee"],
        "ankle": ["*_knee", "*_heel", "*_big_toe"], "heel": ["*_ankle", "*_big_toe", "*_knee"],
        "big_toe": ["*_ankle", "*_heel", "*_small_toe"],
    }
    return [n.replace("*", side).replace("#", other) for n in table[part]]


def _fit_row(residual: np.ndarray, features: np.ndarray, ridge: float, iterations: int = 6) -> np.ndarray:
    """Coefficients c of ``residual (n, 2) ~ features (n, 2, m) @ c``: ridge, Huber-reweighted."""
    n, _, m = features.shape
    flat_f, flat_r = features.reshape(-1, m), residual.reshape(-1)
    scale = float((flat_f**2).mean()) if n else 1.0
    weight = np.ones(n)
    coef = np.zeros(m)
    for _ in range(iterations if n else 0):
        w2 = np.repeat(weight, 2)
        gram = (flat_f * w2[:, None]).T @ flat_f + ridge * scale * n * np.eye(m)
        coef = np.linalg.solve(gram, (flat_f * w2[:, None]).T @ flat_r)
        error = np.linalg.norm(residual - features @ coef, axis=1)
        delta = 1.5 * max(float(np.median(error)), 1e-6)
        weight = np.minimum(1.0, delta / np.maximum(error, 1e-12))
    return coef


def fit_calibration(detected: np.ndarray, projected: np.ndarray, body_names: list[str],
                    keep: np.ndarray, ridge: float = 1e-2) -> np.ndarray:
    """(len(KEYPOINT_NAMES), len(body_names)) affine weights from N renders (robust least squares).

    detected: (N, K, 2) detector keypoints (``KEYPOINT_NAMES``); projected: (N, B, 2) the body's
    projected keypoints (``body_names``); keep: (N, K) bool samples to fit on.
    """
    names = list(body_names)
    weights = np.zeros((len(KEYPOINT_NAMES), len(names)))
    for k, name in enumerate(KEYPOINT_NAMES):
        own = names.index(name)
        others = [names.index(n) for n in _neighbours(name) if n in names]
        rows = keep[:, k]
        residual = detected[rows, k] - projected[rows, own]
        features = (projected[rows][:, others] - projected[rows, own][:, None]).transpose(0, 2, 1)
        coef = _fit_row(residual, features, ridge)
        weights[k, others] = coef
        weights[k, own] = 1.0 - coef.sum()
    return weights.astype(np.float32)
