"""A trained run on real photos it never saw: the self-supervised losses need no ground truth.

Per photo, ``L_c`` (contact regions against the keypoint anchors) and ``L_d`` (garment silhouette
against the estimated clothing boundary), each reported in % of the crop side like the 2D error.
"""

from collections.abc import Callable
from pathlib import Path

import torch

from garmentkit.frontend.detect import Frontend
from garmentkit.garment.bundle import GarmentBundle
from garmentkit.model.crnet import CRNet
from garmentkit.model.photo_losses import PhotoLosses, PhotoTargets
from garmentkit.train.real import RealImages

@torch.no_grad()
def real_photo_losses(model: CRNet, bundle: GarmentBundle, cfg, frontend: Callable[[], Frontend], folder: Path,
                      resolution: int, progress: bool = True) -> dict:
    """Mean and per-photo ``Lc_pct`` / ``Ld_pct`` of ``model`` on the photos in ``folder`` (``cfg``:
    the typed config, its ``detect`` and ``loss`` sections; ``frontend()`` the front end of ``detect``)."""
    photos = RealImages.from_folder(Path(folder), bundle, frontend, cfg.detect, resolution, progress)
    losses = PhotoLosses(bundle, cfg.loss)
    model.eval()
    per_photo = {}
    for i, name in enumerate(photos.names):
        batch = photos.batch([i])
        out = model(batch["inputs"])
        per_photo[name] = losses.percent(out.delta, out.camera, PhotoTargets.of(batch))
    mean = {key: sum(p[key] for p in per_photo.values()) / len(per_photo) for key in ("Lc_pct", "Ld_pct")}
    return {"folder": str(folder), "photos": len(per_photo), "skipped": photos.skipped, **mean, "per_photo": per_photo}
