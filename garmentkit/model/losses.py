"""CRNet's losses (paper Sec. 3.1-3.2): supervised L_s, contact L_c, clothing silhouette L_d.

Pure, batched, differentiable functions on torch tensors. Each returns a dict of named terms with
its value under ``"total"`` (L_s) or ``"loss"`` (L_c, L_d) and, for the self-supervised ones, how
many regions or pairs counted; with nothing to count the loss is 0 (never NaN). 2D distances are in
normalised crop coordinates (``garmentkit.camera``: the crop side spans 2 units), so a distance
``d`` is ``d * R / 2`` pixels in an R x R crop (``to_crop_pixels``).
"""

from dataclasses import dataclass

import cv2
import numpy as np
import torch

from garmentkit.camera import Camera, project
from garmentkit.garment.binding import GarmentBinding
from garmentkit.model.config import LossConfig
from garmentkit.model.crnet import CRNetOutput

#: Added under square roots so that distances of exactly 0 have finite gradients.
_EPS = 1e-12


def _distance(a: torch.Tensor, b: torch.Tensor) -> torch.Tensor:
    return ((a - b).square().sum(dim=-1) + _EPS).sqrt()


def to_crop_pixels(distance: torch.Tensor | float, resolution: int) -> torch.Tensor | float:
    """A distance in normalised crop units as pixels of a ``resolution`` x ``resolution`` crop."""
    return distance * (resolution / 2.0)


def camera_terms(camera: torch.Tensor, yaw_sincos: torch.Tensor, target_camera: torch.Tensor, cfg: LossConfig) -> dict[str, torch.Tensor]:
    """The camera's L_s terms of predicted cameras (B, 6) and unit yaws (B, 2) against targets (B, 6)
    (``supervised_loss`` says what each is); also the universal model's."""
    yaw = target_camera[:, 0]
    return {
        "yaw": (yaw_sincos - torch.stack([yaw.sin(), yaw.cos()], dim=1)).square().sum(dim=1).mean(),
        "angles": (camera[:, 1:3] - target_camera[:, 1:3]).square().mean() / cfg.angle_scale_rad**2,
        "translation": (camera[:, 3:5] - target_camera[:, 3:5]).square().mean() / cfg.translation_scale**2,
        "scale": (camera[:, 5].log() - target_camera[:, 5].log()).square().mean() / cfg.log_scale_scale**2,
    }


def camera_weights(cfg: LossConfig) -> dict[str, float]:
    """The weights of ``camera_terms``."""
    return {"yaw": cfg.yaw_weight, "angles": cfg.angle_weight, "translation": cfg.translation_weight, "scale": cfg.scale_weight}


def supervised_loss(pred: CRNetOutput, target_delta: torch.Tensor, target_camera: torch.Tensor, cfg: LossConfig,
                    target_coefficients: torch.Tensor | None = None,
                    projection: tuple[torch.Tensor, torch.Tensor, torch.Tensor] | None = None) -> dict[str, torch.Tensor]:
    """L_s on synthetic tuples: ΔM (B, M, 3) metres and cameras (B, 6) in ``camera`` layout.

    Terms (each O(1) before its weight, see ``LossConfig``): ``delta`` mean squared vertex error
    / delta_scale_m²; ``coefficients`` (only with ``target_coefficients`` (B, K), e.g.
    ``deformation_head.coefficients_of(target_delta)``, and a basis head) mean squared coefficient
    error; ``yaw`` squared distance of the (sin, cos) pairs, 2 - 2 cos(error), so -179° and 179°
    are close; ``angles`` pitch and roll, ``translation`` tx and ty, ``scale`` log scale, each a
    mean squared error over its scale²; ``projection`` (only with ``projection`` = (template (M, 3),
    true garment uv (B, M, 2), visible (B, M) bool)) the mean squared 2D distance of the visible
    vertices of template + predicted ΔM seen by the predicted camera from their true image points,
    over projection_scale² (the paper's 2D error as a loss: it lets camera and ΔM errors cancel in
    the image). ``total`` is the weighted sum.
    """
    terms = {"delta": (pred.delta - target_delta).square().sum(dim=-1).mean() / cfg.delta_scale_m**2,
             **camera_terms(pred.camera, pred.yaw_sincos, target_camera, cfg)}
    weights = {"delta": cfg.delta_weight, **camera_weights(cfg)}
    if target_coefficients is not None and pred.coefficients is not None:
        terms["coefficients"] = (pred.coefficients - target_coefficients).square().mean()
        weights["coefficients"] = cfg.coefficient_weight
    if projection is not None:
        template, target_uv, visible = projection
        uv = project(template + pred.delta, Camera.from_vector(pred.camera))
        squared = (uv - target_uv).square().sum(dim=-1)
        visible = visible.to(squared)
        terms["projection"] = (squared * visible).sum() / visible.sum().clamp(min=1) / cfg.projection_scale**2
        weights["projection"] = cfg.projection_weight
    terms["total"] = sum(weights[name] * terms[name] for name in weights)
    return terms


