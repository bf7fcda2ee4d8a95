"""Typed config of the train stage (``train``): optimisation, the self-supervised losses, data, runs.

The ablations of paper Table 1 are presets over these defaults: ``train=synthetic`` (L_s only: the
defaults), ``train=contact`` (+ L_c on real photos), ``train=full`` (+ L_c + L_d).
"""

from dataclasses import dataclass, field

from garmentkit.config_checks import require, require_spec, values_field

OPTIMIZERS = ("sgd", "adam")
DEVICES = ("auto", "cpu", "cuda")
INPUTS = ("auto", "cache", "encode")


@dataclass
class AugmentConfig:
    """Augmentations of synthetic batches (paper Sec. 4), exact for the targets: rotation about the
    crop centre (it adds to the camera roll), shift, zoom, and a mirror flip with left/right swapped."""

    rotation_deg: float = 10.0  # uniform in [-this, this]
    shift: float = 0.05  # uniform in [-this, this] normalised crop units, per axis
    zoom: list[float] = values_field(0.92, 1.08)  # uniform scale about the crop centre
    flip: float = 0.5  # probability of a mirror flip (needs a left/right-symmetric template)

    def __post_init__(self) -> None:
        require(0.0 <= self.rotation_deg <= 45.0, "train.augment.rotation_deg", "must be in [0, 45] degrees")
        require(0.0 <= self.shift <= 0.3, "train.augment.shift", "must be in [0, 0.3]")
        require_spec(self.zoom, "train.augment.zoom")
        require(0.5 <= self.zoom[0] and self.zoom[1] <= 2.0, "train.augment.zoom", "must lie in [0.5, 2]")
        require(0.0 <= self.flip <= 1.0, "train.augment.flip", "must be in [0, 1]")


@dataclass
class TrainConfig:
    """``garmentkit train``: CRNet on a garment's synthetic shards (plus real photos for L_c / L_d)."""

    steps: int = 1000  # optimizer steps (~4 min on 2 CPU cores from another garment's encoder; from scratch 5000 suit, ~15 min)
    batch_size: int = 32
    optimizer: str = "adam"  # adam, or sgd as in the paper (then lr 0.01 and momentum 0.9 suit)
    lr: float = 1e-3
    momentum: float = 0.9  # sgd only
    weight_decay: float = 0.0
    final_lr: float = 0.05  # cosine decay to this share of lr
    contact_weight: float = 0.0  # L_c on real batches (train=contact, train=full)
    silhouette_weight: float = 0.0  # L_d on real batches (train=full)
    real_images: str = ""  # a folder of photos of people for L_c / L_d ("": synthetic only)
    real_every: int = 4  # one real batch after this many synthetic ones
    real_batch_size: int = 8
    validation_shards: int = 4  # the last finished shards, never trained on
    validate_every: int = 250  # 4 points on the validation curve of a default run
    checkpoint_every: int = 250
    log_every: int = 20
    workers: int = 0  # DataLoader processes (0: in this process; fastest on 2 cores with the input cache)
    inputs: str = "auto"  # synthetic inputs: auto, cache (encoded once) or encode (every time)
    device: str = "auto"  # auto: CUDA with mixed precision when present, else CPU
    threads: int = 0  # torch CPU threads (0: torch's default)
    run: str = "default"  # name of the run in the checkpoint store
    # where the run starts (garmentkit.train.start): auto (another garment's encoder and camera head, see DONORS),
    # a checkpoint folder or garment name (the same garment's: continued whole), or empty (from scratch)
    init: str = "auto"
    transfer_lr: float = 0.3  # lr share of an encoder and camera head taken from another garment (train.init)
    transfer_warmup: float = 0.25  # share of the steps over which that lr ramps up from 0 (the fresh head learns first)
    augment: AugmentConfig = field(default_factory=AugmentConfig)

    def __post_init__(self) -> None:
        for name in ("steps", "batch_size", "real_every", "real_batch_size", "validate_every", "checkpoint_every", "log_every"):
            require(getattr(self, name) >= 1, f"train.{name}", "must be at least 1")
        require(self.optimizer in OPTIMIZERS, "train.optimizer", f"must be one of {', '.join(OPTIMIZERS)}")
        require(0.0 < self.lr <= 10.0, "train.lr", "must be in (0, 10]")
        require(0.0 <= self.momentum < 1.0, "train.momentum", "must be in [0, 1)")
        require(self.weight_decay >= 0.0, "train.weight_decay", "must be >= 0")
        require(0.0 <= self.final_lr <= 1.0, "train.final_lr", "must be in [0, 1]")
        require(0.0 <= self.transfer_lr <= 1.0, "train.transfer_lr", "must be in [0, 1]")
        require(0.0 <= self.transfer_warmup <= 1.0, "train.transfer_warmup", "must be in [0, 1]")
        require(self.contact_weight >= 0.0 and self.silhouette_weight >= 0.0, "train.contact_weight",
                "the loss weights must be >= 0")
        require(self.validation_shards >= 1, "train.validation_shards", "must be at least 1")
        require(0 <= self.workers <= 64, "train.workers", "must be in 0..64")
        require(self.inputs in INPUTS, "train.inputs", f"must be one of {', '.join(INPUTS)}")
        require(self.device in DEVICES, "train.device", f"must be one of {', '.join(DEVICES)}")
        require(0 <= self.threads <= 256, "train.threads", "must be in 0..256")
        require(bool(self.run) and "/" not in self.run, "train.run", "must be a plain name")


#: The ablations of paper Table 1 as presets over ``TrainConfig`` (``train=NAME``): L_s only, + L_c,
#: + L_c + L_d; the self-supervised losses act on ``train.real_images``.
TRAIN_PRESETS: dict[str, dict] = {
    "synthetic": {},
    "contact": {"contact_weight": 10.0},
    "full": {"contact_weight": 10.0, "silhouette_weight": 10.0},
}
