"""Accuracy measures of a retargeted garment (paper Sec. 4), batched torch, each a small function.

2D quantities are in normalised crop coordinates (``garmentkit.camera``: the crop side spans 2).
"""

import math

import torch


def error_2d_percent(predicted_uv: torch.Tensor, true_uv: torch.Tensor, visible: torch.Tensor) -> torch.Tensor:
    """(B,) the paper's 2D error: mean over visible vertices of the distance between predicted and
    true projections, as % of the crop side. predicted_uv, true_uv (B, M, 2); visible (B, M) bool."""
    distance = (predicted_uv - true_uv).norm(dim=-1) / 2.0 * 100.0
    visible = visible.to(distance.dtype)
    return (distance * visible).sum(dim=1) / visible.sum(dim=1).clamp(min=1)


def vertex_error_mm(predicted: torch.Tensor, true: torch.Tensor) -> torch.Tensor:
    """(B,) mean 3D distance between predicted and true garment vertices (B, M, 3), millimetres."""
    return (predicted - true).norm(dim=-1).mean(dim=1) * 1000.0


def camera_errors(predicted: torch.Tensor, true: torch.Tensor) -> dict[str, torch.Tensor]:
    """(B,) per-camera errors: yaw, pitch, roll (degrees, yaw wrapped), translation (crop units)
    and relative scale, for cameras (B, 6) in ``garmentkit.camera`` layout."""
    difference = predicted[:, :3] - true[:, :3]
    yaw = torch.atan2(difference[:, 0].sin(), difference[:, 0].cos())
    return {
        "yaw_deg": yaw.abs() * 180 / math.pi,
        "pitch_deg": difference[:, 1].abs() * 180 / math.pi,
        "roll_deg": difference[:, 2].abs() * 180 / math.pi,
        "translation": (predicted[:, 3:5] - true[:, 3:5]).norm(dim=1),
        "scale_rel": (predicted[:, 5] / true[:, 5] - 1).abs(),
    }