@dataclass
class ContactRegions:
    """The contact regions of one garment as index tensors (from its ``GarmentBinding``).

    vertex_index (C,) garment vertex of each contact; region_index (C,) its region; keypoint_weights
    (R, K) each region's affine anchor weights over ``body2d.KEYPOINT_NAMES`` (rows sum to 1).
    """

    names: tuple[str, ...]
    vertex_index: torch.Tensor
    region_index: torch.Tensor
    keypoint_weights: torch.Tensor

    @classmethod
    def from_binding(cls, binding: GarmentBinding) -> "ContactRegions":
        """The regions of a garment's binding (``GarmentBundle.binding``)."""
        return cls(names=tuple(str(n) for n in binding.region_names),
                   vertex_index=torch.as_tensor(binding.contact_vertices, dtype=torch.long),
                   region_index=torch.as_tensor(binding.contact_region, dtype=torch.long),
                   keypoint_weights=torch.as_tensor(binding.region_keypoint_weights, dtype=torch.float32))

    def centroids(self, vertices: torch.Tensor) -> torch.Tensor:
        """(B, R, 3) centroid of each region's contact vertices of garments (B, M, 3)."""
        sums = vertices.new_zeros(len(vertices), len(self.names), 3)
        sums = sums.index_add(1, self.region_index, vertices[:, self.vertex_index])
        counts = torch.bincount(self.region_index, minlength=len(self.names)).clamp(min=1)
        return sums / counts.to(vertices)[:, None]


def contact_loss(vertices: torch.Tensor, camera: torch.Tensor, keypoints_uv: torch.Tensor, keypoint_visibility: torch.Tensor,
                 regions: ContactRegions, *, min_weight: float, visibility_threshold: float) -> dict[str, torch.Tensor]:
    """L_c: mean Euclidean distance (normalised crop units) between each contact region's projected
    centroid and its anchor, ``keypoint_weights @ keypoints_uv`` (DESIGN.md section 2: affine, so it
    commutes with the weak-perspective camera).

    vertices (B, M, 3) posed garments (template + ΔM), camera (B, 6), keypoints_uv (B, K, 2) in
    normalised crop coordinates, keypoint_visibility (B, K) in [0, 1]. A region counts only where
    every keypoint with ``|weight| > min_weight`` has visibility ``>= visibility_threshold`` and
    finite coordinates. Returns ``loss``, ``count`` (regions counted), ``distance`` (B, R),
    ``valid`` (B, R), and the ``anchors`` and ``projected`` centroids (B, R, 2) it compares.
    """
    finite = torch.isfinite(keypoints_uv).all(dim=-1)
    keypoints_uv = torch.where(finite[..., None], keypoints_uv, torch.zeros_like(keypoints_uv))
    weights = regions.keypoint_weights.to(keypoints_uv)
    visible = (keypoint_visibility >= visibility_threshold) & finite
    needed = weights.abs() > min_weight
    valid = ~(needed[None] & ~visible[:, None]).any(dim=-1)
    anchors = torch.einsum("rk,bkd->brd", weights, keypoints_uv)
    projected = project(regions.centroids(vertices), Camera.from_vector(camera))
    distance = _distance(projected, anchors)
    count = valid.sum()
    loss = torch.where(valid, distance, torch.zeros_like(distance)).sum() / count.clamp(min=1)
    return {"loss": loss, "count": count, "distance": distance, "valid": valid, "anchors": anchors, "projected": projected}


