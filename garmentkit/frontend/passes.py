"""One detector run on a square crop of the photo, mapped back to original pixels."""

from dataclasses import dataclass

import cv2
import numpy as np

from garmentkit.body2d import KP
from garmentkit.frontend.crop import CropTransform
from garmentkit.frontend.detector import Detector

#: Keypoints with at least this visibility count as seen (extent, checks, drawing).
SEEN = 0.5


@dataclass
class PosePass:
    """A detection in ``crop``: keypoints in original pixels (visibility 0 outside the photo),
    the person mask as a (size, size) float map in crop pixels."""

    crop: CropTransform
    keypoints: np.ndarray
    visibility: np.ndarray
    mask: np.ndarray
    score: float

    def seen(self) -> np.ndarray:
        return self.visibility >= SEEN

    def person_component(self) -> np.ndarray:
        """(size, size) bool: the mask's connected parts that hold the seen keypoints."""
        mask = (self.mask > 0.5).astype(np.uint8)
        count, labels = cv2.connectedComponents(mask, connectivity=8)
        if count <= 1:
            return mask > 0
        points = np.round(self.crop.to_crop(self.keypoints[self.seen()])).astype(int)
        inside = (points >= 0).all(axis=1) & (points < self.crop.size).all(axis=1)
        keep = np.unique(labels[points[inside, 1], points[inside, 0]])
        keep = keep[keep > 0]
        if len(keep) == 0:
            return mask > 0
        return np.isin(labels, keep)

    def extent(self) -> tuple[float, float, float, float]:
        """(x0, y0, x1, y1) original-pixel box of the seen keypoints and the person's mask."""
        points = [self.keypoints[self.seen()] if self.seen().any() else self.keypoints]
        ys, xs = np.nonzero(self.person_component())
        if len(xs):
            corners = np.array([[xs.min(), ys.min()], [xs.max() + 1, ys.max() + 1]], np.float32)
            points.append(self.crop.to_image(corners))
        points = np.concatenate(points)
        return (float(points[:, 0].min()), float(points[:, 1].min()), float(points[:, 0].max()), float(points[:, 1].max()))


#: Two detections whose torsos lie within this fraction of the person's size are the same person.
SAME_PERSON = 0.25
_TORSO = [KP[n] for n in ("left_shoulder", "right_shoulder", "left_hip", "right_hip")]


def moved_little(keypoints: np.ndarray, other: np.ndarray, box: tuple[float, float, float, float]) -> bool:
    """Whether two sets of keypoints (K, 2) belong to the person in ``box`` (the first set's
    extent): their torso keypoints lie within ``SAME_PERSON`` of the box's size."""
    x0, y0, x1, y1 = box
    size = max(x1 - x0, y1 - y0, 1.0)
    shift = np.linalg.norm(keypoints[_TORSO] - other[_TORSO], axis=1).mean()
    return bool(shift < SAME_PERSON * size)


def same_person(a: PosePass, b: PosePass) -> bool:
    """Whether two detections are of the same person (their torso keypoints agree)."""
    return moved_little(a.keypoints, b.keypoints, a.extent())


def run_pass(detector: Detector, image: np.ndarray, crop: CropTransform) -> PosePass | None:
    """Run ``detector`` on ``crop`` of ``image``; None if it finds nobody."""
    found = detector.detect(crop.extract(image))
    if found is None:
        return None
    keypoints = crop.to_image(found.keypoints)
    height, width = image.shape[:2]
    inside = (keypoints[:, 0] >= 0) & (keypoints[:, 0] < width) & (keypoints[:, 1] >= 0) & (keypoints[:, 1] < height)
    in_photo = crop.extract(np.ones((height, width), np.uint8)).astype(np.float32)  # no person in the padding
    return PosePass(crop, keypoints, np.where(inside, found.visibility, 0.0).astype(np.float32),
                    found.person_mask.astype(np.float32) * in_photo, found.score)
