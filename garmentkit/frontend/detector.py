"""The detector plugin interface and the built-in MediaPipe Pose detector.

A detector finds one person's ``body2d.KEYPOINT_NAMES`` keypoints and person mask in an RGB image,
and lists where people are (for group photos). Register another one (DensePose, a whole-body
model...) as ``register("detector", NAME, factory)`` and select it with ``detect.detector=NAME``.
"""

import contextlib
import os
from collections.abc import Iterator
from dataclasses import dataclass
from typing import Protocol

import numpy as np

from garmentkit.body2d import KEYPOINT_NAMES


@dataclass
class PoseDetection:
    """One person in the image given to the detector (pixel coordinates of that image).

    keypoints: (K, 2) float32 (x, y) in ``KEYPOINT_NAMES`` order; visibility: (K,) in [0, 1];
    person_mask: (H, W) float32 probability; score: overall confidence in [0, 1].
    """

    keypoints: np.ndarray
    visibility: np.ndarray
    person_mask: np.ndarray
    score: float


@dataclass
class PersonHint:
    """Where one person is: ``box`` (x0, y0, x1, y1) should hold the whole body, ``head`` the head."""

    box: tuple[float, float, float, float]
    head: tuple[float, float, float, float]
    score: float


class Detector(Protocol):
    """What the front end needs from a detector; images are (H, W, 3) uint8 RGB."""

    def detect(self, rgb: np.ndarray) -> PoseDetection | None:
        """The most prominent person, or None if there is nobody."""

    def find_people(self, rgb: np.ndarray) -> list[PersonHint]:
        """Every person seen (possibly more than ``detect`` can return at once)."""


#: MediaPipe Pose landmark index of each ``KEYPOINT_NAMES`` entry (foot_index = big toe).
MEDIAPIPE_INDEX = {
    "nose": 0, "left_eye": 2, "right_eye": 5, "left_ear": 7, "right_ear": 8,
    "left_shoulder": 11, "right_shoulder": 12, "left_elbow": 13, "right_elbow": 14,
    "left_wrist": 15, "right_wrist": 16, "left_hip": 23, "right_hip": 24,
    "left_knee": 25, "right_knee": 26, "left_ankle": 27, "right_ankle": 28,
    "left_heel": 29, "right_heel": 30, "left_big_toe": 31, "right_big_toe": 32,
}
_LANDMARKS = np.array([MEDIAPIPE_INDEX[name] for name in KEYPOINT_NAMES])
#: A face box of width w is taken to belong to a body about this wide and tall (standing adult).
_BODY_FROM_FACE = {"left": 2.2, "right": 2.2, "up": 0.8, "down": 7.5}


@contextlib.contextmanager
def _quiet_native_logs() -> Iterator[None]:
    """Silence the TensorFlow Lite / glog lines MediaPipe's C++ code writes to stderr."""
    if os.environ.get("GARMENTKIT_DEBUG"):
        yield
        return
    saved = os.dup(2)
    devnull = os.open(os.devnull, os.O_WRONLY)
    try:
        os.dup2(devnull, 2)
        yield
    finally:
        os.dup2(saved, 2)
        os.close(saved)
        os.close(devnull)


class MediaPipeDetector:
    """MediaPipe Pose (legacy ``solutions.pose``, bundled full model, ``model_complexity=1``) for
    keypoints and the person mask; its bundled full-range face detector to count people."""

    def __init__(self, min_confidence: float = 0.5) -> None:
        import mediapipe as mp

        with _quiet_native_logs():
            self._pose = mp.solutions.pose.Pose(
                static_image_mode=True, model_complexity=1, enable_segmentation=True,
                min_detection_confidence=min_confidence,
            )
            self._faces = mp.solutions.face_detection.FaceDetection(model_selection=1, min_detection_confidence=min_confidence)
            blank = np.zeros((64, 64, 3), np.uint8)  # graphs load their models on worker threads:
            self._pose.process(blank)  # wait for that here, while their log lines are silenced
            self._faces.process(blank)

    def detect(self, rgb: np.ndarray) -> PoseDetection | None:
        with _quiet_native_logs():
            result = self._pose.process(np.ascontiguousarray(rgb))
        if result.pose_landmarks is None:
            return None
        height, width = rgb.shape[:2]
        marks = result.pose_landmarks.landmark
        keypoints = np.array([[marks[i].x * width, marks[i].y * height] for i in _LANDMARKS], np.float32)
        visibility = np.array([marks[i].visibility for i in _LANDMARKS], np.float32).clip(0, 1)
        mask = result.segmentation_mask
        mask = np.zeros((height, width), np.float32) if mask is None else np.asarray(mask, np.float32)
        return PoseDetection(keypoints, visibility, mask, float(visibility.mean()))

    def find_people(self, rgb: np.ndarray) -> list[PersonHint]:
        with _quiet_native_logs():
            result = self._faces.process(np.ascontiguousarray(rgb))
        height, width = rgb.shape[:2]
        hints = []
        for detection in result.detections or []:
            rel = detection.location_data.relative_bounding_box
            x0, y0, w, h = rel.xmin * width, rel.ymin * height, rel.width * width, rel.height * height
            f = _BODY_FROM_FACE
            body = (x0 - f["left"] * w, y0 - f["up"] * h, x0 + w + f["right"] * w, y0 + h + f["down"] * h)
            hints.append(PersonHint(body, (x0, y0, x0 + w, y0 + h), float(detection.score[0])))
        return hints