#: Where ``silhouette_pairs`` moves invalid points (normalised crop units): never anyone's nearest.
_FAR = 1e6


@dataclass(frozen=True)
class SilhouettePairs:
    """Whom ``L_d`` pairs with whom (``silhouette_pairs``, found without gradients): each row's
    silhouette vertices (B, S) as indices into the garment's M vertices (``vertex_valid``: the real
    ones, moved to the front), each one's nearest valid target point (B, S), each target point's
    nearest silhouette vertex (B, P) as an index into S, and whether a row has any valid target point
    and any silhouette vertex (B,)."""

    vertex: torch.Tensor
    vertex_valid: torch.Tensor
    nearest_target: torch.Tensor
    nearest_vertex: torch.Tensor
    any_target: torch.Tensor
    any_vertex: torch.Tensor


def _gather_points(points: torch.Tensor, index: torch.Tensor) -> torch.Tensor:
    """Rows of points (B, N, 2) at index (B, K): (B, K, 2)."""
    return torch.gather(points, 1, index[..., None].expand(-1, -1, 2))


@torch.no_grad()
def silhouette_pairs(garment_uv: torch.Tensor, vertex_mask: torch.Tensor, target_points: torch.Tensor,
                     target_valid: torch.Tensor) -> SilhouettePairs:
    """The nearest pairs between the silhouette vertices ``vertex_mask`` (B, M) bool of the projected
    garments (B, M, 2) and the valid target points (B, P, 2), both directions from one distance matrix."""
    keep = int(vertex_mask.sum(dim=1).max()) if vertex_mask.numel() else 0
    vertex = torch.argsort(vertex_mask.to(torch.int8), dim=1, descending=True, stable=True)[:, :keep]
    vertex_valid = torch.gather(vertex_mask, 1, vertex)
    points = _gather_points(garment_uv, vertex)
    # invalid points moved far away (opposite sides), not masked in the matrix: 3x faster; squared distances
    # |a|^2 + |b|^2 - 2 a.b in one batched product (the order cdist's square roots keep, 3x faster)
    near, far = torch.where(vertex_valid[..., None], points, _FAR), torch.where(target_valid[..., None], target_points, -_FAR)
    squared = torch.baddbmm(near.square().sum(dim=-1, keepdim=True) + far.square().sum(dim=-1)[:, None], near,
                            far.transpose(1, 2), alpha=-2.0)
    batch, count, targets = squared.shape
    # min's indices: faster than argmin on CPU
    nearest_target = squared.min(dim=2).indices if targets else vertex.new_zeros(batch, count)
    nearest_vertex = squared.min(dim=1).indices if count else vertex.new_zeros(batch, targets)
    return SilhouettePairs(vertex, vertex_valid, nearest_target, nearest_vertex, target_valid.any(dim=1), vertex_valid.any(dim=1))


