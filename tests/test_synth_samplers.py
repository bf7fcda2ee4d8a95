"""Samplers, solver and one sample on a small test garment (fast); the built-ins are in test_synth_quality."""

from pathlib import Path

import numpy as np
import pytest
import torch
from scipy.ndimage import binary_dilation

from conftest import tights_top
from garmentkit.config import load_config
from garmentkit.errors import ConfigError
from garmentkit.garment.bundle import GarmentBundle, GarmentSpec
from garmentkit.garment.derive import bind_garment
from garmentkit.synth.shard_making import sample_rngs
from garmentkit.synth.sample import SampleGenerator
from garmentkit.body.poses import LEG_MODES, PoseSampler
from garmentkit.synth.body_surface import reduced_faces
from garmentkit.synth.samplers import CameraSampler
from garmentkit.synth.solver import GarmentSolver


@pytest.fixture(scope="module")
def cfg():
    return load_config([])


@pytest.fixture(scope="module")
def top(body, cfg) -> GarmentBundle:
    vertices, faces = tights_top(body)
    spec = GarmentSpec(name="testtop", kind="top", output_size=len(vertices), segmentation_classes=["upper_clothes"])
    return GarmentBundle(Path("."), spec, vertices.astype(np.float32), faces, bind_garment(vertices, body, 0.012, 8, cfg.synth.pose))


def test_shapes_are_adults_within_the_configured_ranges(body, cfg):
    rng = np.random.default_rng(0)
    shapes = np.stack([body.sample_shape(rng, cfg.synth.shape) for _ in range(300)])
    names = body.shape_names
    age, gender = shapes[:, names.index("age")], shapes[:, names.index("gender")]
    assert shapes.min() >= 0 and shapes.max() <= 1
    assert 0.76 <= age.min() and age.max() <= 0.86  # anny's adult range
    assert (gender < 0.5).mean() > 0.3 and (gender > 0.5).mean() > 0.3
    height, weight = shapes[:, names.index("height")], shapes[:, names.index("weight")]
    assert height.max() - height.min() > 0.6 and weight.max() - weight.min() > 0.6  # wide range
    assert weight.max() <= cfg.synth.shape.weight[1]


def test_pose_angles_respect_ranges_and_leg_modes(body, cfg):
    sampler = PoseSampler(body, cfg.synth.pose)
    rng = np.random.default_rng(1)
    angles = np.stack([sampler.sample(rng) for _ in range(400)])
    names = list(sampler.angle_names)
    for side in ("left", "right"):
        raise_ = angles[:, names.index(f"{side}_shoulder_raise")]
        assert cfg.synth.pose.down.shoulder_raise[0] <= raise_.min() and raise_.max() <= cfg.synth.pose.raised.shoulder_raise[2]
        assert (raise_ < -15).mean() > 0.35 and (raise_ > 45).mean() > 0.08  # hanging to raised
    modes = angles[:, names.index("leg_mode")].astype(int)
    assert set(modes) == set(range(len(LEG_MODES)))
    crouch = modes == LEG_MODES.index("crouching")
    assert (angles[crouch, names.index("left_knee_bend")] > 30).all()
    walking = modes == LEG_MODES.index("walking")
    left, right = angles[walking, names.index("left_hip_forward")], angles[walking, names.index("right_hip_forward")]
    assert (np.minimum(left, right) <= 0).all() and (np.maximum(left, right) >= 0).all()  # one leads, one trails
    assert 0.3 < (left > right).mean() < 0.7  # either leg leads
    assert abs(np.corrcoef(angles[:, names.index("left_elbow_bend")], angles[:, names.index("right_elbow_bend")])[0, 1]) < 0.2


def test_zero_angles_are_the_a_pose_and_the_sides_mirror(body, cfg):
    sampler = PoseSampler(body, cfg.synth.pose)
    zero = np.zeros(len(sampler.angle_names), np.float32)
    assert torch.allclose(sampler.transforms(zero), body.identity_pose(1))
    names = list(sampler.angle_names)
    raised = zero.copy()
    raised[names.index("left_shoulder_raise")] = raised[names.index("right_shoulder_raise")] = 60.0
    raised[names.index("left_elbow_bend")] = raised[names.index("right_elbow_bend")] = 40.0
    with torch.no_grad():
        state = body.forward(sampler.transforms(raised))
    kp = dict(zip(body.keypoint_names, state.keypoints[0].numpy()))
    rest = dict(zip(body.keypoint_names, body.rest_keypoints))
    assert kp["left_elbow"][2] > rest["left_elbow"][2] + 0.15  # raised
    mirrored = kp["right_wrist"] * np.array([-1, 1, 1])
    assert np.linalg.norm(kp["left_wrist"] - mirrored) < 0.01


