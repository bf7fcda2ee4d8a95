"""The whole config: one typed section per stage, each defined (with its defaults and range checks)
beside the code that reads it, gathered here. ``conf/`` holds only the Hydra composition and named
presets (e.g. ``conf/synth/paper.yaml``); ``garmentkit show-config`` prints the composed result. A
plugin stage that declares a config adds a section named after it (``with_stage_sections``).
"""

import dataclasses
import functools
from dataclasses import dataclass, field

from garmentkit.benchmark.config import BenchmarkConfig
from garmentkit.body.config import BodyConfig
from garmentkit.config_checks import require
from garmentkit.errors import ConfigError
from garmentkit.evaluate.config import EvaluateConfig
from garmentkit.frontend.config import DetectConfig
from garmentkit.garment.config import AddGarmentConfig, GarmentBuildConfig
from garmentkit.model.config import LossConfig, ModelConfig
from garmentkit.retargeting.config import ExportConfig, RefineConfig, VideoConfig
from garmentkit.synth.config import SynthConfig
from garmentkit.train.config import TrainConfig
from garmentkit.universal.config import UniversalConfig


@dataclass
class PipelineConfig:
    """``garmentkit pipeline``: the registered stages it runs, in order (a plugin's may be added)."""

    stages: list[str] = field(default_factory=lambda: ["synthesize", "train", "evaluate"])

    def __post_init__(self) -> None:
        require(len(self.stages) > 0 and len(set(self.stages)) == len(self.stages), "pipeline.stages",
                "must name at least one stage, each once (see `garmentkit list-stages`)")


@dataclass
class GarmentkitConfig:
    """The whole composed config."""

    garment: str = "tshirt"  # the garment bundle the stages run on (see `garmentkit list-garments`)
    seed: int = 0
    output_dir: str = "outputs"
    body: BodyConfig = field(default_factory=BodyConfig)
    garment_build: GarmentBuildConfig = field(default_factory=GarmentBuildConfig)
    add_garment: AddGarmentConfig = field(default_factory=AddGarmentConfig)
    detect: DetectConfig = field(default_factory=DetectConfig)
    synth: SynthConfig = field(default_factory=SynthConfig)
    model: ModelConfig = field(default_factory=ModelConfig)
    loss: LossConfig = field(default_factory=LossConfig)
    train: TrainConfig = field(default_factory=TrainConfig)
    evaluate: EvaluateConfig = field(default_factory=EvaluateConfig)
    refine: RefineConfig = field(default_factory=RefineConfig)
    export: ExportConfig = field(default_factory=ExportConfig)
    video: VideoConfig = field(default_factory=VideoConfig)
    universal: UniversalConfig = field(default_factory=UniversalConfig)
    benchmark: BenchmarkConfig = field(default_factory=BenchmarkConfig)
    pipeline: PipelineConfig = field(default_factory=PipelineConfig)

    def __reduce__(self):
        """Pickled (e.g. for synthesis worker processes) with its plugin sections, whose class is made at run time."""
        extra = tuple((f.name, f.type) for f in dataclasses.fields(self) if f.name not in _CORE_FIELDS)
        return _rebuild, (extra, {f.name: getattr(self, f.name) for f in dataclasses.fields(self)})


_CORE_FIELDS = frozenset(f.name for f in dataclasses.fields(GarmentkitConfig))


@functools.cache
def with_stage_sections(sections: tuple[tuple[str, type], ...]) -> type[GarmentkitConfig]:
    """``GarmentkitConfig`` plus a section ``name`` of dataclass ``cls`` for each ``(name, cls)``."""
    if not sections:
        return GarmentkitConfig
    taken = sorted(_CORE_FIELDS & {name for name, _ in sections})
    if taken:
        raise ConfigError(f"the config section of stage '{taken[0]}' clashes with a built-in section; rename the stage")
    fields = [(name, cls, field(default_factory=cls)) for name, cls in sections]
    return dataclasses.make_dataclass("GarmentkitConfig", fields, bases=(GarmentkitConfig,), namespace={"__module__": __name__})


def _rebuild(sections: tuple[tuple[str, type], ...], values: dict) -> GarmentkitConfig:
    return with_stage_sections(sections)(**values)
