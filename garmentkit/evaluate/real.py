"""A trained run on real photos it never saw: the self-supervised losses need no ground truth.

Per photo, ``L_c`` (contact regions against the keypoint anchors) and ``L_d`` (garment silhouette
against the estimated clothing boundary), each reported in % of the crop side like the 2D error.
"""

from pathlib import Path

import torch

from garmentkit.config_checks import typed_section
from garmentkit.garment.bundle import GarmentBundle
from garmentkit.model.config import LossConfig
from garmentkit.model.crnet import CRNet
from garmentkit.model.photo_losses import PhotoLosses, PhotoTargets
from garmentkit.train.real import RealImages

@torch.no_grad()
def real_photo_losses(model: CRNet, bundle: GarmentBundle, cfg, folder: Path, resolution: int, progress: bool = True) -> dict:
    """Mean and per-photo ``Lc_pct`` / ``Ld_pct`` of ``model`` on the photos in ``folder``."""
    photos = RealImages.from_folder(Path(folder), bundle, cfg, resolution, progress)
    losses = PhotoLosses(bundle, typed_section(cfg.loss, LossConfig))
    model.eval()
    per_photo = {}
    for i, name in enumerate(photos.names):
        batch = photos.batch([i])
        out = model(batch["inputs"])
        per_photo[name] = losses.percent(out.delta, out.camera, PhotoTargets.of(batch))
    mean = {key: sum(p[key] for p in per_photo.values()) / len(per_photo) for key in ("Lc_pct", "Ld_pct")}
    return {"folder": str(folder), "photos": len(per_photo), "skipped": photos.skipped, **mean, "per_photo": per_photo}