def test_camera_frames_the_person_in_the_crop(cfg):
    sampler = CameraSampler(cfg.synth.camera, crop_padding=1.15)
    rng = np.random.default_rng(2)
    yaws = [sampler.sample_euler(rng)[0] for _ in range(200)]
    assert min(yaws) < -2.5 and max(yaws) > 2.5  # the full circle
    extent = np.array([-0.3, -0.9, 0.2, 0.8])
    for _ in range(50):
        translation, scale = sampler.frame(rng, extent)
        corners = scale * extent.reshape(2, 2) + translation
        assert (np.abs(corners) < 1.0).all()  # inside the crop, with padding left
        assert 0.75 < (corners[1, 1] - corners[0, 1]) / 2 < 0.95


def test_upper_body_share_and_cut_range_are_respected():
    camera = load_config(["synth.camera.upper_body_share=0.25", "synth.camera.upper_body_cut=[0.4,0.9]"]).synth.camera
    sampler = CameraSampler(camera, crop_padding=1.15)
    rng = np.random.default_rng(3)
    cuts = [sampler.upper_body_cut(rng) for _ in range(200)]
    upper = np.array([c for c in cuts if c is not None])
    assert 0.15 < len(upper) / 200 < 0.35  # binomial(200, 0.25): 3.2 standard deviations either side
    assert 0.4 <= upper.min() and upper.max() <= 0.9 and np.ptp(upper) > 0.3
    none = CameraSampler(load_config(["synth.camera.upper_body_share=0"]).synth.camera, crop_padding=1.15)
    state = rng.bit_generator.state
    assert all(none.upper_body_cut(rng) is None for _ in range(50))
    assert rng.bit_generator.state == state  # share 0 draws nothing: random streams stay as before
    every = CameraSampler(load_config(["synth.camera.upper_body_share=1"]).synth.camera, crop_padding=1.15)
    assert all(every.upper_body_cut(rng) is not None for _ in range(50))


def test_upper_body_extent_is_framed_like_the_front_end_crop(cfg):
    """The person's box in a photo ending at the cut, framed by the front end's rule."""
    sampler = CameraSampler(cfg.synth.camera, crop_padding=1.15)
    points = np.array([[-0.2, -0.9], [0.25, -0.6], [0.0, 0.2], [-0.3, 0.9], [0.1, -0.1]], np.float32)
    extent = sampler.cut_extent(points, 0.0)
    assert np.allclose(extent, [-0.2, -0.9, 0.25, 0.0])  # only the points above y = 0; bottom on the cut
    assert sampler.cut_extent(points, -1.0) is None
    translation, scale = sampler.place(extent, 1.0, np.zeros(2))
    top, cut = scale * -0.9 + translation[1], scale * 0.0 + translation[1]
    assert np.isclose(cut - top, 2 / 1.15) and np.isclose((top + cut) / 2, 0.0, atol=1e-6)  # square_around's rule
    assert np.isclose(1.0 - cut, (2 - 2 / 1.15) / 2)  # the crop reaches the padding below the photo's edge


@pytest.mark.parametrize("override", ["synth.camera.upper_body_share=1.5", "synth.camera.upper_body_share=-0.1",
                                      "synth.camera.upper_body_cut=[0.9,0.4]", "synth.camera.upper_body_cut=[0,1]",
                                      "synth.camera.upper_body_cut=[0.5,2]", "synth.camera.upper_body_cut=[0.5]"])
def test_bad_upper_body_settings_are_refused(override):
    with pytest.raises(ConfigError, match=override.split("=")[0]):
        load_config([override])


def test_solver_keeps_the_canonical_garment_in_place(body, top, cfg):
    solver = GarmentSolver(top, body, cfg.synth.solver, reduced_faces(body))
    with torch.no_grad():
        state = body.forward()
    result = solver.solve(state.vertices[0].numpy(), state.bone_transforms[0].numpy())
    assert np.abs(result.vertices - top.vertices).max() < 0.002


def test_one_sample_has_consistent_arrays(body, top):
    cfg = load_config(["synth.camera.upper_body_share=0"])  # full body (upper-body framings: test_upper_body_framing)
    generator = SampleGenerator(top, body, cfg)
    sample = generator.generate(sample_rngs(0, "testtop", 0, 1))[0]
    assert sample.cut is None
    a = sample.arrays
    size = cfg.synth.resolution
    assert a["person_mask"].shape == (size, size) and a["person_mask"].any()
    assert not (a["garment_mask"] & ~a["person_mask"]).any()
    assert 0.3 < a["garment_visible"].mean() < 0.8  # roughly the front half shows
    assert np.allclose(a["delta"] + top.vertices, sample.garment_vertices)
    assert set(np.unique(a["visibility"])) <= {0.0, 1.0} and a["visibility"].sum() >= 8
    inside = ((a["keypoints"] >= 0) & (a["keypoints"] < size)).all(axis=1)
    assert inside.all()
    assert np.abs(a["garment_uv"]).max() < 1.0
    # visible garment vertices land on (or next to) garment pixels
    pix = np.floor((a["garment_uv"][a["garment_visible"]] + 1) * size / 2).astype(int)
    assert binary_dilation(a["garment_mask"])[pix[:, 1], pix[:, 0]].mean() > 0.97
    for value in a.values():
        assert np.isfinite(value).all()
