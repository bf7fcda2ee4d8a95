"""The training loop: synthetic batches (L_s) alternating with real ones (L_c, L_d), validation on
held-out shards, atomic resumable checkpoints, a metrics log and a loss curve.

Deterministic given the config: epoch ``e`` visits the training samples in the order of a generator
seeded by (seed, e), and the augmentation and real-photo draws of step ``n`` come from generators
seeded by (seed, n), so a resumed run takes exactly the batches the killed one would have taken.
Under ``torchrun`` each process takes every ``world``-th sample of that order and the model is
wrapped in ``DistributedDataParallel``; only rank 0 writes.
"""

import hashlib
import json
import math
import os
import time
from collections.abc import Callable
from dataclasses import asdict, dataclass, field
from pathlib import Path

import numpy as np
import torch
import torch.distributed as dist
from torch.utils.data import DataLoader, Sampler
from tqdm import tqdm

from garmentkit import metrics
from garmentkit.camera import Camera, project
from garmentkit.data.shards import ShardSet
from garmentkit.data.torch_dataset import SyntheticDataset
from garmentkit.errors import GarmentkitError
from garmentkit.frontend.detect import Frontend
from garmentkit.garment.bundle import GarmentBundle
from garmentkit.model.basis import fit_deformation_basis
from garmentkit.model.crnet import CRNet, camera_statistics
from garmentkit.model.losses import supervised_loss
from garmentkit.model.photo_losses import PhotoLosses, PhotoTargets
from garmentkit.train.augment import Augmenter, mirror_map
from garmentkit.train.checkpoint import (CheckpointMeta, load_checkpoint, load_optimizer_state, read_meta, run_dir,
                                         save_checkpoint, template_digest)
from garmentkit.train.curve import write_loss_curve
from garmentkit.train.metrics_log import append_record, trim_log
from garmentkit.train.real import RealImages
from garmentkit.train.start import BODY_READING_PARTS, CheckpointOf, init_folder, start_model

CHECKPOINT = "checkpoint"
METRICS_FILE, CURVE_FILE = "metrics.jsonl", "loss_curve.png"
#: ΔM samples the deformation basis is fitted on.
BASIS_SAMPLES = 2000


class TrainingError(GarmentkitError):
    """Training cannot go on (e.g. the loss became NaN); the last good checkpoint is kept."""


@dataclass
class TrainResult:
    """Where the run lives, how far it got and its last validation."""

    folder: Path
    checkpoint: Path
    step: int
    validation: dict[str, float] = field(default_factory=dict)
    resumed_from: int = 0
    skipped: bool = False


class EpochSampler(Sampler[int]):
    """Indices of epoch ``epoch`` (a permutation seeded by (seed, epoch)) from ``start`` on, every
    ``world``-th one for this ``rank``."""

    def __init__(self, count: int, seed: int, epoch: int, start: int = 0, rank: int = 0, world: int = 1) -> None:
        order = torch.randperm(count, generator=torch.Generator().manual_seed(seed * 1_000_003 + epoch))
        self.indices = order[rank::world][start:].tolist()

    def __iter__(self):
        return iter(self.indices)

    def __len__(self) -> int:
        return len(self.indices)


def _generator(seed: int, step: int, stream: int) -> torch.Generator:
    return torch.Generator().manual_seed((seed * 7919 + stream) * 10_000_019 + step)


def run_hash(cfg, samples: int) -> str:
    """A short hash of what shapes a run: the model, loss and train sections (less step counts and
    machine settings), the seed and the data set's size (its hash leaves ``num_samples`` out)."""
    train = {k: v for k, v in asdict(cfg.train).items()
             if k not in ("steps", "validate_every", "checkpoint_every", "log_every", "workers", "device", "threads")}
    key = {"model": asdict(cfg.model), "loss": asdict(cfg.loss),
           "train": train, "seed": int(cfg.seed), "samples": int(samples)}
    return hashlib.sha256(json.dumps(key, sort_keys=True).encode()).hexdigest()[:8]


def _device(name: str) -> torch.device:
    if name == "auto":
        return torch.device("cuda" if torch.cuda.is_available() else "cpu")
    if name == "cuda" and not torch.cuda.is_available():
        raise GarmentkitError("train.device=cuda but no CUDA device is available")
    return torch.device(name)


