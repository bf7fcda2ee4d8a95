"""Everybody in a photo: the detector's main person plus one pose run per other person it lists."""

from dataclasses import dataclass

import numpy as np

from garmentkit.body2d import KP
from garmentkit.frontend.crop import CropTransform, square_around, whole_image
from garmentkit.frontend.detector import Detector, PersonHint
from garmentkit.frontend.passes import PosePass, run_pass, same_person

_HEAD = [KP[n] for n in ("nose", "left_eye", "right_eye", "left_ear", "right_ear")]


@dataclass
class Person:
    """One person: ``box`` (x0, y0, x1, y1) in original pixels; ``found`` is None when the
    detector listed them but found no body."""

    box: tuple[float, float, float, float]
    found: PosePass | None

    @property
    def area(self) -> float:
        return (self.box[2] - self.box[0]) * (self.box[3] - self.box[1])


def _grow(box: tuple[float, float, float, float], factor: float) -> tuple[float, float, float, float]:
    cx, cy, hw, hh = (box[0] + box[2]) / 2, (box[1] + box[3]) / 2, (box[2] - box[0]) / 2, (box[3] - box[1]) / 2
    return cx - hw * factor, cy - hh * factor, cx + hw * factor, cy + hh * factor


def _head_in(found: PosePass, head: tuple[float, float, float, float]) -> bool:
    """Whether the detection's head keypoints sit in ``head`` (grown 1.5x)."""
    x0, y0, x1, y1 = _grow(head, 1.5)
    centre = np.median(found.keypoints[_HEAD], axis=0)
    return bool(x0 <= centre[0] <= x1 and y0 <= centre[1] <= y1)


def _hints(detector: Detector, image: np.ndarray, view: CropTransform) -> list[PersonHint]:
    """The detector's people list in original pixels."""
    hints = []
    for hint in detector.find_people(view.extract(image)):
        box = view.to_image(np.reshape(hint.box, (2, 2))).ravel()
        head = view.to_image(np.reshape(hint.head, (2, 2))).ravel()
        hints.append(PersonHint(tuple(map(float, box)), tuple(map(float, head)), hint.score))
    return hints


def _without_heads(image: np.ndarray, heads: list[tuple[float, float, float, float]]) -> np.ndarray:
    """A copy of ``image`` with the ``heads`` boxes (grown 1.3x) greyed out, so that a detector
    that starts from the face (BlazePose does) finds somebody else."""
    blanked = image.copy()
    height, width = image.shape[:2]
    for head in heads:
        x0, y0, x1, y1 = (int(round(v)) for v in _grow(head, 1.3))
        blanked[max(y0, 0):min(y1, height), max(x0, 0):min(x1, width)] = 127
    return blanked


def _pose_in_hint(detector: Detector, image: np.ndarray, hint: PersonHint, box: tuple[float, float, float, float],
                  padding: float, resolution: int) -> PosePass | None:
    """The first framing around ``hint`` (the detector is sensitive to framing) whose detection has
    its head in the hint's head box, on ``image`` with the other people's heads greyed out."""
    for framing in (square_around(box, padding, resolution), square_around(hint.box, padding, resolution),
                    square_around(box, 1.0, resolution)):
        found = run_pass(detector, image, framing)
        if found is not None and _head_in(found, hint.head):
            return found
    return None


def find_people(detector: Detector, image: np.ndarray, resolution: int, padding: float) -> list[Person]:
    """Every person seen, largest first. The whole-image detection belongs to the first listed
    person whose head it has; each other listed person gets their own pose run on a crop in which
    the other people's heads are greyed out; two detections of one person count once."""
    height, width = image.shape[:2]
    view = whole_image(width, height, resolution)
    main = run_pass(detector, image, view)
    hints = _hints(detector, image, view)
    main_hint = next((i for i, hint in enumerate(hints) if main is not None and _head_in(main, hint.head)), None)
    candidates: list[Person] = []
    for i, hint in enumerate(hints):
        box = tuple(float(v) for v in np.clip(hint.box, 0, [width, height, width, height]))
        if i == main_hint:
            found = main
        else:
            others = _without_heads(image, [h.head for j, h in enumerate(hints) if j != i])
            found = _pose_in_hint(detector, others, hint, box, padding, resolution)
        candidates.append(Person(found.extent(), found) if found is not None else Person(box, None))
    if main is not None and main_hint is None:
        candidates.append(Person(main.extent(), main))
    people: list[Person] = []
    for person in candidates:
        if person.found is None or not any(p.found and same_person(person.found, p.found) for p in people):
            people.append(person)
    if not people:
        found = _zoom_search(detector, image, resolution)
        people = [Person(found.extent(), found)] if found is not None else []
    return sorted(people, key=lambda p: -p.area)


def _zoom_search(detector: Detector, image: np.ndarray, resolution: int) -> PosePass | None:
    """For people too small to see at whole-image scale: overlapping windows of 1/2, then 1/3 of
    the photo; the most confident detection of the first level that finds anybody."""
    view = whole_image(image.shape[1], image.shape[0], resolution)
    for zoom in (2, 3):
        side, best = view.side // zoom, None
        steps = 2 * zoom - 1
        for gy in range(steps):
            for gx in range(steps):
                window = CropTransform(view.x0 + gx * side // 2, view.y0 + gy * side // 2, side, resolution)
                found = run_pass(detector, image, window)
                if found is not None and (best is None or found.score > best.score):
                    best = found
        if best is not None:
            return best
    return None
