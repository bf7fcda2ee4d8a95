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


def rotation_matrix(euler: torch.Tensor) -> torch.Tensor:
    """(B, 3, 3) canonical-to-camera rotation ``B @ Ry(roll) @ Rx(pitch) @ Rz(yaw)``, multiplied out
    (a few dozen small operations instead of three stacked axis rotations: refinement builds it
    several times a step)."""
    (cy, cp, cr), (sy, sp, sr) = euler.cos().unbind(dim=-1), euler.sin().unbind(dim=-1)
    sp_sy, sp_cy = sp * sy, sp * cy
    rows = [cr * cy + sr * sp_sy, sr * sp_cy - cr * sy, sr * cp,  # camera x: Ry's first row of Rx @ Rz
            sr * cy - cr * sp_sy, -(sr * sy + cr * sp_cy), -cr * cp,  # camera y (down): minus its third row
            cp * sy, cp * cy, -sp]  # depth: Rx @ Rz's second row
    return torch.stack(rows, dim=-1).unflatten(-1, (3, 3))


def euler_of(rotation: torch.Tensor) -> torch.Tensor:
    """(B, 3) yaw, pitch, roll whose ``rotation_matrix`` is the (B, 3, 3) canonical-to-camera
    rotation given (pitch within (-90, 90) degrees)."""
    depth, right, down = rotation[:, 2], rotation[:, 0], rotation[:, 1]
    yaw = torch.atan2(depth[:, 0], depth[:, 1])
    pitch = torch.asin((-depth[:, 2]).clamp(-1.0, 1.0))
    roll = torch.atan2(right[:, 2], -down[:, 2])
    return torch.stack([yaw, pitch, roll], dim=-1)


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
