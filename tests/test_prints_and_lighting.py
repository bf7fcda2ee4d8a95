"""Varied looks of rendered photos: fabric prints on the garment's rest surface, random lights, noise."""

import numpy as np
import pytest
import torch

from garmentkit.camera import Camera
from garmentkit.components import sample_generator
from garmentkit.config import load_config
from garmentkit.render.prints import PATTERNS, Print
from garmentkit.render.raycast import Light
from garmentkit.seam.photos import Look, draw_person

TEMPLATE = np.array([[-0.3, -0.15, -0.05], [0.3, 0.15, 0.6]])  # a garment's box in the body frame


def test_horizontal_stripes_alternate_up_the_garment_at_their_period():
    stripes = Print("stripes", (1.0, 1.0, 1.0), period=0.05, angle=np.pi / 2, phase=0.0)
    z = np.linspace(0.0, 0.5, 501)
    mix = stripes.mix(np.stack([np.zeros_like(z), np.zeros_like(z), z], axis=1), TEMPLATE)
    assert mix.min() == 0.0 and mix.max() == 1.0
    assert 0.4 < mix.mean() < 0.6  # stripes of equal width
    crossings = np.count_nonzero(np.diff(mix > 0.5))
    assert crossings == pytest.approx(2 * 0.5 / 0.05, abs=1)  # two edges per period
    sideways = stripes.mix(np.stack([z - 0.25, np.zeros_like(z), np.full_like(z, 0.2)], axis=1), TEMPLATE)
    assert np.ptp(sideways) == 0.0  # horizontal: constant across the garment


def test_every_pattern_mixes_both_colours_and_the_graphic_is_on_the_front_only():
    rng = np.random.default_rng(0)
    points = rng.uniform(TEMPLATE[0], TEMPLATE[1], size=(20000, 3))
    for kind in PATTERNS:
        drawn = Print.draw(np.random.default_rng(1), (0.0, 0.0, 1.0))
        noise = rng.uniform(-1, 1, (7, 7, 7)).astype(np.float32)
        pattern = Print(kind, drawn.colour, 0.08 if kind == "graphic" else drawn.period, np.pi / 2, 0.2, noise)
        mix = pattern.mix(points, TEMPLATE)
        assert ((mix >= 0) & (mix <= 1)).all(), kind
        assert 0.01 < (mix > 0.5).mean() < 0.9, kind
    graphic = Print("graphic", (1.0, 1.0, 1.0), 0.08, 0.0, 0.0).mix(points, TEMPLATE)
    assert not graphic[points[:, 1] > 0].any()  # the body's front is -y


def test_the_default_light_is_the_plain_shading_and_a_drawn_light_varies():
    normals = np.random.default_rng(0).normal(size=(100, 3)).astype(np.float32)
    normals /= np.linalg.norm(normals, axis=1, keepdims=True)
    forward = np.array([0.0, 1.0, 0.0])
    light = -forward + np.array([0.3, 0.0, 0.6])
    light /= np.linalg.norm(light)
    colour = np.full((100, 3), 0.5, np.float32)
    np.testing.assert_allclose(Light().apply(colour, normals, forward),
                               colour * (0.35 + 0.65 * np.abs(normals @ light))[:, None], rtol=1e-6)
    drawn = [Light.draw(np.random.default_rng(i)) for i in range(20)]
    assert len({d.offset for d in drawn}) == 20 and np.ptp([d.ambient for d in drawn]) > 0.2
    assert np.ptp([sum(d.tint) for d in drawn]) > 0.3  # darker and brighter exposures


def test_plain_looks_draw_the_same_numbers_as_before_and_varied_ones_add_prints():
    plain = Look.draw(np.random.default_rng(3), 64)
    assert plain.pattern is None and plain.light == Light() and plain.noise == 0.0
    rng = np.random.default_rng(3)
    varied = Look.draw(rng, 64, varied=True)
    assert (varied.skin, varied.shorts, varied.cloth) == (plain.skin, plain.shorts, plain.cloth)
    assert np.array_equal(varied.backdrop, plain.backdrop)
    printed = sum(Look.draw(np.random.default_rng(i), 16, varied=True).pattern is not None for i in range(200))
    assert 90 < printed < 150  # about 60 %


@pytest.mark.slow
def test_a_printed_garment_is_drawn_in_two_colours_under_its_light():
    generator = sample_generator(load_config(["garment=tshirt"]))
    sample = generator.generate([np.random.default_rng(3)])[0]
    camera = Camera.from_vector(torch.from_numpy(sample.arrays["camera"])[None])
    look = Look.draw(np.random.default_rng(5), 192)
    plain, mesh_id = draw_person(generator.body, generator.bundle, sample.body_vertices, sample.garment_vertices, camera,
                                 look, 192)
    look.pattern = Print("stripes", (1.0, 1.0, 1.0), 0.05, np.pi / 2, 0.0)
    striped, _ = draw_person(generator.body, generator.bundle, sample.body_vertices, sample.garment_vertices, camera,
                             look, 192)
    cloth = mesh_id == 2
    bright = striped[cloth].astype(float).sum(axis=1) > plain[cloth].astype(float).sum(axis=1) + 60
    assert 0.25 < bright.mean() < 0.75  # about half of the garment is the white stripe
    assert np.array_equal(striped[~cloth], plain[~cloth])  # the print is on the garment only
    look.pattern, look.light = None, Light(ambient=0.35, tint=(0.5, 0.5, 0.5))
    dim, _ = draw_person(generator.body, generator.bundle, sample.body_vertices, sample.garment_vertices, camera, look, 192)
    assert dim[cloth].mean() == pytest.approx(plain[cloth].mean() / 2, abs=2)
