"""Online refinement of CRNet's heads on one photo (paper Sec. 3.4, supplementary Algorithm 1).

The shared feature of the photo's input ``s`` is computed once; copies of the camera and
deformation heads are then fine-tuned on the photo's self-supervised losses in three phases
(``RefineConfig``). The deformation head ends in the garment's linear ΔM basis, which holds the
deformations seen in training; so phase 3 also fits the garment's length below the waist
(``hem.HemLength``) and smooth free offsets (``offsets.FreeOffsets``) to the photo's clothing mask. A
rigidity term keeps the cloth's edge lengths near the feed-forward prediction's. The refined heads
(with the hem and offsets) are returned, so a video can warm-start the next frame.
"""

import copy
import time
from collections.abc import Callable, Iterator
from contextlib import contextmanager
from dataclasses import dataclass, field, replace

import numpy as np
import torch
import torch.nn.functional as F
from torch import nn

from garmentkit import metrics
from garmentkit.adam import Adam
from garmentkit.camera import Camera, project
from garmentkit.garment.bundle import GarmentBundle
from garmentkit.garment.cutting import undirected_edges
from garmentkit.model.config import LossConfig
from garmentkit.model.crnet import CRNet
from garmentkit.model.losses import SilhouettePairs
from garmentkit.model.photo_losses import PERCENT_OF_CROP, PhotoLosses, PhotoTargets
from garmentkit.retargeting.config import RefineConfig
from garmentkit.retargeting.edges import EdgeEnds
from garmentkit.retargeting.gauge import hand_turn_to_camera
from garmentkit.retargeting.hem import HemLength
from garmentkit.retargeting.offsets import FreeOffsets

@dataclass
class Heads:
    """The two heads of a CRNet and the garment's ``HemLength`` (None: the template's length);
    refinement fine-tunes a ``copy``, so the model is left as it is."""

    deformation: nn.Module
    camera: nn.Module
    hem: HemLength | None = None
    offsets: FreeOffsets | None = None

    @classmethod
    def of(cls, model: CRNet, hem: HemLength | None = None, offsets: FreeOffsets | None = None) -> "Heads":
        """The model's own heads (not a copy), with a hem length and free offsets to fit, if given."""
        return cls(model.deformation_head, model.camera_head, hem, offsets)

    def copy(self) -> "Heads":
        return Heads(*(copy.deepcopy(m) for m in (self.deformation, self.camera, self.hem, self.offsets)))

    def garment(self, features: torch.Tensor) -> tuple[torch.Tensor, torch.Tensor]:
        """(1, M, 3) the cloth's ΔM (the head's, plus the free offsets) and the same after the hem
        length (the garment) of the feature (1, F)."""
        cloth = self.deformation(features)[0]
        if self.offsets is not None:
            cloth = self.offsets(cloth)
        return cloth, cloth if self.hem is None else self.hem(cloth)

    def __call__(self, features: torch.Tensor) -> tuple[torch.Tensor, torch.Tensor]:
        """(1, M, 3) ΔM (after the hem length) and (1, 6) camera of the feature (1, F)."""
        return self.garment(features)[1], self.camera(features)[0]


@dataclass
class Refinement:
    """One photo's result: ΔM (M, 3) and camera (6,), the measures before and after refinement
    (``Lc_pct``, ``Ld_pct``: % of the crop side; ``edge_change_pct``: mean relative change of the
    edge lengths from the template), the iterations of each phase, seconds, the refined heads, the
    final objective and the refit's outcome (``RefineConfig``)."""

    delta: torch.Tensor
    camera: torch.Tensor
    before: dict[str, float]
    after: dict[str, float]
    iterations: list[int]
    seconds: float
    heads: Heads
    objective: float  # the final value of phase 3's objective
    refit: str | None = None  # None: no refit wanted; "kept" / "bolder": refit, and which camera phase went on


