"""The benchmark: truth scoring, the body-fit baseline, and the stage (table, figure, resume)."""

import json
import shutil
from pathlib import Path

import numpy as np
import pytest

from garmentkit.universal.bodyfit import BodyFitter, dress
from garmentkit.benchmark.clips import render_clip, true_stability
from garmentkit.benchmark.config import BenchmarkConfig
from garmentkit.universal.config import BodyFitConfig
from garmentkit.benchmark.methods import Methods
from garmentkit.benchmark.results import MethodStore
from garmentkit.benchmark.scoring import PhotoTruth
from garmentkit.benchmark.stage import BenchmarkStage
from garmentkit.components import build_frontend, load_garment, sample_generator, stage_context
from garmentkit.config import load_config
from garmentkit.errors import ConfigError
from garmentkit.frontend.crop import CropTransform
from garmentkit.retargeting.photo_camera import PhotoCamera
from garmentkit.seam.photos import render_photo

from conftest import SHARED

FULL_BODY = ["garment=tshirt", "synth.camera.yaw=[-45,45]", "synth.camera.upper_body_share=0"]


@pytest.fixture(scope="module")
def generator():
    return sample_generator(load_config(FULL_BODY))


def _truth(generator, photo) -> PhotoTruth:
    height, width = photo.image.shape[:2]
    arrays = {"garment_vertices": photo.garment_vertices, "camera": photo.camera, "body_vertices": photo.sample.body_vertices}
    return PhotoTruth.of(arrays, (width, height), generator.bundle, generator.surfaces.raycast)


def test_the_truth_scores_itself_perfectly_and_a_shift_by_its_size(generator):
    photo = render_photo(generator, np.random.default_rng(3))
    truth = _truth(generator, photo)
    assert 0.3 < truth.visible.mean() < 0.8  # the back of the garment is hidden
    # the true silhouette drawn alone covers the visible garment of the photo (the body hides some of it)
    assert (truth.silhouette & photo.garment_mask).sum() / photo.garment_mask.sum() > 0.97
    exact = truth.score(truth.vertices, truth.camera, generator.bundle)
    assert exact["error_2d_pct"] < 1e-4 and exact["vertex_error_mm"] < 1e-3 and exact["silhouette_iou"] > 0.999
    shift = 0.05 * truth.box[2]  # 5 % of the clothing box, to the right
    moved = PhotoCamera(truth.camera.rotation, truth.camera.focal, truth.camera.principal + [shift, 0.0], truth.camera.image_size)
    scores = truth.score(truth.vertices, moved, generator.bundle)
    assert scores["error_2d_pct"] == pytest.approx(5.0, rel=1e-3)
    assert scores["vertex_error_mm"] < 1e-3  # 3D is aligned: blind to where the camera puts it
    assert 0.5 < scores["silhouette_iou"] < 0.95


def test_a_rendered_clip_moves_smoothly_and_is_reproducible(generator):
    first = render_clip(generator, seed=5, index=0, count=5, size=192)
    again = render_clip(generator, seed=5, index=0, count=5, size=192)
    assert len(first.frames) == 5 and first.frames[0].shape == (192, 192, 3)
    assert all(np.array_equal(a, b) for a, b in zip(first.frames, again.frames))
    steps = np.linalg.norm(np.diff(first.garments, axis=0), axis=2).mean(axis=1)
    assert (steps > 1e-4).all()  # it moves on every frame...
    assert 1.0 <= true_stability(first) < 1.5  # ...smoothly: eased between two poses
    assert not np.array_equal(first.frames[0], first.frames[-1])


def test_bad_benchmark_values_are_refused_by_name():
    with pytest.raises(ConfigError, match="benchmark.methods"):
        BenchmarkConfig(methods=["crnet-magic"])
    with pytest.raises(ConfigError, match="bodyfit.lr"):
        BodyFitConfig(lr=0.0)
    with pytest.raises(ConfigError, match="benchmark.num_images"):
        load_config(["benchmark.num_images=0"])


def test_result_keys_that_name_one_setting_twice_are_refused(tmp_path):
    a = MethodStore(tmp_path, "clips", "crnet-full", {"version": 2}, {"set_version": 2})
    b = MethodStore(tmp_path, "clips", "crnet-full", {"version": 2}, {"set_version": 3})
    assert a.folder != b.folder  # every part of the key counts
    with pytest.raises(ValueError, match="version"):
        MethodStore(tmp_path, "clips", "crnet-full", {"version": 2}, {"version": 3})


