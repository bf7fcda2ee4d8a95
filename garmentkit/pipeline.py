"""``garmentkit pipeline``: synthesize -> train -> evaluate -> register the checkpoint, resumable.

Each stage finds its own finished output for the same config (a data set folder named by its hash,
a run folder named by the model/train hash, an evaluation of the current checkpoint) and skips;
a killed pipeline re-run picks up inside the stage it was in (shards and checkpoints are atomic).
``sweep`` expands Hydra's sweep syntax (``train.lr=0.001,0.01``) into one config per combination.
"""

import itertools
import time
from collections.abc import Callable
from dataclasses import dataclass

from hydra.core.override_parser.overrides_parser import OverridesParser

from garmentkit.components import load_garment, load_stage
from garmentkit.config import load_config
from garmentkit.errors import ConfigError
from garmentkit.stages import StageResult
from garmentkit.train.checkpoint import register_checkpoint

STAGES = ("synthesize", "train", "evaluate")


@dataclass
class PipelineResult:
    """Each stage's result and seconds, and the checkpoint registered for the garment."""

    results: dict[str, StageResult]
    seconds: dict[str, float]
    checkpoint: str


def run_pipeline(overrides: list[str], report: Callable[[str], None] = print, progress: bool = True) -> PipelineResult:
    """Run the stages on the config ``overrides`` compose to; ``report`` gets one line per stage."""
    cfg = load_config(overrides)
    bundle = load_garment(cfg.garment)
    results, seconds = {}, {}
    for name in STAGES:
        start = time.perf_counter()
        results[name] = load_stage(name).run(bundle, cfg, progress=progress)
        seconds[name] = time.perf_counter() - start
        resumed = results[name].summary.get("resumed_from", 0)
        state = "up to date, skipped" if results[name].skipped else ("done" + (f" (resumed from step {resumed})" if resumed else ""))
        report(f"{name:<11} {state} in {seconds[name]:.0f} s: {results[name].folder}")
    checkpoint = results["train"].files[0]
    register_checkpoint(bundle.name, checkpoint)
    report(f"{'register':<11} {bundle.name} now uses {checkpoint}")
    return PipelineResult(results, seconds, str(checkpoint))


def sweep(overrides: list[str]) -> list[list[str]]:
    """One override list per combination of the sweep overrides (``key=a,b``); others kept as they are."""
    try:
        parsed = OverridesParser.create().parse_overrides(list(overrides))
    except Exception as exc:  # Hydra's parser raises its own error types
        raise ConfigError(f"bad sweep override: {' '.join(str(exc).split())[:160]}") from None
    choices = [[f"{o.get_key_element()}={v}" for v in o.sweep_string_iterator()] if o.is_sweep_override() else [o.input_line]
               for o in parsed]
    return [list(combination) for combination in itertools.product(*choices)]
