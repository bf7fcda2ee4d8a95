"""Typed config sections of the network (``model``) and of its losses (``loss``); ranges here.

Defaults are the CPU preset; ``PRESETS`` holds it and the paper-shaped ones as plain dicts of
``ModelConfig`` fields. A value out of range raises ``ConfigError`` naming the key, e.g.
``model.widths``.
"""

from dataclasses import asdict, dataclass, field

from garmentkit.config_checks import require

COMPRESSORS = ("pooled", "flatten")
HEADS = ("basis", "dense")


@dataclass
class ModelConfig:
    """CRNet's shape (supplementary Sec. B): conv blocks, one compressor per block, two MLP heads.

    resolution: input side in pixels; widths: channels of each stride-2 conv block (one depth
    level each); convs_per_block: 3x3 convs per block (the first has stride 2); compressor:
    ``pooled`` (average-pool each level to ``pool_size`` x ``pool_size``, 1x1 conv, FC) or
    ``flatten`` (1x1 conv, flatten the whole level map, FC: the paper's form);
    compressor_channels: channels after the 1x1 conv; compressor_dim: FC output per level
    (LayerNorm'd, then all levels are concatenated); head: ``basis`` (MLP to ``basis_size``
    coefficients of a fixed linear basis of ΔM) or ``dense`` (MLP ending in a linear layer to 3M);
    head_hidden / camera_hidden: hidden widths of the deformation and camera MLPs.
    """

    resolution: int = 128
    widths: list[int] = field(default_factory=lambda: [16, 32, 64, 96, 128])
    convs_per_block: int = 1
    compressor: str = "pooled"
    pool_size: int = 4
    compressor_channels: int = 16
    compressor_dim: int = 192
    head: str = "basis"
    basis_size: int = 64
    head_hidden: list[int] = field(default_factory=lambda: [256, 256])
    camera_hidden: list[int] = field(default_factory=lambda: [128])

    def __post_init__(self) -> None:
        require(1 <= len(self.widths) <= 8 and all(1 <= w <= 2048 for w in self.widths),
                "model.widths", "must be 1..8 block widths, each in 1..2048 channels")
        smallest = self.resolution // 2 ** len(self.widths)
        require(32 <= self.resolution <= 1024 and smallest * 2 ** len(self.widths) == self.resolution,
                "model.resolution", f"must be in [32, 1024] pixels and divisible by 2^{len(self.widths)} (one halving per block)")
        require(1 <= self.convs_per_block <= 4, "model.convs_per_block", "must be 1..4")
        require(self.compressor in COMPRESSORS, "model.compressor", f"must be one of {', '.join(COMPRESSORS)}")
        require(1 <= self.pool_size <= smallest, "model.pool_size",
                f"must be in 1..{smallest} (the deepest level's map side at this resolution)")
        require(1 <= self.compressor_channels <= 1024, "model.compressor_channels", "must be in 1..1024")
        require(8 <= self.compressor_dim <= 4096, "model.compressor_dim", "must be in 8..4096")
        require(self.head in HEADS, "model.head", f"must be one of {', '.join(HEADS)}")
        require(1 <= self.basis_size <= 1024, "model.basis_size", "must be in 1..1024")
        for name in ("head_hidden", "camera_hidden"):
            require(len(getattr(self, name)) <= 6 and all(1 <= w <= 8192 for w in getattr(self, name)),
                    f"model.{name}", "must be at most 6 hidden widths, each in 1..8192")


@dataclass
class LossConfig:
    """Weights and scales of the losses (``garmentkit.model.losses``).

    L_s: each term is a mean squared error divided by the square of its ``*_scale`` (the typical
    spread of that quantity in the synthetic data, ``conf/synth``), so each is O(1) before its
    ``*_weight``; yaw compares (sin, cos) pairs (already O(1)); the coefficient term compares basis
    coefficients, which the basis head keeps at unit variance. L_c: a region counts only where every
    keypoint with ``|weight| > contact_min_weight`` has visibility ``>= visibility_threshold``.
    L_d: Chamfer pairs farther apart than ``silhouette_threshold`` (normalised crop units, where the
    crop side is 2) are outliers and dropped.
    """

    delta_weight: float = 1.0
    coefficient_weight: float = 1.0
    yaw_weight: float = 1.0
    angle_weight: float = 1.0
    translation_weight: float = 1.0
    scale_weight: float = 1.0
    projection_weight: float = 1.0
    delta_scale_m: float = 0.05
    angle_scale_rad: float = 0.1
    translation_scale: float = 0.05
    log_scale_scale: float = 0.05
    projection_scale: float = 0.05  # normalised crop units (2.5 % of the crop side)
    contact_min_weight: float = 0.05
    visibility_threshold: float = 0.5
    silhouette_threshold: float = 0.1

    def __post_init__(self) -> None:
        for name in ("delta_weight", "coefficient_weight", "yaw_weight", "angle_weight", "translation_weight", "scale_weight",
                     "projection_weight"):
            require(getattr(self, name) >= 0, f"loss.{name}", "must be >= 0")
        for name in ("delta_scale_m", "angle_scale_rad", "translation_scale", "log_scale_scale", "projection_scale"):
            require(getattr(self, name) > 0, f"loss.{name}", "must be positive")
        require(0.0 <= self.contact_min_weight < 1.0, "loss.contact_min_weight", "must be in [0, 1)")
        require(0.0 <= self.visibility_threshold <= 1.0, "loss.visibility_threshold", "must be in [0, 1]")
        require(0.0 < self.silhouette_threshold <= 2.0 * 2 ** 0.5, "loss.silhouette_threshold",
                "must be in (0, 2.83] normalised crop units (the crop diagonal)")


#: Model presets as plain dicts of every ``ModelConfig`` field. ``default``: the CPU net
#: (``scripts/benchmark_crnet.py`` measures it). ``paper``: supplementary Sec. B at the paper's
#: 256 px: four VGG blocks (two 3x3 convs each, widths 64-512), flatten compressors to 512, four
#: levels concatenated to 2048, FC layers to the dense 3M output. ``literal128``: the paper's form
#: at 128 px with the CPU widths (shared DESIGN.md section 6): five blocks 16-128, flatten + FC-512
#: compressors, a 512 -> 3M dense head.
PRESETS: dict[str, dict] = {
    "default": asdict(ModelConfig()),
    "paper": asdict(ModelConfig(
        resolution=256, widths=[64, 128, 256, 512], convs_per_block=2, compressor="flatten",
        compressor_channels=4, compressor_dim=512, head="dense", head_hidden=[1024, 512], camera_hidden=[512, 256])),
    "literal128": asdict(ModelConfig(
        resolution=128, widths=[16, 32, 64, 96, 128], convs_per_block=1, compressor="flatten",
        compressor_channels=8, compressor_dim=512, head="dense", head_hidden=[512], camera_hidden=[512])),
}


def preset(name: str) -> ModelConfig:
    """The ``ModelConfig`` of preset ``name`` (a key of ``PRESETS``)."""
    require(name in PRESETS, "model", f"unknown preset {name!r}; one of {', '.join(PRESETS)}")
    return ModelConfig(**PRESETS[name])
