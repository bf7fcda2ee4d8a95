"""Real photos with human-annotated garment and person masks: a measure refinement does not optimise.

A folder holds ``<id>.jpg`` (or another image type), ``<id>_garment.png`` (non-zero: the upper-body
garment or dress) and ``<id>_person.png`` (non-zero: the annotated person), and optionally
``labels.json`` (``{"<id>": {"garment": "tshirt", ...}}``) naming the built-in garment that matches
each photo's clothes: then only the photos of the benchmarked garment are scored. Each method's
fitted garment, rendered by the photo's camera, is compared with the annotation: garment IoU,
precision (share of the fitted garment on the annotated garment: low means boxy) and recall, its
share inside the annotated person, and the front end's own clothing mask against the annotation.
"""

import hashlib
import json
from pathlib import Path

import cv2
import numpy as np

from garmentkit.errors import InputError
from garmentkit.frontend.detect import DetectionResult
from garmentkit.frontend.image_io import load_image
from garmentkit.garment.bundle import GarmentBundle
from garmentkit.retargeting.drawing import render_in_photo
from garmentkit.retargeting.photo_camera import PhotoCamera
from garmentkit.train.real import IMAGE_SUFFIXES

#: Version of ``AnnotatedSource.score``'s measures (stored results of another are scored again).
ANNOTATED_SCORING_VERSION = 1
GARMENT_SUFFIX, PERSON_SUFFIX, LABELS_FILE = "_garment.png", "_person.png", "labels.json"


def mask_agreement(predicted: np.ndarray, truth: np.ndarray) -> dict[str, float]:
    """IoU, precision and recall of the bool mask ``predicted`` against ``truth`` (0 where undefined)."""
    overlap, predicted_px, truth_px = int((predicted & truth).sum()), int(predicted.sum()), int(truth.sum())
    union = predicted_px + truth_px - overlap
    return {"iou": overlap / union if union else 0.0, "precision": overlap / predicted_px if predicted_px else 0.0,
            "recall": overlap / truth_px if truth_px else 0.0}


def _read_mask(path: Path, shape: tuple[int, int]) -> np.ndarray:
    mask = cv2.imread(str(path), cv2.IMREAD_GRAYSCALE)
    if mask is None:
        raise InputError(f"benchmark.annotated_photos: cannot read the mask {path}")
    if mask.shape != shape:
        raise InputError(f"benchmark.annotated_photos: {path.name} is {mask.shape[1]}x{mask.shape[0]}, "
                         f"its photo {shape[1]}x{shape[0]}")
    return mask > 0


class AnnotatedSource:
    """The annotated photos of a folder that show ``bundle``'s garment (see the module docstring)."""

    def __init__(self, folder: Path, bundle: GarmentBundle) -> None:
        folder = Path(folder)
        if not folder.is_dir():
            raise InputError(f"benchmark.annotated_photos: {folder} is not a folder")
        photos = {p.stem: p for p in sorted(folder.iterdir()) if p.suffix.lower() in IMAGE_SUFFIXES
                  and not p.stem.endswith((GARMENT_SUFFIX[:-4], PERSON_SUFFIX[:-4]))}
        annotated = {name: path for name, path in photos.items()
                     if (folder / f"{name}{GARMENT_SUFFIX}").is_file() and (folder / f"{name}{PERSON_SUFFIX}").is_file()}
        labels = folder / LABELS_FILE
        if labels.is_file():
            try:
                chosen = {name for name, label in json.loads(labels.read_text()).items() if label.get("garment") == bundle.name}
            except (ValueError, AttributeError) as exc:
                raise InputError(f"benchmark.annotated_photos: {labels} is not a JSON object of objects ({exc})") from None
            annotated = {name: path for name, path in annotated.items() if name in chosen}
        if not annotated:
            raise InputError(f"benchmark.annotated_photos: no photo with {GARMENT_SUFFIX} and {PERSON_SUFFIX} masks"
                             f"{' labelled ' + bundle.name if labels.is_file() else ''} in {folder}")
        digest = hashlib.sha256()
        for name, path in annotated.items():
            digest.update(f"{name}:{path.stat().st_size}".encode())
        self.folder, self.paths, self.bundle = folder, annotated, bundle
        self.key = f"annotated-{folder.name}-{digest.hexdigest()[:10]}"
        self.names = list(annotated)
        self.scoring = ANNOTATED_SCORING_VERSION

    def image(self, name: str) -> np.ndarray:
        return load_image(self.paths[name])

    def masks(self, name: str, shape: tuple[int, int]) -> tuple[np.ndarray, np.ndarray]:
        """The annotated garment and person masks of photo ``name`` (H, W) bool."""
        return (_read_mask(self.folder / f"{name}{GARMENT_SUFFIX}", shape),
                _read_mask(self.folder / f"{name}{PERSON_SUFFIX}", shape))

    def score(self, name: str, detection: DetectionResult, vertices: np.ndarray, camera: np.ndarray) -> dict[str, float]:
        width, height = detection.image_size
        garment, person = self.masks(name, (height, width))
        _, fitted = render_in_photo(vertices, self.bundle, PhotoCamera.of(camera, detection.crop, detection.image_size), (width, height))
        fit = mask_agreement(fitted, garment)
        area = int(fitted.sum())
        return {"garment_iou": fit["iou"], "precision": fit["precision"], "recall": fit["recall"],
                "inside_person": float((fitted & person).sum() / area) if area else 0.0,
                "clothing_mask_iou": mask_agreement(detection.clothing_mask, garment)["iou"],
                "scoring": ANNOTATED_SCORING_VERSION}
