"""Weak-perspective (scaled orthographic) camera C = (Euler angles, t = (tx, ty), scale k).

Projection of canonical-frame points X (metres; Z up, body faces -Y):
``p = B @ R(yaw, pitch, roll) @ X`` with ``B`` mapping canonical axes to camera axes
(x right = +X, y down = -Z, depth = +Y, so yaw 0 sees the body's front), then
``uv = k * p[:2] + t`` in *normalised crop coordinates* ([-1, 1] across the square crop, x right,
y down). Pixels in an S x S crop: ``(uv + 1) / 2 * S``. ``R = Ry(roll) @ Rx(pitch) @ Rz(yaw)``:
yaw turns the body about the vertical, pitch tilts the view up/down, roll rotates in the image.
All functions are batched torch and differentiable (the losses and refinement use them).
"""

from dataclasses import dataclass

import torch

#: Canonical -> camera axes (rows: camera x, y, depth).
CANONICAL_TO_CAMERA = torch.tensor([[1.0, 0.0, 0.0], [0.0, 0.0, -1.0], [0.0, 1.0, 0.0]])
#: Layout of a camera vector: (yaw, pitch, roll, tx, ty, scale).
CAMERA_DIM = 6


@dataclass
class Camera:
    """A batch of weak-perspective cameras; ``as_vector`` packs them into (B, 6)."""

    euler: torch.Tensor  # (B, 3) yaw, pitch, roll in radians
    translation: torch.Tensor  # (B, 2) in normalised crop units
    scale: torch.Tensor  # (B,) normalised crop units per metre

    def as_vector(self) -> torch.Tensor:
        return torch.cat([self.euler, self.translation, self.scale[:, None]], dim=1)

    @classmethod
    def from_vector(cls, vector: torch.Tensor) -> "Camera":
        return cls(euler=vector[:, :3], translation=vector[:, 3:5], scale=vector[:, 5])


def _axis_rotation(angle: torch.Tensor, axis: int) -> torch.Tensor:
    c, s = torch.cos(angle), torch.sin(angle)
    one, zero = torch.ones_like(angle), torch.zeros_like(angle)
    if axis == 0:
        rows = [[one, zero, zero], [zero, c, -s], [zero, s, c]]
    elif axis == 1:
        rows = [[c, zero, s], [zero, one, zero], [-s, zero, c]]
    else:
        rows = [[c, -s, zero], [s, c, zero], [zero, zero, one]]
    return torch.stack([torch.stack(r, dim=-1) for r in rows], dim=-2)


def rotation_matrix(euler: torch.Tensor) -> torch.Tensor:
    """(B, 3, 3) canonical-to-camera rotation ``B @ Ry(roll) @ Rx(pitch) @ Rz(yaw)``."""
    yaw, pitch, roll = euler.unbind(dim=-1)
    rotation = _axis_rotation(roll, 1) @ _axis_rotation(pitch, 0) @ _axis_rotation(yaw, 2)
    return CANONICAL_TO_CAMERA.to(euler) @ rotation


def to_camera(points: torch.Tensor, camera: Camera) -> torch.Tensor:
    """(B, N, 3) points in camera axes (x right, y down, depth away from the viewer)."""
    return points @ rotation_matrix(camera.euler).transpose(1, 2)


def project(points: torch.Tensor, camera: Camera) -> torch.Tensor:
    """(B, N, 2) normalised crop coordinates of (B, N, 3) canonical-frame points."""
    cam = to_camera(points, camera)
    return camera.scale[:, None, None] * cam[..., :2] + camera.translation[:, None, :]


def to_pixels(uv: torch.Tensor, size: int) -> torch.Tensor:
    """Normalised crop coordinates to pixel coordinates in a ``size`` x ``size`` crop."""
    return (uv + 1.0) * (size / 2.0)


def from_pixels(xy: torch.Tensor, size: int) -> torch.Tensor:
    """Pixel coordinates in a ``size`` x ``size`` crop to normalised crop coordinates."""
    return xy * (2.0 / size) - 1.0
