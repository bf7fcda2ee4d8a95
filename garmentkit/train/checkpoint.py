"""Checkpoints: safetensors tensors plus a JSON saying what they belong to; never unpickled.

A checkpoint is a folder written atomically: ``model.safetensors`` (the network's state dict),
``checkpoint.json`` (format, garment name, output size, template digest, data-set hash, the model
and train configs, the step and metrics) and, to resume training, ``optimizer.safetensors`` +
``optimizer.json`` (the optimizer's tensors and the rest of its state). Checkpoints live in a
user-side store keyed by garment, data-set hash and run (``run_dir``), since plugin bundles sit in
read-only site-packages; ``register_checkpoint`` picks the one ``retarget`` uses, and a bundle may
name a shipped one (``garment.yaml: checkpoint``).
"""

import hashlib
import json
from dataclasses import asdict, dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
import torch
from safetensors import SafetensorError
from safetensors.torch import load_file, save_file

from garmentkit.atomic import write_folder_atomic, write_text_atomic
from garmentkit.errors import InputError
from garmentkit.garment.bundle import CHECKPOINT_META_FILE, GarmentBundle
from garmentkit.model.config import ModelConfig
from garmentkit.model.crnet import CRNet
from garmentkit.paths import user_home

FORMAT_VERSION = 1
MODEL_FILE, META_FILE = "model.safetensors", CHECKPOINT_META_FILE
OPTIMIZER_FILE, OPTIMIZER_META_FILE = "optimizer.safetensors", "optimizer.json"


@dataclass
class CheckpointMeta:
    """What a checkpoint belongs to and how it was made."""

    garment: str
    vertex_count: int
    template_digest: str
    dataset_hash: str
    model: dict[str, Any]
    train: dict[str, Any] = field(default_factory=dict)
    step: int = 0
    metrics: dict[str, Any] = field(default_factory=dict)
    format_version: int = FORMAT_VERSION


def template_digest(bundle: GarmentBundle) -> str:
    """A short hash of the template's vertices and faces (the network's output depends on both)."""
    digest = hashlib.sha256(np.ascontiguousarray(bundle.vertices, np.float32).tobytes())
    digest.update(np.ascontiguousarray(bundle.faces, np.int64).tobytes())
    return digest.hexdigest()[:16]


CURRENT_FILE = "current.json"


def runs_dir(garment: str) -> Path:
    """The user-side store of ``garment``'s training runs and its registered checkpoint."""
    return user_home() / "checkpoints" / garment


def run_dir(garment: str, dataset_hash: str, run: str) -> Path:
    """The folder of one training run: ``checkpoint/``, ``metrics.jsonl``, ``loss_curve.png``."""
    return runs_dir(garment) / dataset_hash / run


def register_checkpoint(garment: str, folder: Path) -> Path:
    """Make ``folder`` the checkpoint ``retarget`` uses for ``garment``."""
    target = runs_dir(garment) / CURRENT_FILE
    write_text_atomic(target, json.dumps({"checkpoint": str(Path(folder).resolve())}) + "\n")
    return target


def registered_checkpoint(garment: str) -> Path | None:
    """The checkpoint ``register_checkpoint`` picked for ``garment``, or None."""
    current = runs_dir(garment) / CURRENT_FILE
    if not current.is_file():
        return None
    try:
        return Path(json.loads(current.read_text())["checkpoint"])
    except (OSError, ValueError, KeyError, TypeError):
        raise InputError(f"{current} is damaged; delete it or run `garmentkit pipeline garment={garment}`") from None


def find_checkpoint(bundle: GarmentBundle) -> Path | None:
    """The registered checkpoint of ``bundle`` (``register_checkpoint``), else the one its bundle
    ships (``garment.yaml: checkpoint``), else None."""
    registered = registered_checkpoint(bundle.name)
    if registered is not None:
        return registered
    if bundle.spec.checkpoint:
        return bundle.file(bundle.spec.checkpoint)
    return None


def _optimizer_parts(optimizer: torch.optim.Optimizer) -> tuple[dict[str, torch.Tensor], dict]:
    """The optimizer state as safetensors tensors and a JSON-ready rest."""
    state = optimizer.state_dict()
    tensors, rest = {}, {}
    for index, values in state["state"].items():
        for name, value in values.items():
            if isinstance(value, torch.Tensor):
                tensors[f"{index}.{name}"] = value.detach().cpu().contiguous()
            else:
                rest.setdefault(str(index), {})[name] = value
    return tensors, {"state": rest, "param_groups": state["param_groups"]}


def write_model_folder(folder: Path, model: torch.nn.Module, meta_file: str, meta: Any,
                       optimizer: torch.optim.Optimizer | None = None) -> Path:
    """Write ``model``'s state dict (``MODEL_FILE``), the dataclass ``meta`` as JSON (``meta_file``) and
    ``optimizer``'s state, to resume (``OPTIMIZER_FILE`` + ``OPTIMIZER_META_FILE``), to ``folder`` atomically."""

    def build(staging: Path) -> None:
        save_file({k: v.detach().cpu().contiguous() for k, v in model.state_dict().items()}, str(staging / MODEL_FILE))
        (staging / meta_file).write_text(json.dumps(asdict(meta), indent=1, sort_keys=True))
        if optimizer is not None:
            tensors, rest = _optimizer_parts(optimizer)
            save_file(tensors, str(staging / OPTIMIZER_FILE))
            (staging / OPTIMIZER_META_FILE).write_text(json.dumps(rest))

    return write_folder_atomic(folder, build)


