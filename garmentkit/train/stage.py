"""The ``train`` stage: CRNet on the garment's finished synthetic shards (``synthesize`` first)."""

from garmentkit.data.shards import ShardSet
from garmentkit.errors import ConfigError
from garmentkit.garment.bundle import GarmentBundle
from garmentkit.stages import StageContext, StageResult
from garmentkit.synth.dataset_plan import plan
from garmentkit.train.loop import Trainer


class TrainStage:
    """Trains (or resumes, or finds finished) the run the config describes; writes its checkpoint,
    metrics log and loss curve into the user-side checkpoint store."""

    def __init__(self, context: StageContext) -> None:
        self.context = context

    def run(self, bundle: GarmentBundle) -> StageResult:
        cfg = self.context.config
        t = cfg.train
        if (t.contact_weight or t.silhouette_weight) and not t.real_images:
            raise ConfigError("train.contact_weight / train.silhouette_weight act on real photos: "
                              "give a folder of them with train.real_images=DIR")
        shards = ShardSet.open(plan(cfg, bundle).folder, bundle)
        result = Trainer(cfg, bundle, shards, self.context.frontend_factory, self.context.progress, self.context.checkpoint_of).run()
        files = [p for p in (result.checkpoint, result.folder / "metrics.jsonl", result.folder / "loss_curve.png") if p.exists()]
        summary = {"step": result.step, "resumed_from": result.resumed_from, **result.validation}
        return StageResult(result.folder, files, summary, skipped=result.skipped)
