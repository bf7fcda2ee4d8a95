"""The files of a synthetic data set folder: ``config.json`` (what the hash covers),
``manifest.json`` (counts, array shapes, names) and ``shard-NNNNN.npz``.

Shards are written atomically; one that exists with the expected sample count is finished. Arrays
are plain ``.npz`` (read with ``allow_pickle=False``); masks are bit-packed along their last axis
(``load_shard`` unpacks them).
"""

import json
import os
import zlib
from pathlib import Path

import numpy as np

from garmentkit.atomic import atomic_path, write_text_atomic
from garmentkit.errors import InputError
from garmentkit.synth.dataset_plan import FORMAT_VERSION, Plan

CONFIG_FILE, MANIFEST_FILE = "config.json", "manifest.json"
#: Masks stored bit-packed along their last axis.
PACKED = ("person_mask", "garment_mask")


def shard_path(folder: Path, index: int) -> Path:
    return Path(folder) / f"shard-{index:05d}.npz"


def shard_samples(path: Path) -> int:
    """Samples in a finished shard, or 0 if it is missing or unreadable."""
    try:
        with np.load(path, allow_pickle=False) as data:
            return len(data["sample_index"])
    except (OSError, ValueError, KeyError, EOFError, zlib.error):
        return 0


def write_shard(path: Path, arrays: dict[str, np.ndarray]) -> None:
    """Write atomically, readable by all (a data set on shared storage serves many users)."""
    with atomic_path(path) as tmp:
        with open(tmp, "wb") as handle:
            np.savez(handle, **arrays)
        os.chmod(tmp, 0o644)


def load_shard(path: Path) -> dict[str, np.ndarray]:
    """All arrays of a shard, masks unpacked to bool (n, R, R)."""
    with np.load(path, allow_pickle=False) as data:
        arrays = {name: data[name] for name in data.files}
    for name in PACKED:
        arrays[name] = np.unpackbits(arrays[name], axis=-1).astype(bool)
    return arrays


def prepare_folder(p: Plan) -> None:
    """Create the folder and its config.json; refuse one that holds a different config."""
    p.folder.mkdir(parents=True, exist_ok=True)
    config_file = p.folder / CONFIG_FILE
    if config_file.exists():
        try:
            stored = json.loads(config_file.read_text())
        except (OSError, ValueError):
            stored = None
        if stored != p.key:
            raise InputError(f"{config_file} does not match this config (hash {p.folder.name}); move that folder away")
    else:
        write_text_atomic(config_file, json.dumps(p.key, indent=1, sort_keys=True))


def write_manifest(p: Plan, info: dict) -> dict:
    """Scan the folder and write ``manifest.json``: what the data set has and what is missing."""
    finished = [shard_samples(shard_path(p.folder, i)) == size for i, size in enumerate(p.shard_sizes)]
    layout = {}
    if any(finished):
        with np.load(shard_path(p.folder, finished.index(True)), allow_pickle=False) as data:
            layout = {name: {"shape": list(data[name].shape[1:]), "dtype": str(data[name].dtype)} for name in data.files}
    manifest = {
        "format_version": FORMAT_VERSION,
        "config_hash": p.folder.name,
        "num_samples": sum(p.shard_sizes),
        "samples_per_shard": p.shard_sizes[0],
        "num_shards": len(p.shard_sizes),
        "finished_shards": int(sum(finished)),
        "finished_samples": int(sum(size for size, done in zip(p.shard_sizes, finished) if done)),
        "missing_shards": [i for i, done in enumerate(finished) if not done],
        "shard_files": [shard_path(p.folder, i).name for i in range(len(p.shard_sizes))],
        "arrays": layout,  # per sample, as stored (packed masks: bits along the last axis)
        **info,
    }
    write_text_atomic(p.folder / MANIFEST_FILE, json.dumps(manifest, indent=1))
    return manifest

