"""The universal model: body-only samples, the one input encoding both sides share (the seam),
training that resumes exactly, the shipped checkpoint, the body fit from a prediction, and retargeting
a garment that has no checkpoint of its own."""

import json
from pathlib import Path

import cv2
import numpy as np
import pytest
import torch

import garmentkit
from garmentkit import body2d, components
from garmentkit.body.poses import PoseSampler
from garmentkit.camera import to_pixels
from garmentkit.config import load_config
from garmentkit.config_checks import updated
from garmentkit.errors import ConfigError
from garmentkit.retargeting import retargeter
from garmentkit.retargeting.export import export
from garmentkit.universal import inputs
from garmentkit.universal.model import SHIPPED, load_universal, read_universal_meta
from garmentkit.universal.run import plan
from garmentkit.universal.samples import BodySampleMaker, load_shards, make_shards
from garmentkit.universal import train as train_module
from garmentkit.universal.train import UniversalTrainer, encode_batch, validation_errors

ASTRONAUT = Path(garmentkit.__file__).parent / "assets" / "astronaut.jpg"
SMALL = ["universal.num_samples=96", "universal.samples_per_shard=32", "universal.workers=1", "universal.steps=40",
         "universal.checkpoint_every=20", "universal.batch_size=32"]


@pytest.fixture(scope="module")
def small(tmp_path_factory, body):
    """A 3-shard sample set (1 for validation) made once, and its config."""
    root = tmp_path_factory.mktemp("universal")
    cfg = load_config([*SMALL, f"universal.dir={root}"])
    p = plan(cfg)
    assert sum(make_shards(cfg, lambda: body, p.samples, p.shards)) == 96
    return cfg, p


def test_samples_are_pure_functions_of_their_index(small, body):
    cfg, p = small
    again = BodySampleMaker(body, cfg).make(32, 32)  # shard 1, made again in another process's order
    stored = load_shards(p.samples, [1])
    for key, value in again.items():
        np.testing.assert_array_equal(value, stored[key], err_msg=key)


def test_seen_keypoints_lie_on_the_rendered_person(small):
    """Keypoints and mask come from the same camera: seen keypoints fall on (or a pixel from) the mask."""
    cfg, p = small
    data, size = load_shards(p.samples, p.shards), cfg.universal.render_size
    masks = np.unpackbits(data["mask"], axis=1).reshape(-1, size, size)
    grown = torch.nn.functional.max_pool2d(torch.from_numpy(masks).float()[:, None], 5, 1, 2)[:, 0].numpy() > 0
    pixels = np.clip(to_pixels(torch.from_numpy(data["uv"]), size).numpy().astype(int), 0, size - 1)
    on = grown[np.arange(len(masks))[:, None], pixels[..., 1], pixels[..., 0]]
    assert data["seen"].mean() > 0.6 and on[data["seen"]].mean() > 0.97


def test_a_photo_and_a_sample_of_the_same_person_encode_alike(small):
    """The seam: a sample turned into the ``Body2D`` a photo's front end makes (keypoint pixels with the
    detector's visibility, the person mask) gives the training batch's input, keypoints and mask."""
    cfg, p = small
    data, size = load_shards(p.samples, p.shards[:1]), cfg.universal.render_size
    batch = encode_batch(data, np.arange(4), cfg.universal, list(range(len(data["angles"][0]))))
    for i in range(4):
        pixels = to_pixels(torch.from_numpy(data["uv"][i]), size).numpy()
        mask = np.unpackbits(data["mask"][i]).reshape(size, size).astype(bool)
        photo = body2d.Body2D(pixels.astype(np.float32), data["seen"][i].astype(np.float32), size, mask)
        keypoints, pooled = inputs.of_body(photo, cfg.universal.mask_size)
        torch.testing.assert_close(keypoints[0], batch["keypoints"][i], atol=1e-5, rtol=0)
        torch.testing.assert_close(pooled[0], batch["mask"][i], atol=1e-6, rtol=0)


class Killed(Exception):
    pass


def test_training_lowers_the_loss_and_resumes_exactly(small, body, tmp_path, monkeypatch):
    """A run killed after its first checkpoint and started again ends with the weights of a run
    that was never interrupted."""
    cfg, p = small
    whole = UniversalTrainer(cfg, body, p.samples, p.shards, tmp_path / "whole", progress=False).run()
    saved = train_module.save_universal

    def save_then_die(folder, model, optimizer=None):
        saved(folder, model, optimizer)
        raise Killed

    monkeypatch.setattr(train_module, "save_universal", save_then_die)
    with pytest.raises(Killed):
        UniversalTrainer(cfg, body, p.samples, p.shards, tmp_path / "split", progress=False).run()
    monkeypatch.setattr(train_module, "save_universal", saved)
    resumed = UniversalTrainer(cfg, body, p.samples, p.shards, tmp_path / "split", progress=False).run()
    assert resumed.step == whole.step == 40
    first, last = (load_universal(r.checkpoint).state_dict() for r in (whole, resumed))
    for key in first:
        torch.testing.assert_close(first[key], last[key], msg=key)
    log = [json.loads(line) for line in (tmp_path / "whole" / "metrics.jsonl").read_text().splitlines()]
    losses = [r["Ls_total"] for r in log if "Ls_total" in r]
    assert len(losses) == 4 and losses[-1] < losses[0]
    assert len([r for r in log if "val_error_2d_pct" in r]) == 2
    assert (tmp_path / "whole" / "loss_curve.png").stat().st_size > 0


