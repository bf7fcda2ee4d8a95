"""Batched augmentations of synthetic training data, exact for every target (paper Sec. 4).

In normalised crop coordinates a similarity ``uv' = a·Rot(θ)·uv + d`` of the image is, for a
weak-perspective camera (``garmentkit.camera``), the camera with roll ``+θ``, translation
``a·Rot(θ)·t + d`` and scale ``a·k``: the 3D garment (ΔM) is unchanged. A mirror flip ``u' = -u``
is the mirrored person: yaw and roll negated, ``tx`` negated, left and right keypoints and limb
channels swapped, and ΔM mirrored through the template's own left/right vertex map.
"""

from dataclasses import dataclass

import numpy as np
import torch
import torch.nn.functional as F
from scipy.spatial import cKDTree

from garmentkit import body2d

#: A template is left/right symmetric enough to flip when 99 % of its vertices have a mirror
#: partner within the first distance and all within the second (metres; generated and MakeHuman
#: garments: 99 % within 6 mm, all within 12 mm).
MIRROR_TOLERANCE_M = (0.01, 0.025)


def _swap_side(name: str) -> str:
    return name.replace("left_", "@").replace("right_", "left_").replace("@", "right_")


#: Keypoint order and limb-channel order after a mirror flip.
KEYPOINT_MIRROR = np.array([body2d.KP[_swap_side(n)] for n in body2d.KEYPOINT_NAMES])
_LIMB_INDEX = {frozenset(limb): c for c, limb in enumerate(body2d.LIMBS)}
CHANNEL_MIRROR = np.array([_LIMB_INDEX[frozenset(map(_swap_side, limb))] for limb in body2d.LIMBS] + [len(body2d.LIMBS)])


def mirror_map(template: np.ndarray) -> np.ndarray | None:
    """(M,) index of each vertex's mirror image (x -> -x) in ``template``, or None when the
    template is not left/right symmetric within ``MIRROR_TOLERANCE_M``."""
    mirrored = template * np.array([-1.0, 1.0, 1.0], dtype=template.dtype)
    distance, index = cKDTree(template).query(mirrored)
    most, every = MIRROR_TOLERANCE_M
    symmetric = float(np.percentile(distance, 99)) <= most and float(distance.max()) <= every
    return index.astype(np.int64) if symmetric else None


@dataclass
class Augmenter:
    """Draws and applies augmentations to a batch dict of ``data.SyntheticDataset`` items."""

    cfg: object  # the ``train.augment`` section
    template: torch.Tensor  # (M, 3)
    mirror: torch.Tensor | None  # (M,) from ``mirror_map``

    def __call__(self, batch: dict[str, torch.Tensor], generator: torch.Generator) -> dict[str, torch.Tensor]:
        """The augmented batch (without ``anchor_uv``/``region_uv``: the losses derive them)."""
        batch = {k: v for k, v in batch.items() if k not in ("anchor_uv", "region_uv")}
        size = len(batch["input"])
        if self.mirror is not None and self.cfg.flip > 0:
            flip = torch.rand(size, generator=generator) < self.cfg.flip
            if flip.any():
                batch = self._flip(batch, flip)
        angle = (torch.rand(size, generator=generator) * 2 - 1) * np.radians(self.cfg.rotation_deg)
        low, high = self.cfg.zoom
        zoom = low + torch.rand(size, generator=generator) * (high - low)
        shift = (torch.rand(size, 2, generator=generator) * 2 - 1) * self.cfg.shift
        return self._similarity(batch, angle.float(), zoom.float(), shift.float())

    def _similarity(self, batch: dict, angle: torch.Tensor, zoom: torch.Tensor, shift: torch.Tensor) -> dict:
        cos, sin = angle.cos(), angle.sin()
        rotation = torch.stack([torch.stack([cos, -sin], 1), torch.stack([sin, cos], 1)], 1)  # (B, 2, 2)
        forward = zoom[:, None, None] * rotation

        def move(points: torch.Tensor) -> torch.Tensor:
            return points @ forward.transpose(1, 2) + shift[:, None]

        # the image: each output pixel samples the input at the inverse map
        inverse = rotation.transpose(1, 2) / zoom[:, None, None]
        theta = torch.cat([inverse, -(inverse @ shift[..., None])], dim=2)
        grid = F.affine_grid(theta, list(batch["input"].shape), align_corners=False)
        batch["input"] = F.grid_sample(batch["input"], grid, mode="bilinear", padding_mode="zeros", align_corners=False)
        for key in ("keypoints_uv", "garment_uv", "boundary"):
            batch[key] = move(batch[key])
        camera = batch["camera"].clone()
        camera[:, 2] = camera[:, 2] + angle
        camera[:, 3:5] = move(camera[:, None, 3:5])[:, 0]
        camera[:, 5] = camera[:, 5] * zoom
        batch["camera"] = camera
        inside = ((batch["keypoints_uv"] > -1) & (batch["keypoints_uv"] < 1)).all(dim=-1)
        batch["visibility"] = batch["visibility"] * inside  # keypoints moved out of the crop are not seen
        return batch

    def _flip(self, batch: dict, flip: torch.Tensor) -> dict:
        out = {k: v.clone() for k, v in batch.items()}
        sign = torch.tensor([-1.0, 1.0])
        out["input"][flip] = batch["input"][flip][:, CHANNEL_MIRROR].flip(-1)
        for key in ("keypoints_uv", "visibility"):
            out[key][flip] = batch[key][flip][:, KEYPOINT_MIRROR]
        out["keypoints_uv"][flip] = out["keypoints_uv"][flip] * sign
        m = self.mirror
        out["garment_uv"][flip] = batch["garment_uv"][flip][:, m] * sign
        out["garment_visible"][flip] = batch["garment_visible"][flip][:, m]
        posed = (self.template + batch["delta"][flip])[:, m] * torch.tensor([-1.0, 1.0, 1.0])
        out["delta"][flip] = posed - self.template
        out["boundary"][flip] = batch["boundary"][flip] * sign
        camera = batch["camera"][flip].clone()
        camera[:, [0, 2, 3]] = -camera[:, [0, 2, 3]]  # yaw, roll, tx
        out["camera"][flip] = camera
        return out
