"""The front end in one call: photo -> people -> two-pass pose -> crop -> person and clothing masks.

Framing (DESIGN.md section 3): the detector runs on the whole photo, then again on a square crop
padded around the person (``detect.pass_padding``) when that crop zooms in (``detect.second_pass_zoom``);
the more confident result is kept. The network
crop is the square around the person's box (seen keypoints and mask) times ``detect.crop_padding``.

In a video, ``Frontend.follow`` runs one pass on the framing around the previous frame's person
(what the second pass would use) and falls back to ``run`` when it finds nobody or somebody else.
"""

import inspect
import time
from collections.abc import Sequence
from concurrent.futures import Future, ThreadPoolExecutor
from dataclasses import dataclass, field
from typing import Any

import cv2
import numpy as np

from garmentkit.body2d import KEYPOINT_NAMES, Body2D
from garmentkit.errors import InputError
from garmentkit.frontend.clothing import ClothingSegmenter, boundary_points
from garmentkit.frontend.crop import CropTransform, square_around, transfer
from garmentkit.frontend.detector import Detector
from garmentkit.frontend.passes import PosePass, moved_little, run_pass, same_person
from garmentkit.frontend.people import find_people



@dataclass
class Clothing:
    """The clothing the segmenter found on the person: ``mask`` (H, W) bool in original pixels,
    ``crop`` (R, R) bool on the network crop, ``boundary`` (N, 2) its contour points there (what
    ``L_d`` uses) and what made them (``source``: the segmenter's name or ``mask file``)."""

    mask: np.ndarray
    crop: np.ndarray
    boundary: np.ndarray
    source: str


@dataclass
class DetectionResult:
    """Everything the front end found in one photo.

    Original-pixel outputs: ``keypoints`` (K, 2), ``person_mask`` and ``clothing_mask`` (H, W)
    bool. Network-crop outputs (``crop``: original -> crop pixels): ``body2d`` (keypoints in crop
    pixels, visibility, person mask), ``clothing_crop`` (R, R) bool and ``boundary`` (N, 2), the
    clothing contour points the silhouette loss L_d uses. ``found_clothing`` holds the
    ``Clothing``, or its future while the segmenter is still at work (``Frontend.run(...,
    wait=False)``): reading a clothing attribute waits for it. ``timings_ms``: ``total`` is the time
    until the result was returned (without the clothing when it was deferred); ``clothing`` is added
    when the segmenter is done.
    """

    image_size: tuple[int, int]
    crop: CropTransform
    keypoints: np.ndarray
    visibility: np.ndarray
    body2d: Body2D
    person_mask: np.ndarray
    found_clothing: "Clothing | Future[Clothing]"
    people: list[tuple[float, float, float, float]]
    person_index: int | None
    detection_pass: str
    scores: dict[str, float]
    classes: list[str]
    person_box: tuple[float, float, float, float]
    timings_ms: dict[str, float] = field(default_factory=dict)

    @property
    def clothing(self) -> Clothing:
        """The clothing masks (waiting for the segmenter while it is still at work)."""
        if isinstance(self.found_clothing, Future):
            self.found_clothing = self.found_clothing.result()
        return self.found_clothing

    @property
    def clothing_mask(self) -> np.ndarray:
        return self.clothing.mask

    @property
    def clothing_crop(self) -> np.ndarray:
        return self.clothing.crop

    @property
    def boundary(self) -> np.ndarray:
        return self.clothing.boundary

    @property
    def clothing_source(self) -> str:
        return self.clothing.source

    def summary(self) -> dict[str, Any]:
        """A JSON-ready description (no masks)."""
        crop_xy = self.body2d.keypoints
        person_px, cloth_px = int(self.person_mask.sum()), int(self.clothing_mask.sum())
        return {
            "image_size": {"width": self.image_size[0], "height": self.image_size[1]},
            "people_count": len(self.people),
            "people_boxes": [[round(v, 1) for v in box] for box in self.people],
            "person_index": self.person_index,
            "crop": {"box": list(self.crop.box), "size": self.crop.size, "scale": self.crop.scale},
            "keypoints": {
                name: {"x": float(self.keypoints[i, 0]), "y": float(self.keypoints[i, 1]),
                       "crop_x": float(crop_xy[i, 0]), "crop_y": float(crop_xy[i, 1]),
                       "visibility": float(self.visibility[i])}
                for i, name in enumerate(KEYPOINT_NAMES)
            },
            "detection_pass": self.detection_pass,
            "person_box": [round(v, 1) for v in self.person_box],
            "scores": self.scores,
            "clothing": {"source": self.clothing_source, "classes": self.classes},
            "mask_areas": {
                "person_px": person_px, "clothing_px": cloth_px,
                "clothing_inside_person": float((self.clothing_mask & self.person_mask).sum() / max(cloth_px, 1)),
                "crop_person_px": int(self.body2d.person_mask.sum()), "crop_clothing_px": int(self.clothing_crop.sum()),
            },
            "boundary_points": len(self.boundary),
            "timings_ms": {k: round(v, 1) for k, v in self.timings_ms.items()},
        }


