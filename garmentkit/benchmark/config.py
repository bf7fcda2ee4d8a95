"""Typed config of ``garmentkit benchmark`` (the ``benchmark`` section): the held-out set, the
physics that drapes its garments, the body-fit baseline and which methods run.

Kept free of heavy imports (Warp, the body model): the config schema imports it at start-up.
"""

from dataclasses import dataclass, field

from garmentkit.config_checks import require, values_field
from garmentkit.universal.config import BodyFitConfig

#: Seeds of benchmark photos start here: the synthesize stage draws shard seeds far below it.
BENCHMARK_SEED = 9_000_000
#: A development set for choosing settings (``benchmark.seed=8000000``): tune on it, never on the test seed.
DEV_SEED = 8_000_000
#: Every method the benchmark knows, in table order (``benchmark.methods`` picks among them). ``oracle``
#: is no method: the true body and camera, dressed by the synthesis solver (synthetic photos only).
METHODS = ("oracle", "bodyfit", "bodyfit+clothing", "universal", "universal+refine", "crnet-synthetic", "crnet-synthetic+refine",
           "crnet-contact", "crnet-contact+refine", "crnet-full", "crnet-full+refine")


@dataclass
class ClothConfig:
    """Material and solver settings of the physics drape (cotton jersey by default)."""

    seconds: float = 1.0  # simulated time; the T-shirt settles (mean speed ~4 mm/s) by 1 s
    fps: int = 60
    substeps: int = 2
    iterations: int = 5  # Style3D non-linear iterations per substep
    linear_iterations: int = 10  # PCG iterations of each global solve
    density: float = 0.15  # kg/m²
    stretch_stiffness: list[float] = values_field(1.0e3, 1.0e3, 1.0e2)  # weft, warp, shear (N/m)
    bend_stiffness: list[float] = values_field(2.0e-5, 2.0e-5, 1.0e-5)  # weft, warp, shear
    contact_stiffness: float = 5.0e3
    contact_damping: float = 1.0e-5
    friction: float = 0.3
    particle_radius: float = 3.0e-3  # metres
    contact_gap: float = 5.0e-3  # metres: body contacts are found this far out
    push_out: float = 4.0e-3  # start vertices inside the body, or closer to it, are first moved this far outside

    def __post_init__(self) -> None:
        require(0 < self.seconds <= 10, "benchmark.cloth.seconds", "must be in (0, 10] simulated seconds")
        require(1 <= self.fps <= 1000 and 1 <= self.substeps <= 100, "benchmark.cloth.fps", "fps and substeps must be positive")
        require(self.iterations >= 1 and self.linear_iterations >= 1, "benchmark.cloth.iterations", "must be at least 1")
        require(self.density > 0, "benchmark.cloth.density", "must be positive")
        for name in ("stretch_stiffness", "bend_stiffness"):
            values = getattr(self, name)
            require(len(values) == 3 and all(v >= 0 for v in values), f"benchmark.cloth.{name}", "must be three values >= 0")
        require(self.contact_stiffness > 0 and self.friction >= 0, "benchmark.cloth.contact_stiffness", "must be positive (friction >= 0)")
        require(self.particle_radius > 0 and self.contact_gap > 0 and self.push_out >= 0, "benchmark.cloth.particle_radius",
                "radii and gaps must be positive")


@dataclass
class AblationCheckpoints:
    """The CRNet checkpoint folder of each training ablation (Table 1's columns). An empty one is
    fine-tuned by the benchmark when ``benchmark.train_images`` is set (``benchmark.ablations``); else
    ``synthetic`` is the garment's registered or shipped checkpoint and the others are left out."""

    synthetic: str = ""
    contact: str = ""
    full: str = ""


@dataclass
class BenchmarkConfig:
    """``garmentkit benchmark``: the set is fixed by (seed, num_images, size) before any result is seen."""

    num_images: int = 50
    seed: int = BENCHMARK_SEED
    size: int = 512  # photo side, pixels
    methods: list[str] = values_field(*METHODS)
    checkpoints: AblationCheckpoints = field(default_factory=AblationCheckpoints)
    train_images: str = ""  # real photos the ablations fine-tune L_c / L_d on, e.g. ../shared/realdata-train/images
    ablation_steps: int = 600  # fine-tune steps of each ablation from the garment's checkpoint
    ablation_lr: float = 3e-4
    # refinement runs to its iteration caps here, so results do not depend on the CPU's speed
    refine_time_budget_s: float = 60.0
    real_photos: str = ""  # a folder of real photos for the second table (no ground truth), e.g. ../shared/realdata
    # real photos with human garment/person masks (benchmark.annotated), e.g. ../shared/realdata-masks
    annotated_photos: str = ""
    figure_photos: int = 4  # rows of the Fig. 7-like figure
    clips: int = 3  # rendered motion clips for temporal stability (Eq. 9)
    clip_frames: int = 30  # frames per clip (and the most taken from real_clip)
    real_clip: str = ""  # a real video for temporal stability, e.g. ../shared/realdata-train/video/musepose_dance.mp4
    dir: str = ""  # where sets and results live; empty: <output_dir>/benchmark
    cloth: ClothConfig = field(default_factory=ClothConfig)
    bodyfit: BodyFitConfig = field(default_factory=BodyFitConfig)

    def __post_init__(self) -> None:
        require(1 <= self.num_images <= 100_000, "benchmark.num_images", "must be in 1..100000")
        require(64 <= self.size <= 4096, "benchmark.size", "must be in 64..4096 pixels")
        unknown = [m for m in self.methods if m not in METHODS]
        require(not unknown and len(self.methods) > 0, "benchmark.methods", f"must list some of {', '.join(METHODS)}")
        require(self.ablation_steps >= 1 and self.ablation_lr > 0, "benchmark.ablation_steps", "steps and lr must be positive")
        require(self.refine_time_budget_s > 0, "benchmark.refine_time_budget_s", "must be positive")
        require(0 <= self.figure_photos <= 20, "benchmark.figure_photos", "must be in 0..20")
        require(0 <= self.clips <= 100, "benchmark.clips", "must be in 0..100")
        require(3 <= self.clip_frames <= 1000, "benchmark.clip_frames", "must be in 3..1000 (Eq. 9 needs 3 frames)")
