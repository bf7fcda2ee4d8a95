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
