"""The 2D body input ``s``: ONE representation for synthetic samples and real photos.

Both sides produce a ``Body2D`` (keypoints in a square crop, their visibility, the person mask)
and ``encode`` turns it into the network input, so training and test inputs cannot drift apart.
The synthetic side projects the body model's keypoints (``body_keypoints_3d``); the image side maps
a detector's landmarks onto ``KEYPOINT_NAMES``.

Encoding (``encode``): one channel per limb in ``LIMBS`` (a soft line between two keypoints, drawn
when both are ``seen``; left and right limbs are separate channels) and a last channel with the
person mask. Values in [0, 1], shape (len(LIMBS) + 1, R, R).

Visibility, one rule for both sides (``seen``): a keypoint is in the input when its score reaches
``VISIBILITY_THRESHOLD`` and it lies inside the crop; drawn limbs are full strength. The detector's
score is a confidence that the keypoint is *there*, not that it is unoccluded (MediaPipe scores the
face and shoulders of a back view near 1), so synthetic samples score 1 for every keypoint in the
crop (and above an upper-body photo's bottom edge). Measured on 40 bridge renders of all views, a
quarter of them upper-body photos (``scripts/calibrate_visibility.py``): at threshold 0.5 the
detector's seen/not-seen agrees with that rule on 94.2 % of all keypoints and on 94.0 % of those
out of the photo (0.3: 94.8 / 93.4 %, 0.7: 91.3 / 94.6 %). Ray-cast self-occlusion, the rule the
synthetic samples used before, agreed on 72 % (60 full-body renders).
"""

import functools
from dataclasses import dataclass

import cv2
import numpy as np

#: The shared keypoint set: COCO-17 order, then heels and big toes (MediaPipe has all of them).
KEYPOINT_NAMES: tuple[str, ...] = (
    "nose", "left_eye", "right_eye", "left_ear", "right_ear",
    "left_shoulder", "right_shoulder", "left_elbow", "right_elbow", "left_wrist", "right_wrist",
    "left_hip", "right_hip", "left_knee", "right_knee", "left_ankle", "right_ankle",
    "left_heel", "right_heel", "left_big_toe", "right_big_toe",
)
KP = {name: i for i, name in enumerate(KEYPOINT_NAMES)}

#: Limbs drawn into the input, as keypoint-name pairs.
LIMBS: tuple[tuple[str, str], ...] = (
    ("left_shoulder", "left_elbow"), ("left_elbow", "left_wrist"),
    ("right_shoulder", "right_elbow"), ("right_elbow", "right_wrist"),
    ("left_hip", "left_knee"), ("left_knee", "left_ankle"), ("left_ankle", "left_big_toe"),
    ("right_hip", "right_knee"), ("right_knee", "right_ankle"), ("right_ankle", "right_big_toe"),
    ("left_shoulder", "right_shoulder"), ("left_hip", "right_hip"),
    ("left_shoulder", "left_hip"), ("right_shoulder", "right_hip"),
    ("nose", "left_ear"), ("nose", "right_ear"),
)
CHANNELS = len(LIMBS) + 1
#: Score from which a keypoint counts as seen (calibrated: see the module docstring).
VISIBILITY_THRESHOLD = 0.5


@dataclass
class Body2D:
    """A person in a square crop of ``size`` pixels.

    keypoints: (K, 2) float32 pixel (x, y) in the crop, K = len(KEYPOINT_NAMES);
    visibility: (K,) float32 in [0, 1]; person_mask: (size, size) bool, or None if unknown.
    """

    keypoints: np.ndarray
    visibility: np.ndarray
    size: int
    person_mask: np.ndarray | None = None

    def __post_init__(self) -> None:
        if self.keypoints.shape != (len(KEYPOINT_NAMES), 2) or self.visibility.shape != (len(KEYPOINT_NAMES),):
            raise ValueError(f"Body2D needs ({len(KEYPOINT_NAMES)}, 2) keypoints and ({len(KEYPOINT_NAMES)},) visibility")