def _paired_distances(garment_uv: torch.Tensor, pairs: SilhouettePairs, target_points: torch.Tensor
                      ) -> tuple[torch.Tensor, torch.Tensor]:
    """(B, S) each silhouette vertex's distance to its paired target point and (B, P) each target
    point's to its paired silhouette vertex (+inf in a row with nobody to pair with); the gradient
    flows through the pairs' current positions."""
    points = _gather_points(garment_uv, pairs.vertex)
    distances = []
    for ours, others, index, any_other in ((points, target_points, pairs.nearest_target, pairs.any_target),
                                            (target_points, points, pairs.nearest_vertex, pairs.any_vertex)):
        if others.shape[1] == 0:
            distances.append(ours.new_full(ours.shape[:2], float("inf")))
            continue
        distance = _distance(ours, _gather_points(others, index))
        distances.append(torch.where(any_other[:, None], distance, torch.full_like(distance, float("inf"))))
    return distances[0], distances[1]


def silhouette_loss(garment_uv: torch.Tensor, vertex_mask: torch.Tensor | None, target_points: torch.Tensor,
                    target_valid: torch.Tensor, *, threshold: float, pairs: SilhouettePairs | None = None
                    ) -> dict[str, torch.Tensor | SilhouettePairs]:
    """L_d: symmetric Chamfer distance between the garment's silhouette points and the clothing
    boundary in the image, with outlier rejection (paper Sec. 3.2).

    garment_uv (B, M, 2) projected garment vertices; vertex_mask (B, M) bool, the vertices that are
    silhouette points (e.g. visible boundary vertices); target_points (B, P, 2) clothing-boundary
    points (``boundary_points``) with target_valid (B, P) bool; all in normalised crop units. Each
    point of either set is paired with its nearest point of the other (``pairs``: pairs found
    before, to measure at the garment's new position instead; ``vertex_mask`` is then unused); pairs
    farther apart than ``threshold`` are dropped. Returns ``loss`` (mean Euclidean distance over the
    kept pairs of both directions), ``count`` (kept pairs), ``target_distances`` (B, P): each target
    point's distance to its nearest silhouette point, none dropped (+inf in a row without silhouette
    points), which the refinement's clothing coverage pulls the garment out with, and the ``pairs``.
    """
    target_valid = target_valid.bool()
    if pairs is None:
        pairs = silhouette_pairs(garment_uv, vertex_mask.bool(), target_points, target_valid)
    paired = _paired_distances(garment_uv, pairs, target_points)
    distances, kept = [], []
    for distance, valid in zip(paired, (pairs.vertex_valid, target_valid)):
        keep = valid & (distance <= threshold)
        distances.append(torch.where(keep, distance, torch.zeros_like(distance)))
        kept.append(keep)
    count = sum(k.sum() for k in kept)
    loss = sum(d.sum() for d in distances) / count.clamp(min=1)
    return {"loss": loss, "count": count, "target_distances": paired[1], "pairs": pairs}


def boundary_points(mask: np.ndarray, count: int) -> tuple[np.ndarray, np.ndarray]:
    """``count`` points on the contours of a clothing mask (H, W) bool, in normalised crop
    coordinates (pixel centres: x = (column + 0.5) * 2 / W - 1, likewise y), and a validity mask.

    All contours (outer ones and those of holes, e.g. an arm in front of the torso) are traced
    pixel by pixel (OpenCV) and ``count`` of their points taken evenly spaced along them, in a
    fixed order (deterministic). With fewer contour pixels than ``count`` all are returned and the
    rest is padding (zeros, ``valid`` False).
    """
    height, width = mask.shape
    contours, _ = cv2.findContours(np.ascontiguousarray(mask, dtype=np.uint8), cv2.RETR_LIST, cv2.CHAIN_APPROX_NONE)
    pixels = np.concatenate([c.reshape(-1, 2) for c in contours]) if contours else np.zeros((0, 2), np.int32)
    if len(pixels) > count:
        pixels = pixels[np.linspace(0, len(pixels), count, endpoint=False).astype(np.int64)]
    points = np.zeros((count, 2), np.float32)
    points[:len(pixels)] = (pixels + 0.5) * (2.0 / np.array([width, height])) - 1.0
    valid = np.arange(count) < len(pixels)
    return points, valid
