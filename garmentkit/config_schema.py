"""Typed schema of the Hydra config in ``conf/``: types are checked by OmegaConf, ranges here.

Each stage owns one section. A value out of range raises ``ConfigError`` naming the key.
"""

from dataclasses import dataclass, field

from garmentkit.errors import ConfigError


def require(condition: bool, key: str, message: str) -> None:
    """Raise a ``ConfigError`` for ``key`` unless ``condition`` holds."""
    if not condition:
        raise ConfigError(f"bad value for config key '{key}': {message}")


@dataclass
class BodyConfig:
    """Which registered body model to use."""

    model: str = "anny"


@dataclass
class GarmentBuildConfig:
    """How a garment template is bound to the canonical body (paper Sec. 4)."""

    contact_threshold_m: float = 0.012
    ease_m: float = 0.006
    skin_weights_per_vertex: int = 8

    def __post_init__(self) -> None:
        require(0.0 < self.contact_threshold_m <= 0.1, "garment_build.contact_threshold_m", "must be in (0, 0.1] metres")
        require(0.0 <= self.ease_m <= 0.05, "garment_build.ease_m", "must be in [0, 0.05] metres")
        require(1 <= self.skin_weights_per_vertex <= 16, "garment_build.skin_weights_per_vertex", "must be 1..16")


@dataclass
class AddGarmentConfig:
    """Limits and fitting settings for ``add-garment``."""

    max_faces: int = 200_000
    target_faces: int = 12_000
    max_vertices: int = 8_000
    fit_iterations: int = 30
    max_fit_residual_m: float = 0.08

    def __post_init__(self) -> None:
        require(self.max_faces > 0, "add_garment.max_faces", "must be positive")
        require(100 <= self.target_faces <= self.max_faces, "add_garment.target_faces", "must be in [100, max_faces]")
        require(self.max_vertices >= 100, "add_garment.max_vertices", "must be at least 100")
        require(self.fit_iterations >= 0, "add_garment.fit_iterations", "must be >= 0")
        require(self.max_fit_residual_m > 0, "add_garment.max_fit_residual_m", "must be positive")


@dataclass
class DetectConfig:
    """The image front end (``garmentkit detect``): detector and clothing plugins, crop framing."""

    detector: str = "mediapipe"
    clothing: str = "skin"
    resolution: int = 256
    work_resolution: int = 512
    crop_padding: float = 1.15
    pass_padding: float = 1.4
    second_pass: bool = True

    def __post_init__(self) -> None:
        require(32 <= self.resolution <= 2048, "detect.resolution", "must be in [32, 2048] pixels")
        require(128 <= self.work_resolution <= 4096, "detect.work_resolution", "must be in [128, 4096] pixels")
        require(1.0 <= self.crop_padding <= 3.0, "detect.crop_padding", "must be in [1, 3]")
        require(1.0 <= self.pass_padding <= 3.0, "detect.pass_padding", "must be in [1, 3]")


def _values(*values: float):
    """A dataclass field defaulting to the list ``values`` (a range or a distribution)."""
    return field(default_factory=lambda: list(values))


def require_spec(values: list[float], key: str, triangular: bool = False) -> None:
    """Check a ``[min, max]`` range, or a ``[min, mode, max]`` triangular distribution."""
    size, what = (3, "[min, mode, max]") if triangular else (2, "[min, max]")
    require(len(values) == size and list(values) == sorted(values), key, f"must be {what} in increasing order")


@dataclass
class SynthShapeConfig:
    """Body shapes: anny's age-conditioned distributions, a share drawn uniformly, then clipped."""

    age_years: list[float] = _values(18.0, 65.0)
    gender: list[float] = _values(0.0, 1.0)
    uniform_fraction: float = 0.2
    height: list[float] = _values(0.0, 1.0)
    weight: list[float] = _values(0.0, 0.85)

    def __post_init__(self) -> None:
        require_spec(self.age_years, "synth.shape.age_years")
        require(16.0 <= self.age_years[0] and self.age_years[1] <= 90.0, "synth.shape.age_years", "adults: within [16, 90] years")
        require(0.0 <= self.uniform_fraction <= 1.0, "synth.shape.uniform_fraction", "must be in [0, 1]")
        for name in ("gender", "height", "weight"):
            require_spec(getattr(self, name), f"synth.shape.{name}")
            require(0.0 <= getattr(self, name)[0] and getattr(self, name)[1] <= 1.0, f"synth.shape.{name}", "must lie in [0, 1]")


