"""The refined garment's turn handed to the camera (``retargeting.gauge``): the photo sees the same
pixels, the garment keeps the prediction's orientation."""

import math

import torch

from garmentkit.camera import Camera, euler_of, project, rotation_matrix
from garmentkit.retargeting.gauge import hand_turn_to_camera
from garmentkit.rotations import best_rotation


def test_euler_of_inverts_the_camera_rotation():
    generator = torch.Generator().manual_seed(0)
    euler = (torch.rand(500, 3, generator=generator) * 2 - 1) * torch.tensor([math.pi, 1.4, math.pi])
    torch.testing.assert_close(euler_of(rotation_matrix(euler)), euler, atol=1e-5, rtol=0)


def test_a_turned_garment_is_turned_back_and_the_camera_sees_the_same():
    generator = torch.Generator().manual_seed(1)
    reference = torch.randn(300, 3, generator=generator) * torch.tensor([0.25, 0.12, 0.35])
    turn = torch.linalg.matrix_exp(torch.tensor([[0.0, -0.1, 0.05], [0.1, 0.0, -0.08], [-0.05, 0.08, 0.0]]))
    bent = reference + 0.01 * torch.randn(300, 3, generator=generator)  # refinement also changed the shape a little
    refined = bent @ turn.T + torch.tensor([0.02, -0.03, 0.01])
    camera = torch.tensor([0.4, -0.1, 0.2, 0.05, -0.02, 2.5])

    turned, new_camera = hand_turn_to_camera(refined, reference, camera)

    seen = project(refined[None], Camera.from_vector(camera[None]))
    torch.testing.assert_close(project(turned[None], Camera.from_vector(new_camera[None])), seen, atol=1e-5, rtol=0)
    left = torch.from_numpy(best_rotation(turned.double().numpy(), reference.double().numpy()))
    assert float(torch.linalg.matrix_norm(left - torch.eye(3, dtype=left.dtype))) < 1e-6  # no turn left
    # the shape kept, turned back to the bent garment's (up to the little turn the noise itself holds)
    torch.testing.assert_close(turned - turned.mean(0), (bent - bent.mean(0)), atol=3e-3, rtol=0)
    torch.testing.assert_close(torch.pdist(turned), torch.pdist(refined), atol=1e-5, rtol=0)  # a rigid turn
    torch.testing.assert_close(turned.mean(0), refined.mean(0))
    assert new_camera[5] == camera[5]


def test_a_garment_that_did_not_turn_keeps_its_camera():
    reference = torch.randn(100, 3, generator=torch.Generator().manual_seed(2))
    camera = torch.tensor([-1.2, 0.3, -0.4, 0.1, 0.2, 1.7])
    turned, new_camera = hand_turn_to_camera(reference + 0.5, reference, camera)
    torch.testing.assert_close(turned, reference + 0.5)
    torch.testing.assert_close(new_camera, camera, atol=1e-5, rtol=0)