def save_checkpoint(folder: Path, model: CRNet, meta: CheckpointMeta, optimizer: torch.optim.Optimizer | None = None) -> Path:
    """Write ``model`` (and ``optimizer``, to resume) to ``folder`` atomically."""
    return write_model_folder(folder, model, META_FILE, meta, optimizer)


def read_json_meta(folder: Path, meta_file: str, cls: type, version: int, what: str, hint: str = ""):
    """The dataclass ``cls`` stored as JSON in ``folder / meta_file``, or an ``InputError`` saying what is
    wrong: missing (``hint`` added), unreadable, or of another format than ``version``; ``what`` names
    the kind of folder in the messages."""
    path = Path(folder) / meta_file
    if not path.is_file():
        raise InputError(f"{folder} is not a {what} (no {meta_file}){hint}")
    try:
        meta = cls(**json.loads(path.read_text()))
    except (OSError, ValueError, TypeError) as exc:
        raise InputError(f"{what} {folder} is damaged: {meta_file} is unreadable ({type(exc).__name__})") from None
    if meta.format_version != version:
        raise InputError(f"{what} {folder} has format {meta.format_version}; this garmentkit reads format {version}")
    return meta


def read_meta(folder: Path) -> CheckpointMeta:
    """The ``checkpoint.json`` of ``folder``, or an ``InputError`` saying what is wrong."""
    return read_json_meta(folder, META_FILE, CheckpointMeta, FORMAT_VERSION, "checkpoint")


def check_belongs(meta: CheckpointMeta, bundle: GarmentBundle, folder: Path) -> None:
    """Refuse a checkpoint made for another garment, output size or template."""
    if meta.garment != bundle.name:
        raise InputError(f"checkpoint {folder} belongs to garment '{meta.garment}', not '{bundle.name}'")
    if meta.vertex_count != bundle.output_size:
        raise InputError(f"checkpoint {folder} outputs {meta.vertex_count} vertices; garment '{bundle.name}' has {bundle.output_size}")
    if meta.template_digest != template_digest(bundle):
        raise InputError(f"checkpoint {folder} was trained on another version of garment '{bundle.name}' "
                         "(its template changed); train it again")


def load_tensors(path: Path, folder: Path) -> dict[str, torch.Tensor]:
    """The safetensors file ``path`` of checkpoint ``folder``, or an ``InputError`` naming the damage."""
    try:
        return load_file(str(path))
    except (OSError, SafetensorError, ValueError) as exc:
        raise InputError(f"checkpoint {folder} is damaged or truncated ({path.name}: {' '.join(str(exc).split())[:80]})") from None


def load_checkpoint(folder: Path, bundle: GarmentBundle | None = None) -> tuple[CRNet, CheckpointMeta]:
    """The network stored in ``folder`` (in eval mode) and its metadata; refused with one line if
    it belongs to another garment than ``bundle`` or is damaged."""
    folder = Path(folder)
    meta = read_meta(folder)
    if bundle is not None:
        check_belongs(meta, bundle, folder)
    model = CRNet(ModelConfig(**meta.model), meta.vertex_count)
    state = load_tensors(folder / MODEL_FILE, folder)
    try:
        model.load_state_dict(state)
    except RuntimeError as exc:
        raise InputError(f"checkpoint {folder} does not match its own model config ({' '.join(str(exc).split())[:100]})") from None
    return model.eval(), meta


def load_optimizer_state(folder: Path, optimizer: torch.optim.Optimizer) -> bool:
    """Restore ``optimizer`` from ``folder``; False when the checkpoint has no optimizer state."""
    folder = Path(folder)
    if not (folder / OPTIMIZER_FILE).is_file():
        return False
    tensors = load_tensors(folder / OPTIMIZER_FILE, folder)
    try:
        rest = json.loads((folder / OPTIMIZER_META_FILE).read_text())
    except (OSError, ValueError):
        raise InputError(f"checkpoint {folder} is damaged: {OPTIMIZER_META_FILE} is unreadable") from None
    state: dict[int, dict[str, Any]] = {}
    for key, value in tensors.items():
        index, name = key.split(".", 1)
        state.setdefault(int(index), {})[name] = value
    for index, values in rest["state"].items():
        state.setdefault(int(index), {}).update(values)
    try:
        optimizer.load_state_dict({"state": state, "param_groups": rest["param_groups"]})
    except ValueError as exc:  # e.g. written by a garmentkit whose optimizer had other parameter groups
        raise InputError(f"checkpoint {folder}: its optimizer state does not fit this run ({' '.join(str(exc).split())[:80]}); "
                         f"delete the folder to train the run afresh") from None
    return True