class Trainer:
    """One training run of CRNet for ``bundle`` on the finished shards in ``shards``."""

    def __init__(self, cfg, bundle: GarmentBundle, shards: ShardSet, frontend: Callable[[], Frontend], progress: bool = True,
                 checkpoint_of: CheckpointOf = lambda garment: None) -> None:
        """``cfg``: the typed config; ``frontend()``: the front end for ``train.real_images`` (built only if needed);
        ``checkpoint_of(name)``: the checkpoint a garment name in ``train.init`` stands for (``garmentkit.train.start``)."""
        self.cfg, self.bundle, self.progress = cfg, bundle, progress
        self.checkpoint_of = checkpoint_of
        self.train_cfg = cfg.train
        self.loss_cfg = cfg.loss
        self.model_cfg = cfg.model
        self.rank, self.world = int(os.environ.get("RANK", 0)), int(os.environ.get("WORLD_SIZE", 1))
        self.device = _device(self.train_cfg.device)
        self.train_set, self.val_set = shards.split(self.train_cfg.validation_shards)
        self.dataset_hash = shards.config_hash
        self.folder = run_dir(bundle.name, shards.config_hash, f"{self.train_cfg.run}-{run_hash(cfg, len(shards))}")
        self.template = torch.from_numpy(bundle.vertices.astype(np.float32))
        self.photo_losses = PhotoLosses(bundle, self.loss_cfg, self.device)
        mirror = mirror_map(bundle.vertices)
        self.augment = Augmenter(self.train_cfg.augment, self.template, None if mirror is None else torch.from_numpy(mirror))
        self.real = (RealImages.from_folder(Path(self.train_cfg.real_images), bundle, frontend, cfg.detect, self.model_cfg.resolution, progress)
                     if self.train_cfg.real_images and (self.train_cfg.contact_weight or self.train_cfg.silhouette_weight) else None)

    # set-up ----------------------------------------------------------------------------------
    def _fresh_model(self) -> CRNet:
        """A new network with its deformation basis and camera normalisation fitted on the training set."""
        count = min(BASIS_SAMPLES, len(self.train_set))
        chosen = np.sort(np.random.default_rng(int(self.cfg.seed)).choice(len(self.train_set), count, replace=False))
        samples = [self.train_set.sample(int(i)) for i in chosen]
        deltas = np.stack([s["delta"] for s in samples])
        basis = fit_deformation_basis(deltas, min(self.model_cfg.basis_size, count - 1), seed=int(self.cfg.seed))
        cfg = self.model_cfg
        if cfg.head == "basis" and basis.basis.shape[0] != cfg.basis_size:
            raise TrainingError(f"model.basis_size={cfg.basis_size} needs more than {count} training samples")
        torch.manual_seed(int(self.cfg.seed))
        model = CRNet(cfg, self.bundle.output_size, basis)
        model.camera_head.set_normalisation(*camera_statistics(np.stack([s["camera"] for s in samples])))
        return model

    def _optimizer(self, model: CRNet, transferred: bool) -> torch.optim.Optimizer:
        """Two parameter groups: the body-reading parts (when they came from another garment's checkpoint:
        ``train.transfer_lr`` x the lr, ramped up from 0 over the first ``train.transfer_warmup`` of the
        steps; frozen at share 0) and the deformation head; each group's ``scale`` and ``ramp`` are saved with it."""
        t = self.train_cfg
        body = [p for name, p in model.named_parameters() if name.startswith(BODY_READING_PARTS)]
        head = [p for name, p in model.named_parameters() if not name.startswith(BODY_READING_PARTS)]
        ramp = round(t.transfer_warmup * t.steps) if transferred else 0
        groups = [{"params": body, "scale": t.transfer_lr if transferred else 1.0, "ramp": ramp},
                  {"params": head, "scale": 1.0, "ramp": 0}]
        for parameter in body:  # frozen at share 0: no backward pass through the encoder at all
            parameter.requires_grad_(groups[0]["scale"] > 0)
        if t.optimizer == "sgd":
            return torch.optim.SGD(groups, lr=t.lr, momentum=t.momentum, weight_decay=t.weight_decay)
        return torch.optim.Adam(groups, lr=t.lr, weight_decay=t.weight_decay)

    def _lr(self, step: int) -> float:
        t = self.train_cfg
        progress = min(step / max(t.steps, 1), 1.0)
        return t.lr * (t.final_lr + (1 - t.final_lr) * 0.5 * (1 + math.cos(math.pi * progress)))

    def _meta(self, step: int, validation: dict) -> CheckpointMeta:
        return CheckpointMeta(garment=self.bundle.name, vertex_count=self.bundle.output_size,
                              template_digest=template_digest(self.bundle), dataset_hash=self.dataset_hash,
                              model=asdict(self.model_cfg), train=asdict(self.cfg.train),
                              step=step, metrics=validation)

    def _loader(self, dataset: SyntheticDataset, sampler: Sampler, workers: int) -> DataLoader:
        return DataLoader(dataset, batch_size=self.train_cfg.batch_size, sampler=sampler, num_workers=workers,
                          drop_last=False, persistent_workers=False)

    # steps -------------------------------------------------------------------------------------
    def _synthetic_loss(self, model, batch: dict, step: int) -> tuple[torch.Tensor, dict]:
        batch = self.augment(batch, _generator(int(self.cfg.seed), step, 1))
        batch = {k: v.to(self.device) for k, v in batch.items()}
        out = model(batch["input"])
        head = model.module.deformation_head if hasattr(model, "module") else model.deformation_head
        target_coefficients = head.coefficients_of(batch["delta"]) if head.form == "basis" else None
        terms = supervised_loss(out, batch["delta"], batch["camera"], self.loss_cfg, target_coefficients,
                                self._projection_targets(batch))
        return terms["total"], {f"Ls_{k}": float(v.detach()) for k, v in terms.items()}

    def _projection_targets(self, batch: dict) -> tuple[torch.Tensor, torch.Tensor, torch.Tensor] | None:
        """What L_s's projection term needs, or None when its weight is 0."""
        if not self.loss_cfg.projection_weight:
            return None
        return self.template.to(self.device), batch["garment_uv"], batch["garment_visible"]

    def _real_loss(self, model, step: int) -> tuple[torch.Tensor, dict]:
        t = self.train_cfg
        pick = torch.randint(len(self.real), (t.real_batch_size,), generator=_generator(int(self.cfg.seed), step, 2)).numpy()
        batch = {k: v.to(self.device) for k, v in self.real.batch(pick).items()}
        out = model(batch["inputs"])
        targets = PhotoTargets.of(batch)
        total, logged = torch.zeros((), device=self.device), {}
        if t.contact_weight:
            lc = self.photo_losses.contact(out.delta, out.camera, targets)["loss"]
            total = total + t.contact_weight * lc
            logged["Lc"] = float(lc.detach())
        if t.silhouette_weight:
            ld = self.photo_losses.silhouette(out.delta, out.camera, targets)["loss"]
            total = total + t.silhouette_weight * ld
            logged["Ld"] = float(ld.detach())
        return total, logged

    @torch.no_grad()
    def validate(self, model: CRNet, dataset: SyntheticDataset) -> dict[str, float]:
        """Mean L_s, 2D error (% of the crop side), 3D vertex error (mm) and yaw error on ``dataset``."""
        model.eval()
        sums: dict[str, float] = {}
        count = 0
        for batch in self._loader(dataset, range(len(dataset)), 0):
            batch = {k: v.to(self.device) for k, v in batch.items()}
            out = model(batch["input"])
            vertices = self.template.to(self.device) + out.delta
            uv = project(vertices, Camera.from_vector(out.camera))
            values = {
                "Ls": supervised_loss(out, batch["delta"], batch["camera"], self.loss_cfg,
                                      projection=self._projection_targets(batch))["total"] * len(uv),
                "error_2d_pct": metrics.error_2d_percent(uv, batch["garment_uv"], batch["garment_visible"]).sum(),
                "vertex_error_mm": metrics.vertex_error_mm(out.delta, batch["delta"]).sum(),
                "yaw_error_deg": metrics.camera_errors(out.camera, batch["camera"])["yaw_deg"].sum(),
            }
            for key, value in values.items():
                sums[key] = sums.get(key, 0.0) + float(value)
            count += len(uv)
        model.train()
        return {key: value / max(count, 1) for key, value in sums.items()}

    # the run -----------------------------------------------------------------------------------
    def run(self) -> TrainResult:
        t, seed = self.train_cfg, int(self.cfg.seed)
        checkpoint = self.folder / CHECKPOINT
        start, validation, begun = 0, {}, None
        if (checkpoint / "checkpoint.json").is_file():
            meta = read_meta(checkpoint)
            if meta.step >= t.steps:
                return TrainResult(self.folder, checkpoint, meta.step, meta.metrics, meta.step, skipped=True)
            model, meta = load_checkpoint(checkpoint, self.bundle)
            start, validation = meta.step, meta.metrics
        else:
            begun = start_model(init_folder(t.init, self.bundle.name, self.checkpoint_of, self.model_cfg),
                                self.bundle, self.model_cfg, self._fresh_model)
            model = begun.model
        model = model.to(self.device).train()
        optimizer = self._optimizer(model, transferred=begun is not None and begun.how == "transferred")
        if start:
            load_optimizer_state(checkpoint, optimizer)
        self._trim_log(start)
        if begun is not None and self.rank == 0:
            self._log({"step": 0, "start": begun.describe()})
        wrapped = model
        if self.world > 1:
            if not dist.is_initialized():
                dist.init_process_group("nccl" if self.device.type == "cuda" else "gloo")
            wrapped = torch.nn.parallel.DistributedDataParallel(model)
        scaler = torch.amp.GradScaler("cuda", enabled=self.device.type == "cuda")
        workers = t.workers
        train_data = SyntheticDataset(self.train_set, self.model_cfg.resolution, inputs=t.inputs, workers=workers)
        val_data = SyntheticDataset(self.val_set, self.model_cfg.resolution, inputs=t.inputs, workers=workers)
        per_epoch = math.ceil(len(self.train_set) / self.world / t.batch_size)
        bar = tqdm(total=t.steps, initial=start, desc=f"train {self.bundle.name}", unit="step",
                   disable=not self.progress or self.rank != 0, dynamic_ncols=True)
        if begun is not None and self.progress and self.rank == 0:
            bar.write(f"train {self.bundle.name}: {begun.describe()}")
        step, tick, first = start, time.perf_counter(), start
        while step < t.steps:
            epoch, offset = divmod(step, per_epoch)
            sampler = EpochSampler(len(self.train_set), seed, epoch, offset * t.batch_size, self.rank, self.world)
            for batch in self._loader(train_data, sampler, workers):
                for group in optimizer.param_groups:
                    group["lr"] = self._lr(step) * group["scale"] * min(1.0, step / group["ramp"] if group["ramp"] else 1.0)
                with torch.autocast(self.device.type, enabled=self.device.type == "cuda"):
                    loss, logged = self._synthetic_loss(wrapped, batch, step)
                    if self.real is not None and step % t.real_every == t.real_every - 1:
                        real, real_logged = self._real_loss(wrapped, step)
                        loss, logged = loss + real, {**logged, **real_logged}
                if not torch.isfinite(loss):
                    raise TrainingError(f"the loss became {float(loss.detach())} at step {step}; the last good checkpoint "
                                        f"(step {start}) is kept in {checkpoint}; try a lower train.lr")
                optimizer.zero_grad(set_to_none=True)
                scaler.scale(loss).backward()
                scaler.step(optimizer)
                scaler.update()
                step += 1
                bar.update(1)
                bar.set_postfix({k: f"{v:.3g}" for k, v in logged.items() if k in ("Ls_total", "Lc", "Ld")}, refresh=False)
                if self.rank == 0 and step % t.log_every == 0:
                    rate = t.log_every * t.batch_size * self.world / (time.perf_counter() - tick)
                    self._log({"step": step, "lr": self._lr(step), "samples_per_s": round(rate, 1), **logged})
                    tick = time.perf_counter()
                if step % t.validate_every == 0 or step == t.steps:
                    validation = self.validate(model, val_data)
                    if self.rank == 0:
                        self._log({"step": step, **{f"val_{k}": v for k, v in validation.items()}})
                        bar.write(f"step {step}: validation " + ", ".join(f"{k} {v:.3g}" for k, v in validation.items()))
                if self.rank == 0 and (step % t.checkpoint_every == 0 or step == t.steps):
                    save_checkpoint(checkpoint, model, self._meta(step, validation), optimizer)
                    start = step
                    write_loss_curve(self.folder / METRICS_FILE, self.folder / CURVE_FILE, self.bundle.name)
                if step >= t.steps:
                    break
        bar.close()
        return TrainResult(self.folder, checkpoint, step, validation, resumed_from=first)

    def _log(self, record: dict) -> None:
        append_record(self.folder / METRICS_FILE, record)

    def _trim_log(self, step: int) -> None:
        if self.rank == 0:
            trim_log(self.folder / METRICS_FILE, step)
