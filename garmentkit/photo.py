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

#: Mask contour points this close to the photo's edge (crop pixels) lie on the edge, not on a silhouette.
EDGE_MARGIN_PX = 2


def has_clothing(result: DetectionResult) -> bool:
    """Whether the front end found clothing on the person (a non-empty clothing mask in the crop):
    without it ``L_d`` has no target and a fit can only use the contacts ``L_c``."""
    return bool(result.clothing_crop.any())


def require_clothing(result: DetectionResult) -> None:
    """``InputError`` when the front end found the person but no clothing on them (nothing for ``L_d``)."""
    if not has_clothing(result):
        raise InputError("no clothing found on the person")


def photo_arrays(result: DetectionResult, resolution: int, allow_no_clothing: bool = False) -> dict[str, np.ndarray]:
    """``person_arrays`` and ``clothing_arrays`` of one detection together.

    Without clothing on the person (``has_clothing`` false) this is an ``InputError`` (training on
    real photos skips such a photo), unless ``allow_no_clothing``."""
    if not allow_no_clothing:
        require_clothing(result)
    return {**person_arrays(result, resolution), **clothing_arrays(result, allow_no_clothing)}


def person_arrays(result: DetectionResult, resolution: int) -> dict[str, np.ndarray]:
    """What needs the person alone: ``inputs`` (C, R, R) float32 (CRNet's ``s``), ``keypoints_uv``
    (K, 2) and ``visibility`` (K,) in normalised crop coordinates."""
    body = result.body2d
    return {
        "inputs": body2d.encode(body, resolution),
        "keypoints_uv": from_pixels(torch.from_numpy(body.keypoints.astype(np.float32)), body.size).numpy(),
        "visibility": body.visibility.astype(np.float32),
    }


def clothing_arrays(result: DetectionResult, allow_no_clothing: bool = False) -> dict[str, np.ndarray]:
    """The targets of ``L_d``: ``boundary`` (P, 2) and ``boundary_valid`` (P,). With
    ``allow_no_clothing`` also ``has_clothing`` () bool, which ``PhotoTargets`` passes on so that
    ``L_d`` gets weight 0 for a photo without clothing and its fit uses the contacts alone (``retarget``)."""
    boundary, valid = photo_boundary(result, result.clothing_crop, BOUNDARY_POINTS)
    arrays = {"boundary": boundary, "boundary_valid": valid}
    if allow_no_clothing:
        arrays["has_clothing"] = np.array(has_clothing(result))
    return arrays


def in_photo(result: DetectionResult, size: int, margin: float = 0.0) -> np.ndarray:
    """(size, size) bool: the pixels of a ``size`` crop (the detection's framing) that show the
    photo, at least ``margin`` crop pixels in from its edges. A crop can reach past the photo (an
    upper-body photo ends at the waist): there the masks are empty because nothing was seen."""
    crop, (width, height) = result.crop.resized(size), result.image_size
    centres = np.arange(size) + 0.5
    xs, ys = crop.to_image(np.stack([centres, centres], axis=1)).T
    edge = margin / crop.scale
    return ((ys >= edge) & (ys < height - edge))[:, None] & ((xs >= edge) & (xs < width - edge))[None, :]


def photo_boundary(result: DetectionResult, mask: np.ndarray, count: int) -> tuple[np.ndarray, np.ndarray]:
    """``boundary_points`` of a crop mask (clothing or person), with the points where the mask only
    meets the photo's edge marked invalid: the photo ends there, not the garment or the person."""
    points, valid = boundary_points(mask, count)
    size = mask.shape[0]
    pixels = ((points + 1.0) * (size / 2.0)).astype(int).clip(0, size - 1)
    return points, valid & in_photo(result, size, margin=EDGE_MARGIN_PX)[pixels[:, 1], pixels[:, 0]]


def outside_distance(result: DetectionResult) -> np.ndarray:
    """(R, R) float32 distance of each crop pixel to the person mask (0 inside, and 0 outside the
    photo, where nobody could be seen), in normalised crop units: what refinement pulls garment
    points that fall outside the person back in with."""
    mask = result.body2d.person_mask
    if mask is None:
        return np.zeros((result.body2d.size, result.body2d.size), np.float32)
    return _distance_outside(result, mask)


def outside_clothing_distance(result: DetectionResult) -> np.ndarray:
    """(R, R) float32 distance of each crop pixel to the clothing mask with its holes filled (an arm
    or a bag in front of the garment hides it, it does not end it), 0 outside the photo, normalised
    crop units: what refinement pulls garment points on bare arms or the background in with."""
    filled = np.zeros(result.clothing_crop.shape, np.uint8)
    contours, _ = cv2.findContours(result.clothing_crop.astype(np.uint8), cv2.RETR_EXTERNAL, cv2.CHAIN_APPROX_NONE)
    cv2.drawContours(filled, contours, -1, 1, thickness=cv2.FILLED)
    return _distance_outside(result, filled > 0)


def _distance_outside(result: DetectionResult, mask: np.ndarray) -> np.ndarray:
    outside = np.ascontiguousarray(~mask, dtype=np.uint8)
    distance = cv2.distanceTransform(outside, cv2.DIST_L2, 3) if mask.any() else np.zeros(mask.shape, np.float32)
    distance = np.where(in_photo(result, mask.shape[0]), distance, 0.0)
    return (distance * (2.0 / mask.shape[0])).astype(np.float32)


def as_batch(arrays: dict[str, np.ndarray]) -> dict[str, torch.Tensor]:
    """One photo's ``photo_arrays`` as a batch of one."""
    return {key: torch.from_numpy(np.asarray(value))[None] for key, value in arrays.items()}
