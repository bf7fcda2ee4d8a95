"""Synthetic photos run through the real front end: the one render -> detect -> skip loop of the
seam's measurements and calibrations."""

from collections.abc import Iterator
from typing import TYPE_CHECKING

import numpy as np
from tqdm import tqdm

from garmentkit.errors import InputError
from garmentkit.seam.photos import SyntheticPhoto, render_photo
from garmentkit.synth.sample import SampleGenerator

if TYPE_CHECKING:
    from garmentkit.frontend.detect import DetectionResult, Frontend


class DetectedRenders:
    """``count`` photos of fresh samples of ``generator`` (``render_photo`` with ``render_options``),
    each run through ``frontend`` for the garment's segmentation classes.

    Iterating renders them in order and yields ``(photo, detection)`` (a ``SyntheticPhoto``, its
    sample ``photo.sample``, and the front end's ``DetectionResult``) for each photo the front end
    finds a person on; the others (``InputError``) are left out and counted in ``missed``, the
    found ones in ``found`` (both reset by each iteration). The photos are drawn from one random
    stream ``default_rng(seed)``, or with ``seed_each`` photo ``i`` from its own
    ``default_rng([seed, i])`` (then it does not depend on the photos before it). ``progress``: a
    progress bar with that title.
    """

    def __init__(self, generator: SampleGenerator, frontend: "Frontend", count: int, seed: int, *, seed_each: bool = False,
                 progress: str | None = None, **render_options):
        self.generator, self.frontend, self.count, self.seed = generator, frontend, count, seed
        self.seed_each, self.progress, self.render_options = seed_each, progress, render_options
        self.found = self.missed = 0

    def __iter__(self) -> Iterator[tuple[SyntheticPhoto, "DetectionResult"]]:
        self.found = self.missed = 0
        stream = np.random.default_rng(self.seed)
        spec = self.generator.bundle.spec
        for i in tqdm(range(self.count), desc=self.progress, unit="photo", mininterval=5, disable=self.progress is None):
            rng = np.random.default_rng([self.seed, i]) if self.seed_each else stream
            photo = render_photo(self.generator, rng, **self.render_options)
            try:
                detection = self.frontend.run(photo.image, spec.segmentation_classes, reach=spec.torso_reach)
            except InputError:
                self.missed += 1
                continue
            self.found += 1
            yield photo, detection
