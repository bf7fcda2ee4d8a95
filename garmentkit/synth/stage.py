"""The ``synthesize`` stage: a garment's synthetic training set (``garmentkit.synth.dataset``)."""

from typing import Any

from garmentkit.components import load_body_model
from garmentkit.garment.bundle import GarmentBundle
from garmentkit.stages import StageResult
from garmentkit.synth.dataset import shard_path, synthesize


class SynthesizeStage:
    """Sharded (s, ΔM, C) samples of a garment; resumable, and a finished set is not remade."""

    def run(self, bundle: GarmentBundle, cfg: Any, progress: bool = True) -> StageResult:
        folder, manifest, made = synthesize(cfg, bundle, load_body_model(cfg.body.model), progress=progress)
        files = [shard_path(folder, i) for i in range(manifest["num_shards"]) if i not in set(manifest["missing_shards"])]
        summary = {key: manifest[key] for key in ("finished_samples", "num_samples", "finished_shards", "num_shards", "missing_shards")}
        return StageResult(folder, files, summary, skipped=made == 0)
