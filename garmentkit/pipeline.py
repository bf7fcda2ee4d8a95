"""``garmentkit pipeline`` and ``garmentkit run``: registered stages run on the selected garment.

``run_stage`` runs one stage by name (a built-in or a plugin's) with a ``StageContext`` built once
at this edge. The pipeline runs ``pipeline.stages`` (synthesize -> train -> evaluate by default)
and registers the train stage's checkpoint for the garment. Each stage finds its own finished
output for the same config (a data set folder named by its hash, a run folder named by the
model/train hash, an evaluation of the current checkpoint) and skips; a killed pipeline re-run
picks up inside the stage it was in (shards and checkpoints are atomic). ``sweep`` expands Hydra's
sweep syntax (``train.lr=0.001,0.01``) into one config per combination.
"""

import itertools
import time
from collections.abc import Callable
from dataclasses import dataclass

from hydra.core.override_parser.overrides_parser import OverridesParser

from garmentkit.components import load_garment, load_stage, stage_context
from garmentkit.config import load_config
from garmentkit.errors import ConfigError
from garmentkit.garment.bundle import GarmentBundle
from garmentkit.plugins.registry import component
from garmentkit.stages import StageContext, StageResult
from garmentkit.train.checkpoint import register_checkpoint


@dataclass
class PipelineResult:
    """Each stage's result and seconds, and the checkpoint registered for the garment ("" if no train stage ran)."""

    results: dict[str, StageResult]
    seconds: dict[str, float]
    checkpoint: str


def run_stage(name: str, context: StageContext, bundle: GarmentBundle) -> tuple[StageResult, float]:
    """Run the registered stage ``name`` on ``bundle``; its result and seconds."""
    start = time.perf_counter()
    result = load_stage(name, context).run(bundle)
    return result, time.perf_counter() - start


def stage_line(name: str, result: StageResult, seconds: float) -> str:
    """One line saying what a stage run did: done (resumed?) or skipped, how long, where."""
    resumed = result.summary.get("resumed_from", 0)
    state = "up to date, skipped" if result.skipped else ("done" + (f" (resumed from step {resumed})" if resumed else ""))
    return f"{name:<11} {state} in {seconds:.0f} s: {result.folder}"


def run_pipeline(overrides: list[str], report: Callable[[str], None] = print, progress: bool = True) -> PipelineResult:
    """Run ``pipeline.stages`` on the config ``overrides`` compose to; ``report`` gets one line per stage."""
    cfg = load_config(overrides)
    for name in cfg.pipeline.stages:  # a misspelt stage fails before the first one runs for minutes
        component("stage", name)
    bundle = load_garment(cfg.garment)
    context = stage_context(cfg, progress)
    results, seconds = {}, {}
    for name in cfg.pipeline.stages:
        results[name], seconds[name] = run_stage(name, context, bundle)
        report(stage_line(name, results[name], seconds[name]))
    checkpoint = str(results["train"].files[0]) if "train" in results else ""
    if checkpoint:
        register_checkpoint(bundle.name, checkpoint)
        report(f"{'register':<11} {bundle.name} now uses {checkpoint}")
    return PipelineResult(results, seconds, checkpoint)


def sweep(overrides: list[str]) -> list[list[str]]:
    """One override list per combination of the sweep overrides (``key=a,b``); others kept as they are."""
    try:
        parsed = OverridesParser.create().parse_overrides(list(overrides))
    except Exception as exc:  # Hydra's parser raises its own error types
        raise ConfigError(f"bad sweep override: {' '.join(str(exc).split())[:160]}") from None
    choices = [[f"{o.get_key_element()}={v}" for v in o.sweep_string_iterator()] if o.is_sweep_override() else [o.input_line]
               for o in parsed]
    return [list(combination) for combination in itertools.product(*choices)]
