"""Where a training run starts (``train.init``).

- empty: from scratch (a fresh network, its basis and camera normalisation fitted on this set);
- a checkpoint of the same garment: continued whole (e.g. ``train=full`` from a synthetic run);
- another garment's checkpoint: its **encoder and camera head** start this run, the deformation
  head starts fresh on this garment's basis (the trainer runs the borrowed parts at
  ``train.transfer_lr`` of the lr, ramped over ``train.transfer_warmup``). The input ``s`` is the
  person's limbs and silhouette, with no channel of the garment's own, and the poses, shapes and
  cameras are the synthesize stage's for every garment, so reading the body and the camera is the
  same job whichever garment a network was trained for; only ΔM is the garment's own;
- ``auto``: the checkpoint of the first garment in ``DONORS`` that is not the one being trained
  (so no garment starts from its own weights), or from scratch when that checkpoint has other
  ``model.*`` settings (e.g. ``model=paper``) or none exists.

A garment name stands for its checkpoint (registered, else shipped); anything else is a folder.
"""

from collections.abc import Callable
from dataclasses import asdict, dataclass
from pathlib import Path

from garmentkit.errors import ConfigError, GarmentkitError
from garmentkit.garment.bundle import GarmentBundle
from garmentkit.model.crnet import CRNet
from garmentkit.model.config import ModelConfig
from garmentkit.train.checkpoint import MODEL_FILE, load_checkpoint, load_tensors, read_meta

#: Garments whose checkpoints ``train.init=auto`` starts from, in this order.
DONORS = ("tshirt", "sleeveless")
#: The parts of CRNet that read the body and camera, shared by every garment.
BODY_READING_PARTS = ("encoder.", "camera_head.")

CheckpointOf = Callable[[str], Path | None]


@dataclass
class Start:
    """The network a run starts from and how it got it (``how``: scratch, continued, transferred)."""

    model: CRNet
    how: str
    source: Path | None = None

    def describe(self) -> str:
        """One line for the log: where the weights came from."""
        if self.how == "scratch":
            return "from scratch"
        if self.how == "continued":
            return f"continuing {self.source}"
        return f"encoder and camera head from {self.source}, a fresh deformation head"


def init_folder(init: str, garment: str, checkpoint_of: CheckpointOf, model_cfg: ModelConfig) -> Path | None:
    """The checkpoint folder ``train.init`` names for a run of ``garment``, or None (from scratch)."""
    if not init:
        return None
    if init == "auto":
        for donor in DONORS:
            folder = checkpoint_of(donor) if donor != garment else None
            if folder is not None:
                return folder if read_meta(folder).model == asdict(model_cfg) else None
        return None
    if "/" in init or Path(init).is_dir():
        return Path(init)
    try:
        folder = checkpoint_of(init)
    except GarmentkitError as exc:  # an unknown garment: say which key it came from
        raise ConfigError(f"train.init={init}: not a checkpoint folder, and {exc}") from None
    if folder is None:
        raise ConfigError(f"train.init={init}: garment '{init}' has no checkpoint to start from")
    return folder


def start_model(folder: Path | None, bundle: GarmentBundle, model_cfg: ModelConfig, fresh: Callable[[], CRNet]) -> Start:
    """The network a run of ``bundle`` starts from: ``fresh()``, the checkpoint in ``folder`` whole
    (same garment), or ``fresh()`` with the checkpoint's encoder and camera head (another garment)."""
    if folder is None:
        return Start(fresh(), "scratch")
    meta = read_meta(folder)
    if meta.model != asdict(model_cfg):
        raise ConfigError(f"train.init={folder} was trained with other model.* settings than this run")
    if meta.garment == bundle.name:
        return Start(load_checkpoint(folder, bundle)[0], "continued", folder)
    model = fresh()
    parts = {k: v for k, v in load_tensors(folder / MODEL_FILE, folder).items() if k.startswith(BODY_READING_PARTS)}
    missing, unexpected = model.load_state_dict(parts, strict=False)
    left = [k for k in missing if not k.startswith("deformation_head.")]
    if left or unexpected:
        raise ConfigError(f"train.init={folder}: its encoder or camera head does not fit this network ({(left + unexpected)[0]})")
    return Start(model, "transferred", folder)
