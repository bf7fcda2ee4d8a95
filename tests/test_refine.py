"""Online refinement (``garmentkit.retargeting.refine``) on the embedded astronaut photo with the
shipped T-shirt checkpoint: it lowers L_c within its caps and keeps the garment's edges, it leaves
the prediction alone when disabled, and the containment term pulls a garment that sticks out of the
person mask back in."""

from dataclasses import replace
from pathlib import Path

import cv2
import numpy as np
import pytest
import torch

from garmentkit.camera import Camera, project, to_pixels
from garmentkit.components import load_garment, retargeter as load_retargeter
from garmentkit.config import load_config
from garmentkit.errors import ConfigError
from garmentkit.frontend.image_io import load_image
from garmentkit.garment.cutting import undirected_edges
from garmentkit.model.losses import boundary_points
from garmentkit.photo import as_batch, clothing_arrays, outside_clothing_distance, outside_distance, person_arrays, photo_arrays
from garmentkit.retargeting.hem import HemLength
from garmentkit.retargeting.offsets import FreeOffsets
from garmentkit.retargeting.refine import Refiner
from garmentkit.retargeting.retargeter import Retargeter
from garmentkit.rotations import best_rotation

ASTRONAUT = Path(__file__).resolve().parents[1] / "garmentkit" / "assets" / "astronaut.jpg"


@pytest.fixture(scope="module")
def setup(tmp_path_factory):
    """The T-shirt retargeter (shipped checkpoint) and the astronaut's photo batch."""
    with pytest.MonkeyPatch.context() as patch:
        patch.setenv("GARMENTKIT_HOME", str(tmp_path_factory.mktemp("home")))
        retargeter = load_retargeter(load_config(["garment=tshirt", "refine.time_budget_s=10"]))
    detection = retargeter.detect(load_image(ASTRONAUT))
    arrays = photo_arrays(detection, retargeter.resolution)
    return retargeter, detection, arrays


def refiner(retargeter: Retargeter, **changes) -> Refiner:
    return Refiner(retargeter.model, retargeter.bundle, retargeter.loss_cfg, replace(retargeter.refine_cfg, **changes))


def garment_pixels(retargeter: Retargeter, delta: torch.Tensor, camera: torch.Tensor, size: int) -> torch.Tensor:
    """(M, 2) the garment ``template + delta`` (M, 3) seen by ``camera`` (6,), in a ``size`` crop's pixels."""
    uv = project(torch.from_numpy(retargeter.template)[None] + delta[None], Camera.from_vector(camera[None]))
    return to_pixels(uv[0], size)


def share_outside(retargeter: Retargeter, delta: torch.Tensor, camera: torch.Tensor, person: np.ndarray) -> float:
    """Share of the garment's projected vertices that land outside ``person`` (crop mask)."""
    pixels = garment_pixels(retargeter, delta, camera, person.shape[0]).numpy().astype(int).clip(0, person.shape[0] - 1)
    return float((~person[pixels[:, 1], pixels[:, 0]]).mean())


def test_refinement_lowers_the_contact_loss_within_its_caps_and_keeps_the_edges(setup):
    retargeter, detection, arrays = setup
    result = refiner(retargeter).run(as_batch({**arrays, "outside": outside_distance(detection)}))
    caps = retargeter.refine_cfg.iterations
    assert result.after["Lc_pct"] < 0.8 * result.before["Lc_pct"], (result.before, result.after)
    assert all(0 < n <= cap for n, cap in zip(result.iterations, caps)), result.iterations
    assert result.after["edge_change_pct"] < result.before["edge_change_pct"] + 5.0  # no collapse, no blow-up


