"""The universal model: one network for every garment, reading the body and the camera from a
person's 2D input (``universal.inputs``): pose angles and body shape of the configured body model,
and the weak-perspective camera on the crop (``model.crnet.CameraHead``, as CRNet's).

Shape: the person mask through three stride-2 convs (16, 32, 32 channels) flattened, concatenated
with the keypoint vector, an MLP of ``hidden`` widths (ReLU, LayerNorm after the first), then linear
heads for the fitted pose angles and the shape (each predicted in units of its training spread:
``target_mean`` / ``target_std`` buffers) and the camera head.

Checkpoints are folders of ``model.safetensors`` and ``universal.json`` (what the network is, which
angles and shape it predicts, how it was trained), plus a training run's optimizer state, written and
read by ``train.checkpoint``'s helpers (atomic, never unpickled), as CRNet's are.
"""

from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
import torch
from torch import nn

from garmentkit import body2d
from garmentkit.errors import InputError
from garmentkit.model.crnet import CameraHead
from garmentkit.train.checkpoint import load_tensors, read_json_meta, write_model_folder
from garmentkit.universal.bodyfit import GaussianPrior

FORMAT_VERSION = 1
MODEL_FILE, META_FILE = "model.safetensors", "universal.json"
#: The checkpoint shipped in the package (``garmentkit train-universal`` reproduces it).
SHIPPED = Path(__file__).resolve().parent / "weights"


@dataclass
class UniversalMeta:
    """What a universal checkpoint is: its input and widths, the names of what it predicts, how it was trained."""

    mask_size: int
    hidden: list[int]
    angle_names: list[str]  # all pose angles (``PoseSampler.angle_names``)
    fitted_angles: list[str]  # those the network predicts (the rest, mode labels, are 0)
    shape_names: list[str]
    body_model: str
    samples: int = 0
    step: int = 0
    metrics: dict[str, Any] = field(default_factory=dict)
    config: dict[str, Any] = field(default_factory=dict)
    format_version: int = FORMAT_VERSION


@dataclass
class UniversalOutput:
    """What ``UniversalNet.forward`` returns for a batch of B persons."""

    angles: torch.Tensor  # (B, P) every pose angle (degrees; mode labels 0)
    shape: torch.Tensor  # (B, S)
    camera: torch.Tensor  # (B, 6) ``garmentkit.camera`` layout
    yaw_sincos: torch.Tensor  # (B, 2)
    angles_z: torch.Tensor  # (B, P_fitted) fitted angles in units of their training spread
    shape_z: torch.Tensor  # (B, S)


