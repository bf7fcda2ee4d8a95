"""``garmentkit train-universal`` end to end: make the body-only samples the run lacks (resumable,
``universal.workers`` processes; a ``universal.shards`` slice makes only those, for job arrays
writing into one shared ``universal.dir``), then train (resumable; ``torchrun`` ready), and ship the
result into the package when asked."""

import math
import shutil
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path

from tqdm import tqdm

from garmentkit.atomic import write_folder_atomic
from garmentkit.body.model import BodyModel
from garmentkit.synth.dataset_plan import parse_shards
from garmentkit.universal.model import META_FILE, MODEL_FILE, SHIPPED, load_universal
from garmentkit.universal.samples import make_shards, samples_hash
from garmentkit.universal.train import UniversalRun, UniversalTrainer, run_hash


@dataclass
class UniversalPlan:
    """Where a run's samples and training live, and which shards this process makes."""

    samples: Path
    shards: list[int]  # every shard of the set
    mine: list[int]  # the ones this process makes
    run: Path


def plan(cfg) -> UniversalPlan:
    u = cfg.universal
    root = Path(u.dir) if u.dir else Path(cfg.output_dir) / "universal"
    count = math.ceil(u.num_samples / u.samples_per_shard)
    every = list(range(count))
    return UniversalPlan(root / "samples" / samples_hash(cfg), every, parse_shards(u.shards, count, "universal.shards"),
                         root / "runs" / run_hash(cfg, count * u.samples_per_shard))


def make_samples(cfg, body_factory: Callable[[], BodyModel], plan: UniversalPlan, progress: bool = True) -> int:
    """Make the plan's missing shards of this process; the samples made."""
    done = 0
    with tqdm(total=len(plan.mine), desc="body samples", unit="shard", disable=not progress, dynamic_ncols=True) as bar:
        for count in make_shards(cfg, body_factory, plan.samples, plan.mine):
            done += count
            bar.update(1)
    return done


def train(cfg, body_factory: Callable[[], BodyModel], plan: UniversalPlan, progress: bool = True) -> UniversalRun:
    return UniversalTrainer(cfg, body_factory(), plan.samples, plan.shards, plan.run, progress).run()


def ship(checkpoint: Path, target: Path = SHIPPED) -> Path:
    """Copy a trained checkpoint's weights and metadata (no optimizer) to ``target`` atomically."""
    load_universal(checkpoint)  # refuse a damaged one

    def build(staging: Path) -> None:
        for name in (MODEL_FILE, META_FILE):
            shutil.copyfile(Path(checkpoint) / name, staging / name)

    return write_folder_atomic(target, build)