def test_clothing_given_late_refines_as_clothing_given_at_once(setup):
    """``Retargeter.run`` lets the segmenter finish on its own thread while the first phases run:
    clothing targets handed over by a call (made once, when phase 3 needs them) give the same
    refinement, measures included, as a batch that held them from the start; and the front end's
    deferred clothing equals the clothing it waits for."""
    retargeter, detection, _ = setup
    person = {**person_arrays(detection, retargeter.resolution), "outside": outside_distance(detection)}
    clothing = {**clothing_arrays(detection, allow_no_clothing=True), "outside_clothing": outside_clothing_distance(detection)}
    calls = []

    def late() -> dict[str, torch.Tensor]:
        calls.append(len(calls))
        return as_batch(clothing)

    at_once = refiner(retargeter).run(as_batch({**person, **clothing}))
    given_late = refiner(retargeter).run(as_batch(person), clothing=late)
    assert calls == [0]
    assert torch.equal(at_once.delta, given_late.delta) and torch.equal(at_once.camera, given_late.camera)
    assert at_once.before == given_late.before and at_once.after == given_late.after
    deferred = retargeter.detect(load_image(ASTRONAUT), wait=False)
    assert np.array_equal(deferred.clothing_crop, detection.clothing_crop)
    assert np.array_equal(deferred.clothing_mask, detection.clothing_mask)


def test_disabled_refinement_returns_the_feed_forward_prediction(setup):
    retargeter, detection, arrays = setup
    batch = as_batch({**arrays, "outside": outside_distance(detection)})
    result = refiner(retargeter, enabled=False).run(batch)
    with torch.no_grad():
        out = retargeter.model(batch["inputs"])
    assert result.iterations == [0, 0, 0]
    assert torch.allclose(result.delta, out.delta[0]) and torch.allclose(result.camera, out.camera[0])
    assert result.before == result.after


def test_containment_pulls_a_garment_that_sticks_out_back_into_the_person(setup):
    """A person mask made narrower than the garment: with the containment term fewer of the garment's
    vertices stay outside it than without, and the contact loss still drops."""
    retargeter, detection, arrays = setup
    size = detection.body2d.size
    with torch.no_grad():
        out = retargeter.model(as_batch(arrays)["inputs"])
    hull = cv2.convexHull(garment_pixels(retargeter, out.delta[0], out.camera[0], size).numpy().astype(np.int32))
    silhouette = cv2.fillConvexPoly(np.zeros((size, size), np.uint8), hull, 1)
    person = cv2.erode(silhouette, np.ones((9, 9), np.uint8)).astype(bool)  # 4 px in from the garment's outline
    narrow = replace(detection, body2d=replace(detection.body2d, person_mask=person))
    batch = as_batch({**arrays, "outside": outside_distance(narrow)})
    free = refiner(retargeter, containment_weights=[0.0, 0.0, 0.0]).run(batch)
    held = refiner(retargeter).run(batch)
    outside_free = share_outside(retargeter, free.delta, free.camera, person)
    outside_held = share_outside(retargeter, held.delta, held.camera, person)
    assert outside_held < outside_free - 0.03, (outside_free, outside_held)
    assert held.after["Lc_pct"] < held.before["Lc_pct"]


def test_the_bolder_refit_goes_on_with_the_camera_phase_of_the_lower_objective(setup):
    """With the refit's thresholds wide open, phases 1 and 2 run twice (the second time with a bolder
    camera phase) and the pair with the lower objective goes on: kept, the result is the single fit's."""
    retargeter, detection, arrays = setup
    batch = as_batch({**arrays, "outside": outside_distance(detection)})
    single = refiner(retargeter, restart_outside_share=1.0).run(batch)
    bold = refiner(retargeter, restart_outside_share=0.0, restart_contact_below_pct=100.0)
    calls = []
    bold.first_phases = lambda *args, **kwargs: calls.append(args[2]) or type(bold).first_phases(bold, *args, **kwargs)
    restarted = bold.run(batch)
    del bold.first_phases
    fit, cfg = bold.photo_fit(batch), bold.cfg
    objectives = [bold._final_objective(bold.first_phases(bold.fresh_heads(), fit, lr, caps)[0], fit)
                  for lr, caps in ((cfg.lr_camera, cfg.iterations), (cfg.lr_camera * cfg.restart_camera_lr_scale, [2 * cfg.iterations[0], cfg.iterations[1]]))]
    assert single.refit is None
    assert restarted.refit == ("bolder" if objectives[1] < objectives[0] else "kept")
    if restarted.refit == "kept":
        assert torch.equal(restarted.delta, single.delta) and torch.equal(restarted.camera, single.camera)
    assert calls == [cfg.lr_camera, cfg.lr_camera * cfg.restart_camera_lr_scale]  # phases 1 and 2 ran twice, the second time bolder


