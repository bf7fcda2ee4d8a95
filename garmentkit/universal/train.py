"""Training the universal model on body-only samples (``universal.samples``).

Deterministic given the config: step ``n`` draws its batch and augmentation from a generator seeded
by (seed, rank, n), so a resumed run (from the last atomic checkpoint, with Adam's moments) takes the
batches the killed one would have taken. Under ``torchrun`` every process draws its own batches and
the model is wrapped in ``DistributedDataParallel``; only rank 0 writes.

Loss: the fitted pose angles and the shape in units of their training spread (mean squared), the
camera terms of CRNet's L_s (``model.losses.camera_terms``) and the true body's keypoints projected
by the predicted camera against their image points (``loss.projection_scale``). Validation (the last
``universal.validation_shards`` shards, no augmentation): the predicted body's keypoints seen by the
predicted camera against the true image points (``val_error_2d_pct``, % of the crop side, through the
body model), the same with the true body (camera alone), angle and shape errors, yaw error.
"""

import hashlib
import json
import math
import os
import time
from dataclasses import asdict, dataclass
from pathlib import Path

import numpy as np
import torch
import torch.distributed as dist
import torch.nn.functional as F
from tqdm import tqdm

from garmentkit import body2d
from garmentkit.body.model import BodyModel
from garmentkit.body.poses import PoseSampler
from garmentkit.camera import Camera, project
from garmentkit.errors import GarmentkitError
from garmentkit.model.crnet import camera_statistics
from garmentkit.model.losses import camera_terms, camera_weights
from garmentkit.train.checkpoint import load_optimizer_state
from garmentkit.train.curve import write_loss_curve
from garmentkit.train.metrics_log import append_record, trim_log
from garmentkit.universal import inputs
from garmentkit.universal.bodyfit import MODE_SUFFIX
from garmentkit.universal.model import MODEL_FILE, UniversalMeta, UniversalNet, load_universal, read_universal_meta, save_universal
from garmentkit.universal.samples import load_shards

CHECKPOINT, METRICS_FILE, CURVE_FILE = "checkpoint", "metrics.jsonl", "loss_curve.png"
#: Validation samples whose predicted bodies go through the body model (the rest: camera metrics only).
BODY_CHECKS = 500
LOG_EVERY = 10


@dataclass
class UniversalRun:
    folder: Path
    checkpoint: Path
    step: int
    validation: dict[str, float]
    skipped: bool = False


def run_hash(cfg, samples: int) -> str:
    """A short hash of what shapes a run: the universal section (less step counts and machine
    settings), the loss scales, the sample folder's hash and the number of samples."""
    u = {k: v for k, v in asdict(cfg.universal).items() if k not in ("steps", "checkpoint_every", "workers", "dir", "checkpoint", "use", "bodyfit")}
    key = {"universal": u, "loss": asdict(cfg.loss), "samples": samples, "body": cfg.body.model}
    return hashlib.sha256(json.dumps(key, sort_keys=True).encode()).hexdigest()[:8]


def encode_batch(data: dict[str, np.ndarray], index: np.ndarray, u, fitted_index: list[int],
                 generator: torch.Generator | None = None) -> dict[str, torch.Tensor]:
    """The model's inputs and the targets of samples ``index`` of ``data`` (``load_shards``; ``u``
    the universal section); augmented when ``generator`` is given."""
    size = u.render_size
    uv = torch.from_numpy(data["uv"][index])
    seen = torch.from_numpy(data["seen"][index])
    mask = torch.from_numpy(np.unpackbits(data["mask"][index], axis=1).reshape(len(index), size, size))
    if generator is not None:
        noisy = uv + u.keypoint_noise * torch.randn(uv.shape, generator=generator)
        seen = seen & (torch.rand(seen.shape, generator=generator) >= u.keypoint_drop)
        grow = torch.rand(len(index), generator=generator) < u.mask_dilate
        dilated = F.max_pool2d(mask.float()[:, None], 3, stride=1, padding=1)[:, 0].bool()
        mask = torch.where(grow[:, None, None], dilated, mask)
        uv = noisy
    return {"keypoints": inputs.keypoint_vector(uv, seen), "mask": inputs.pooled_mask(mask, u.mask_size),
            "angles": torch.from_numpy(data["angles"][index][:, fitted_index]), "shape": torch.from_numpy(data["shape"][index]),
            "camera": torch.from_numpy(data["camera"][index]), "keypoints3d": torch.from_numpy(data["keypoints3d"][index]),
            "uv": torch.from_numpy(data["uv"][index]), "seen": torch.from_numpy(data["seen"][index])}


