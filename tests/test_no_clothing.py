"""A person on whom the front end finds no clothing (or an all-empty ``mask=``) is fitted with the
contacts alone (L_c; the silhouette term L_d gets weight 0) and says so: ``result.json``'s
``warnings`` and a CLI ``warning`` line; training on real photos still skips such a photo, and a
video frame without clothing is fitted under the same rule, with the warning in ``video.json``."""

import json
from pathlib import Path

import numpy as np
import pytest
import torch

from garmentkit.api import detect, retarget
from garmentkit.components import load_garment
from garmentkit.config import load_config
from garmentkit.errors import InputError
from garmentkit.frontend.image_io import load_image
from garmentkit.model.config import LossConfig
from garmentkit.model.photo_losses import PhotoLosses, PhotoTargets
from garmentkit.photo import has_clothing, photo_arrays
from garmentkit.retargeting.export import NO_CLOTHING_WARNING, export
from garmentkit.retargeting.refine import PhaseWeights, PhotoFit, Refiner
from garmentkit.retargeting.video import _record, clip_warnings

ASTRONAUT = Path(__file__).resolve().parents[1] / "garmentkit" / "assets" / "astronaut.jpg"


@pytest.fixture(scope="module")
def bare(tmp_path_factory):
    """The astronaut retargeted as a T-shirt through the Python API with an all-False clothing mask."""
    with pytest.MonkeyPatch.context() as patch:
        patch.setenv("GARMENTKIT_HOME", str(tmp_path_factory.mktemp("home")))
        image = load_image(ASTRONAUT)
        return retarget(image, "tshirt", mask=np.zeros(image.shape[:2], bool), overrides=["refine.time_budget_s=10"]).retargeted


def test_an_empty_clothing_mask_retargets_with_the_contacts_alone_and_warns_in_result_json(bare, tmp_path):
    assert not has_clothing(bare.detection)
    assert bare.vertices.shape == bare.bundle.vertices.shape
    assert np.isfinite(bare.vertices).all() and np.isfinite(bare.camera).all() and bare.camera[5] > 0
    assert bare.refined and sum(bare.iterations) > 0
    assert bare.after["Ld_pct"] == 0.0 and bare.before["Ld_pct"] == 0.0  # nothing to measure L_d against
    assert np.isfinite(bare.after["Lc_pct"]) and bare.after["Lc_pct"] <= bare.before["Lc_pct"] + 1e-6
    assert bare.after["Lc_pct"] < 3.0, bare.after  # the contacts alone still place the garment on the body
    done = export(bare.state(), bare.bundle, load_config([]).export, LossConfig(), tmp_path / "out")
    result = json.loads((done.folder / "result.json").read_text())
    assert result["warnings"] == [NO_CLOTHING_WARNING]
    assert "no clothing found on the person" in NO_CLOTHING_WARNING and "L_c" in NO_CLOTHING_WARNING
    assert (done.folder / "overlay.png").is_file() and (done.folder / "garment.obj").is_file()


def test_without_clothing_photo_arrays_refuse_unless_allowed(bare):
    """Training on real photos (the default) still gets the ``InputError`` it skips the photo with;
    ``retarget`` asks for the arrays anyway and gets ``has_clothing`` False and no boundary."""
    with pytest.raises(InputError, match="no clothing found on the person"):
        photo_arrays(bare.detection, 64)
    arrays = photo_arrays(bare.detection, 64, allow_no_clothing=True)
    assert not arrays["has_clothing"] and not arrays["boundary_valid"].any()
    assert "has_clothing" not in photo_arrays(detect(ASTRONAUT, "tshirt"), 64)


def test_a_photo_without_clothing_gets_no_silhouette_term():
    """L_d is 0 with no pairs for a photo marked without clothing even when boundary points are
    given, and refinement's phases drop its weight to 0 for such a photo (and only for it)."""
    bundle = load_garment("tshirt")
    losses = PhotoLosses(bundle, LossConfig())
    delta, camera = torch.zeros(1, *bundle.vertices.shape), torch.tensor([[0.0, 0.0, 0.0, 0.0, 0.0, 1.0]])
    points = torch.rand(1, 50, 2) * 2 - 1
    targets = PhotoTargets(torch.zeros(1, 17, 2), torch.ones(1, 17), points, torch.ones(1, 50, dtype=torch.bool))
    assert int(losses.silhouette(delta, camera, targets)["count"]) > 0
    without = PhotoTargets(targets.keypoints_uv, targets.visibility, points, targets.boundary_valid, torch.tensor([False]))
    silhouette = losses.silhouette(delta, camera, without)
    assert int(silhouette["count"]) == 0 and float(silhouette["loss"]) == 0.0
    assert not without.any_clothing and targets.any_clothing
    phase = PhaseWeights(1.0, 2.0, 0.5, clothing=3.0, coverage=4.0)
    fit = lambda t: PhotoFit(torch.zeros(1, 4), t, torch.ones(1, 1), torch.ones(1), None)
    assert Refiner._weights(phase, fit(without)) == PhaseWeights(1.0, 0.0, 0.5)
    assert Refiner._weights(phase, fit(targets)) == phase


def test_a_video_frame_without_clothing_is_fitted_with_the_warning(bare):
    record = _record(3, 6, bare, warm=False, seconds={})
    assert record["skipped"] is None and record["clothing_found"] is False and record["warnings"] == [NO_CLOTHING_WARNING]
    skipped = {"frame": 4, "clip_frame": 8, "skipped": "no person found in the image", "seconds": {}}
    (warning,) = clip_warnings([record, skipped])
    assert "1 of the 1 retargeted frames (frames 3)" in warning and "L_c" in warning
    assert clip_warnings([skipped]) == []


def test_the_cli_retargets_a_person_without_clothing_and_prints_the_warning(tmp_path, monkeypatch):
    """The CLI path, in process, with a segmenter that finds no clothing on the astronaut."""
    from typer.testing import CliRunner

    from garmentkit.cli.app import _register_commands, app
    from garmentkit.frontend.clothing import SkinClothingSegmenter

    monkeypatch.setenv("GARMENTKIT_HOME", str(tmp_path / "home"))
    monkeypatch.setattr(SkinClothingSegmenter, "segment", lambda self, rgb, *args: np.zeros(rgb.shape[:2], bool))
    out = tmp_path / "out"
    _register_commands()
    done = CliRunner().invoke(app, ["retarget", str(ASTRONAUT), "garment=tshirt", "--out", str(out)])
    assert done.exit_code == 0, done.output
    warnings = [line for line in done.output.splitlines() if line.startswith("warning")]
    assert len(warnings) == 1 and "no clothing found on the person" in warnings[0], warnings
    result = json.loads((out / "result.json").read_text())
    assert result["warnings"][0] == NO_CLOTHING_WARNING
    assert result["measures"]["silhouette"]["inside_person"] > 0.8  # person-mask containment still holds it in
