"""The CRNet checkpoints of Table 1's training ablations, fine-tuned here when not given.

Each ablation (``train=synthetic``, ``contact``, ``full``: ``train.config.TRAIN_PRESETS``) starts
from the garment's checkpoint (registered or shipped) and trains ``benchmark.ablation_steps`` more
steps at ``benchmark.ablation_lr`` with its own losses, the self-supervised ones on the real photos
of ``benchmark.train_images``, all three alike so only the losses differ. The runs are ordinary
train-stage runs (``ab-<name>``), so a finished one is found again and a killed one resumes.
"""

import dataclasses
from pathlib import Path

from garmentkit.benchmark.config import BenchmarkConfig
from garmentkit.config_checks import updated
from garmentkit.errors import InputError
from garmentkit.garment.bundle import GarmentBundle
from garmentkit.stages import StageContext
from garmentkit.synth.stage import SynthesizeStage
from garmentkit.train.checkpoint import find_checkpoint
from garmentkit.train.config import TRAIN_PRESETS
from garmentkit.train.stage import TrainStage

ABLATIONS = tuple(TRAIN_PRESETS)


def ablation_config(cfg, bench: BenchmarkConfig, name: str, base: Path):
    """The config of ablation ``name``'s fine-tune from the checkpoint ``base``."""
    weights = {"contact_weight": 0.0, "silhouette_weight": 0.0, **TRAIN_PRESETS[name]}
    train = {**weights, "init": str(Path(base).resolve()), "steps": bench.ablation_steps, "lr": bench.ablation_lr,
             "real_images": str(Path(bench.train_images).resolve()), "run": f"ab-{name}"}
    return updated(cfg, {"train": train})


def fine_tune(context: StageContext, bundle: GarmentBundle, bench: BenchmarkConfig, name: str) -> Path:
    """The checkpoint folder of ablation ``name`` (synthesizing and training what is missing)."""
    base = find_checkpoint(bundle)
    if base is None:
        raise InputError(f"garment '{bundle.name}' has no trained checkpoint to fine-tune the ablations from; "
                         f"make one with `garmentkit pipeline garment={bundle.name}`")
    tuned = dataclasses.replace(context, config=ablation_config(context.config, bench, name, base))
    SynthesizeStage(tuned).run(bundle)
    return TrainStage(tuned).run(bundle).files[0]
