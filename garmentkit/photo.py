"""A photo's detection as CRNet sees it: the encoded input ``s`` and the targets of ``L_c`` / ``L_d``.

Training on real photos, the real-photo evaluation and ``retarget`` all turn a
``frontend.DetectionResult`` into these arrays here, so the three cannot drift apart.
"""

import cv2
import numpy as np
import torch

from garmentkit import body2d
from garmentkit.camera import from_pixels
from garmentkit.data.torch_dataset import BOUNDARY_POINTS
from garmentkit.errors import InputError
from garmentkit.frontend.detect import DetectionResult
from garmentkit.model.losses import boundary_points


def photo_arrays(result: DetectionResult, resolution: int) -> dict[str, np.ndarray]:
    """``inputs`` (C, R, R) float32, ``keypoints_uv`` (K, 2) and ``visibility`` (K,) in normalised
    crop coordinates, ``boundary`` (P, 2) and ``boundary_valid`` (P,); ``InputError`` when the
    front end found no clothing on the person."""
    body = result.body2d
    if not result.clothing_crop.any():
        raise InputError("no clothing found on the person")
    boundary, valid = boundary_points(result.clothing_crop, BOUNDARY_POINTS)
    return {
        "inputs": body2d.encode(body, resolution),
        "keypoints_uv": from_pixels(torch.from_numpy(body.keypoints.astype(np.float32)), body.size).numpy(),
        "visibility": body.visibility.astype(np.float32),
        "boundary": boundary,
        "boundary_valid": valid,
    }


def outside_distance(result: DetectionResult) -> np.ndarray:
    """(R, R) float32 distance of each crop pixel to the person mask (0 inside), in normalised crop
    units: what refinement pulls garment points that fall outside the person back in with."""
    mask = result.body2d.person_mask
    if mask is None:
        return np.zeros((result.body2d.size, result.body2d.size), np.float32)
    outside = np.ascontiguousarray(~mask, dtype=np.uint8)
    distance = cv2.distanceTransform(outside, cv2.DIST_L2, 3) if mask.any() else np.zeros(mask.shape, np.float32)
    return (distance * (2.0 / mask.shape[0])).astype(np.float32)


def as_batch(arrays: dict[str, np.ndarray]) -> dict[str, torch.Tensor]:
    """One photo's ``photo_arrays`` as a batch of one."""
    return {key: torch.from_numpy(np.asarray(value))[None] for key, value in arrays.items()}