def test_a_missing_ablation_is_left_out_with_the_command_that_makes_it(generator):
    methods = Methods(stage_context(load_config([*FULL_BODY, "benchmark.methods=[crnet-synthetic,crnet-full]"])), generator)
    assert methods.names == ["crnet-synthetic"]
    reason = methods.unavailable["crnet-full"]
    assert "benchmark.train_images" in reason and "benchmark.checkpoints.full" in reason


@pytest.mark.slow
def test_the_body_fit_finds_the_rendered_body(generator):
    cfg = load_config(FULL_BODY)
    photo = render_photo(generator, np.random.default_rng(11), zoom=(0.9, 0.9), shift=0.0)
    detection = build_frontend(cfg).run(photo.image, generator.bundle.spec.segmentation_classes)
    fitter = BodyFitter(generator.body, generator.poses, generator.synth.shape, BodyFitConfig())
    fit = fitter.fit(detection)
    camera = PhotoCamera.of(fit.camera, detection.crop, detection.image_size)
    true_camera = PhotoCamera.of(photo.camera, CropTransform(0, 0, 512, 512), (512, 512))
    # the fitted body's surface lands on the rendered one: mean vertex distance in the photo, % of the person's height
    ys = np.flatnonzero(photo.person_mask.any(axis=1))
    offset = np.linalg.norm(camera.project(fit.vertices) - true_camera.project(photo.sample.body_vertices), axis=1)
    assert offset.mean() / np.ptp(ys) < 0.04
    garments = dress(generator.solver, fit)
    truth = _truth(generator, photo)
    template = truth.score(generator.bundle.vertices, camera, generator.bundle)  # the garment undeformed, same camera
    for vertices, seconds in garments.values():
        scores = truth.score(vertices, camera, generator.bundle)
        # seconds: measured for the table's time column (how fast is the benchmark's to report, not a test's)
        assert scores["error_2d_pct"] < min(4.5, 0.75 * template["error_2d_pct"]) and scores["silhouette_iou"] > 0.7 and np.isfinite(seconds) and seconds >= 0


def annotated_folder(folder: Path, names: list[str]) -> Path:
    """Some photos of ../shared/realdata-masks with their masks and labels (test data, copied to ``folder``)."""
    source = SHARED / "realdata-masks"
    folder.mkdir(parents=True)
    for name in names:
        for suffix in (".jpg", "_garment.png", "_person.png"):
            shutil.copyfile(source / f"{name}{suffix}", folder / f"{name}{suffix}")
    labels = json.loads((source / "labels.json").read_text())
    (folder / "labels.json").write_text(json.dumps({name: labels[name] for name in names}))
    return folder


