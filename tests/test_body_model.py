"""The anny body adapter: frame, units, skinning, parts, keypoints, posing."""

import numpy as np
import torch

from garmentkit.body.model import PART_NAMES
from garmentkit.geometry import MeshQuery


def test_canonical_frame_units_and_a_pose(body):
    v = body.rest_vertices
    assert v.dtype == np.float32 and v.shape[1] == 3
    height = v[:, 2].max() - v[:, 2].min()
    assert 1.5 < height < 1.9  # metres, Z up
    kp = dict(zip(body.keypoint_names, body.rest_keypoints))
    assert kp["left_shoulder"][0] > 0 > kp["right_shoulder"][0]  # character's left is +X
    assert kp["nose"][1] < kp["left_ear"][1]  # the body faces -Y
    assert abs(kp["left_hip"][2]) < 0.1  # pelvis near the origin
    # A-pose: wrists well below the shoulders and well out from the torso
    assert kp["left_shoulder"][2] - kp["left_wrist"][2] > 0.25
    assert kp["left_wrist"][0] - kp["left_shoulder"][0] > 0.2


def test_surface_is_closed_and_skinning_is_normalised(body):
    assert body.faces.max() < len(body.rest_vertices)
    inside = MeshQuery(body.rest_vertices, body.faces).signed_distance(np.zeros((1, 3), np.float32))
    assert inside[0] < 0  # the pelvis origin is inside the closed body surface
    np.testing.assert_allclose(body.skinning_weights.sum(axis=1), 1.0, atol=1e-4)
    np.testing.assert_allclose(body.keypoint_regressor.sum(axis=1), 1.0, atol=1e-4)


def test_body_parts_sit_where_they_belong(body):
    parts = body.vertex_parts
    z = body.rest_vertices[:, 2]
    x = body.rest_vertices[:, 0]
    head = z[parts == PART_NAMES.index("head")].mean()
    torso = z[parts == PART_NAMES.index("torso")].mean()
    calf = z[parts == PART_NAMES.index("calf_l")].mean()
    assert head > torso > calf
    assert x[parts == PART_NAMES.index("upperarm_l")].mean() > 0.15
    assert x[parts == PART_NAMES.index("thigh_r")].mean() < 0


def test_identity_pose_is_canonical_and_a_rotation_moves_the_arm(body):
    state = body.forward()
    np.testing.assert_allclose(state.vertices[0].numpy(), body.rest_vertices, atol=1e-5)
    np.testing.assert_allclose(state.bone_transforms[0].numpy(), np.broadcast_to(np.eye(4), state.bone_transforms[0].shape), atol=1e-5)
    pose = body.identity_pose()
    elbow = body.bone_labels.index("lowerarm01.L")
    angle = torch.tensor(1.2)
    pose[0, elbow, :3, :3] = torch.tensor([[1.0, 0, 0], [0, torch.cos(angle), -torch.sin(angle)], [0, torch.sin(angle), torch.cos(angle)]])
    posed = body.forward(pose)
    wrist = body.keypoint_names.index("left_wrist")
    moved = torch.linalg.norm(posed.keypoints[0, wrist] - state.keypoints[0, wrist])
    assert moved > 0.1
    shoulder = body.keypoint_names.index("left_shoulder")
    assert torch.linalg.norm(posed.keypoints[0, shoulder] - state.keypoints[0, shoulder]) < 1e-4


def test_shape_changes_height(body):
    shapes = torch.tensor(np.stack([body.canonical_shape] * 2))
    height = body.shape_names.index("height")
    shapes[0, height], shapes[1, height] = 0.0, 1.0
    state = body.forward(shape=shapes)
    tall = state.vertices[1, :, 2].max() - state.vertices[1, :, 2].min()
    short = state.vertices[0, :, 2].max() - state.vertices[0, :, 2].min()
    assert tall - short > 0.15


def test_keypoints_and_points_equal_the_whole_forward_pass(body):
    """The body fit's fast path (keypoints from the contracted regressor, only the asked vertices
    skinned) gives what ``forward`` gives, values and gradients, on random poses and shapes."""
    from garmentkit.body.model import BodyModel

    generator = torch.Generator().manual_seed(0)
    shape = torch.rand(2, len(body.shape_names), generator=generator).requires_grad_(True)
    angles = 0.3 * torch.randn(2, len(body.bone_labels), 3, generator=generator)
    pose = body.identity_pose(2)
    pose[:, :, :3, :3] = torch.linalg.matrix_exp(torch.cross(angles[..., None, :].expand(-1, -1, 3, -1),
                                                              torch.eye(3).expand(2, len(body.bone_labels), 3, 3), dim=-1))
    points = torch.arange(0, len(body.rest_vertices), 7)
    fast = body.keypoints_and_points(pose, shape, points)
    slow = BodyModel.keypoints_and_points(body, pose, shape, points)
    for a, b in zip(fast, slow):
        assert torch.allclose(a, b, atol=1e-4), float((a - b).abs().max())
    gradients = [torch.autograd.grad(sum(p.square().sum() for p in out), shape)[0] for out in (fast, slow)]
    assert torch.allclose(*gradients, rtol=1e-3, atol=1e-3)
