"""The weak-perspective camera and the shared 2D body input."""

import math

import numpy as np
import torch

from garmentkit import body2d
from garmentkit.camera import Camera, from_pixels, project, rotation_matrix, to_pixels


def _camera(yaw=0.0, pitch=0.0, roll=0.0, tx=0.0, ty=0.0, k=1.0) -> Camera:
    return Camera(torch.tensor([[yaw, pitch, roll]]), torch.tensor([[tx, ty]]), torch.tensor([k]))


def test_front_view_maps_up_to_image_up_and_left_to_image_right():
    points = torch.tensor([[[0.0, 0.0, 1.0], [1.0, 0.0, 0.0]]])  # head direction, character's left
    uv = project(points, _camera(k=0.5, tx=0.1))
    assert torch.allclose(uv[0, 0], torch.tensor([0.1, -0.5]))  # up is towards y = -1
    assert torch.allclose(uv[0, 1], torch.tensor([0.6, 0.0]))  # character's left on image right


def test_yaw_quarter_turn_shows_the_side():
    points = torch.tensor([[[0.0, -1.0, 0.0]]])  # a point in front of the body
    uv = project(points, _camera(yaw=math.pi / 2))
    assert abs(float(uv[0, 0, 0])) > 0.99  # it moved to the image side


def test_rotation_is_orthonormal_and_pixels_round_trip():
    rot = rotation_matrix(torch.tensor([[0.3, -0.2, 0.1]]))[0]
    assert torch.allclose(rot @ rot.T, torch.eye(3), atol=1e-6)
    xy = torch.tensor([[10.0, 200.0]])
    assert torch.allclose(to_pixels(from_pixels(xy, 256), 256), xy)


def _axis_rotation(angle: float, axis: int) -> torch.Tensor:
    c, s = math.cos(angle), math.sin(angle)
    return torch.tensor({0: [[1, 0, 0], [0, c, -s], [0, s, c]], 1: [[c, 0, s], [0, 1, 0], [-s, 0, c]],
                         2: [[c, -s, 0], [s, c, 0], [0, 0, 1]]}[axis], dtype=torch.float64)


def test_rotation_is_the_product_of_the_axis_rotations_the_module_names():
    """``B @ Ry(roll) @ Rx(pitch) @ Rz(yaw)``, B: canonical x -> camera x, -z -> camera y (down), y -> depth."""
    canonical_to_camera = torch.tensor([[1.0, 0.0, 0.0], [0.0, 0.0, -1.0], [0.0, 1.0, 0.0]], dtype=torch.float64)
    eulers = torch.tensor([[0.3, -0.2, 0.1], [2.5, 1.2, -0.7], [-1.9, -0.4, 3.0], [0.0, 0.0, 0.0]], dtype=torch.float64)
    for euler, rotation in zip(eulers, rotation_matrix(eulers)):
        yaw, pitch, roll = euler.tolist()
        expected = canonical_to_camera @ _axis_rotation(roll, 1) @ _axis_rotation(pitch, 0) @ _axis_rotation(yaw, 2)
        assert torch.allclose(rotation, expected, atol=1e-12), (euler, rotation, expected)


def test_camera_vector_round_trip():
    cam = _camera(0.1, 0.2, 0.3, 0.4, 0.5, 0.6)
    again = Camera.from_vector(cam.as_vector())
    assert torch.equal(again.as_vector(), cam.as_vector())


def _body(size=256, visible=1.0) -> body2d.Body2D:
    rng = np.random.default_rng(0)
    keypoints = rng.uniform(40, 216, size=(len(body2d.KEYPOINT_NAMES), 2)).astype(np.float32)
    mask = np.zeros((size, size), bool)
    mask[60:200, 80:180] = True
    return body2d.Body2D(keypoints, np.full(len(body2d.KEYPOINT_NAMES), visible, np.float32), size, mask)


def test_encode_draws_each_limb_between_its_keypoints():
    body = _body()
    channels = body2d.encode(body, 64)
    assert channels.shape == (body2d.CHANNELS, 64, 64)
    assert channels.min() >= 0 and channels.max() <= 1.0 + 1e-6
    for c, (a, b) in enumerate(body2d.LIMBS):
        mid = (body.keypoints[body2d.KP[a]] + body.keypoints[body2d.KP[b]]) / 2 * 64 / 256
        x, y = np.clip(np.round(mid).astype(int), 0, 63)
        assert channels[c, y - 1:y + 2, x - 1:x + 2].max() > 0.3, (a, b)
    assert abs(channels[-1].mean() - body.person_mask.mean()) < 0.02


def test_encode_drops_invisible_limbs_and_is_resolution_independent():
    assert body2d.encode(_body(visible=0.0), 32)[:-1].max() == 0.0
    small, large = body2d.encode(_body(), 32), body2d.encode(_body(), 128)
    assert small.shape[1:] == (32, 32) and large.shape[1:] == (128, 128)


def test_body_keypoints_follow_names_not_order():
    names = list(reversed(body2d.KEYPOINT_NAMES)) + ["left_small_toe", "right_small_toe", "extra"]
    values = np.random.default_rng(0).normal(size=(len(names), 3)).astype(np.float32)
    picked = body2d.body_keypoints_3d(values, names)
    order = np.random.default_rng(1).permutation(len(names))
    again = body2d.body_keypoints_3d(values[order], [names[i] for i in order])
    assert picked.shape == (len(body2d.KEYPOINT_NAMES), 3)
    assert np.allclose(picked, again, atol=1e-5)