@functools.cache
def _calibration(body_keypoint_names: tuple[str, ...]) -> np.ndarray:
    """(K, K_body) affine weights of ``garmentkit.keypoint_calibration`` over the given names."""
    from garmentkit.keypoint_calibration import WEIGHTS

    names = list(body_keypoint_names)
    missing = sorted({n for row in WEIGHTS.values() for n in row} - set(names))
    if missing:
        raise ValueError(f"the keypoint calibration needs body keypoints {missing}")
    weights = np.zeros((len(KEYPOINT_NAMES), len(names)), np.float32)
    for k, name in enumerate(KEYPOINT_NAMES):
        for other, w in WEIGHTS[name].items():
            weights[k, names.index(other)] = w
    return weights


def body_keypoints_3d(body_keypoints: np.ndarray, body_keypoint_names: list[str]) -> np.ndarray:
    """``KEYPOINT_NAMES`` from a body model's keypoints (..., K_body, D) (numpy, or torch), in the
    detector's convention: each is a fixed affine combination of body keypoints (calibrated by
    ``scripts/calibrate_keypoints.py``: MediaPipe's hips, shoulders, ankles... sit off anny's
    regressor). Affine, so it commutes with the weak-perspective camera (2D input works too)."""
    weights = _calibration(tuple(body_keypoint_names))
    if isinstance(body_keypoints, np.ndarray):
        return (weights @ body_keypoints).astype(body_keypoints.dtype)
    return body_keypoints.new_tensor(weights) @ body_keypoints


def seen(body: Body2D) -> np.ndarray:
    """(K,) bool: the keypoints the input shows (score >= ``VISIBILITY_THRESHOLD``, inside the crop)."""
    inside = ((body.keypoints >= 0) & (body.keypoints < body.size)).all(axis=1)
    return (body.visibility >= VISIBILITY_THRESHOLD) & inside


def encode(body: Body2D, resolution: int, line_width: float | None = None) -> np.ndarray:
    """The network input (CHANNELS, resolution, resolution) float32 for one ``Body2D``."""
    scale = resolution / body.size
    width = line_width if line_width is not None else max(1.0, resolution / 42)
    points = body.keypoints * scale
    channels = np.zeros((CHANNELS, resolution, resolution), dtype=np.float32)
    shown = seen(body)
    shift = 4  # sub-pixel precision for cv2.line
    for c, (a, b) in enumerate(LIMBS):
        if not (shown[KP[a]] and shown[KP[b]]):
            continue
        p0 = np.round(points[KP[a]] * (1 << shift)).astype(np.int64)
        p1 = np.round(points[KP[b]] * (1 << shift)).astype(np.int64)
        canvas = np.zeros((resolution, resolution), dtype=np.float32)
        cv2.line(canvas, tuple(int(v) for v in p0), tuple(int(v) for v in p1), 1.0,
                 thickness=max(1, int(round(width))), lineType=cv2.LINE_AA, shift=shift)
        blurred = cv2.GaussianBlur(canvas, (0, 0), sigmaX=width / 2)
        channels[c] = blurred / max(float(blurred.max()), 1e-6)
    if body.person_mask is not None:
        mask = cv2.resize(body.person_mask.astype(np.float32), (resolution, resolution), interpolation=cv2.INTER_AREA)
        channels[-1] = mask
    return channels


def preview(channels: np.ndarray) -> np.ndarray:
    """A BGR uint8 picture of an encoded input: limbs in distinct colours over the grey mask."""
    resolution = channels.shape[-1]
    image = np.repeat((channels[-1] * 90 + 20)[..., None], 3, axis=2)
    hues = np.linspace(0, 170, len(LIMBS), endpoint=False).astype(np.uint8)
    for c, hue in enumerate(hues):
        color = cv2.cvtColor(np.array([[[hue, 255, 255]]], np.uint8), cv2.COLOR_HSV2BGR)[0, 0].astype(np.float32)
        alpha = channels[c][..., None]
        image = image * (1 - alpha) + color * alpha
    return image.clip(0, 255).astype(np.uint8).reshape(resolution, resolution, 3)