@torch.no_grad()
def validation_errors(model: UniversalNet, data: dict[str, np.ndarray], u, body: BodyModel, poses: PoseSampler) -> dict[str, float]:
    """The model's errors on ``data`` without augmentation (see the module docstring)."""
    index = np.arange(len(data["uv"]))
    batch = encode_batch(data, index, u, model.fitted_index.tolist())
    out = model(batch["keypoints"], batch["mask"])
    seen, errors = batch["seen"].float(), {}
    camera_only = (project(batch["keypoints3d"], Camera.from_vector(out.camera)) - batch["uv"]).norm(dim=-1)
    errors["camera_only_2d_pct"] = float((camera_only * seen).sum() / seen.sum()) * 50
    checks = index[:BODY_CHECKS]
    state = body.forward(poses.transforms(out.angles[checks]), out.shape[checks].clamp(0.0, 1.0))
    keypoints = body2d.body_keypoints_3d(state.keypoints, list(body.keypoint_names))
    error = (project(keypoints, Camera.from_vector(out.camera[checks])) - batch["uv"][checks]).norm(dim=-1)
    errors["error_2d_pct"] = float((error * seen[checks]).sum() / seen[checks].sum()) * 50
    errors["angle_rmse_deg"] = float((out.angles[:, model.fitted_index] - batch["angles"]).square().mean().sqrt())
    errors["shape_rmse"] = float((out.shape - batch["shape"]).square().mean().sqrt())
    yaw = torch.remainder(out.camera[:, 0] - batch["camera"][:, 0] + math.pi, 2 * math.pi) - math.pi
    errors["yaw_median_deg"] = float(yaw.abs().median().rad2deg())
    return errors


