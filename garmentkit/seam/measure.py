"""The front end measured on synthetic photos: keypoint error against the true keypoints (calibrated
and plain) and clothing-mask IoU against the true visible garment (``scripts/measure_bridge.py``)."""

from dataclasses import dataclass

import numpy as np

from garmentkit.body2d import KEYPOINT_NAMES, KP, body_keypoints_3d
from garmentkit.seam.detections import DetectedRenders
from garmentkit.seam.photos import SyntheticPhoto
from garmentkit.synth.sample import SampleGenerator


@dataclass
class Comparison:
    """Front end vs ground truth on one photo (``errors`` in photo pixels, ``KEYPOINT_NAMES`` order)."""

    errors: np.ndarray  # (K,) distance detected - true keypoint
    box_height: float  # true person box height, pixels
    crop_side: float  # side of the front end's network crop, photo pixels
    mask_iou: float  # clothing mask vs true visible garment
    flipped: bool  # left and right swapped (the swapped labelling fits much better)


def compare(result, photo: SyntheticPhoto, truth: np.ndarray) -> Comparison:
    """Compare a ``DetectionResult`` with ``photo``; ``truth`` (K, 2) are the true keypoints."""
    errors = np.linalg.norm(result.keypoints - truth, axis=1)
    swap = [KP[n.replace("left_", "@").replace("right_", "left_").replace("@", "right_")] for n in KEYPOINT_NAMES]
    flipped = bool(np.linalg.norm(result.keypoints[swap] - truth, axis=1).mean() < 0.5 * errors.mean())
    ys = np.flatnonzero(photo.person_mask.any(axis=1))
    union = (result.clothing_mask | photo.garment_mask).sum()
    iou = float((result.clothing_mask & photo.garment_mask).sum() / union) if union else 0.0
    return Comparison(errors, float(ys.max() + 1 - ys.min()), float(result.crop.side), iou, flipped)


@dataclass
class BridgeReport:
    """Front end vs ground truth over many photos; flipped (left/right swapped) ones counted apart.
    Errors against the calibrated keypoints (``body2d.body_keypoints_3d``) and the plain ones."""

    photos: int
    found: int
    flipped: int
    error_pct: np.ndarray  # (n, K) keypoint error, % of the true person box height
    error_px256: np.ndarray  # (n, K) keypoint error in pixels of the 256 network crop
    plain_pct: np.ndarray  # (n, K) like error_pct, against the uncalibrated body keypoints
    mask_iou: np.ndarray  # (n,)

    def summary(self) -> dict[str, float]:
        return {
            "photos": self.photos, "found": self.found, "flipped": self.flipped,
            "median_pct": float(np.median(self.error_pct)), "p90_pct": float(np.percentile(self.error_pct, 90)),
            "median_px256": float(np.median(self.error_px256)), "p90_px256": float(np.percentile(self.error_px256, 90)),
            "plain_median_pct": float(np.median(self.plain_pct)), "plain_p90_pct": float(np.percentile(self.plain_pct, 90)),
            "median_iou": float(np.median(self.mask_iou)), "p10_iou": float(np.percentile(self.mask_iou, 10)),
        }


def measure(frontend, generator: SampleGenerator, count: int, seed: int, **render_options) -> BridgeReport:
    """Render ``count`` photos (``render_photo`` options), run ``frontend`` on each and compare
    with the true keypoints and the true garment mask."""
    body = generator.body
    index = [list(body.keypoint_names).index(n) for n in KEYPOINT_NAMES]
    flipped, pct, px, plain, iou = 0, [], [], [], []
    renders = DetectedRenders(generator, frontend, count, seed, **render_options)
    for photo, result in renders:
        check = compare(result, photo, body_keypoints_3d(photo.keypoints, body.keypoint_names))
        iou.append(check.mask_iou)
        if check.flipped:
            flipped += 1
            continue
        pct.append(check.errors / check.box_height * 100)
        px.append(check.errors * 256 / check.crop_side)
        plain.append(np.linalg.norm(result.keypoints - photo.keypoints[index], axis=1) / check.box_height * 100)
    return BridgeReport(count, renders.found, flipped, np.array(pct), np.array(px), np.array(plain), np.array(iou))