def test_a_fit_that_missed_its_contacts_is_not_refit(setup):
    """However much of the garment lies outside the person, a fit whose L_c stays above
    ``restart_contact_below_pct`` is kept as it is (there the detection is in doubt, not the camera)."""
    retargeter, detection, arrays = setup
    batch = as_batch({**arrays, "outside": outside_distance(detection)})
    single = refiner(retargeter, restart_outside_share=1.0).run(batch)
    doubtful = refiner(retargeter, restart_outside_share=0.0, restart_contact_below_pct=1e-6).run(batch)
    assert single.after["Lc_pct"] > 1e-6
    assert torch.equal(doubtful.delta, single.delta) and torch.equal(doubtful.camera, single.camera)
    assert doubtful.objective == single.objective


@pytest.mark.parametrize("weights", [[1.0, 2.0], [1.0, -1.0, 1.0]])
def test_containment_weights_are_three_non_negative_numbers(weights):
    with pytest.raises(ConfigError, match="refine.containment_weights"):
        load_config([f"refine.containment_weights={weights}"])


def test_the_hem_length_moves_the_body_below_its_pivot_up_and_leaves_the_sleeves():
    bundle = load_garment("tshirt")
    hem = HemLength(bundle, 0.3, 1.15)
    delta = torch.zeros(1, *bundle.vertices.shape)
    assert torch.allclose(hem(delta), delta, atol=1e-6)  # the template's length at the start
    with torch.no_grad():
        hem.logit.fill_(-20.0)  # the shortest
    moved = (hem(delta) - delta)[0]
    assert float(hem.factor.detach()) == pytest.approx(0.3, abs=1e-6)
    assert torch.all(moved[:, :2] == 0)  # height only
    assert torch.all(moved[~hem.body] == 0)  # sleeves as they were
    heights = torch.from_numpy(bundle.vertices[:, 2]).float()
    lowest = hem.body & (heights == heights[hem.body].min())
    assert float(moved[lowest, 2].min().detach()) > 0.1  # the hem rises by more than 10 cm


def test_free_offsets_cost_nothing_when_they_move_the_garment_as_a_whole():
    bundle = load_garment("tshirt")
    edges, _ = undirected_edges(bundle.faces)
    offsets = FreeOffsets(len(bundle.vertices), edges, edge_length=0.01)
    with torch.no_grad():
        offsets.offsets.fill_(0.02)
    assert float(offsets.roughness().detach()) == pytest.approx(0.0, abs=1e-9) and float(offsets.size().detach()) == pytest.approx(12.0, rel=1e-4)
    with torch.no_grad():
        offsets.offsets[0] += 0.01  # one vertex pulled a centimetre: rough
    assert float(offsets.roughness().detach()) > 0