class UniversalTrainer:
    """One training run on the shards ``shards`` of ``samples_dir``, into ``folder``."""

    def __init__(self, cfg, body: BodyModel, samples_dir: Path, shards: list[int], folder: Path, progress: bool = True) -> None:
        self.cfg, self.u, self.body, self.progress = cfg, cfg.universal, body, progress
        self.poses = PoseSampler(body, cfg.synth.pose)
        self.rank, self.world = int(os.environ.get("RANK", 0)), int(os.environ.get("WORLD_SIZE", 1))
        split = len(shards) - self.u.validation_shards
        self.train_data = load_shards(samples_dir, shards[:split])
        self.val_data = load_shards(samples_dir, shards[split:])
        self.folder = Path(folder)
        names = list(self.poses.angle_names)
        self.fitted = [n for n in names if not n.endswith(MODE_SUFFIX)]
        self.fitted_index = [names.index(n) for n in self.fitted]

    def _fresh_model(self) -> UniversalNet:
        meta = UniversalMeta(mask_size=self.u.mask_size, hidden=list(self.u.hidden), angle_names=list(self.poses.angle_names),
                             fitted_angles=self.fitted, shape_names=list(self.body.shape_names), body_model=self.cfg.body.model,
                             samples=len(self.train_data["uv"]), config={"universal": asdict(self.u)})
        with torch.random.fork_rng():
            torch.manual_seed(int(self.cfg.seed))
            model = UniversalNet(meta)
        model.set_normalisation(self.train_data["angles"][:, self.fitted_index], self.train_data["shape"])
        model.camera_head.set_normalisation(*camera_statistics(self.train_data["camera"]))
        return model

    def loss(self, model, batch: dict[str, torch.Tensor]) -> tuple[torch.Tensor, dict[str, float]]:
        out = model(batch["keypoints"], batch["mask"])
        core = model.module if hasattr(model, "module") else model
        angles_z, shape_z = core.normalised(batch["angles"], batch["shape"])
        loss_cfg = self.cfg.loss
        terms = {"angles_z": (out.angles_z - angles_z).square().mean(), "shape_z": (out.shape_z - shape_z).square().mean(),
                 **camera_terms(out.camera, out.yaw_sincos, batch["camera"], loss_cfg)}
        seen = batch["seen"].float()
        squared = (project(batch["keypoints3d"], Camera.from_vector(out.camera)) - batch["uv"]).square().sum(-1)
        terms["projection"] = (squared * seen).sum() / seen.sum().clamp(min=1) / loss_cfg.projection_scale**2
        weights = {"angles_z": 1.0, "shape_z": 1.0, "projection": loss_cfg.projection_weight, **camera_weights(loss_cfg)}
        total = sum(weights[k] * terms[k] for k in weights)
        return total, {"Ls_total": float(total.detach()), **{k: float(v.detach()) for k, v in terms.items()}}

    def batch(self, data: dict[str, np.ndarray], index: np.ndarray, generator: torch.Generator | None) -> dict[str, torch.Tensor]:
        return encode_batch(data, index, self.u, self.fitted_index, generator)

    def validate(self, model: UniversalNet) -> dict[str, float]:
        model.eval()
        errors = validation_errors(model, self.val_data, self.u, self.body, self.poses)
        model.train()
        return errors

    def run(self) -> UniversalRun:
        u = self.u
        checkpoint = self.folder / CHECKPOINT
        start, validation = 0, {}
        if (checkpoint / MODEL_FILE).is_file():
            meta = read_universal_meta(checkpoint)
            if meta.step >= u.steps:
                return UniversalRun(self.folder, checkpoint, meta.step, meta.metrics, skipped=True)
            model, start, validation = load_universal(checkpoint), meta.step, meta.metrics
        else:
            model = self._fresh_model()
        model.train()
        optimizer = torch.optim.Adam(model.parameters(), lr=u.lr)
        if start:
            load_optimizer_state(checkpoint, optimizer)
        self._trim_log(start)
        wrapped = model
        if self.world > 1:
            if not dist.is_initialized():
                dist.init_process_group("gloo")
            wrapped = torch.nn.parallel.DistributedDataParallel(model)
        count = len(self.train_data["uv"])
        bar = tqdm(total=u.steps, initial=start, desc="train universal", unit="step", disable=not self.progress or self.rank != 0,
                   dynamic_ncols=True)
        tick = time.perf_counter()
        for step in range(start, u.steps):
            generator = torch.Generator().manual_seed((int(self.cfg.seed) * 7919 + self.rank) * 10_000_019 + step)
            index = torch.randint(count, (u.batch_size,), generator=generator).numpy()
            for group in optimizer.param_groups:
                group["lr"] = u.lr * 0.5 * (1 + math.cos(math.pi * step / u.steps))
            loss, logged = self.loss(wrapped, self.batch(self.train_data, index, generator))
            if not torch.isfinite(loss):
                raise GarmentkitError(f"the universal model's loss became {float(loss)} at step {step}; the last good checkpoint "
                                      f"is kept in {checkpoint}; try a lower universal.lr")
            optimizer.zero_grad(set_to_none=True)
            loss.backward()
            optimizer.step()
            bar.update(1)
            bar.set_postfix({"loss": f"{logged['Ls_total']:.3g}"}, refresh=False)
            done = step + 1
            if self.rank == 0 and done % LOG_EVERY == 0:
                self._log({"step": done, "samples_per_s": round(LOG_EVERY * u.batch_size / (time.perf_counter() - tick), 1), **logged})
                tick = time.perf_counter()
            if self.rank == 0 and (done % u.checkpoint_every == 0 or done == u.steps):
                validation = self.validate(model)
                model.meta.step, model.meta.metrics = done, validation
                self._log({"step": done, **{f"val_{k}": v for k, v in validation.items()}})
                bar.write(f"step {done}: validation " + ", ".join(f"{k} {v:.3g}" for k, v in validation.items()))
                save_universal(checkpoint, model, optimizer)
                write_loss_curve(self.folder / METRICS_FILE, self.folder / CURVE_FILE, "universal")
        bar.close()
        return UniversalRun(self.folder, checkpoint, u.steps, validation)

    def _log(self, record: dict) -> None:
        append_record(self.folder / METRICS_FILE, record)

    def _trim_log(self, step: int) -> None:
        if self.rank == 0:
            trim_log(self.folder / METRICS_FILE, step)
