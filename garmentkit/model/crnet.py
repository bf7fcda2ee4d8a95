"""CRNet (paper Sec. 3.3, supplementary Sec. B): the 2D body input ``s`` -> ΔM (M, 3) and camera C.

Shape: stride-2 conv blocks (VGG-style 3x3 convs, BatchNorm, ReLU), one compressor per block
(``ModelConfig.compressor``: 1x1 conv, fully connected to ``compressor_dim``, LayerNorm; so each
depth level has the same scale), the level features concatenated, then two MLP heads on that one
feature: ``deformation_head`` (φ: ΔM, garment-agnostic: its output size is the ``vertex_count``
it is built with) and ``camera_head`` (φ_C). The refine stage fine-tunes the heads separately
(paper Algorithm 1); ``CRNet.features`` gives the shared feature for that.

The camera head predicts yaw as a unit (sin, cos) pair and (pitch, roll, tx, ty, log scale) in
normalised units (``set_normalisation``, identity until then) and returns the camera vector in
``garmentkit.camera``'s layout (yaw, pitch, roll, tx, ty, scale) with yaw in (-π, π].
"""

import math
from dataclasses import dataclass

import numpy as np
import torch
from torch import nn

from garmentkit import body2d
from garmentkit.model import basis as linear_basis
from garmentkit.model.basis import DeformationBasis
from garmentkit.model.config import ModelConfig

#: Camera quantities regressed after yaw, in this order.
CAMERA_PARAMS = ("pitch", "roll", "tx", "ty", "log_scale")


@dataclass
class CRNetOutput:
    """What ``CRNet.forward`` returns for a batch of B inputs."""

    delta: torch.Tensor  # (B, M, 3) ΔM in the canonical frame, metres
    camera: torch.Tensor  # (B, 6) yaw, pitch, roll (rad), tx, ty, scale
    yaw_sincos: torch.Tensor  # (B, 2) unit (sin, cos) of the yaw
    coefficients: torch.Tensor | None  # (B, K) basis coefficients (``basis`` head), else None


def camera_params(camera: torch.Tensor) -> torch.Tensor:
    """(B, 5) pitch, roll, tx, ty, log scale of camera vectors (B, 6)."""
    return torch.cat([camera[:, 1:5], camera[:, 5:].log()], dim=1)