def test_a_clothing_mask_that_ends_above_the_garment_shortens_it(setup):
    """The clothing mask is the garment's own feed-forward silhouette cut off half-way down (a top
    tucked in; the astronaut's photo ends above the garment's hem): refinement with the hem length
    and the clothing containment leaves fewer of the garment's vertices below the cut than without."""
    retargeter, detection, arrays = setup
    size = detection.body2d.size
    with torch.no_grad():
        out = retargeter.model(as_batch(arrays)["inputs"])
    pixels = garment_pixels(retargeter, out.delta[0], out.camera[0], size).numpy()
    hull = cv2.convexHull(pixels.astype(np.int32))
    clothing = cv2.fillConvexPoly(np.zeros((size, size), np.uint8), hull, 1).astype(bool)
    top, bottom = pixels[:, 1].min(), pixels[:, 1].max()
    cut = int(top + 0.5 * (bottom - top))
    clothing[cut:] = False
    tucked = replace(detection, found_clothing=replace(detection.clothing, crop=clothing))
    # the distance to the cut-off mask over the whole crop: the photo's own edge (past which
    # ``outside_clothing_distance`` is 0, nothing seen) would let the hem escape below the frame instead
    beyond = cv2.distanceTransform((~clothing).astype(np.uint8), cv2.DIST_L2, 3) * (2.0 / size)
    batch = as_batch({**photo_arrays(tucked, retargeter.resolution), "outside": outside_distance(tucked),
                      "outside_clothing": beyond.astype(np.float32)})
    plain = refiner(retargeter, fit_hem=False, fit_offsets=False, clothing_containment_weights=[0.0, 0.0, 0.0]).run(batch)
    shaped = refiner(retargeter).run(batch)

    def below_cut(result) -> float:
        return float((garment_pixels(retargeter, result.delta, result.camera, size)[:, 1] > cut).float().mean())

    assert below_cut(shaped) < below_cut(plain) - 0.05, (below_cut(plain), below_cut(shaped))
    assert float(shaped.heads.hem.factor.detach()) < 0.95


def test_phase_3_ramps_its_learning_rates_up_so_its_first_steps_do_not_throw_the_fit_away(setup, monkeypatch):
    """Adam's first step moves every free offset by its whole learning rate: without the warm-up the
    phase-3 objective jumps above its start; with it (the default, ``refine.phase3_warmup``) the
    steps' scales rise linearly to 1 and the objective's peak stays lower."""
    import garmentkit.retargeting.refine as refine

    retargeter, detection, arrays = setup
    batch = as_batch({**arrays, "outside": outside_distance(detection), "outside_clothing": outside_clothing_distance(detection)})
    scales, objectives = [], []

    class Recorded(refine.Adam):
        def step(self, scale: float = 1.0) -> None:
            if len(self.groups) > 1:  # phase 3: camera, deformation, hem, offsets
                scales.append(scale)
            super().step(scale)

    def objective(self, heads, fit, weights, cache=None):
        value = Refiner._objective(self, heads, fit, weights, cache)
        if weights is self.phase_weights[2] and torch.is_grad_enabled():
            objectives.append(float(value.detach()))
        return value

    monkeypatch.setattr(refine, "Adam", Recorded)
    peaks = {}
    for warmup in (0, 4):
        scales.clear(), objectives.clear()
        chosen = refiner(retargeter, phase3_warmup=warmup, iterations=[10, 10, 12], tolerance=0.0)
        monkeypatch.setattr(chosen, "_objective", objective.__get__(chosen))
        chosen.run(batch)
        assert scales[:6] == ([1.0] * 6 if warmup == 0 else [0.25, 0.5, 0.75, 1.0, 1.0, 1.0]), scales
        peaks[warmup] = max(objectives) / objectives[0]
    assert peaks[4] < peaks[0], peaks


