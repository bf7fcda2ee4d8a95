"""A second body model, registered by a plugin, runs the synthesize stage's sample path unchanged:
only ``BodyModel`` is used, never anny's bone names or anny itself.

The fake body is a plain linear-blend-skinning model over fixed arrays (captured once from the anny
body for its surface), with its own bone names, its own forward kinematics, a one-parameter shape
(overall size) and a uniform shape prior."""

from pathlib import Path

import numpy as np
import torch

from garmentkit.body.model import BodyModel, BodyState, Rig
from garmentkit.components import load_body_model
from garmentkit.config import load_config
from garmentkit.garment.bundle import GarmentBundle, GarmentSpec
from garmentkit.garment.derive import bind_garment
from garmentkit.plugins.hookspecs import ComponentSpec, hookimpl
from garmentkit.plugins.manager import plugin_manager
from garmentkit.synth.shard_making import sample_rngs
from garmentkit.synth.sample import SampleGenerator

from conftest import tights_top


class FakeBody(BodyModel):
    """LBS over given arrays; pose rotations about world-aligned axes at each bone's rest head."""

    name = "fake"

    def __init__(self, vertices, faces, joints, parents, weights, regressor, keypoint_names, parts, rig) -> None:
        self._vertices, self._faces, self._joints = vertices, faces, joints
        self._parents, self._weights, self._regressor = parents, weights, regressor
        self.keypoint_names, self._parts, self._rig = keypoint_names, parts, rig
        self.bone_labels = [f"fake_bone_{j:03d}" for j in range(len(joints))]
        self.shape_names = ["size"]

    faces = property(lambda self: self._faces)
    rest_vertices = property(lambda self: self._vertices)
    rest_joints = property(lambda self: self._joints)
    rest_keypoints = property(lambda self: self._regressor @ self._vertices)
    skinning_weights = property(lambda self: self._weights)
    keypoint_regressor = property(lambda self: self._regressor)
    canonical_shape = property(lambda self: np.array([0.5], np.float32))
    bone_parts = property(lambda self: self._parts)
    rig = property(lambda self: self._rig)

    def sample_shape(self, rng, cfg) -> np.ndarray:
        return np.array([rng.uniform()], np.float32)

    def forward(self, pose=None, shape=None) -> BodyState:
        batch = 1 if pose is None else pose.shape[0]
        pose = self.identity_pose(batch) if pose is None else pose.float()
        size = torch.full((batch,), 0.5) if shape is None else shape[:, 0].float()
        heads = torch.from_numpy(self._joints)
        at_head, from_head = torch.eye(4).repeat(len(heads), 1, 1), torch.eye(4).repeat(len(heads), 1, 1)
        at_head[:, :3, 3], from_head[:, :3, 3] = heads, -heads
        local = at_head @ pose @ from_head  # (B, J, 4, 4)
        world = [None] * len(heads)
        for j, parent in enumerate(self._parents):
            world[j] = local[:, j] if parent < 0 else world[parent] @ local[:, j]
        scale = torch.diag_embed(torch.stack([0.9 + 0.2 * size] * 3 + [torch.ones_like(size)], dim=1))
        transforms = scale[:, None] @ torch.stack(world, dim=1)
        blended = torch.einsum("vj,bjrc->bvrc", torch.from_numpy(self._weights), transforms)
        rest = torch.cat([torch.from_numpy(self._vertices), torch.ones(len(self._vertices), 1)], dim=1)
        vertices = (blended @ rest[None, :, :, None])[..., :3, 0]
        keypoints = torch.einsum("kv,bvd->bkd", torch.from_numpy(self._regressor), vertices)
        return BodyState(vertices=vertices, keypoints=keypoints, bone_transforms=transforms)


def fake_from(anny: BodyModel) -> FakeBody:
    """The fake body over anny's canonical arrays (captured here; the fake never calls anny)."""
    parents = [int(p) for p in anny._model.bone_parents]
    assert all(p < j for j, p in enumerate(parents))  # parents come first
    rig = Rig(limbs=dict(anny.rig.limbs), spine=dict(anny.rig.spine), neck=dict(anny.rig.neck), mirror=anny.rig.mirror.copy())
    return FakeBody(anny.rest_vertices.copy(), anny.faces.copy(), anny.rest_joints.copy(), parents,
                    anny.skinning_weights.copy(), anny.keypoint_regressor.copy(), list(anny.keypoint_names),
                    list(anny.bone_parts), rig)


class _FakeBodyPlugin:
    def __init__(self, body: FakeBody) -> None:
        self.body = body

    @hookimpl
    def register_components(self, register):
        register(ComponentSpec("body_model", "fake", lambda: self.body, "a test body: LBS over fixed arrays"))


def test_a_plugin_body_model_makes_a_synthetic_sample(body):
    fake = fake_from(body)
    manager = plugin_manager()
    plugin = _FakeBodyPlugin(fake)
    manager.register(plugin, name="test-fake-body")
    try:
        cfg = load_config(["body.model=fake", "synth.resolution=64"])
        chosen = load_body_model(cfg.body.model)
    finally:
        manager.unregister(plugin)
    assert chosen is fake and chosen.bone_labels[0] == "fake_bone_000"
    with torch.no_grad():
        rest = fake.forward()
    np.testing.assert_allclose(rest.vertices[0].numpy(), fake.rest_vertices, atol=1e-5)  # identity pose = canonical
    vertices, faces = tights_top(body)  # cut from anny's helper mesh: the canonical frame is shared
    binding = bind_garment(vertices, fake, 0.012, 8, cfg.synth.pose)
    assert list(binding.bone_labels) == fake.bone_labels
    spec = GarmentSpec(name="faketop", kind="top", output_size=len(vertices), segmentation_classes=["upper_clothes"], body_model="fake")
    bundle = GarmentBundle(Path("."), spec, vertices.astype(np.float32), faces, binding)
    sample = SampleGenerator(bundle, fake, cfg).generate(sample_rngs(0, "faketop", 0, 1))[0]
    arrays = sample.arrays
    assert arrays["person_mask"].shape == (64, 64) and arrays["garment_mask"].any()
    assert arrays["shape"].shape == (1,) and 0 <= arrays["shape"][0] <= 1
    assert np.isfinite(arrays["delta"]).all() and np.abs(arrays["delta"]).max() < 1.0
    assert arrays["visibility"].sum() >= 6