def camera_statistics(cameras: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Mean and std (5,) of ``camera_params`` over cameras (N, 6), for ``CameraHead.set_normalisation``."""
    params = camera_params(torch.as_tensor(np.asarray(cameras), dtype=torch.float64)).numpy()
    return params.mean(axis=0).astype(np.float32), np.maximum(params.std(axis=0), 1e-6).astype(np.float32)


def yaw_from_sincos(sincos: torch.Tensor) -> torch.Tensor:
    """(B,) yaw in (-π, π] from (B, 2) (sin, cos) pairs."""
    yaw = torch.atan2(sincos[:, 0], sincos[:, 1])
    return torch.where(yaw <= -math.pi, yaw + 2 * math.pi, yaw)


def mlp(in_features: int, hidden: list[int], out_features: int) -> nn.Sequential:
    """Linear + ReLU per hidden width, then a linear output layer (zero-initialised: the first
    prediction is the head's offset, e.g. the mean ΔM)."""
    layers: list[nn.Module] = []
    for width in hidden:
        layers += [nn.Linear(in_features, width), nn.ReLU(inplace=True)]
        in_features = width
    out = nn.Linear(in_features, out_features)
    nn.init.zeros_(out.weight)
    nn.init.zeros_(out.bias)
    return nn.Sequential(*layers, out)


def conv_block(in_channels: int, out_channels: int, convs: int) -> nn.Sequential:
    """``convs`` 3x3 conv + BatchNorm + ReLU layers; the first halves the resolution (stride 2)."""
    layers: list[nn.Module] = []
    for i in range(convs):
        layers += [nn.Conv2d(in_channels, out_channels, 3, stride=2 if i == 0 else 1, padding=1, bias=False),
                   nn.BatchNorm2d(out_channels), nn.ReLU(inplace=True)]
        in_channels = out_channels
    return nn.Sequential(*layers)


class Compressor(nn.Module):
    """One depth level's map (B, C, S, S) -> (B, compressor_dim): [average pool to ``pool_size``],
    1x1 conv to ``compressor_channels`` + ReLU, flatten, fully connected, LayerNorm."""

    def __init__(self, channels: int, side: int, cfg: ModelConfig) -> None:
        super().__init__()
        pooled = cfg.compressor == "pooled"
        self.pool = nn.AdaptiveAvgPool2d(cfg.pool_size) if pooled else nn.Identity()
        side = cfg.pool_size if pooled else side
        self.reduce = nn.Sequential(nn.Conv2d(channels, cfg.compressor_channels, 1), nn.ReLU(inplace=True))
        self.fc = nn.Linear(cfg.compressor_channels * side * side, cfg.compressor_dim)
        self.norm = nn.LayerNorm(cfg.compressor_dim)

    def forward(self, level: torch.Tensor) -> torch.Tensor:
        return self.norm(self.fc(self.reduce(self.pool(level)).flatten(1)))


class Encoder(nn.Module):
    """Conv blocks and their compressors: s (B, C_in, R, R) -> (B, len(widths) * compressor_dim)."""

    def __init__(self, cfg: ModelConfig, in_channels: int) -> None:
        super().__init__()
        channels = [in_channels, *cfg.widths]
        self.blocks = nn.ModuleList(conv_block(channels[i], channels[i + 1], cfg.convs_per_block) for i in range(len(cfg.widths)))
        self.compressors = nn.ModuleList(Compressor(w, cfg.resolution >> (i + 1), cfg) for i, w in enumerate(cfg.widths))
        self.out_features = len(cfg.widths) * cfg.compressor_dim

    def forward(self, s: torch.Tensor) -> torch.Tensor:
        levels = []
        for block, compressor in zip(self.blocks, self.compressors):
            s = block(s)
            levels.append(compressor(s))
        return torch.cat(levels, dim=1)


class DeformationHead(nn.Module):
    """φ: feature (B, F) -> ΔM (B, vertex_count, 3).

    ``basis`` form: an MLP to K coefficients, ``ΔM = mean + coefficients @ basis`` with ``mean``
    and ``basis`` buffers (saved in the state dict; zero until ``set_basis`` or a checkpoint load).
    ``dense`` form: an MLP ending in a linear layer to 3M (a ``DeformationBasis`` given to it only
    sets that layer's starting offset to the mean ΔM).
    """

    def __init__(self, in_features: int, cfg: ModelConfig, vertex_count: int, basis: DeformationBasis | None = None) -> None:
        super().__init__()
        self.vertex_count = vertex_count
        self.form = cfg.head
        size = vertex_count * 3
        if self.form == "basis":
            self.mlp = mlp(in_features, cfg.head_hidden, cfg.basis_size)
            self.register_buffer("mean", torch.zeros(size))
            self.register_buffer("basis", torch.zeros(cfg.basis_size, size))
        else:
            self.mlp = mlp(in_features, cfg.head_hidden, size)
        if basis is not None:
            self.set_basis(basis)

    def set_basis(self, basis: DeformationBasis) -> None:
        """Use a fitted basis (``basis`` form) or its mean as the output offset (``dense`` form)."""
        mean = torch.as_tensor(basis.mean, dtype=torch.float32).reshape(-1)
        if mean.numel() != self.vertex_count * 3:
            raise ValueError(f"basis is for {mean.numel() // 3} vertices, the head for {self.vertex_count}")
        if self.form == "dense":
            with torch.no_grad():
                self.mlp[-1].bias.copy_(mean)
            return
        components = torch.as_tensor(basis.basis, dtype=torch.float32)
        if components.shape != self.basis.shape:
            raise ValueError(f"basis has shape {tuple(components.shape)}, the head expects {tuple(self.basis.shape)}")
        self.mean.copy_(mean)
        self.basis.copy_(components)

    def coefficients_of(self, delta: torch.Tensor) -> torch.Tensor:
        """(B, K) basis coefficients of ΔM targets (B, M, 3): the coefficient-space L_s target."""
        if self.form != "basis":
            raise ValueError("a dense deformation head has no basis coefficients")
        return linear_basis.coefficients(delta, self.mean, self.basis)

    def forward(self, features: torch.Tensor) -> tuple[torch.Tensor, torch.Tensor | None]:
        out = self.mlp(features)
        if self.form == "basis":
            return linear_basis.reconstruct(out, self.mean, self.basis), out
        return out.reshape(len(out), self.vertex_count, 3), None


class CameraHead(nn.Module):
    """φ_C: feature (B, F) -> camera vectors (B, 6) and the unit yaw (sin, cos) pair (B, 2).

    Regresses (sin, cos, pitch, roll, tx, ty, log scale); the last five are de-normalised with the
    ``target_mean`` / ``target_std`` buffers (``CAMERA_PARAMS`` order; fit with
    ``camera_statistics``), so a fresh head predicts yaw 0 and the mean of the rest.
    """

    def __init__(self, in_features: int, hidden: list[int]) -> None:
        super().__init__()
        self.mlp = mlp(in_features, hidden, 2 + len(CAMERA_PARAMS))
        with torch.no_grad():
            self.mlp[-1].bias[1] = 1.0  # cos yaw: a well-defined direction to start from
        self.register_buffer("target_mean", torch.zeros(len(CAMERA_PARAMS)))
        self.register_buffer("target_std", torch.ones(len(CAMERA_PARAMS)))

    def set_normalisation(self, mean: np.ndarray, std: np.ndarray) -> None:
        """Set the (5,) mean and std of (pitch, roll, tx, ty, log scale), e.g. ``camera_statistics``."""
        self.target_mean.copy_(torch.as_tensor(mean, dtype=torch.float32))
        self.target_std.copy_(torch.as_tensor(std, dtype=torch.float32))

    def forward(self, features: torch.Tensor) -> tuple[torch.Tensor, torch.Tensor]:
        out = self.mlp(features)
        sincos = nn.functional.normalize(out[:, :2], dim=1, eps=1e-6)
        params = out[:, 2:] * self.target_std + self.target_mean
        camera = torch.cat([yaw_from_sincos(sincos)[:, None], params[:, :4], params[:, 4:].exp()], dim=1)
        return camera, sincos


class CRNet(nn.Module):
    """The network for one garment of ``vertex_count`` vertices (``ModelConfig`` picks its shape)."""

    def __init__(self, cfg: ModelConfig, vertex_count: int, basis: DeformationBasis | None = None,
                 in_channels: int = body2d.CHANNELS) -> None:
        super().__init__()
        self.input_shape = (in_channels, cfg.resolution, cfg.resolution)
        self.encoder = Encoder(cfg, in_channels)
        self.deformation_head = DeformationHead(self.encoder.out_features, cfg, vertex_count, basis)
        self.camera_head = CameraHead(self.encoder.out_features, cfg.camera_hidden)

    def features(self, s: torch.Tensor) -> torch.Tensor:
        """(B, F) shared feature of inputs s (B, C, R, R) that both heads read."""
        if tuple(s.shape[1:]) != self.input_shape:
            raise ValueError(f"CRNet expects inputs (B, {', '.join(map(str, self.input_shape))}), got {tuple(s.shape)}")
        return self.encoder(s)

    def forward(self, s: torch.Tensor) -> CRNetOutput:
        features = self.features(s)
        delta, coefficients = self.deformation_head(features)
        camera, sincos = self.camera_head(features)
        return CRNetOutput(delta=delta, camera=camera, yaw_sincos=sincos, coefficients=coefficients)
