"""A refined garment's turn, handed to the camera.

A weak-perspective camera turned by Rᵀ sees a garment turned by R exactly as before, so no term of
refinement can tell a turned garment from a turned camera, and its steps let the garment drift from
the orientation the prediction gave it (a median 4.5 degrees, up to 12.5, on the T-shirt's synthetic
development set; each degree costs 3D accuracy and tilts the garment in the viewer and the export).
``hand_turn_to_camera`` takes the rotation that best maps the refined garment back onto the
prediction it started from and moves it into the camera: every pixel of the photo's fit is the same.
"""

import torch

from garmentkit.camera import euler_of, rotation_matrix
from garmentkit.rotations import best_rotation


def hand_turn_to_camera(vertices: torch.Tensor, reference: torch.Tensor, camera: torch.Tensor) -> tuple[torch.Tensor, torch.Tensor]:
    """The garment ``vertices`` (M, 3) turned about their centroid onto ``reference`` (M, 3, the
    prediction refinement started from), and the camera (6,) that sees them where ``camera`` saw
    ``vertices``: yaw, pitch and roll take the turn, the shift the centroid's move in the image."""
    turn = torch.from_numpy(best_rotation(vertices.double().numpy(), reference.double().numpy())).to(vertices)
    centre = vertices.mean(0)
    turned = (vertices - centre) @ turn.T + centre
    view = rotation_matrix(camera[None, :3])[0]
    moved = view @ (turn.T @ centre - centre)  # where the centroid's image goes under the new camera
    new_camera = torch.cat([euler_of((view @ turn.T)[None])[0], camera[3:5] - camera[5] * moved[:2], camera[5:]])
    return turned, new_camera
