"""The diagnostic picture of one detection: photo with people, crop and skeleton; the crop with the
person mask, clothing mask and its boundary; the network input (``body2d.encode`` + ``preview``)."""


import cv2
import numpy as np

from garmentkit import body2d
from garmentkit.frontend.detect import DetectionResult
from garmentkit.frontend.passes import SEEN

PANEL = 512
_PERSON_BGR = np.array([230, 160, 40], np.float32)
_CLOTH_BGR = np.array([40, 40, 230], np.float32)


def _skeleton(panel: np.ndarray, points: np.ndarray, visibility: np.ndarray) -> None:
    hues = np.linspace(0, 170, len(body2d.LIMBS), endpoint=False).astype(np.uint8)
    for (a, b), hue in zip(body2d.LIMBS, hues):
        i, j = body2d.KP[a], body2d.KP[b]
        color = tuple(int(c) for c in cv2.cvtColor(np.array([[[hue, 255, 255]]], np.uint8), cv2.COLOR_HSV2BGR)[0, 0])
        style = 2 if min(visibility[i], visibility[j]) >= SEEN else 1
        cv2.line(panel, tuple(np.round(points[i]).astype(int)), tuple(np.round(points[j]).astype(int)), color, style, cv2.LINE_AA)
    for (x, y), vis in zip(points, visibility):
        cv2.circle(panel, (int(round(x)), int(round(y))), 3, (255, 255, 255) if vis >= SEEN else (90, 90, 90), -1, cv2.LINE_AA)


def _photo_panel(rgb: np.ndarray, result: DetectionResult) -> np.ndarray:
    height, width = rgb.shape[:2]
    scale = PANEL / max(height, width)
    panel = np.full((PANEL, PANEL, 3), 40, np.uint8)
    small = cv2.resize(cv2.cvtColor(rgb, cv2.COLOR_RGB2BGR), (max(1, round(width * scale)), max(1, round(height * scale))),
                       interpolation=cv2.INTER_AREA)
    panel[:small.shape[0], :small.shape[1]] = small
    for i, box in enumerate(result.people):
        p0, p1 = (np.array(box).reshape(2, 2) * scale).round().astype(int)
        chosen = i == result.person_index
        cv2.rectangle(panel, tuple(p0), tuple(p1), (0, 220, 255) if chosen else (160, 160, 160), 1, cv2.LINE_AA)
        cv2.putText(panel, str(i), (int(p0[0]) + 3, int(p0[1]) + 14), cv2.FONT_HERSHEY_SIMPLEX, 0.45, (0, 220, 255), 1, cv2.LINE_AA)
    x0, y0, x1, y1 = (np.array(result.crop.box) * scale).round().astype(int)
    cv2.rectangle(panel, (int(x0), int(y0)), (int(x1), int(y1)), (0, 255, 0), 2, cv2.LINE_AA)
    _skeleton(panel, result.keypoints * scale, result.visibility)
    return panel


def _crop_panel(rgb: np.ndarray, result: DetectionResult) -> np.ndarray:
    crop = result.crop.resized(PANEL)
    image = cv2.cvtColor(crop.extract(rgb), cv2.COLOR_RGB2BGR).astype(np.float32)
    person = crop.extract(result.person_mask)
    cloth = crop.extract(result.clothing_mask)
    image[person & ~cloth] = image[person & ~cloth] * 0.6 + _PERSON_BGR * 0.4
    image[cloth] = image[cloth] * 0.5 + _CLOTH_BGR * 0.5
    panel = image.clip(0, 255).astype(np.uint8)
    points = result.boundary * (PANEL / result.crop.size)
    for x, y in points[:: max(1, len(points) // 3000)]:
        cv2.circle(panel, (int(x), int(y)), 1, (0, 255, 255), -1)
    _skeleton(panel, crop.to_crop(result.keypoints), result.visibility)
    return panel


def _input_panel(result: DetectionResult) -> np.ndarray:
    picture = body2d.preview(body2d.encode(result.body2d, result.crop.size))
    return cv2.resize(picture, (PANEL, PANEL), interpolation=cv2.INTER_NEAREST)


def diagnostic_image(rgb: np.ndarray, result: DetectionResult, title: str) -> np.ndarray:
    """BGR picture: photo (people boxes, chosen in yellow, crop in green, skeleton), crop with
    person (blue) and clothing (red) masks and the clothing boundary (yellow), network input."""
    panels = np.concatenate([_photo_panel(rgb, result), _crop_panel(rgb, result), _input_panel(result)], axis=1)
    info = result.summary()
    lines = [
        f"{title}   people seen: {info['people_count']}   person: {result.person_index}   pass kept: {result.detection_pass}   "
        + "   ".join(f"score {k} {v:.2f}" for k, v in result.scores.items()),
        f"clothing ({result.clothing_source}; {', '.join(result.classes)}): {info['mask_areas']['clothing_px']} px, "
        f"person {info['mask_areas']['person_px']} px, inside person {info['mask_areas']['clothing_inside_person']:.1%}   "
        + "  ".join(f"{k} {v:.0f} ms" for k, v in info["timings_ms"].items()),
    ]
    header = np.full((52, panels.shape[1], 3), 255, np.uint8)
    for row, text in enumerate(lines):
        cv2.putText(header, text, (8, 20 + 22 * row), cv2.FONT_HERSHEY_SIMPLEX, 0.5, (0, 0, 0), 1, cv2.LINE_AA)
    return np.concatenate([header, panels], axis=0)
