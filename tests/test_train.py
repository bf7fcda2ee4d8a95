"""The train stage: overfitting a tiny set, exact checkpoint round trip and resume, refusal of
foreign or damaged checkpoints, a NaN stop that keeps the last good checkpoint, exact augmentation."""

from functools import partial
import json
import os
import shutil
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
import torch
from safetensors.torch import load_file

from garmentkit.camera import Camera, project
from garmentkit.components import load_body_model, load_garment, stage_context
from garmentkit.config import load_config
from garmentkit.data.shards import ShardSet
from garmentkit.data.torch_dataset import SyntheticDataset
from garmentkit.errors import BundleError, ConfigError, InputError
from garmentkit.synth.dataset import synthesize
from garmentkit.train import loop
from garmentkit.train.augment import Augmenter, mirror_map
from garmentkit.garment.bundle import load_bundle
from garmentkit.train.checkpoint import find_checkpoint, load_checkpoint, registered_checkpoint, save_checkpoint
from garmentkit.train.shipping import ship_checkpoint, shipped_size
from garmentkit.train.config import AugmentConfig
from garmentkit.evaluate.stage import EvaluateStage
from garmentkit.train.stage import TrainStage

TINY = ["garment=tshirt", "synth.num_samples=12", "synth.samples_per_shard=4", "synth.workers=1", "synth.resolution=64",
        "model.resolution=64", "model.pool_size=2", "model.basis_size=4", "train.batch_size=4", "train.validation_shards=1", "train.workers=0",
        "train.log_every=1", "train.validate_every=1000", "train.checkpoint_every=2", "train.threads=0"]
STILL = ["train.augment.rotation_deg=0", "train.augment.shift=0", "train.augment.zoom=[1,1]", "train.augment.flip=0"]


@pytest.fixture(scope="module")
def tiny(tmp_path_factory):
    """A 12-sample data set (3 shards) and an isolated user folder for checkpoints."""
    root = tmp_path_factory.mktemp("train")
    with pytest.MonkeyPatch.context() as patch:
        patch.setenv("GARMENTKIT_HOME", str(root / "home"))
        patch.setenv("GARMENTKIT_CACHE", str(root / "cache"))
        overrides = [*TINY, f"output_dir={root}"]
        cfg = load_config(overrides)
        bundle = load_garment("tshirt")
        synthesize(cfg, bundle, partial(load_body_model, cfg.body.model), progress=False)
        yield overrides, bundle, root


def run(overrides, bundle, *extra):
    cfg = load_config([*overrides, *extra])
    return TrainStage(stage_context(cfg, progress=False)).run(bundle)


def losses(folder: Path) -> list[float]:
    return [r["Ls_total"] for r in map(json.loads, (folder / "metrics.jsonl").read_text().splitlines()) if "Ls_total" in r]


def test_overfits_a_tiny_set(tiny):
    overrides, bundle, _ = tiny
    result = run(overrides, bundle, *STILL, "train.steps=120", "train.run=overfit", "train.checkpoint_every=120")
    curve = losses(result.folder)
    assert np.mean(curve[-10:]) < np.mean(curve[:3]) / 5  # L_s falls at least 5x
    assert (result.folder / "loss_curve.png").stat().st_size > 1000
    assert result.summary["error_2d_pct"] < 100 and np.isfinite(result.summary["vertex_error_mm"])


def test_checkpoint_round_trips_exactly(tiny, tmp_path):
    overrides, bundle, _ = tiny
    result = run(overrides, bundle, "train.steps=2", "train.run=roundtrip")
    model, meta = load_checkpoint(result.folder / "checkpoint", bundle)
    assert meta.step == 2 and meta.garment == "tshirt" and meta.vertex_count == bundle.output_size
    save_checkpoint(tmp_path / "copy", model, meta)
    again, _ = load_checkpoint(tmp_path / "copy", bundle)
    s = torch.rand(2, 17, 64, 64)
    assert torch.equal(model(s).delta, again(s).delta) and torch.equal(model(s).camera, again(s).camera)
    first, second = load_file(str(result.folder / "checkpoint/model.safetensors")), load_file(str(tmp_path / "copy/model.safetensors"))
    assert first.keys() == second.keys() and all(torch.equal(first[k], second[k]) for k in first)


