"""Typed config of the garment-agnostic model (the ``universal`` section) and of the body fit it
shares with the benchmark's body-fit baseline (``BodyFitConfig``). Free of heavy imports: the
config schema imports it at start-up."""

from dataclasses import dataclass, field

from garmentkit.config_checks import require, values_field

#: Seeds of the universal model's body-only samples: far from the synthesize stage's shard seeds
#: (from 0), the benchmark's development set (8,000,000) and its test set (9,000,000).
UNIVERSAL_SEED = 3_000_000
#: How ``retarget`` picks its model (``universal.use``): ``auto`` the garment's own CRNet when it has
#: a checkpoint (and is not in ``universal.prefer``), else the universal model; ``crnet`` /
#: ``universal`` always that one.
USES = ("auto", "crnet", "universal")


@dataclass
class BodyFitConfig:
    """Iterations and weights of a body fit to a detection (all energies in normalised crop units):
    ``benchmark.bodyfit`` (the body-fit baseline, from the mean body) and ``universal.bodyfit`` (from
    the universal model's prediction, so no yaw search and fewer steps)."""

    yaw_hypotheses: int = 8  # initial yaws, evenly spaced; the best two go on to the full fit
    camera_iterations: int = 60
    pose_iterations: int = 120
    silhouette_iterations: int = 80
    lr: float = 0.05
    keypoint_sigma: float = 0.03  # detector noise, normalised crop units (the crop spans 2)
    pose_prior_weight: float = 0.5
    shape_prior_weight: float = 0.5
    silhouette_weight: float = 1.0
    silhouette_sigma: float = 0.02
    body_points: int = 1500  # body vertices the silhouette terms use (evenly strided)
    boundary_points: int = 300

    def __post_init__(self) -> None:
        require(self.yaw_hypotheses >= 1, "bodyfit.yaw_hypotheses", "must be >= 1")
        for name in ("camera_iterations", "pose_iterations", "silhouette_iterations"):
            require(getattr(self, name) >= 0, f"bodyfit.{name}", "must be >= 0")
        for name in ("lr", "keypoint_sigma", "silhouette_sigma"):
            require(getattr(self, name) > 0, f"bodyfit.{name}", "must be > 0")


def _from_prediction() -> BodyFitConfig:
    return BodyFitConfig(yaw_hypotheses=1, camera_iterations=0, pose_iterations=8, silhouette_iterations=8, lr=0.05)


@dataclass
class UniversalConfig:
    """The garment-agnostic model: body-only samples (``num_samples`` in shards of
    ``samples_per_shard``, from ``seed``, masks rendered at ``render_size`` px), the network (an MLP
    of ``hidden`` widths over the keypoints and a ``mask_size`` person mask), its training (Adam,
    ``steps`` of ``batch_size``, cosine-decayed ``lr``; augmentation: keypoint noise in normalised
    crop units, a share of keypoints dropped, a share of masks dilated by a pixel), and how
    ``retarget`` uses it (``use``, ``prefer``, ``checkpoint``: empty for the shipped one, ``bodyfit``: the body fit
    that refines its prediction before the garment is draped)."""

    num_samples: int = 60_000
    samples_per_shard: int = 2_000
    seed: int = UNIVERSAL_SEED
    render_size: int = 64
    mask_size: int = 32
    workers: int = 2
    hidden: list[int] = values_field(512, 512, 256)
    steps: int = 20_000
    batch_size: int = 256
    lr: float = 1e-3
    validation_shards: int = 1
    keypoint_noise: float = 0.01
    keypoint_drop: float = 0.05
    mask_dilate: float = 0.5
    checkpoint_every: int = 1_000
    shards: str = "all"  # which sample shards this run makes: all (then trains), or a slice (3-7, 0-9,20-29: makes them, stops)
    dir: str = ""  # samples and training runs; empty: <output_dir>/universal
    checkpoint: str = ""  # the model folder retarget uses; empty: the one shipped in the package
    use: str = "auto"
    # garments ``auto`` retargets with the universal model although they have a checkpoint: where the
    # benchmark showed it better (longsleeve, 12 test photos: 2D 7.82 vs 8.14 %, 3D 60.2 vs 70.0 mm; docs/universal.md)
    prefer: list[str] = field(default_factory=lambda: ["longsleeve"])
    bodyfit: BodyFitConfig = field(default_factory=_from_prediction)

    def __post_init__(self) -> None:
        require(1 <= self.samples_per_shard <= 100_000, "universal.samples_per_shard", "must be in 1..100000")
        require(self.num_samples > self.validation_shards * self.samples_per_shard >= 1, "universal.num_samples",
                "must exceed the validation shards' samples (universal.validation_shards x universal.samples_per_shard)")
        require(16 <= self.render_size <= 512 and self.render_size % self.mask_size == 0, "universal.render_size",
                "must be in 16..512 pixels and a multiple of universal.mask_size")
        require(8 <= self.mask_size <= 128 and self.mask_size % 8 == 0, "universal.mask_size", "must be 8..128, a multiple of 8")
        require(self.workers >= 1, "universal.workers", "must be >= 1")
        require(1 <= len(self.hidden) <= 6 and all(8 <= w <= 8192 for w in self.hidden), "universal.hidden",
                "must be 1..6 widths in 8..8192")
        require(self.steps >= 1 and self.batch_size >= 1 and self.lr > 0, "universal.steps", "steps, batch size and lr must be positive")
        require(self.keypoint_noise >= 0 and 0 <= self.keypoint_drop < 1 and 0 <= self.mask_dilate <= 1, "universal.keypoint_noise",
                "noise must be >= 0 and the drop and dilate shares in [0, 1)")
        require(self.checkpoint_every >= 1, "universal.checkpoint_every", "must be >= 1")
        require(self.use in USES, "universal.use", f"must be one of {', '.join(USES)}")