def test_shipped_model_reads_bodies_it_never_trained_on(small, body):
    """The shipped checkpoint is small and, on samples of a seed it never saw, puts the predicted
    body's keypoints within a few % of the crop (what its own validation reports)."""
    size = sum(f.stat().st_size for f in SHIPPED.iterdir())
    meta = read_universal_meta(SHIPPED)
    assert size < 20e6 and meta.samples >= 50_000
    unseen = updated(small[0], {"universal": {"seed": 4_321}})
    data = BodySampleMaker(body, unseen).make(0, 64)
    errors = validation_errors(load_universal(), data, unseen.universal, body, PoseSampler(body, unseen.synth.pose))
    assert errors["error_2d_pct"] < 6.0 and errors["yaw_median_deg"] < 15.0, errors


def test_config_rejects_a_bad_use():
    with pytest.raises(ConfigError, match="universal.use"):
        load_config(["universal.use=sometimes"])


def test_a_garment_without_a_checkpoint_is_retargeted_by_the_universal_model(monkeypatch, tmp_path):
    """``universal.use=auto``: no checkpoint -> the universal model; the garment is draped on its body,
    refinement lowers L_c, and result.json says which model served."""
    monkeypatch.setattr(retargeter, "find_checkpoint", lambda bundle: None)
    cfg = load_config(["garment=sleeveless"])
    fitter = components.retargeter(cfg)
    assert fitter.predictor.name == "universal" and fitter.checkpoint == SHIPPED
    image = cv2.cvtColor(cv2.imread(str(ASTRONAUT)), cv2.COLOR_BGR2RGB)
    result = fitter.run(image)
    assert result.model == "universal" and result.refined and set(result.seconds) >= {"detect", "universal", "bodyfit", "refine"}
    assert result.after["Lc_pct"] < min(result.before["Lc_pct"], 2.0)
    # the feed-forward garment is the solver's drape of a body: rigid-ish, no torn edges
    assert result.before["edge_change_pct"] < 15
    done = export(result.state(), fitter.bundle, cfg.export, cfg.loss, tmp_path / "out", None)
    assert json.loads((done.folder / "result.json").read_text())["measures"]["model"] == "universal"


def test_a_clip_of_a_garment_without_a_checkpoint_runs_frame_by_frame(monkeypatch):
    """The video path on the universal model: every frame draped afresh (no warm start from a
    previous frame's drape), one fit per frame (the smoothing window off, which would average the
    mirrored frame's garment with its neighbours')."""
    monkeypatch.setattr(retargeter, "find_checkpoint", lambda bundle: None)
    fitter = garmentkit.load("tshirt", overrides=["video.warm_start=heads", "video.smooth_sigma=0"])
    assert fitter.retargeter.predictor.name == "universal"
    image = cv2.cvtColor(cv2.imread(str(ASTRONAUT)), cv2.COLOR_BGR2RGB)
    fits = list(fitter.clip([image, image[:, ::-1].copy(), image]))
    assert len(fits) == 3 and all(f is not None and f.retargeted.model == "universal" for f in fits)
    # the mirrored frame is fitted on its own: its garment is not the first frame's
    assert np.abs(fits[1].vertices - fits[0].vertices).max() > 0.01


def test_a_missing_or_damaged_universal_checkpoint_is_one_clear_error(tmp_path):
    from garmentkit.errors import InputError
    import shutil

    with pytest.raises(InputError, match="is not a universal-model checkpoint"):
        load_universal(tmp_path)
    damaged = shutil.copytree(SHIPPED, tmp_path / "damaged")
    (damaged / "model.safetensors").write_bytes((SHIPPED / "model.safetensors").read_bytes()[:1000])
    with pytest.raises(InputError, match="damaged or truncated"):
        load_universal(damaged)


def test_auto_takes_the_universal_model_for_the_garments_it_prefers(tmp_path):
    """``universal.prefer`` (longsleeve, where the benchmark showed it better) overrides the garment's
    own checkpoint under ``auto``; an explicit checkpoint, or ``prefer=[]``, keeps CRNet."""
    bundle = components.load_garment("longsleeve")
    shipped = bundle.file(bundle.spec.checkpoint)
    assert components.retargeter(load_config(["garment=longsleeve"])).predictor.name == "universal"
    assert components.retargeter(load_config(["garment=longsleeve", "universal.prefer=[]"])).predictor.name == "crnet"
    assert components.retargeter(load_config(["garment=longsleeve"]), shipped).predictor.name == "crnet"
