"""Quality of generated samples for every built-in garment, and determinism.

Bounds (measured on 24 samples per garment: contact mean 0.12-0.16 mm, 95th percentile 0.3 mm;
0.1-0.4 % of vertices more than 2 mm inside; 98 % of edges within 0.59-1.47 of the template):
contact residual mean < 1 mm and 95th percentile < 3 mm; fewer than 1 % of garment vertices more
than 2 mm inside the body; 98 % of edge lengths within [0.5, 2.0] x the template's (pooled over
the samples: a dress over crouching, spread legs stretches up to 3 % of its edges further).
"""

import functools

import numpy as np
import pytest

from garmentkit.components import load_body_model, sample_generator
from garmentkit.config import load_config
from garmentkit.geometry import MeshQuery
from garmentkit.paths import BUILTIN_GARMENTS_DIR
from garmentkit.synth.shard_files import write_shard
from garmentkit.synth.shard_making import make_shard, sample_rngs

BUILTINS = ("tshirt", "longsleeve", "sleeveless", "dress")
SAMPLES = 5

pytestmark = pytest.mark.slow


@functools.cache
def _generator(garment: str):
    if not (BUILTIN_GARMENTS_DIR / garment / "garment.yaml").is_file():
        pytest.skip(f"built-in garment {garment} is not in garments/")
    cfg = load_config([f"garment={garment}"])
    return cfg, sample_generator(cfg)


@functools.cache
def _samples(garment: str):
    cfg, generator = _generator(garment)
    return generator.generate(sample_rngs(int(cfg.seed), garment, 0, SAMPLES))


def _edges(faces: np.ndarray) -> np.ndarray:
    return np.unique(np.sort(np.concatenate([faces[:, [0, 1]], faces[:, [1, 2]], faces[:, [2, 0]]]), axis=1), axis=0)


@pytest.mark.parametrize("garment", BUILTINS)
def test_contacts_follow_the_body(garment):
    _, generator = _generator(garment)
    residual = np.concatenate([np.linalg.norm(s.garment_vertices[generator.solver.contacts] - s.contact_targets, axis=1)
                               for s in _samples(garment)])
    assert residual.mean() < 0.001 and np.percentile(residual, 95) < 0.003


@pytest.mark.parametrize("garment", BUILTINS)
def test_garment_stays_outside_the_body(garment):
    body = load_body_model()
    inside = [(MeshQuery(s.body_vertices, body.faces).signed_distance(s.garment_vertices) < -0.002).mean()
              for s in _samples(garment)]
    assert np.mean(inside) < 0.01


@pytest.mark.parametrize("garment", BUILTINS)
def test_edges_keep_their_length_and_nothing_is_nan(garment):
    _, generator = _generator(garment)
    edges = _edges(generator.bundle.faces)
    rest = np.linalg.norm(np.subtract(*generator.bundle.vertices[edges.T]), axis=1)
    ratios = []
    for sample in _samples(garment):
        for value in sample.arrays.values():
            assert np.isfinite(value).all()
        ratios.append(np.linalg.norm(np.subtract(*sample.garment_vertices[edges.T]), axis=1) / rest)
    ratios = np.concatenate(ratios)
    assert ((ratios > 0.5) & (ratios < 2.0)).mean() > 0.98


@pytest.mark.parametrize("garment", BUILTINS)
def test_inputs_show_the_person_and_the_garment_on_it(garment):
    """Full-body samples show (almost) every keypoint and a good share of the garment; upper-body
    ones (``Sample.cut``) at least head and shoulders, and only what is above the cut."""
    for sample in _samples(garment):
        a = sample.arrays
        assert 0.1 < a["person_mask"].mean() < 0.7 and a["garment_mask"].sum() > 0.2 * a["person_mask"].sum()
        if sample.cut is None:
            assert a["visibility"].sum() >= 17
            assert 0.2 < a["garment_visible"].mean() < 0.85
        else:
            assert a["visibility"].sum() >= 3 and a["garment_visible"].mean() < 0.85


def test_same_seed_gives_the_same_bytes(tmp_path):
    cfg, generator = _generator("sleeveless")
    for name in ("a", "b"):
        write_shard(tmp_path / f"{name}.npz", make_shard(generator, cfg, shard=3, count=2))
    assert (tmp_path / "a.npz").read_bytes() == (tmp_path / "b.npz").read_bytes()
    other = make_shard(generator, cfg, shard=4, count=2)
    assert not np.array_equal(other["delta"], np.load(tmp_path / "a.npz")["delta"])