@dataclass
class SynthLegModeConfig:
    """Leg angles of one leg mode (degrees, [min, mode, max]); a random leg leads, the other trails."""

    lead_hip: list[float] = _values(-8.0, 0.0, 12.0)
    trail_hip: list[float] = _values(-8.0, 0.0, 12.0)
    lead_knee: list[float] = _values(0.0, 3.0, 15.0)
    trail_knee: list[float] = _values(0.0, 3.0, 15.0)
    spine_flexion: list[float] = _values(0.0, 0.0, 0.0)


@dataclass
class SynthArmModeConfig:
    """Arm angles of one arm mode (degrees, [min, mode, max]); each arm draws its mode on its own."""

    shoulder_raise: list[float] = _values(-38.0, -30.0, -15.0)
    shoulder_forward: list[float] = _values(-25.0, 5.0, 40.0)
    elbow_bend: list[float] = _values(0.0, 10.0, 100.0)


@dataclass
class SynthPoseConfig:
    """Joint angles in degrees from the A-pose, each a triangular [min, mode, max] (see samplers)."""

    spine_flexion: list[float] = _values(-10.0, 2.0, 25.0)
    spine_side: list[float] = _values(-12.0, 0.0, 12.0)
    spine_twist: list[float] = _values(-25.0, 0.0, 25.0)
    neck_flexion: list[float] = _values(-20.0, 5.0, 30.0)
    neck_side: list[float] = _values(-15.0, 0.0, 15.0)
    neck_twist: list[float] = _values(-45.0, 0.0, 45.0)
    clavicle_raise: list[float] = _values(-5.0, 0.0, 15.0)
    shoulder_twist: list[float] = _values(-40.0, 0.0, 40.0)
    hip_side: list[float] = _values(-4.0, 2.0, 20.0)
    hip_twist: list[float] = _values(-15.0, 0.0, 20.0)
    arm_modes: list[float] = _values(0.5, 0.35, 0.15)  # weights of down, out, raised
    down: SynthArmModeConfig = field(default_factory=SynthArmModeConfig)
    out: SynthArmModeConfig = field(default_factory=SynthArmModeConfig)
    raised: SynthArmModeConfig = field(default_factory=SynthArmModeConfig)
    leg_modes: list[float] = _values(0.5, 0.35, 0.15)  # weights of standing, walking, crouching
    standing: SynthLegModeConfig = field(default_factory=SynthLegModeConfig)
    walking: SynthLegModeConfig = field(default_factory=SynthLegModeConfig)
    crouching: SynthLegModeConfig = field(default_factory=SynthLegModeConfig)

    def __post_init__(self) -> None:
        for name in ("spine_flexion", "spine_side", "spine_twist", "neck_flexion", "neck_side", "neck_twist",
                     "clavicle_raise", "shoulder_twist", "hip_side", "hip_twist"):
            require_spec(getattr(self, name), f"synth.pose.{name}", triangular=True)
        for modes, names in ((("down", "out", "raised"), ("shoulder_raise", "shoulder_forward", "elbow_bend")),
                             (("standing", "walking", "crouching"), ("lead_hip", "trail_hip", "lead_knee", "trail_knee", "spine_flexion"))):
            for mode in modes:
                for name in names:
                    require_spec(getattr(getattr(self, mode), name), f"synth.pose.{mode}.{name}", triangular=True)
        for name, modes in (("arm_modes", "down, out, raised"), ("leg_modes", "standing, walking, crouching")):
            weights = getattr(self, name)
            require(len(weights) == 3 and min(weights) >= 0 and sum(weights) > 0,
                    f"synth.pose.{name}", f"must be 3 non-negative weights ({modes}), not all 0")