@dataclass
class PhotoFit:
    """What one photo's objective refers to: the shared feature (1, F), the photo's targets, and
    CRNet's own prediction on it (edge lengths (1, E), camera scale (1,)), which the plausibility
    terms keep near; ``outside`` / ``outside_clothing`` (1, R, R) the distance to the person mask /
    to the clothing mask, if known. ``pending``: the clothing targets (``boundary``,
    ``boundary_valid``, ``has_clothing``, ``outside_clothing`` as a batch) still being made, fetched
    by ``complete`` when an objective first needs them; until then ``targets`` holds the contacts'."""

    features: torch.Tensor
    targets: PhotoTargets
    reference_lengths: torch.Tensor
    reference_scale: torch.Tensor
    outside: torch.Tensor | None
    outside_clothing: torch.Tensor | None = None
    pending: Callable[[], dict[str, torch.Tensor]] | None = None
    distance_maps: torch.Tensor | None = field(init=False)  # (1, C, R, R) both as channels (person first): one lookup

    def __post_init__(self) -> None:
        maps = [m for m in (self.outside, self.outside_clothing) if m is not None]
        self.distance_maps = torch.stack(maps, dim=1) if maps else None

    def complete(self) -> None:
        """Take in the clothing targets (waiting for them) if they are still pending."""
        if self.pending is None:
            return
        clothing, self.pending = self.pending(), None
        self.targets = replace(self.targets, boundary=clothing["boundary"], boundary_valid=clothing["boundary_valid"],
                               has_clothing=clothing.get("has_clothing"))
        self.outside_clothing = clothing.get("outside_clothing")
        self.__post_init__()

    def mask_distances(self, uv: torch.Tensor) -> tuple[torch.Tensor | None, torch.Tensor | None]:
        """(1, M) distance (normalised crop units) outside the person mask and outside the clothing
        mask of the projected garment vertices ``uv`` (1, M, 2), each None where its mask is unknown."""
        if self.distance_maps is None:
            return None, None
        sampled = iter(F.grid_sample(self.distance_maps, uv[:, :, None], mode="bilinear", padding_mode="border",
                                     align_corners=False)[..., 0].unbind(1))
        return (next(sampled) if self.outside is not None else None, next(sampled) if self.outside_clothing is not None else None)


@dataclass(frozen=True)
class PhaseWeights:
    """The weights of one phase's objective: L_c, L_d, the containment in the person mask and in the
    clothing mask, the clothing coverage. A photo without clothing (``PhotoTargets.has_clothing``
    false) fits with ``silhouette``, ``clothing`` and ``coverage`` 0 in every phase: L_c, the
    person-mask containment and the plausibility terms alone (``Refiner._weights``)."""

    contact: float
    silhouette: float
    containment: float
    clothing: float = 0.0
    coverage: float = 0.0


@dataclass
class PhaseCache:
    """What one phase keeps between its steps. ``pairs``: L_d's pairs (``SilhouettePairs``; None:
    find them afresh), kept for ``RefineConfig.silhouette_pairs_every`` steps, since finding them (the
    contour, the nearest points) is a third of a phase-3 step while the silhouette moves by less than
    a pixel a step. ``garment``: the cloth, the garment and their plausibility terms, and
    ``camera``, computed once where the phase does not train them (phases 1 and 2)."""

    pairs: SilhouettePairs | None = None
    garment: tuple[torch.Tensor, torch.Tensor, torch.Tensor] | None = None
    camera: torch.Tensor | None = None


@contextmanager
def one_thread() -> Iterator[None]:
    """Run torch on one thread: refinement is many small operations, for which one thread is
    faster than two and does not stall when the other core is busy (12 ms against 60+ ms an
    iteration measured on the 2-core machine under load)."""
    threads = torch.get_num_threads()
    torch.set_num_threads(1)
    try:
        yield
    finally:
        torch.set_num_threads(threads)


