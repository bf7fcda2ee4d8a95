"""``retarget`` on the real photos of ``../shared/realdata/`` with the shipped checkpoints: the
garment sits on the person (silhouette IoU with the estimated clothing mask, share inside the person
mask) and refinement lowers L_c and L_d against feed-forward on most photos. Per-photo numbers:
``scripts/measure_retarget.py ../shared/realdata`` (the closing note of the retarget issue)."""

import tempfile
from pathlib import Path

import pytest

from garmentkit.components import retargeter as load_retargeter
from garmentkit.config import load_config
from garmentkit.frontend.image_io import load_image
from garmentkit.retargeting.config import ExportConfig
from garmentkit.retargeting.export import export

pytestmark = pytest.mark.slow

REALDATA = Path(__file__).resolve().parents[2] / "shared" / "realdata"
#: The built-in garment that suits each photo (SOURCES.md says what each shows); the rest wear T-shirts.
SUITS = {"male-5-outdoor_0.jpg": "longsleeve", "COCO_val2014_000000000536.jpg": "dress"}
MIN_IOU = 0.3
MIN_INSIDE = 0.9


@pytest.fixture(scope="module")
def results(tmp_path_factory):
    photos = sorted(p for p in REALDATA.glob("*") if p.suffix.lower() in (".jpg", ".png")) if REALDATA.is_dir() else []
    if not photos:
        pytest.skip("shared/realdata is not beside the checkout")
    home = tmp_path_factory.mktemp("home")  # no registered checkpoints: the shipped ones are used
    with pytest.MonkeyPatch.context() as patch:
        patch.setenv("GARMENTKIT_HOME", str(home))
        retargeters, rows = {}, {}
        for photo in photos:
            garment = SUITS.get(photo.name, "tshirt")
            retargeter = retargeters.setdefault(garment, load_retargeter(load_config([f"garment={garment}", "refine.time_budget_s=10"])))
            result = retargeter.run(load_image(photo))
            with tempfile.TemporaryDirectory() as tmp:
                summary = export(result.state(), retargeter.bundle, ExportConfig(), retargeter.loss_cfg, Path(tmp) / "out").summary
            rows[photo.name] = (result, summary["measures"]["silhouette"])
        yield rows


def test_the_garment_sits_on_the_person_in_every_photo(results):
    for name, (result, silhouette) in results.items():
        assert silhouette["silhouette_iou"] > MIN_IOU, (name, silhouette)
        assert silhouette["inside_person"] >= MIN_INSIDE, (name, silhouette)


def test_refinement_lowers_both_self_supervised_losses_on_most_photos(results):
    lower = [r.after["Lc_pct"] < r.before["Lc_pct"] and r.after["Ld_pct"] < r.before["Ld_pct"] for r, _ in results.values()]
    assert sum(lower) >= 0.7 * len(lower), {n: (r.before, r.after) for n, (r, _) in results.items()}
    assert all(r.after["Lc_pct"] < r.before["Lc_pct"] for r, _ in results.values())  # L_c always drops
