"""The benchmark's held-out photos: synthetic people wearing a physics-draped garment, exact truth.

Photo ``i`` of a set is a pure function of ``(seed, i)``: a synthesis sample (body shape, pose,
camera, framing from the synth samplers; never a training seed), its garment re-simulated by
``benchmark.cloth.drape``, rendered as a photo by ``seam.photos.render_photo`` (skin tones,
garment colours and prints, lighting, sensor noise, backgrounds, zoom and shift; upper-body framings included), so the real detector
runs on it. Each photo is written atomically as ``NNNNN.png`` (the image) and ``NNNNN.npz`` (the
truth: the drawn garment, the synthesis garment it started from, the posed body, the photo camera,
keypoints, person and garment masks); finished photos are kept, so an interrupted build resumes.
"""

from dataclasses import dataclass
from pathlib import Path

import cv2
import numpy as np

from garmentkit.atomic import write_atomic, write_png
from garmentkit.benchmark.cloth import drape
from garmentkit.benchmark.config import BenchmarkConfig
from garmentkit.seam.photos import SyntheticPhoto, render_photo
from garmentkit.synth.sample import SampleGenerator

#: How the set's photos and clips are drawn (part of their keys): 2 added prints, lighting and noise.
SET_VERSION = 2


@dataclass
class BenchmarkPhoto:
    """One photo of the set with its truth (see ``BenchmarkSet.load``)."""

    image: np.ndarray
    truth: dict[str, np.ndarray]


def make_photo(generator: SampleGenerator, index: int, cfg: BenchmarkConfig) -> SyntheticPhoto:
    """Photo ``index`` of the set (its ``sample`` holds the synthesis garment the drape started from)."""
    bundle = generator.bundle

    def simulate(sample) -> np.ndarray:
        return drape(bundle.vertices, sample.garment_vertices, bundle.faces, sample.body_vertices, generator.body.faces,
                     cfg.cloth).vertices

    return render_photo(generator, np.random.default_rng([cfg.seed, index]), size=cfg.size, garment=simulate, varied=True)


class BenchmarkSet:
    """The photos of one garment's benchmark set in ``folder``."""

    def __init__(self, folder: Path, cfg: BenchmarkConfig) -> None:
        self.folder, self.cfg = Path(folder), cfg

    def paths(self, index: int) -> tuple[Path, Path]:
        return self.folder / f"{index:05d}.png", self.folder / f"{index:05d}.npz"

    def missing(self) -> list[int]:
        """Indices of the photos not written yet."""
        return [i for i in range(self.cfg.num_images) if not all(p.is_file() for p in self.paths(i))]

    def build(self, generator: SampleGenerator, on_photo=None) -> int:
        """Write every missing photo (truth first, then the image, each atomically); returns how many were made."""
        self.folder.mkdir(parents=True, exist_ok=True)
        todo = self.missing()
        for index in todo:
            photo = make_photo(generator, index, self.cfg)
            image_path, truth_path = self.paths(index)
            truth = {"garment_vertices": photo.garment_vertices, "synthesis_vertices": photo.sample.garment_vertices,
                     "body_vertices": photo.sample.body_vertices, "camera": photo.camera, "keypoints": photo.keypoints,
                     "person_mask": photo.person_mask, "garment_mask": photo.garment_mask,
                     "cut": np.float32(np.nan if photo.sample.cut is None else photo.sample.cut)}
            write_atomic(truth_path, lambda path: np.savez_compressed(path, **truth))
            write_png(image_path, cv2.cvtColor(photo.image, cv2.COLOR_RGB2BGR))
            if on_photo is not None:
                on_photo(index)
        return len(todo)

    def load(self, index: int) -> BenchmarkPhoto:
        image_path, truth_path = self.paths(index)
        image = cv2.cvtColor(cv2.imread(str(image_path), cv2.IMREAD_COLOR), cv2.COLOR_BGR2RGB)
        with np.load(truth_path) as data:
            return BenchmarkPhoto(image, {key: data[key] for key in data.files})