def test_a_resumed_run_continues_where_it_stopped(tiny, monkeypatch):
    overrides, bundle, _ = tiny
    whole = run(overrides, bundle, "train.steps=4", "train.run=whole")
    real_save = loop.save_checkpoint

    def save_then_die(folder, model, meta, optimizer=None):
        real_save(folder, model, meta, optimizer)
        if meta.step == 2:
            raise KeyboardInterrupt  # killed right after the step-2 checkpoint

    monkeypatch.setattr(loop, "save_checkpoint", save_then_die)
    with pytest.raises(KeyboardInterrupt):
        run(overrides, bundle, "train.steps=4", "train.run=parts")
    monkeypatch.setattr(loop, "save_checkpoint", real_save)
    resumed = run(overrides, bundle, "train.steps=4", "train.run=parts")
    assert resumed.summary["resumed_from"] == 2 and resumed.summary["step"] == 4
    a, b = (load_file(str(r.folder / "checkpoint/model.safetensors")) for r in (whole, resumed))
    assert all(torch.allclose(a[k], b[k], atol=1e-6) for k in a)
    logged = [r["step"] for r in map(json.loads, (resumed.folder / "metrics.jsonl").read_text().splitlines()) if "Ls_total" in r]
    assert logged == [1, 2, 3, 4]  # the log of the killed run kept up to its checkpoint, then continued
    assert run(overrides, bundle, "train.steps=4", "train.run=parts").skipped  # finished: nothing to do


def test_a_run_can_start_from_another_runs_checkpoint(tiny):
    overrides, bundle, _ = tiny
    first = run(overrides, bundle, "train.steps=2", "train.run=first")
    started = run(overrides, bundle, "train.steps=2", "train.lr=0.00001", "train.run=second",
                  f"train.init={first.folder / 'checkpoint'}")
    (a, _), (b, _) = (load_checkpoint(r.folder / "checkpoint", bundle) for r in (first, started))
    assert all(torch.allclose(p, q, atol=1e-3) for p, q in zip(a.parameters(), b.parameters()))  # barely moved from the init
    starts = [[r["start"] for r in map(json.loads, (x.folder / "metrics.jsonl").read_text().splitlines()) if "start" in r]
              for x in (first, started)]
    assert starts == [["from scratch"], [f"continuing {first.folder / 'checkpoint'}"]]  # auto: no donor of this model shape
    with pytest.raises(ConfigError, match="other model"):
        run(overrides, bundle, "train.steps=2", "model.compressor_dim=64", "train.run=third", f"train.init={first.folder / 'checkpoint'}")