def test_a_clothing_mask_that_reaches_below_the_garment_lengthens_it(setup):
    """The clothing mask is the garment's own feed-forward silhouette with its lower half stretched
    down (a longer dress than the template): without the clothing coverage the hem stays where it
    was; with it the garment reaches a good part of the way down."""
    retargeter, detection, arrays = setup
    size = detection.body2d.size
    with torch.no_grad():
        out = retargeter.model(as_batch(arrays)["inputs"])
    pixels = garment_pixels(retargeter, out.delta[0], out.camera[0], size).numpy()
    top, bottom = pixels[:, 1].min(), pixels[:, 1].max()
    stretch = 0.15 * (bottom - top)
    longer = pixels.copy()
    low = longer[:, 1] > top + 0.5 * (bottom - top)
    longer[low, 1] += stretch * (longer[low, 1] - longer[low, 1].min()) / np.ptp(longer[low, 1])
    clothing = cv2.fillConvexPoly(np.zeros((size, size), np.uint8), cv2.convexHull(longer.astype(np.int32)), 1).astype(bool)
    long = replace(detection, found_clothing=replace(detection.clothing, crop=clothing))
    # distances and boundary over the whole crop: the astronaut's photo ends above the garment's hem,
    # and past the photo's edge nothing counts as seen (``photo.in_photo``)
    def beyond(mask: np.ndarray) -> np.ndarray:
        return (cv2.distanceTransform((~mask).astype(np.uint8), cv2.DIST_L2, 3) * (2.0 / size)).astype(np.float32)

    arrays = {**photo_arrays(long, retargeter.resolution), "outside": beyond(clothing | detection.body2d.person_mask),
              "outside_clothing": beyond(clothing)}
    arrays["boundary"], arrays["boundary_valid"] = boundary_points(clothing, len(arrays["boundary"]))
    batch = as_batch(arrays)

    def hem_height(result) -> float:
        return float(torch.quantile(garment_pixels(retargeter, result.delta, result.camera, size)[:, 1], 0.98))

    plain = hem_height(refiner(retargeter, clothing_coverage_weight=0.0).run(batch))
    covered = hem_height(refiner(retargeter).run(batch))
    assert covered > plain + 0.2 * stretch, (plain, covered, bottom + stretch)


def test_what_a_phase_does_not_train_is_computed_once_and_fits_the_same(setup, monkeypatch):
    """Phases 1 and 2 take the garment (phase 1) and the camera (phase 2) they do not train from a
    ``PhaseCache`` made once: the fit is the one that recomputes them every step, bit for bit."""
    import garmentkit.retargeting.refine as refine

    retargeter, detection, arrays = setup
    batch = as_batch({**arrays, "outside": outside_distance(detection), "outside_clothing": outside_clothing_distance(detection)})
    chosen = refiner(retargeter, silhouette_pairs_every=1, iterations=[6, 6, 6], tolerance=0.0)
    cached = chosen.run(batch)
    kinds = []
    monkeypatch.setattr(refine.Refiner, "_fixed", lambda self, heads, fit, trained: kinds.append(len(trained)) or refine.PhaseCache())
    recomputed = chosen.run(batch)
    assert kinds == [1, 1, 4]  # camera, deformation, then camera + deformation + hem + offsets
    assert torch.equal(cached.delta, recomputed.delta) and torch.equal(cached.camera, recomputed.camera)


def test_silhouette_pairs_every_is_a_step_count():
    with pytest.raises(ConfigError, match="refine.silhouette_pairs_every"):
        load_config(["refine.silhouette_pairs_every=0"])


def test_the_refined_garment_keeps_the_prediction_s_orientation_and_the_photo_sees_the_same(setup):
    """``refine.hand_turn_to_camera``: with it the refined garment is not turned against CRNet's
    prediction (``retargeting.gauge``), and its every vertex lands on the pixel it lands on without it."""
    retargeter, detection, arrays = setup
    batch = as_batch({**arrays, "outside": outside_distance(detection)})
    kept, drifted = refiner(retargeter).run(batch), refiner(retargeter, hand_turn_to_camera=False).run(batch)
    with torch.no_grad():
        predicted = torch.from_numpy(retargeter.template) + retargeter.model(batch["inputs"]).delta[0]

    def turn_deg(delta: torch.Tensor) -> float:
        rotation = best_rotation((torch.from_numpy(retargeter.template) + delta).double().numpy(), predicted.double().numpy())
        return float(np.degrees(np.arccos(np.clip((np.trace(rotation) - 1) / 2, -1, 1))))

    assert turn_deg(kept.delta) < 0.05 and turn_deg(drifted.delta) > 1.0  # 0.0 and 6.1 degrees here
    size = retargeter.resolution
    seen = garment_pixels(retargeter, drifted.delta, drifted.camera, size)
    assert float((garment_pixels(retargeter, kept.delta, kept.camera, size) - seen).abs().max()) < 0.01 * size / 256
    assert kept.after == pytest.approx(drifted.after, rel=1e-4, abs=1e-4)
