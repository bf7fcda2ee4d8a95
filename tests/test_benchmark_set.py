"""The benchmark set: photos of physics-draped garments, reproducible from (seed, index), resumable."""

import numpy as np
import pytest

from garmentkit.benchmark.config import BenchmarkConfig, ClothConfig
from garmentkit.benchmark.dataset import BenchmarkSet
from garmentkit.components import sample_generator
from garmentkit.config import load_config
from garmentkit.errors import ConfigError


def test_bad_set_sizes_are_refused_by_name():
    with pytest.raises(ConfigError, match="benchmark.num_images"):
        BenchmarkConfig(num_images=0)


@pytest.mark.slow
def test_a_set_is_built_once_and_holds_the_physics_garment(tmp_path):
    generator = sample_generator(load_config(["garment=tshirt"]))
    cfg = BenchmarkConfig(num_images=1, size=256, cloth=ClothConfig(seconds=0.2))
    photos = BenchmarkSet(tmp_path / "set", cfg)
    assert photos.missing() == [0]
    assert photos.build(generator) == 1
    image_path, truth_path = photos.paths(0)
    written = (image_path.stat().st_mtime_ns, truth_path.stat().st_mtime_ns)
    assert photos.build(generator) == 0 and photos.missing() == []  # a rerun keeps the finished photo
    assert (image_path.stat().st_mtime_ns, truth_path.stat().st_mtime_ns) == written
    photo = photos.load(0)
    truth = photo.truth
    assert photo.image.shape[1] == 256 and photo.image.dtype == np.uint8
    assert truth["garment_mask"].shape == photo.image.shape[:2] and truth["garment_mask"].any()
    assert (truth["garment_mask"] <= truth["person_mask"]).all()
    moved = np.linalg.norm(truth["garment_vertices"] - truth["synthesis_vertices"], axis=1)
    assert moved.mean() > 1e-3  # the physics changed the garment the synthesis made
    assert not [p for p in (tmp_path / "set").iterdir() if p.name.startswith(".")]  # no temporary files left
