"""The photos a benchmark scores methods on: its synthetic set (exact truth) or a folder of real photos.

A source names its photos, loads each, and scores a method's garment on a detected photo: against
the truth (``scoring.PhotoTruth``) for the synthetic set, with the measures that need none on
real photos (``L_c`` in % of the crop and in pixels of a 256 crop, silhouette IoU with the
estimated clothing mask, share of the silhouette inside the person mask).
"""

import hashlib
from pathlib import Path

import numpy as np
import torch

from garmentkit.benchmark.dataset import SET_VERSION, BenchmarkSet
from garmentkit.benchmark.scoring import SCORING_VERSION, PhotoTruth
from garmentkit.errors import InputError
from garmentkit.frontend.crop import CropTransform
from garmentkit.frontend.detect import DetectionResult
from garmentkit.frontend.image_io import load_image
from garmentkit.garment.bundle import GarmentBundle
from garmentkit.model.photo_losses import PhotoLosses, PhotoTargets
from garmentkit.photo import as_batch, photo_arrays
from garmentkit.retargeting.drawing import render_in_photo
from garmentkit.retargeting.export import masks_measures
from garmentkit.retargeting.photo_camera import PhotoCamera, camera_on_crop
from garmentkit.synth.dataset_plan import config_hash, dataset_key
from garmentkit.synth.sample import SampleGenerator
from garmentkit.train.real import IMAGE_SUFFIXES

#: Side of the crop the paper reports pixel errors in.
PAPER_CROP_PX = 256
#: Version of ``RealSource.score``'s measures (stored results of another are scored again).
REAL_SCORING_VERSION = 1


class SyntheticSource:
    """The garment's benchmark set (built here if missing): photos ``00000`` ... with exact truth."""

    def __init__(self, cfg, generator: SampleGenerator, root: Path) -> None:
        bench = cfg.benchmark
        bundle = generator.bundle
        set_key = {"dataset": dataset_key(cfg, bundle), "seed": bench.seed, "size": bench.size,
                   "cloth": dict(vars(bench.cloth)), "version": SET_VERSION}
        self.key = f"set-{config_hash(set_key)}"
        self.photos = BenchmarkSet(Path(root) / self.key, bench)
        self.names = [f"{i:05d}" for i in range(bench.num_images)]
        self.bundle, self.body_faces = bundle, generator.surfaces.raycast
        self.scoring = SCORING_VERSION
        self._truth: dict[str, PhotoTruth] = {}

    def image(self, name: str) -> np.ndarray:
        return self.photos.load(int(name)).image

    def truth(self, name: str) -> PhotoTruth:
        if name not in self._truth:
            photo = self.photos.load(int(name))
            size = (photo.image.shape[1], photo.image.shape[0])
            self._truth = {name: PhotoTruth.of(photo.truth, size, self.bundle, self.body_faces)}
        return self._truth[name]

    def oracle(self, name: str, detection: DetectionResult) -> tuple[np.ndarray, np.ndarray]:
        """The oracle row's garment: the synthesis solver's drape on the photo's true body (M, 3),
        seen by the true camera, re-expressed on the detection's crop (6,)."""
        truth = self.photos.load(int(name)).truth
        width = detection.image_size[0]
        return truth["synthesis_vertices"], camera_on_crop(truth["camera"], CropTransform(0, 0, width, width), detection.crop)

    def score(self, name: str, detection: DetectionResult, vertices: np.ndarray, camera: np.ndarray) -> dict[str, float]:
        return self.truth(name).score(vertices, PhotoCamera.of(camera, detection.crop, detection.image_size), self.bundle)


class RealSource:
    """The photos of a folder (no truth)."""

    def __init__(self, folder: Path, bundle: GarmentBundle, cfg) -> None:
        folder = Path(folder)
        if not folder.is_dir():
            raise InputError(f"benchmark.real_photos: {folder} is not a folder")
        self.paths = {p.stem: p for p in sorted(folder.iterdir()) if p.suffix.lower() in IMAGE_SUFFIXES}
        if not self.paths:
            raise InputError(f"benchmark.real_photos: no images ({', '.join(IMAGE_SUFFIXES)}) in {folder}")
        digest = hashlib.sha256()
        for name, path in self.paths.items():
            digest.update(f"{name}:{path.stat().st_size}".encode())
        self.key = f"real-{folder.name}-{digest.hexdigest()[:10]}"
        self.names = list(self.paths)
        self.bundle = bundle
        self.losses = PhotoLosses(bundle, cfg.loss)
        self.template = bundle.vertices.astype(np.float32)
        self.scoring = REAL_SCORING_VERSION
        self._targets: dict[str, PhotoTargets] = {}

    def image(self, name: str) -> np.ndarray:
        return load_image(self.paths[name])

    def score(self, name: str, detection: DetectionResult, vertices: np.ndarray, camera: np.ndarray) -> dict[str, float]:
        if name not in self._targets:  # every method is scored on the same detection: keep the last photo's targets
            self._targets = {name: PhotoTargets.of(as_batch(photo_arrays(detection, detection.body2d.size)))}
        targets = self._targets[name]
        delta = torch.from_numpy(np.asarray(vertices, np.float32) - self.template)[None]
        losses = self.losses.percent(delta, torch.from_numpy(np.asarray(camera, np.float32))[None], targets)
        photo_camera = PhotoCamera.of(camera, detection.crop, detection.image_size)
        _, mask = render_in_photo(vertices, self.bundle, photo_camera, detection.image_size)
        silhouette = masks_measures(mask, detection.clothing_mask, detection.person_mask)
        return {"Lc_pct": losses["Lc_pct"], "Lc_px256": losses["Lc_pct"] * PAPER_CROP_PX / 100.0,
                "clothing_iou": silhouette["silhouette_iou"], "inside_person": silhouette["inside_person"],
                "scoring": REAL_SCORING_VERSION}
