"""The ``synthesize`` stage: a garment's synthetic training set (``garmentkit.synth.dataset``)."""

from garmentkit.garment.bundle import GarmentBundle
from garmentkit.stages import StageContext, StageResult
from garmentkit.synth.dataset import synthesize
from garmentkit.synth.shard_files import shard_path


class SynthesizeStage:
    """Sharded (s, ΔM, C) samples of a garment; resumable, and a finished set is not remade."""

    def __init__(self, context: StageContext) -> None:
        self.context = context

    def run(self, bundle: GarmentBundle) -> StageResult:
        c = self.context
        folder, manifest, made = synthesize(c.config, bundle, c.body_factory, progress=c.progress)
        files = [shard_path(folder, i) for i in range(manifest["num_shards"]) if i not in set(manifest["missing_shards"])]
        summary = {key: manifest[key] for key in ("finished_samples", "num_samples", "finished_shards", "num_shards", "missing_shards")}
        return StageResult(folder, files, summary, skipped=made == 0)