class Refiner:
    """Refines a trained CRNet's prediction for single photos of ``bundle``'s garment."""

    def __init__(self, model: CRNet, bundle: GarmentBundle, loss_cfg: LossConfig, cfg: RefineConfig) -> None:
        self.model, self.cfg = model.eval(), cfg
        self.losses = PhotoLosses(bundle, loss_cfg)
        edges, _ = undirected_edges(bundle.faces)
        self.edges = torch.from_numpy(edges.astype(np.int64))
        self.edge_ends = EdgeEnds(edges)
        self.hem = HemLength(bundle, *cfg.hem_range) if cfg.fit_hem else None
        edge_length = float(self._lengths(self.losses.template[None]).mean())
        self.offsets = FreeOffsets(len(bundle.vertices), edges, edge_length) if cfg.fit_offsets else None
        person, clothing = cfg.containment_weights, cfg.clothing_containment_weights
        self.phase_weights = [PhaseWeights(1.0, 0.0, person[0], clothing[0]), PhaseWeights(1.0, 0.0, person[1], clothing[1]),
                              PhaseWeights(cfg.phase3_contact_weight, cfg.silhouette_weight, person[2], clothing[2],
                                           cfg.clothing_coverage_weight)]

    def fresh_heads(self) -> Heads:
        """The model's own heads with the hem length and free offsets at their start (refinement fits a copy)."""
        return Heads.of(self.model, self.hem, self.offsets)

    def _lengths(self, vertices: torch.Tensor) -> torch.Tensor:
        return self.edge_ends.differences(vertices).norm(dim=-1).clamp(min=1e-9)

    def measure(self, delta: torch.Tensor, camera: torch.Tensor, targets: PhotoTargets) -> dict[str, float]:
        """L_c and L_d (% of the crop side) and the edge-length change from the template (%)."""
        with torch.no_grad():
            change = metrics.edge_change_pct(self.losses.template + delta, self.losses.template, self.edges)
            return {**self.losses.percent(delta, camera, targets), "edge_change_pct": float(change[0])}

    def run(self, batch: dict[str, torch.Tensor], start: Heads | None = None, frame: bool = False,
            clothing: Callable[[], dict[str, torch.Tensor]] | None = None) -> Refinement:
        """Refine for one photo (``photo.as_batch(photo_arrays(...))``); ``start``: heads to begin
        from (a previous frame's), else the model's; ``frame``: a video frame (``frame_iterations``
        within ``frame_time_budget_s``, no refit). ``clothing``: where the batch lacks the clothing
        targets (``photo.clothing_arrays`` and ``outside_clothing``), the call that gives them; it is
        made when an objective first needs them (phase 3 by default), so the segmenter can still be
        at work during the first phases."""
        with one_thread():
            return self._run(batch, start, frame, clothing)

    def _run(self, batch: dict[str, torch.Tensor], start: Heads | None, frame: bool,
             clothing: Callable[[], dict[str, torch.Tensor]] | None) -> Refinement:
        began = time.perf_counter()
        cfg = self.cfg
        fit = self.photo_fit(batch, clothing)
        start = start or self.fresh_heads()  # ``_fit`` refines a copy
        deadline = began + (cfg.frame_time_budget_s if frame else cfg.time_budget_s)
        caps = cfg.frame_iterations if frame else cfg.iterations
        heads, iterations, refit = self._fit(start, fit, caps, deadline, refit=not frame)
        objective = self._final_objective(heads, fit)
        fit.complete()
        with torch.no_grad():
            before = self.measure(*start(fit.features), fit.targets)
            delta, camera = heads(fit.features)
            if cfg.enabled and cfg.hand_turn_to_camera:
                delta, camera = self._turn_to_camera(delta, camera, fit)
        return Refinement(delta[0], camera[0], before, self.measure(delta, camera, fit.targets), iterations,
                          time.perf_counter() - began, heads, objective, refit)

    def _turn_to_camera(self, delta: torch.Tensor, camera: torch.Tensor, fit: PhotoFit) -> tuple[torch.Tensor, torch.Tensor]:
        """The refined ΔM (1, M, 3) and camera (1, 6) with the garment's turn away from the model's
        own prediction handed to the camera (``gauge``: the photo sees the same)."""
        template = self.losses.template
        own_delta, _ = Heads.of(self.model)(fit.features)
        garment, camera = hand_turn_to_camera(template + delta[0], template + own_delta[0], camera[0])
        return (garment - template)[None], camera[None]

    @torch.no_grad()
    def photo_fit(self, batch: dict[str, torch.Tensor], clothing: Callable[[], dict[str, torch.Tensor]] | None = None) -> PhotoFit:
        """The objective's references for one photo's batch (``run``): the shared feature, the
        targets (the contacts' alone while ``clothing`` is pending) and CRNet's own prediction."""
        features = self.model.features(batch["inputs"])
        if clothing is None:
            targets = PhotoTargets.of(batch)
        else:
            none = torch.zeros(len(features), 0)
            targets = PhotoTargets(batch["keypoints_uv"], batch["visibility"], none[..., None].expand(-1, -1, 2), none.bool(),
                                   torch.zeros(len(features), dtype=torch.bool))
        own_delta, own_camera = Heads.of(self.model)(features)  # the plausibility terms refer to it: warm starts cannot drift
        return PhotoFit(features, targets, self._lengths(self.losses.template + own_delta), own_camera[:, 5], batch.get("outside"),
                        batch.get("outside_clothing"), pending=clothing)

    def _fit(self, start: Heads, fit: PhotoFit, caps: list[int], deadline: float, refit: bool) -> tuple[Heads, list[int], str | None]:
        """The three phases on a copy of ``start``: the refined heads, each phase's iterations and the
        refit's outcome (``Refinement.refit``). With ``refit``, phases 1 and 2 that leave the garment
        in a wrong basin (``_wants_refit``) run again from ``start`` with a bolder camera phase, and
        the pair with the lower objective goes on to phase 3."""
        cfg = self.cfg
        if not cfg.enabled:
            return start.copy(), [0, 0, 0], None
        heads, iterations = self.first_phases(start, fit, cfg.lr_camera, caps, deadline)
        outcome = None
        if refit and self._wants_refit(heads, fit):
            bold, bold_iterations = self.first_phases(start, fit, cfg.lr_camera * cfg.restart_camera_lr_scale, [2 * caps[0], caps[1]],
                                                      deadline)
            outcome = "bolder" if self._final_objective(bold, fit) < self._final_objective(heads, fit) else "kept"
            if outcome == "bolder":
                heads, iterations = bold, bold_iterations
        scale_c, scale_d = cfg.phase3_lr_scale
        shape = [(module, lr) for module, lr in ((heads.hem, cfg.lr_hem), (heads.offsets, cfg.lr_offsets_m)) if module is not None]
        groups = [(heads.camera, cfg.lr_camera * scale_c), (heads.deformation, cfg.lr_deformation * scale_d), *shape]
        return heads, [*iterations, self._phase(heads, fit, groups, self.phase_weights[2], caps[2], deadline, cfg.phase3_warmup)], outcome

    def first_phases(self, start: Heads, fit: PhotoFit, lr_camera: float, caps: list[int],
                     deadline: float = float("inf")) -> tuple[Heads, list[int]]:
        """Phases 1 (camera, at ``lr_camera``) and 2 (deformation) on a copy of ``start``: the heads
        and their iterations (``caps``: their caps)."""
        heads = start.copy()
        return heads, [self._phase(heads, fit, [(heads.camera, lr_camera)], self.phase_weights[0], caps[0], deadline),
                       self._phase(heads, fit, [(heads.deformation, self.cfg.lr_deformation)], self.phase_weights[1], caps[1], deadline)]

    @torch.no_grad()
    def _final_objective(self, heads: Heads, fit: PhotoFit) -> float:
        return float(self._objective(heads, fit, self.phase_weights[2]))

    @torch.no_grad()
    def _wants_refit(self, heads: Heads, fit: PhotoFit) -> bool:
        """Whether a fit met its contacts yet left more than ``restart_outside_share`` of the garment's
        projected vertices outside the person mask (``RefineConfig``: the sign of a wrong camera basin)."""
        cfg = self.cfg
        if fit.outside is None or cfg.restart_outside_share >= 1:
            return False
        delta, camera = heads(fit.features)
        person, _ = fit.mask_distances(project(self.losses.template + delta, Camera.from_vector(camera)))
        outside = float((person > 0).float().mean())
        contact_pct = PERCENT_OF_CROP * float(self.losses.contact(delta, camera, fit.targets)["loss"])
        return outside > cfg.restart_outside_share and contact_pct < cfg.restart_contact_below_pct

    @staticmethod
    def _weights(weights: PhaseWeights, fit: PhotoFit) -> PhaseWeights:
        """The phase's weights for this photo: no L_d where the front end found no clothing."""
        return weights if fit.targets.any_clothing else replace(weights, silhouette=0.0, clothing=0.0, coverage=0.0)

    def _objective(self, heads: Heads, fit: PhotoFit, weights: PhaseWeights, cache: PhaseCache | None = None) -> torch.Tensor:
        """The phase's objective; ``cache``: what the phase keeps between its steps (``_phase``)."""
        if weights.silhouette or weights.clothing or weights.coverage:
            fit.complete()
        weights, cache = self._weights(weights, fit), cache or PhaseCache()
        cloth, delta, plausibility = cache.garment or self._garment(heads, fit)
        camera = heads.camera(fit.features)[0] if cache.camera is None else cache.camera
        loss = plausibility + weights.contact * self.losses.contact(cloth, camera, fit.targets)["loss"]  # the hem length leaves the contacts
        uv = project(self.losses.template + delta, Camera.from_vector(camera))  # once, for the masks and L_d
        person, clothing = fit.mask_distances(uv) if weights.containment or weights.clothing else (None, None)
        if weights.containment and person is not None:
            loss = loss + weights.containment * person.mean()
        if weights.clothing and clothing is not None:  # the contact regions are L_c's: a strapless dress keeps its straps on
            clothing = clothing.index_fill(1, self.losses.regions.vertex_index, 0.0)
            loss = loss + weights.clothing * (clothing - self.cfg.clothing_containment_margin).clamp(min=0.0).mean()
        if self.cfg.scale_prior_weight:
            loss = loss + self.cfg.scale_prior_weight * (camera[:, 5] / fit.reference_scale).log().square().mean()
        if weights.silhouette or weights.coverage:
            silhouette = self.losses.silhouette(delta, camera, fit.targets, uv, cache.pairs)
            cache.pairs = silhouette["pairs"]
            loss = loss + weights.silhouette * silhouette["loss"]
            if weights.coverage:
                loss = loss + weights.coverage * self._uncovered(silhouette["target_distances"], fit.targets.silhouette_valid())
        return loss

    def _garment(self, heads: Heads, fit: PhotoFit) -> tuple[torch.Tensor, torch.Tensor, torch.Tensor]:
        """The cloth's and the garment's ΔM (``Heads.garment``) and the plausibility terms on them:
        the rigidity of the cloth (a shorter hem is no stretched cloth), the hem length's prior, the
        free offsets' smoothness and size."""
        cloth, delta = heads.garment(fit.features)
        loss = cloth.new_zeros(())
        if self.cfg.rigidity_weight:
            change = self._lengths(self.losses.template + cloth) / fit.reference_lengths - 1
            loss = loss + self.cfg.rigidity_weight * change.square().mean()
        if heads.hem is not None and self.cfg.hem_prior_weight:
            loss = loss + self.cfg.hem_prior_weight * heads.hem.factor.log().square()
        if heads.offsets is not None:
            loss = loss + self.cfg.offset_smoothness_weight * heads.offsets.roughness() + self.cfg.offset_size_weight * heads.offsets.size()
        return cloth, delta, loss

    def _uncovered(self, distances: torch.Tensor, valid: torch.Tensor) -> torch.Tensor:
        """The clothing coverage: the clothing boundary points' mean distance (1, P) to the garment's
        silhouette beyond ``clothing_coverage_margin`` (``valid``: the points L_d counts)."""
        counted = valid & distances.isfinite()
        beyond = torch.where(counted, distances - self.cfg.clothing_coverage_margin, torch.zeros_like(distances)).clamp(min=0.0)
        return beyond.sum() / counted.sum().clamp(min=1)

    @torch.no_grad()
    def _fixed(self, heads: Heads, fit: PhotoFit, trained: list[nn.Module]) -> PhaseCache:
        """The outputs a phase training ``trained`` leaves as they are, computed once."""
        garment_trains = any(m is t for m in (heads.deformation, heads.hem, heads.offsets) for t in trained)
        return PhaseCache(garment=None if garment_trains else self._garment(heads, fit),
                          camera=None if any(heads.camera is t for t in trained) else heads.camera(fit.features)[0])

    def _phase(self, heads: Heads, fit: PhotoFit, groups: list[tuple[nn.Module, float]], weights: PhaseWeights,
               cap: int, deadline: float, warmup: int = 0) -> int:
        """Run one phase; the heads keep their best state. Returns the iterations made. The head the
        phase does not update is frozen, so backward skips its weights. ``warmup``: the learning
        rates ramp up linearly over that many steps."""
        modules = [module for module, _ in groups]
        for module in (heads.deformation, heads.camera, heads.hem, heads.offsets):
            if module is not None:
                module.requires_grad_(any(module is m for m in modules))
        optimizer = Adam((m.parameters(), lr) for m, lr in groups)
        history: list[float] = []
        parameters = [parameter for module in modules for parameter in module.parameters()]
        best, best_state = float("inf"), [parameter.detach().clone() for parameter in parameters]  # copied into, not allocated, each step
        cache = self._fixed(heads, fit, modules)
        for step in range(cap):
            if time.perf_counter() > deadline:
                break
            if step % self.cfg.silhouette_pairs_every == 0:
                cache.pairs = None
            loss = self._objective(heads, fit, weights, cache)
            value = float(loss.detach())
            if value < best:
                best = value
                for kept, parameter in zip(best_state, parameters):
                    kept.copy_(parameter.detach())
            history.append(value)
            if not loss.requires_grad:  # nothing to fit (no visible contact region, no silhouette term)
                break
            if len(history) > self.cfg.patience:
                old = history[-1 - self.cfg.patience]
                if abs(old - value) <= self.cfg.tolerance * max(abs(old), 1e-12):
                    break
            optimizer.zero_grad()
            loss.backward()
            optimizer.step(min(1.0, (step + 1) / warmup) if warmup else 1.0)
        else:
            step = cap
        final = float(self._objective(heads, fit, weights).detach())
        if final > best:
            with torch.no_grad():
                for parameter, kept in zip(parameters, best_state):
                    parameter.copy_(kept)
        return step
