"""The ``evaluate`` stage: the config's trained run on its held-out shards, with the baselines."""

import json
from dataclasses import asdict
from pathlib import Path

from garmentkit.atomic import write_text_atomic
from garmentkit.data.shards import ShardSet
from garmentkit.errors import InputError
from garmentkit.evaluate.heldout import evaluate_heldout, table
from garmentkit.evaluate.real import real_photo_losses
from garmentkit.garment.bundle import GarmentBundle
from garmentkit.stages import StageContext, StageResult
from garmentkit.synth.dataset_plan import plan
from garmentkit.train.checkpoint import load_checkpoint, run_dir
from garmentkit.train.loop import CHECKPOINT, run_hash

REPORT_JSON, REPORT_MD = "evaluation.json", "evaluation.md"


class EvaluateStage:
    """Writes ``evaluation.json`` and ``evaluation.md`` into the run folder; skips when they exist
    for the run's current checkpoint."""

    def __init__(self, context: StageContext) -> None:
        self.context = context

    def run(self, bundle: GarmentBundle) -> StageResult:
        cfg, progress = self.context.config, self.context.progress
        shards = ShardSet.open(plan(cfg, bundle).folder, bundle)
        folder = run_dir(bundle.name, shards.config_hash, f"{cfg.train.run}-{run_hash(cfg, len(shards))}")
        if not (folder / CHECKPOINT).is_dir():
            raise InputError(f"no trained run for this config in {folder}; run `garmentkit train garment={bundle.name}` "
                             "(or `garmentkit pipeline`) with the same settings first")
        model, meta = load_checkpoint(folder / CHECKPOINT, bundle)
        report = folder / REPORT_JSON
        real_images = str(cfg.evaluate.real_images)
        if report.is_file():
            done = json.loads(report.read_text())
            if done.get("step") == meta.step and done.get("real", {}).get("folder", "") == real_images:
                return StageResult(folder, [report, folder / REPORT_MD], done, skipped=True)
        train, held_out = shards.split(cfg.train.validation_shards)
        rows = evaluate_heldout(model, bundle, self.context.body, cfg, train, held_out, meta.model["resolution"])
        title = f"{bundle.name}: {len(held_out)} held-out synthetic samples, step {meta.step} (run {folder.name})"
        summary = {"garment": bundle.name, "step": meta.step, "samples": len(held_out), "rows": [asdict(r) for r in rows],
                   "model": asdict(cfg.model), "train": asdict(cfg.train)}
        text = table(rows, title)
        if real_images:
            real = real_photo_losses(model, bundle, cfg, self.context.frontend_factory, Path(real_images), meta.model["resolution"], progress)
            summary["real"] = real
            text += (f"\n\n**{real['photos']} real photos ({real_images})**: L_c {real['Lc_pct']:.2f} %, "
                     f"L_d {real['Ld_pct']:.2f} % of the crop side\n")
        write_text_atomic(folder / REPORT_MD, text + "\n")
        write_text_atomic(report, json.dumps(summary, indent=1) + "\n")
        return StageResult(folder, [report, folder / REPORT_MD], summary)