@dataclass
class SynthCameraConfig:
    """Weak-perspective cameras (degrees); framing follows ``detect.crop_padding``, jittered."""

    yaw: list[float] = _values(-180.0, 180.0)
    pitch: list[float] = _values(-20.0, 0.0, 20.0)
    roll: list[float] = _values(-10.0, 0.0, 10.0)
    scale_jitter: float = 0.06
    shift_jitter: float = 0.04

    def __post_init__(self) -> None:
        require_spec(self.yaw, "synth.camera.yaw")
        require_spec(self.pitch, "synth.camera.pitch", triangular=True)
        require_spec(self.roll, "synth.camera.roll", triangular=True)
        require(0.0 <= self.scale_jitter < 0.5, "synth.camera.scale_jitter", "must be in [0, 0.5)")
        require(0.0 <= self.shift_jitter < 0.5, "synth.camera.shift_jitter", "must be in [0, 0.5)")


@dataclass
class SynthSolverConfig:
    """The deformation energy E = E_c + rigidity E_r + laplacian E_s (paper Sec. 3.5) and collisions."""

    iterations: int = 3
    contact_weight: float = 50.0
    rigidity: float = 1.0
    laplacian: float = 0.5
    collision_weight: float = 2.0
    collision_margin_m: float = 0.004
    skirt_blend_m: float = 0.2

    def __post_init__(self) -> None:
        require(1 <= self.iterations <= 50, "synth.solver.iterations", "must be 1..50")
        for name in ("contact_weight", "rigidity", "collision_weight"):
            require(getattr(self, name) > 0, f"synth.solver.{name}", "must be positive")
        require(self.laplacian >= 0, "synth.solver.laplacian", "must be >= 0")
        require(0.0 <= self.collision_margin_m <= 0.03, "synth.solver.collision_margin_m", "must be in [0, 0.03] metres")
        require(0.0 <= self.skirt_blend_m <= 1.0, "synth.solver.skirt_blend_m", "must be in [0, 1] metres")


@dataclass
class SynthConfig:
    """``garmentkit synthesize``: how many samples, how they are sharded, and their distributions."""

    num_samples: int = 2000
    samples_per_shard: int = 100
    resolution: int = 128
    workers: int = 2
    batch_size: int = 16
    shards: str = "all"
    dir: str = ""
    shape: SynthShapeConfig = field(default_factory=SynthShapeConfig)
    pose: SynthPoseConfig = field(default_factory=SynthPoseConfig)
    camera: SynthCameraConfig = field(default_factory=SynthCameraConfig)
    solver: SynthSolverConfig = field(default_factory=SynthSolverConfig)

    def __post_init__(self) -> None:
        require(self.num_samples > 0, "synth.num_samples", "must be positive")
        require(1 <= self.samples_per_shard <= 100_000, "synth.samples_per_shard", "must be in 1..100000")
        require(16 <= self.resolution <= 1024 and self.resolution % 8 == 0, "synth.resolution", "must be a multiple of 8 in [16, 1024] pixels")
        require(0 <= self.workers <= 256, "synth.workers", "must be in 0..256 (0 or 1: in this process)")
        require(1 <= self.batch_size <= 256, "synth.batch_size", "must be in 1..256")


@dataclass
class GarmentkitConfig:
    """The whole composed config."""

    garment: str = "tshirt"
    seed: int = 0
    output_dir: str = "outputs"
    body: BodyConfig = field(default_factory=BodyConfig)
    garment_build: GarmentBuildConfig = field(default_factory=GarmentBuildConfig)
    add_garment: AddGarmentConfig = field(default_factory=AddGarmentConfig)
    detect: DetectConfig = field(default_factory=DetectConfig)
    synth: SynthConfig = field(default_factory=SynthConfig)