class UniversalNet(nn.Module):
    """Keypoint vector (B, 3K) and person mask (B, 1, m, m) -> body and camera (``UniversalOutput``)."""

    def __init__(self, meta: UniversalMeta) -> None:
        super().__init__()
        self.meta = meta
        m = meta.mask_size
        self.mask_encoder = nn.Sequential(
            nn.Conv2d(1, 16, 3, stride=2, padding=1), nn.ReLU(inplace=True),
            nn.Conv2d(16, 32, 3, stride=2, padding=1), nn.ReLU(inplace=True),
            nn.Conv2d(32, 32, 3, stride=2, padding=1), nn.ReLU(inplace=True), nn.Flatten())
        width = 3 * len(body2d.KEYPOINT_NAMES) + 32 * (m // 8) ** 2
        layers: list[nn.Module] = []
        for i, hidden in enumerate(meta.hidden):
            layers += [nn.Linear(width, hidden), nn.ReLU(inplace=True)] + ([nn.LayerNorm(hidden)] if i == 0 else [])
            width = hidden
        self.trunk = nn.Sequential(*layers)
        fitted, shapes = len(meta.fitted_angles), len(meta.shape_names)
        self.angle_head, self.shape_head = nn.Linear(width, fitted), nn.Linear(width, shapes)
        self.camera_head = CameraHead(width, [128])
        self.register_buffer("angle_mean", torch.zeros(fitted))
        self.register_buffer("angle_std", torch.ones(fitted))
        self.register_buffer("shape_mean", torch.zeros(shapes))
        self.register_buffer("shape_std", torch.ones(shapes))
        self.register_buffer("fitted_index", torch.tensor([meta.angle_names.index(n) for n in meta.fitted_angles]))
        for name, size in (("pose", fitted), ("shape", shapes)):  # the training samples' Gaussians (``priors``)
            self.register_buffer(f"{name}_prior_mean", torch.zeros(size))
            self.register_buffer(f"{name}_prior_chol", torch.eye(size))

    def set_normalisation(self, angles: np.ndarray, shapes: np.ndarray) -> None:
        """The spread of the training targets: fitted angles (N, P_fitted) and shapes (N, S); also
        their Gaussians, the priors of the body fit that refines a prediction (``priors``)."""
        for name, values in (("angle", angles), ("shape", shapes)):
            getattr(self, f"{name}_mean").copy_(torch.as_tensor(values.mean(axis=0), dtype=torch.float32))
            getattr(self, f"{name}_std").copy_(torch.as_tensor(np.maximum(values.std(axis=0), 1e-6), dtype=torch.float32))
        for name, values in (("pose", angles), ("shape", shapes)):
            prior = GaussianPrior(values)
            getattr(self, f"{name}_prior_mean").copy_(prior.mean)
            getattr(self, f"{name}_prior_chol").copy_(prior.chol)

    def priors(self) -> tuple[GaussianPrior, GaussianPrior]:
        """The pose (fitted angles) and shape priors of the training samples, for ``BodyFitter``."""
        return (GaussianPrior.of(self.pose_prior_mean, self.pose_prior_chol),
                GaussianPrior.of(self.shape_prior_mean, self.shape_prior_chol))

    def normalised(self, fitted_angles: torch.Tensor, shape: torch.Tensor) -> tuple[torch.Tensor, torch.Tensor]:
        """Targets in the units the heads predict."""
        return (fitted_angles - self.angle_mean) / self.angle_std, (shape - self.shape_mean) / self.shape_std

    def forward(self, keypoints: torch.Tensor, mask: torch.Tensor) -> UniversalOutput:
        feature = self.trunk(torch.cat([keypoints, self.mask_encoder(mask)], dim=1))
        angles_z, shape_z = self.angle_head(feature), self.shape_head(feature)
        angles = torch.zeros(len(feature), len(self.meta.angle_names), dtype=feature.dtype)
        angles[:, self.fitted_index] = angles_z * self.angle_std + self.angle_mean
        camera, sincos = self.camera_head(feature)
        return UniversalOutput(angles, shape_z * self.shape_std + self.shape_mean, camera, sincos, angles_z, shape_z)


def save_universal(folder: Path, model: UniversalNet, optimizer: torch.optim.Optimizer | None = None) -> Path:
    """Write ``model`` (its ``meta`` as JSON; ``optimizer``'s state to resume) to ``folder`` atomically."""
    return write_model_folder(folder, model, META_FILE, model.meta, optimizer)


def read_universal_meta(folder: Path) -> UniversalMeta:
    """The ``universal.json`` of ``folder``, or an ``InputError`` saying what is wrong."""
    return read_json_meta(folder, META_FILE, UniversalMeta, FORMAT_VERSION, "universal-model checkpoint",
                          "; make one with `garmentkit train-universal`")


def load_universal(folder: Path | None = None) -> UniversalNet:
    """The universal network in ``folder`` (default: the shipped one), in eval mode."""
    folder = Path(folder) if folder else SHIPPED
    model = UniversalNet(read_universal_meta(folder))
    try:
        model.load_state_dict(load_tensors(folder / MODEL_FILE, folder))
    except RuntimeError as exc:
        raise InputError(f"universal checkpoint {folder} does not match its own meta ({' '.join(str(exc).split())[:100]})") from None
    return model.eval()
