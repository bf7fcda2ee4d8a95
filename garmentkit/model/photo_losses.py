"""L_c and L_d of a garment prediction against what the front end found in a photo.

One object per garment holds what both losses need (template, faces, open hems, contact regions)
and the loss settings; training (real batches), the real-photo evaluation and the per-image
refinement all call it, so they measure the same thing.
"""

from dataclasses import dataclass, replace

import numpy as np
import torch

from garmentkit.camera import Camera, project
from garmentkit.garment.bundle import GarmentBundle
from garmentkit.model.config import LossConfig
from garmentkit.model.losses import ContactRegions, SilhouettePairs, contact_loss, silhouette_loss
from garmentkit.model.silhouette import contour_vertices, hem_vertices, vertex_face_incidence


#: Normalised crop units to % of the crop side (the side spans 2 units).
PERCENT_OF_CROP = 50.0


@dataclass
class PhotoTargets:
    """A batch of photo targets in normalised crop coordinates: keypoints (B, K, 2) with their
    scores (B, K), clothing-boundary points (B, P, 2) and which of them are real (B, P) bool.
    ``has_clothing`` (B,) bool: whether the front end found clothing on each photo's person
    (``photo.has_clothing``); a photo without gets no ``L_d`` (weight 0: nothing to match the garment's
    outline to), so its fit rests on ``L_c`` alone. ``None``: every photo has clothing (training on
    real photos skips those without)."""

    keypoints_uv: torch.Tensor
    visibility: torch.Tensor
    boundary: torch.Tensor
    boundary_valid: torch.Tensor
    has_clothing: torch.Tensor | None = None

    @classmethod
    def of(cls, batch: dict[str, torch.Tensor]) -> "PhotoTargets":
        """The targets in a batch dict (``RealImages.batch``, ``photo.as_batch(photo_arrays(...))``)."""
        return cls(batch["keypoints_uv"], batch["visibility"], batch["boundary"], batch["boundary_valid"],
                   batch.get("has_clothing"))

    @property
    def any_clothing(self) -> bool:
        """Whether ``L_d`` has a target in at least one photo of the batch."""
        return self.has_clothing is None or bool(self.has_clothing.any())

    def silhouette_valid(self) -> torch.Tensor:
        """(B, P) bool: the boundary points ``L_d`` counts (none in a photo without clothing)."""
        valid = self.boundary_valid.bool()
        return valid if self.has_clothing is None else valid & self.has_clothing.bool()[:, None]


class PhotoLosses:
    """``L_c`` and ``L_d`` of garments ``template + delta`` seen by ``camera`` for one bundle."""

    def __init__(self, bundle: GarmentBundle, cfg: LossConfig, device: torch.device | str = "cpu") -> None:
        self.cfg = cfg
        self.template = torch.from_numpy(bundle.vertices.astype(np.float32)).to(device)
        self.faces = torch.from_numpy(bundle.faces.astype(np.int64)).to(device)
        self.incidence = vertex_face_incidence(bundle.faces, len(bundle.vertices)).to(device)
        self.hem = hem_vertices(bundle.faces, len(bundle.vertices)).to(device)
        regions = ContactRegions.from_binding(bundle.binding)
        self.regions = replace(regions, vertex_index=regions.vertex_index.to(device), region_index=regions.region_index.to(device),
                               keypoint_weights=regions.keypoint_weights.to(device))

    def contact(self, delta: torch.Tensor, camera: torch.Tensor, targets: PhotoTargets) -> dict[str, torch.Tensor]:
        """``contact_loss`` of the predicted garments (see ``garmentkit.model.losses``)."""
        return contact_loss(self.template + delta, camera, targets.keypoints_uv, targets.visibility, self.regions,
                            min_weight=self.cfg.contact_min_weight, visibility_threshold=self.cfg.visibility_threshold)

    def silhouette(self, delta: torch.Tensor, camera: torch.Tensor, targets: PhotoTargets,
                   uv: torch.Tensor | None = None, pairs: SilhouettePairs | None = None) -> dict:
        """``silhouette_loss`` between the predicted garments' contour and hems and the clothing
        boundary; a photo without clothing (``PhotoTargets.has_clothing``) adds no pairs (0 if no
        photo of the batch has clothing). ``uv``: the garments' projection, if the caller has it;
        ``pairs``: the pairs of an earlier call (its ``"pairs"``) to measure again, not found afresh."""
        vertices = self.template + delta
        uv = project(vertices, Camera.from_vector(camera)) if uv is None else uv
        contour = None
        if pairs is None:
            contour = contour_vertices(vertices, self.faces, self.incidence, camera, self.hem)
            if targets.has_clothing is not None:
                contour = contour & targets.has_clothing.bool()[:, None]
        return silhouette_loss(uv, contour, targets.boundary, targets.silhouette_valid(), threshold=self.cfg.silhouette_threshold,
                               pairs=pairs)

    @torch.no_grad()
    def percent(self, delta: torch.Tensor, camera: torch.Tensor, targets: PhotoTargets) -> dict[str, float]:
        """``Lc_pct`` and ``Ld_pct``: both losses in % of the crop side, as reports give them
        (``Ld_pct`` is 0 for a photo without clothing: not measured, see ``PhotoTargets.has_clothing``)."""
        return {"Lc_pct": PERCENT_OF_CROP * float(self.contact(delta, camera, targets)["loss"]),
                "Ld_pct": PERCENT_OF_CROP * float(self.silhouette(delta, camera, targets)["loss"])}