@pytest.mark.slow
def test_the_stage_writes_table_and_figure_and_resumes(tmp_path, monkeypatch):
    overrides = ["garment=tshirt", f"benchmark.dir={tmp_path}", "benchmark.num_images=2", "benchmark.size=320",
                 "benchmark.cloth.seconds=0.2", "benchmark.methods=[oracle,bodyfit,bodyfit+clothing,universal+refine,crnet-synthetic,crnet-synthetic+refine]",
                 "benchmark.bodyfit.pose_iterations=40", "benchmark.bodyfit.silhouette_iterations=20", "refine.iterations=[5,5,5]",
                 "benchmark.clips=1", "benchmark.clip_frames=4"]
    annotated = (SHARED / "realdata-masks").is_dir()
    if annotated:  # two T-shirt photos and a sleeveless one, which the T-shirt's table leaves out
        folder = annotated_folder(tmp_path / "annotated", ["ccp_0015", "ccp_0049", "ccp_0019"])
        overrides.append(f"benchmark.annotated_photos={folder}")
    cfg = load_config(overrides)
    result = BenchmarkStage(stage_context(cfg, progress=False)).run(load_garment("tshirt"))
    report = json.loads((result.folder / "benchmark.json").read_text())
    rows = report["synthetic"]
    assert list(rows) == ["oracle", "bodyfit", "bodyfit+clothing", "universal+refine", "crnet-synthetic", "crnet-synthetic+refine"]
    # the truth's body and camera dressed by the synthesis solver: what is left is cloth the solver does not model
    # (here a drape of 0.2 simulated seconds, far from settled: 2-6 %)
    assert 0 < rows["oracle"]["error_2d_pct"]["mean"] < 10 and rows["oracle"]["vertex_error_mm"]["mean"] > 0
    for entry in rows.values():
        assert entry["photos"] == 2 and entry["detected"] >= 1
        assert 0 < entry["error_2d_pct"]["mean"] < 30 and 0 < entry["silhouette_iou"]["mean"] <= 1
        assert entry["seconds"] > 0 or entry is rows["oracle"]
    results = result.folder / "results" / report["set"]
    assert all(len(list((results / report["results_folders"][m]).glob("*.json"))) == 2 for m in rows)  # where each method's photos are
    table = (result.folder / "benchmark.md").read_text()
    assert "| crnet-synthetic+refine |" in table and "2D error %" in table
    assert (result.folder / "benchmark.png").is_file()
    clip = report["temporal_stability"]["rendered-00"]
    assert list(clip) == ["crnet-synthetic", "crnet-synthetic+refine"]
    assert all(row["retargeted"] >= 3 and row["stability"] >= 1.0 for row in clip.values())
    assert all(0 < row["error_2d_pct"] < 30 and row["vertex_error_mm"] > 0 for row in clip.values())  # per frame, vs the truth
    assert 0 < clip["crnet-synthetic+refine"]["single_photo_error_2d_pct"] < 30  # the same frames alone, as photos
    assert "Temporal stability" in table and "| rendered-00 |" in table
    if annotated:  # scored against the human masks, per method
        assert list(report["annotated"]) == [m for m in rows if m != "oracle"]  # no truth there
        for entry in report["annotated"].values():
            assert entry["photos"] == 2 and entry["detected"] == 2
            assert all(0 < entry[k]["mean"] <= 1 for k in ("garment_iou", "precision", "recall", "inside_person", "clothing_mask_iou"))
        assert "human-annotated garment and person masks" in table and "| precision |" in table
        assert (result.folder / "benchmark_annotated.png").is_file()

    # a rerun redoes nothing finished: no method runs; a lost result (a kill mid-photo) is redone alone
    def refuse(self, methods, image, detection, oracle=None):
        raise AssertionError(f"re-ran {methods}")

    monkeypatch.setattr(Methods, "run", refuse)
    again = BenchmarkStage(stage_context(cfg, progress=False)).run(load_garment("tshirt"))
    assert json.loads((again.folder / "benchmark.json").read_text())["synthetic"] == rows
    done = sorted((tmp_path / "tshirt" / "results").rglob("00001.json"))
    done[0].unlink()
    with pytest.raises(AssertionError, match=r"re-ran \['bodyfit'\]"):
        BenchmarkStage(stage_context(cfg, progress=False)).run(load_garment("tshirt"))


@pytest.mark.slow
@pytest.mark.skipif(not (SHARED / "garments-external").is_dir(), reason="../shared/garments-external is not present")
def test_an_imported_garment_is_benchmarked_and_a_missing_checkpoint_is_named(tmp_path, user_home):
    from typer.testing import CliRunner

    from garmentkit.cli.app import _register_commands, app

    _register_commands()
    obj = SHARED / "garments-external" / "female_casualsuit01" / "female_casualsuit01.obj"
    added = CliRunner().invoke(app, ["add-garment", str(obj), "--part", "top", "--name", "importedtop"])
    assert added.exit_code == 0, added.output
    cfg = load_config(["garment=importedtop", f"benchmark.dir={tmp_path}", "benchmark.num_images=1", "benchmark.size=256",
                       "benchmark.cloth.seconds=0.1", "benchmark.clips=0", "benchmark.methods=[bodyfit,crnet-synthetic]",
                       "benchmark.bodyfit.pose_iterations=20", "benchmark.bodyfit.silhouette_iterations=10"])
    result = BenchmarkStage(stage_context(cfg, progress=False)).run(load_garment("importedtop"))
    report = json.loads((result.folder / "benchmark.json").read_text())
    assert list(report["synthetic"]) == ["bodyfit"] and report["synthetic"]["bodyfit"]["photos"] == 1
    assert "crnet-synthetic" in report["unavailable"]  # no checkpoint yet: the table says how to get one
    assert "crnet-synthetic: left out" in (result.folder / "benchmark.md").read_text()
