"""Shipping a trained checkpoint inside a garment bundle, so ``retarget`` works right after install.

A bundle's ``garment.yaml: checkpoint`` names a folder in the bundle holding the weights and
metadata of a checkpoint (``model.safetensors``, ``checkpoint.json``; no optimizer state).
``find_checkpoint`` prefers a checkpoint the user registered (``garmentkit pipeline``) over it.
"""

import shutil
from dataclasses import replace
from pathlib import Path

from garmentkit.atomic import write_folder_atomic
from garmentkit.garment.bundle import BUNDLE_FILE, GarmentBundle, load_bundle, write_spec
from garmentkit.train.checkpoint import META_FILE, MODEL_FILE, load_checkpoint

#: The folder name of a shipped checkpoint inside its bundle.
SHIPPED_FOLDER = "checkpoint"


def ship_checkpoint(source: Path, bundle: GarmentBundle) -> GarmentBundle:
    """Copy the checkpoint ``source`` into ``bundle``'s folder and name it in ``garment.yaml``;
    the bundle is rewritten atomically. Refused (``InputError``) when ``source`` belongs to another
    garment, output size or template, or is damaged."""
    load_checkpoint(Path(source), bundle)
    spec = replace(bundle.spec, checkpoint=SHIPPED_FOLDER)
    old = bundle.spec.checkpoint

    def build(staging: Path) -> None:
        for item in bundle.path.iterdir():
            if item.name in (BUNDLE_FILE, SHIPPED_FOLDER, old) or item.name.startswith("."):
                continue
            (shutil.copytree if item.is_dir() else shutil.copyfile)(item, staging / item.name)
        (staging / SHIPPED_FOLDER).mkdir()
        for name in (MODEL_FILE, META_FILE):
            shutil.copyfile(Path(source) / name, staging / SHIPPED_FOLDER / name)
        write_spec(staging, spec)

    return load_bundle(write_folder_atomic(bundle.path, build))


def shipped_size(bundle: GarmentBundle) -> int:
    """Bytes of the checkpoint ``bundle`` ships (0 when it ships none)."""
    if not bundle.spec.checkpoint:
        return 0
    return sum(p.stat().st_size for p in bundle.file(bundle.spec.checkpoint).iterdir() if p.is_file())