def nearest_person(people: list, box: tuple[float, float, float, float]) -> int:
    """Index of the person (``find_people``'s, largest first, at least one) whose box centre is
    nearest ``box``'s centre."""
    centre = np.array([(box[0] + box[2]) / 2, (box[1] + box[3]) / 2])
    return int(np.argmin([np.linalg.norm(np.array([(b[0] + b[2]) / 2, (b[1] + b[3]) / 2]) - centre) for b in (p.box for p in people)]))


def _check_image(image: np.ndarray) -> None:
    if image.ndim != 3 or image.shape[2] != 3 or image.dtype != np.uint8 or min(image.shape[:2]) < 8:
        raise InputError(f"expected an RGB uint8 image of at least 8 x 8 pixels, got {image.dtype} {image.shape}")


def _shrink(values: np.ndarray, size: int) -> np.ndarray:
    return cv2.resize(values.astype(np.float32), (size, size), interpolation=cv2.INTER_AREA) > 0.5


@dataclass
class Frontend:
    """A detector and a clothing segmenter plus the ``detect`` config section
    (``garmentkit.components.build_frontend`` builds the configured one)."""

    detector: Detector
    segmenter: ClothingSegmenter
    settings: Any  # the ``detect`` config section (garmentkit.config_schema.DetectConfig)
    clothing_name: str = "skin"
    _segmenting: ThreadPoolExecutor = field(default_factory=lambda: ThreadPoolExecutor(1, "clothing"), init=False, repr=False)
    #: whether the segmenter takes the garment's ``reach`` (a plugin written before it existed does not, and
    #: segments as it did)
    _takes_reach: bool = field(init=False, repr=False)

    def __post_init__(self) -> None:
        self._takes_reach = "reach" in inspect.signature(self.segmenter.segment).parameters

    def _choose(self, image: np.ndarray, person: int | None, box: Sequence[float] | None,
                near: tuple[float, float, float, float] | None = None) -> tuple[PosePass, list, int | None]:
        """The pass of the person picked by ``box``, else by index ``person``, else the one nearest
        the box ``near`` (a video's lost person), else the largest; the people seen; the index."""
        work, padding = self.settings.work_resolution, self.settings.pass_padding
        people = find_people(self.detector, image, work, padding)
        if box is not None:
            found = run_pass(self.detector, image, self._framing(tuple(box)))
            if found is None:
                raise InputError(f"no person found inside --box {','.join(f'{v:g}' for v in box)}")
            return found, people, None
        if not people:
            raise InputError("no person found in the image")
        index = person if person is not None else nearest_person(people, near) if near is not None else 0
        if not 0 <= index < len(people):
            raise InputError(f"--person {index}: {len(people)} people seen (indices 0..{len(people) - 1}, largest first)")
        chosen = people[index]
        found = chosen.found or run_pass(self.detector, image, self._framing(chosen.box))
        if found is None:
            raise InputError(f"person {index} was seen but their body could not be found; try --box")
        return found, people, index

    def run(self, image: np.ndarray, classes: Sequence[str], mask: np.ndarray | None = None,
            person: int | None = None, box: Sequence[float] | None = None, *,
            near: tuple[float, float, float, float] | None = None, wait: bool = True,
            reach: float | None = None) -> DetectionResult:
        """Detect on an (H, W, 3) uint8 RGB ``image``; ``mask`` is a user's (H, W) bool clothing mask;
        without ``person`` or ``box``, the person nearest the box ``near`` (else the largest).
        ``wait=False`` returns once the person is found, the clothing still being segmented on a
        thread of its own (``DetectionResult.found_clothing``), so that the caller can meanwhile do
        what needs the person alone (GrabCut, most of the segmenter's time, releases the GIL).
        ``reach``: the garment's ``GarmentSpec.torso_reach``, for the segmenter."""
        _check_image(image)
        if mask is not None and mask.shape != image.shape[:2]:
            raise InputError(f"clothing mask is {mask.shape[1]}x{mask.shape[0]} but the image is {image.shape[1]}x{image.shape[0]}")
        timings: dict[str, float] = {}
        start = time.perf_counter()
        first, people, index = self._choose(image, person, box, near)
        timings["people_and_first_pass"] = (time.perf_counter() - start) * 1000
        tick = time.perf_counter()
        final, which, scores = first, "first", {"first": first.score}
        framing = self._framing(first.extent())
        if self.settings.second_pass and framing.side <= self.settings.second_pass_zoom * first.crop.side:
            second = run_pass(self.detector, image, framing)
            if second is not None and same_person(first, second):  # else it locked onto somebody else
                scores["second"] = second.score
                if second.score > first.score:
                    final, which = second, "second"
        timings["second_pass"] = (time.perf_counter() - tick) * 1000
        return self._finish(image, classes, mask, final, [p.box for p in people], index, which, scores, timings, start, wait, reach)

    def follow(self, image: np.ndarray, classes: Sequence[str], previous: DetectionResult, person: int | None = None,
               box: Sequence[float] | None = None, reach: float | None = None) -> DetectionResult:
        """Detect in the next video frame from ``previous`` (the last frame's result): one pass on
        the framing around its person. When that finds nobody or somebody else, the frame is
        detected afresh (``run``) with the given ``person`` / ``box``, or else with the person seen
        nearest the previous one's box (in a crowd: not the largest passer-by)."""
        _check_image(image)
        start = time.perf_counter()
        found = run_pass(self.detector, image, self._framing(previous.person_box))
        if found is None or not moved_little(previous.keypoints, found.keypoints, previous.person_box):
            return self.run(image, classes, None, person, box, near=previous.person_box, reach=reach)
        timings = {"followed_pass": (time.perf_counter() - start) * 1000}
        return self._finish(image, classes, None, found, previous.people, previous.person_index, "followed",
                            {"followed": found.score}, timings, start, reach=reach)

    def _framing(self, person_box: tuple[float, float, float, float]) -> CropTransform:
        """The detector's framing around a person's box (the second pass's)."""
        return square_around(person_box, self.settings.pass_padding, self.settings.work_resolution)

    def _finish(self, image: np.ndarray, classes: Sequence[str], mask: np.ndarray | None, final: PosePass,
                people: list, index: int | None, which: str, scores: dict[str, float], timings: dict[str, float],
                start: float, wait: bool = True, reach: float | None = None) -> DetectionResult:
        """The network crop and the person and clothing masks of the detection ``final``."""
        resolution = self.settings.resolution
        crop = square_around(final.extent(), self.settings.crop_padding, resolution)
        work = crop.resized(self.settings.work_resolution)
        person_work = transfer(final.person_component(), final.crop, work) > 0.5

        def clothing() -> Clothing:
            tick = time.perf_counter()
            if mask is not None:
                cloth_work, source = work.extract(mask), "mask file"
            else:
                given = {"reach": reach} if self._takes_reach else {}
                cloth_work = self.segmenter.segment(work.extract(image), work.to_crop(final.keypoints), final.visibility,
                                                    person_work, list(classes), **given)
                source = self.clothing_name
            cloth_crop = _shrink(cloth_work, resolution)
            found = Clothing(work.paste(cloth_work, image.shape[:2]) > 0.5, cloth_crop, boundary_points(cloth_crop), source)
            timings["clothing"] = (time.perf_counter() - tick) * 1000
            return found

        result = DetectionResult(
            image_size=(image.shape[1], image.shape[0]), crop=crop,
            keypoints=final.keypoints, visibility=final.visibility,
            body2d=Body2D(crop.to_crop(final.keypoints), final.visibility, resolution, _shrink(person_work, resolution)),
            person_mask=work.paste(person_work, image.shape[:2]) > 0.5,
            found_clothing=clothing() if wait else self._segmenting.submit(clothing),
            people=people, person_index=index, detection_pass=which, scores=scores,
            classes=list(classes), person_box=final.extent(), timings_ms=timings,
        )
        timings["total"] = (time.perf_counter() - start) * 1000
        return result
