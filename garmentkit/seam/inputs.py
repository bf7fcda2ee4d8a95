"""How close the network input of a photo is to the synthetic input of the same person: the seam
between synthetic training data and real photos, measured per channel of ``body2d.encode``
(``scripts/measure_input_seam.py``)."""

from dataclasses import dataclass

import cv2
import numpy as np

from garmentkit import body2d
from garmentkit.seam.detections import DetectedRenders


@dataclass
class InputAgreement:
    """Per-channel agreement of two encoded inputs (``body2d.encode``, same resolution).

    limb_on: (L,) bool, the limb is drawn in the synthetic input; limb_agrees: (L,) bool, drawn in
    both or in neither; limb_overlap: (L,) soft IoU sum(min)/sum(max) where drawn in both (NaN
    elsewhere); mask_iou: IoU of the person-mask channels (thresholded at 0.5).
    """

    limb_on: np.ndarray
    limb_agrees: np.ndarray
    limb_overlap: np.ndarray
    mask_iou: float


def compare_inputs(synthetic: np.ndarray, photo: np.ndarray, drawn: float = 0.05) -> InputAgreement:
    """Compare two encoded inputs (C, R, R); a limb channel counts as drawn when its peak exceeds ``drawn``."""
    limbs = len(body2d.LIMBS)
    on_syn = synthetic[:limbs].max(axis=(1, 2)) > drawn
    on_photo = photo[:limbs].max(axis=(1, 2)) > drawn
    both = on_syn & on_photo
    overlap = np.full(limbs, np.nan)
    low, high = np.minimum(synthetic[:limbs], photo[:limbs]).sum(axis=(1, 2)), np.maximum(synthetic[:limbs], photo[:limbs]).sum(axis=(1, 2))
    overlap[both] = low[both] / np.maximum(high[both], 1e-9)
    a, b = synthetic[-1] > 0.5, photo[-1] > 0.5
    union = (a | b).sum()
    return InputAgreement(on_syn, on_syn == on_photo, overlap, float((a & b).sum() / union) if union else 1.0)


def sample_and_photo_inputs(arrays: dict[str, np.ndarray], result, photo_side: int, resolution: int) -> tuple[np.ndarray, np.ndarray]:
    """Encoded inputs of a synthetic sample (its stored arrays) and of the front end's ``result`` on
    a photo of it that is the sample's crop at ``photo_side`` px (rows past an upper-body cut
    missing), both in the sample's crop frame."""
    size = arrays["person_mask"].shape[-1]
    synthetic = body2d.encode(body2d.Body2D(arrays["keypoints"], arrays["visibility"], size, arrays["person_mask"]), resolution)
    mask = np.zeros((photo_side, photo_side), np.float32)
    mask[: len(result.person_mask)] = result.person_mask
    mask = cv2.resize(mask, (size, size), interpolation=cv2.INTER_AREA) > 0.5
    keypoints = (result.keypoints * (size / photo_side)).astype(np.float32)
    photo = body2d.encode(body2d.Body2D(keypoints, result.visibility.astype(np.float32), size, mask), resolution)
    return synthetic, photo


def measure_seam(generator, frontend, count: int, seed: int, resolution: int = 128) -> list[InputAgreement]:
    """``InputAgreement`` of ``count`` synthetic samples rendered as photos (their own framing;
    upper-body ones end at their cut) and run through ``frontend``; photos without a detection are left out."""
    renders = DetectedRenders(generator, frontend, count, seed, zoom=(1.0, 1.0), shift=0.0)
    return [compare_inputs(*sample_and_photo_inputs(photo.sample.arrays, result, photo.image.shape[1], resolution))
            for photo, result in renders]
