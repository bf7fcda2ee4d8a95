"""A body-part map from 2D keypoints: each pixel labelled with its nearest skeleton part."""

import cv2
import numpy as np

from garmentkit.body2d import KP

#: Part labels, in map order.
PARTS: tuple[str, ...] = (
    "head", "torso",
    "upperarm_l", "forearm_l", "hand_l", "upperarm_r", "forearm_r", "hand_r",
    "thigh_l", "calf_l", "foot_l", "thigh_r", "calf_r", "foot_r",
)
UPPER_PARTS = ("torso", "upperarm_l", "forearm_l", "upperarm_r", "forearm_r")
LOWER_PARTS = ("torso", "thigh_l", "calf_l", "thigh_r", "calf_r")
_FACE = [KP[n] for n in ("nose", "left_eye", "right_eye", "left_ear", "right_ear")]
#: A hand reaches this fraction of the forearm's length past the wrist.
HAND_LENGTH = 0.45


def point(keypoints: np.ndarray, name: str) -> np.ndarray:
    return keypoints[KP[name]].astype(np.float64)


def head_centre(keypoints: np.ndarray) -> np.ndarray:
    return np.median(keypoints[_FACE], axis=0).astype(np.float64)


def hand_centre(keypoints: np.ndarray, side: str) -> np.ndarray:
    wrist, elbow = point(keypoints, f"{side}_wrist"), point(keypoints, f"{side}_elbow")
    return wrist + (wrist - elbow) * HAND_LENGTH / 2


def torso_axis(keypoints: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """(mid-shoulder, mid-hip) points."""
    shoulders = (point(keypoints, "left_shoulder") + point(keypoints, "right_shoulder")) / 2
    hips = (point(keypoints, "left_hip") + point(keypoints, "right_hip")) / 2
    return shoulders, hips


def _polylines(keypoints: np.ndarray) -> dict[str, list[np.ndarray]]:
    kp = lambda name: point(keypoints, name)  # noqa: E731
    lines = {"head": [head_centre(keypoints)]}
    for side, tag in (("left", "l"), ("right", "r")):
        wrist, elbow = kp(f"{side}_wrist"), kp(f"{side}_elbow")
        lines[f"upperarm_{tag}"] = [kp(f"{side}_shoulder"), elbow]
        lines[f"forearm_{tag}"] = [elbow, wrist]
        lines[f"hand_{tag}"] = [wrist, wrist + (wrist - elbow) * HAND_LENGTH]
        lines[f"thigh_{tag}"] = [kp(f"{side}_hip"), kp(f"{side}_knee")]
        lines[f"calf_{tag}"] = [kp(f"{side}_knee"), kp(f"{side}_ankle")]
        lines[f"foot_{tag}"] = [kp(f"{side}_heel"), kp(f"{side}_ankle"), kp(f"{side}_big_toe")]
    return lines


def head_radius(keypoints: np.ndarray) -> float:
    """About half the head's width in pixels (from the ears, or the torso length in profile)."""
    ears = np.linalg.norm(point(keypoints, "left_ear") - point(keypoints, "right_ear"))
    shoulders, hips = torso_axis(keypoints)
    return float(max(0.6 * ears, 0.2 * np.linalg.norm(hips - shoulders), 1.0))


def part_map(keypoints: np.ndarray, size: int) -> np.ndarray:
    """(size, size) index into ``PARTS`` of each pixel's nearest part (the head is a disc of
    ``head_radius``); keypoints are (K, 2) crop pixels. Computed at half resolution."""
    half = (size + 1) // 2
    points = keypoints / 2.0
    shift = 4
    distances = np.empty((len(PARTS), half, half), np.float32)
    lines = _polylines(points)
    torso = [point(points, n) for n in ("left_shoulder", "right_shoulder", "right_hip", "left_hip")]
    for i, name in enumerate(PARTS):
        canvas = np.full((half, half), 255, np.uint8)
        if name == "torso":
            poly = np.round((np.array(torso) - 0.5) * (1 << shift)).astype(np.int32)
            cv2.fillPoly(canvas, [poly], 0, lineType=cv2.LINE_8, shift=shift)
            cv2.polylines(canvas, [poly], True, 0, lineType=cv2.LINE_8, shift=shift)
        else:
            pts = np.round((np.array(lines[name]) - 0.5) * (1 << shift)).astype(np.int32)
            if len(pts) == 1:
                cv2.circle(canvas, tuple(int(v) for v in pts[0]), 1 << shift, 0, -1, shift=shift)
            else:
                cv2.polylines(canvas, [pts], False, 0, lineType=cv2.LINE_8, shift=shift)
        distances[i] = cv2.distanceTransform(canvas, cv2.DIST_L2, 3) if (canvas == 0).any() else np.float32(1e6)
    distances[PARTS.index("head")] -= head_radius(points)
    labels = distances.argmin(axis=0).astype(np.uint8)
    return cv2.resize(labels, (size, size), interpolation=cv2.INTER_NEAREST)