def test_foreign_and_damaged_checkpoints_are_refused(tiny, tmp_path):
    overrides, bundle, _ = tiny
    result = run(overrides, bundle, "train.steps=2", "train.run=refuse")
    copy = shutil.copytree(result.folder / "checkpoint", tmp_path / "ckpt")
    with pytest.raises(InputError, match="belongs to garment 'tshirt', not 'dress'"):
        load_checkpoint(copy, load_garment("dress"))
    meta = json.loads((copy / "checkpoint.json").read_text())
    (copy / "checkpoint.json").write_text(json.dumps({**meta, "vertex_count": 7}))
    with pytest.raises(InputError, match="outputs 7 vertices"):
        load_checkpoint(copy, bundle)
    (copy / "checkpoint.json").write_text(json.dumps(meta))
    data = (copy / "model.safetensors").read_bytes()
    (copy / "model.safetensors").write_bytes(data[: len(data) // 2])
    with pytest.raises(InputError, match="damaged or truncated"):
        load_checkpoint(copy, bundle)
    (copy / "checkpoint.json").write_text("{not json")
    with pytest.raises(InputError, match="checkpoint.json is unreadable"):
        load_checkpoint(copy, bundle)


def test_a_nan_loss_stops_and_keeps_the_last_good_checkpoint(tiny, monkeypatch):
    overrides, bundle, _ = tiny
    real = loop.supervised_loss
    calls = {"n": 0}

    def poisoned(*args, **kwargs):
        terms = real(*args, **kwargs)
        calls["n"] += 1
        if calls["n"] == 4:
            terms["total"] = terms["total"] * float("nan")
        return terms

    monkeypatch.setattr(loop, "supervised_loss", poisoned)
    with pytest.raises(loop.TrainingError, match="became nan at step 3.*step 2"):
        run(overrides, bundle, "train.steps=6", "train.run=nan")
    (folder,) = Path(os.environ["GARMENTKIT_HOME"]).glob("checkpoints/tshirt/*/nan-*")
    assert json.loads((folder / "checkpoint/checkpoint.json").read_text())["step"] == 2


def test_a_checkpoint_ships_inside_a_copy_of_its_bundle(tiny, tmp_path):
    overrides, bundle, root = tiny
    result = run(overrides, bundle, "train.steps=2", "train.run=ship")
    copy = load_bundle(shutil.copytree(bundle.path, tmp_path / "tshirt"))
    shipped = ship_checkpoint(result.folder / "checkpoint", copy)
    assert shipped.spec.checkpoint == "checkpoint"
    assert sorted(p.name for p in shipped.file("checkpoint").iterdir()) == ["checkpoint.json", "model.safetensors"]
    assert registered_checkpoint("tshirt") is None and find_checkpoint(shipped) == shipped.file("checkpoint")
    model, meta = load_checkpoint(find_checkpoint(shipped), shipped)
    assert meta.step == 2 and shipped_size(shipped) > 0
    assert sorted(p.name for p in tmp_path.iterdir()) == ["tshirt"]  # no staging folder left behind
    dress = load_bundle(shutil.copytree(load_garment("dress").path, tmp_path / "dress"))
    with pytest.raises(InputError, match="belongs to garment 'tshirt'"):
        ship_checkpoint(result.folder / "checkpoint", dress)
    assert load_bundle(tmp_path / "dress").spec == dress.spec  # untouched
    cli = subprocess.run([sys.executable, "-m", "garmentkit", "ship-checkpoint", "garment=tshirt"], capture_output=True, text=True,
                         env={**os.environ, "GARMENTKIT_HOME": str(root / "empty-home")}, timeout=120)
    assert cli.returncode != 0 and cli.stderr.strip().splitlines() == [
        "error: garment 'tshirt' has no registered checkpoint; run `garmentkit pipeline garment=tshirt` or pass --checkpoint DIR"]


def test_bad_input_is_one_line(tiny, tmp_path):
    overrides, bundle, root = tiny
    with pytest.raises(InputError, match="no synthetic data set at .*garmentkit synthesize"):
        run([*overrides, f"output_dir={tmp_path}"], bundle, "train.steps=2")
    with pytest.raises(ConfigError, match="train.real_images"):
        run(overrides, bundle, "train=full")
    (tmp_path / "photos").mkdir()
    (tmp_path / "photos" / "blank.png").write_bytes(b"not an image")
    with pytest.raises(InputError, match="no usable person"):
        run(overrides, bundle, "train=contact", f"train.real_images={tmp_path / 'photos'}", "train.steps=2")


def test_augmentation_is_exact_for_the_targets(tiny):
    overrides, bundle, _ = tiny
    shards = ShardSet.open(next((tiny[2] / "synth" / "tshirt").iterdir()), bundle)
    data = SyntheticDataset(shards, 64, inputs="encode")
    batch = {k: torch.stack([data[i][k] for i in range(4)]) for k in data[0]}
    template = torch.from_numpy(bundle.vertices)
    for flip in (0.0, 1.0):
        augment = Augmenter(AugmentConfig(rotation_deg=20.0, shift=0.1, zoom=[0.8, 1.2], flip=flip), template,
                            torch.from_numpy(mirror_map(bundle.vertices)))
        out = augment(batch, torch.Generator().manual_seed(3))
        uv = project(template + out["delta"], Camera.from_vector(out["camera"]))
        error = (uv - out["garment_uv"]).norm(dim=-1)
        assert float(error.max()) < (1e-4 if flip == 0 else 0.02)  # a flip is exact up to the template's asymmetry


@pytest.mark.slow
def test_torchrun_two_cpu_processes(tiny):
    overrides, bundle, _ = tiny
    torchrun = Path(sys.executable).with_name("torchrun")
    env = dict(os.environ)
    result = subprocess.run([str(torchrun), "--standalone", "--nproc_per_node", "2", "-m", "garmentkit", "train", *overrides,
                             "train.steps=4", "train.run=ddp"], capture_output=True, text=True, env=env, timeout=600)
    assert result.returncode == 0, result.stderr[-2000:]
    assert "trained: 4 steps" in result.stdout


@pytest.mark.slow
def test_full_training_uses_real_photos(tiny, tmp_path):
    """``train=full``: real batches (photos detected once, cached) add L_c and L_d to the log."""
    overrides, bundle, _ = tiny
    source = Path(__file__).resolve().parents[2] / "shared" / "realdata-train" / "images"
    photos = sorted(source.glob("*.jpg"))[:3] if source.is_dir() else []
    if not photos:
        pytest.skip("shared/realdata-train/images is not beside the checkout")
    folder = tmp_path / "photos"
    folder.mkdir()
    for photo in photos:
        shutil.copyfile(photo, folder / photo.name)
    (folder / "notes.txt").write_text("not an image: ignored")
    result = run(overrides, bundle, "train=full", f"train.real_images={folder}", "train.real_every=1", "train.real_batch_size=2",
                 "train.steps=3", "train.run=full")
    records = [json.loads(line) for line in (result.folder / "metrics.jsonl").read_text().splitlines()]
    logged = [r for r in records if "Lc" in r]
    assert len(logged) == 3 and all(np.isfinite(r["Lc"]) and np.isfinite(r["Ld"]) and r["Ld"] > 0 for r in logged)
    evaluated = EvaluateStage(stage_context(load_config([*overrides, "train=full", f"train.real_images={folder}", "train.real_every=1",
                                                         "train.real_batch_size=2", "train.steps=3", "train.run=full",
                                                         f"evaluate.real_images={folder}"]), progress=False)).run(bundle)
    real = evaluated.summary["real"]
    assert real["photos"] == 3 and set(real["per_photo"]) == {p.name for p in photos}
    assert all(0 < v["Ld_pct"] < 100 and 0 <= v["Lc_pct"] < 200 for v in real["per_photo"].values())
    assert "real photos" in (evaluated.folder / "evaluation.md").read_text()


def test_another_garments_checkpoint_gives_its_encoder_and_camera_head(tmp_path):
    from garmentkit.model.config import ModelConfig
    from garmentkit.model.crnet import CRNet
    from garmentkit.train.start import init_folder, start_model

    cfg, dress, shipped = ModelConfig(), load_garment("dress"), {g: find_checkpoint(load_garment(g)) for g in ("tshirt", "sleeveless")}
    checkpoint_of = shipped.get
    assert init_folder("auto", "dress", checkpoint_of, cfg) == shipped["tshirt"]
    assert init_folder("auto", "tshirt", checkpoint_of, cfg) == shipped["sleeveless"]  # never its own weights
    assert init_folder("auto", "dress", checkpoint_of, ModelConfig(resolution=64, pool_size=2)) is None  # other model: scratch
    assert init_folder("", "dress", checkpoint_of, cfg) is None
    assert init_folder("sleeveless", "dress", checkpoint_of, cfg) == shipped["sleeveless"]
    with pytest.raises(ConfigError, match="garment 'dress' has no checkpoint"):
        init_folder("dress", "tshirt", checkpoint_of, cfg)

    def unknown(name):
        raise BundleError(f"unknown garment '{name}'")

    with pytest.raises(ConfigError, match="train.init=nosuch: not a checkpoint folder, and unknown garment 'nosuch'"):
        init_folder("nosuch", "dress", unknown, cfg)

    torch.manual_seed(0)
    fresh = CRNet(cfg, dress.output_size)
    begun = start_model(shipped["tshirt"], dress, cfg, lambda: fresh)
    donor, _ = load_checkpoint(shipped["tshirt"], load_garment("tshirt"))
    assert begun.how == "transferred" and "encoder and camera head from" in begun.describe()
    ours, theirs = begun.model.state_dict(), donor.state_dict()
    body_reading = [k for k in ours if k.startswith(("encoder.", "camera_head."))]
    assert body_reading and all(torch.equal(ours[k], theirs[k]) for k in body_reading)
    assert ours["deformation_head.mlp.0.weight"].shape == theirs["deformation_head.mlp.0.weight"].shape
    assert begun.model.deformation_head.vertex_count == dress.output_size != donor.deformation_head.vertex_count
    with pytest.raises(ConfigError, match="other model"):
        start_model(shipped["tshirt"], dress, ModelConfig(compressor_dim=64), lambda: CRNet(ModelConfig(compressor_dim=64), dress.output_size))


def test_a_run_from_another_garments_checkpoint_keeps_its_frozen_encoder(tiny, tmp_path):
    overrides, bundle, _ = tiny
    first = run(overrides, bundle, "train.steps=2", "train.run=donor")
    donor = shutil.copytree(first.folder / "checkpoint", tmp_path / "donor")
    meta = json.loads((donor / "checkpoint.json").read_text())
    (donor / "checkpoint.json").write_text(json.dumps({**meta, "garment": "other"}))  # as if trained for another garment
    started = run(overrides, bundle, "train.steps=2", "train.run=borrowed", "train.transfer_lr=0", f"train.init={donor}")
    (a, _), (b, _) = (load_checkpoint(r.folder / "checkpoint", bundle) for r in (first, started))
    body_reading = [(name, p) for name, p in b.named_parameters() if name.startswith(("encoder.", "camera_head."))]
    theirs = dict(a.named_parameters())
    assert body_reading and all(torch.equal(p, theirs[name]) for name, p in body_reading)  # frozen at share 0
    assert b.deformation_head.mlp[-1].weight.abs().sum() > 0  # the fresh head (zero-initialised output) trained
    record = json.loads((started.folder / "metrics.jsonl").read_text().splitlines()[0])
    assert record == {"step": 0, "start": f"encoder and camera head from {donor}, a fresh deformation head"}
