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


def scale_aligned(predicted: torch.Tensor, true: torch.Tensor) -> torch.Tensor:
    """(B, M, 3) each predicted garment moved and scaled onto the true one (least squares over
    translation and scale), the alignment the benchmark's 3D measures are taken after."""
    p = predicted - predicted.mean(dim=1, keepdim=True)
    t = true - true.mean(dim=1, keepdim=True)
    scale = (p * t).sum(dim=(1, 2)) / (p * p).sum(dim=(1, 2)).clamp(min=1e-12)
    return scale[:, None, None] * p + true.mean(dim=1, keepdim=True)


def aligned_vertex_error_mm(predicted: torch.Tensor, true: torch.Tensor) -> torch.Tensor:
    """(B,) mean 3D vertex distance (mm) after aligning each predicted garment (B, M, 3) to the true
    one by translation and scale (``scale_aligned``): the benchmark's 3D error, blind to the depth
    and size a single photo cannot fix."""
    return (scale_aligned(predicted, true) - true).norm(dim=-1).mean(dim=1) * 1000.0


def edge_change_pct(vertices: torch.Tensor, template: torch.Tensor, edges: torch.Tensor) -> torch.Tensor:
    """(B,) mean relative change (%) of garments' (B, M, 3) edge lengths from the template's (M, 3);
    ``edges`` (E, 2) vertex pairs: how much a garment was stretched or shrunk."""
    def lengths(v: torch.Tensor) -> torch.Tensor:
        return (v[..., edges[:, 0], :] - v[..., edges[:, 1], :]).norm(dim=-1).clamp(min=1e-9)

    return 100.0 * (lengths(vertices) / lengths(template) - 1.0).abs().mean(dim=-1)


def silhouette_iou(predicted: torch.Tensor, true: torch.Tensor) -> torch.Tensor:
    """(B,) intersection over union of boolean masks (B, H, W); 1 where both are empty."""
    predicted, true = predicted.bool().flatten(1), true.bool().flatten(1)
    union = (predicted | true).sum(dim=1)
    inter = (predicted & true).sum(dim=1)
    return torch.where(union > 0, inter / union.clamp(min=1), torch.ones_like(union, dtype=torch.float32))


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


def temporal_stability(sequence: torch.Tensor, min_motion: float = 1e-6) -> torch.Tensor:
    """(T - 2,) the paper's temporal stability (Eq. 9) of each interior frame t of a garment
    sequence (T, M, 3): over vertices i, (‖M_i^{t+1} − M_i^t‖ + ‖M_i^t − M_i^{t−1}‖) / ‖M_i^{t+1} − M_i^{t−1}‖.

    The paper prints a sum over vertices yet calls 1 its lower bound, which only a mean has; this is
    the mean over vertices (1: every vertex moves on a straight line, higher: it jitters). Vertices
    that moved less than ``min_motion`` (metres) between t − 1 and t + 1 are left out (the ratio is
    0/0 there, and a vertex that went and came back exactly is a blind spot); a frame where all
    are left out is NaN.
    """
    forward = (sequence[2:] - sequence[1:-1]).norm(dim=-1)
    backward = (sequence[1:-1] - sequence[:-2]).norm(dim=-1)
    across = (sequence[2:] - sequence[:-2]).norm(dim=-1)
    moved = across >= min_motion
    ratio = torch.where(moved, (forward + backward) / across.clamp(min=min_motion), torch.zeros_like(across))
    return ratio.sum(dim=1) / moved.sum(dim=1)
