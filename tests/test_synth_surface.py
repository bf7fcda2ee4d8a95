"""The lighter ray-casting body surface: it indexes the body, is lighter and keeps the person mask.

Bound (measured on 40 T-shirt samples at 128 px: person-mask IoU against the full body min 0.990,
mean 0.995): IoU > 0.98 on every sample.
"""

import pytest
import torch

from garmentkit.components import sample_generator
from garmentkit.camera import rotation_matrix
from garmentkit.config import load_config
from garmentkit.paths import BUILTIN_GARMENTS_DIR
from garmentkit.render.raycast import Mesh, Scene, weak_perspective_rays
from garmentkit.synth.body_surface import RAYCAST_SHARE, reduced_faces
from garmentkit.synth.shard_making import sample_rngs


@pytest.fixture(scope="module")
def generated():
    if not (BUILTIN_GARMENTS_DIR / "tshirt" / "garment.yaml").is_file():
        pytest.skip("built-in garment tshirt is not in garments/")
    generator = sample_generator(load_config(["garment=tshirt"]))
    return generator, generator.generate(sample_rngs(0, "tshirt", 0, 4))


def _rays(sample, size: int):
    camera = sample.arrays["camera"]
    rotation = rotation_matrix(torch.from_numpy(camera[None, :3]))[0].numpy()
    return weak_perspective_rays(rotation, float(camera[5]), camera[3:5], size)


def test_reduced_surface_indexes_the_body_and_is_lighter(generated):
    generator, _ = generated
    body = generator.body
    faces = reduced_faces(body, RAYCAST_SHARE)
    assert faces.min() >= 0 and faces.max() < len(body.rest_vertices)
    assert len(faces) < 0.3 * len(body.faces)
    assert len(reduced_faces(body)) > len(faces)  # collisions keep the torso and limbs whole


def test_reduced_surface_keeps_the_person_mask(generated):
    generator, samples = generated
    for sample in samples:
        origins, forward = _rays(sample, 128)
        garment = Mesh(sample.garment_vertices, generator.bundle.faces)
        full = Scene([Mesh(sample.body_vertices, generator.body.faces), garment]).cast(origins, forward).mesh_id >= 0
        light = Scene([Mesh(sample.body_vertices, reduced_faces(generator.body, RAYCAST_SHARE)), garment]).cast(origins, forward).mesh_id >= 0
        assert (full & light).sum() / (full | light).sum() > 0.98
