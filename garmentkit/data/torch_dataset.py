"""The training view of a ``ShardSet``: a ``torch.utils.data.Dataset`` of tensors for CRNet's losses.

Each item is a dict: ``input`` (C, R', R') float32, ``body2d.encode`` of the stored keypoints,
visibility and person mask at the network's resolution R' (which may differ from the stored R);
``delta`` (M, 3) and ``camera`` (6,) (L_s); ``keypoints_uv`` (K, 2) normalised crop coordinates and
``visibility`` (K,) (L_c); ``garment_uv`` (M, 2), ``garment_visible`` (M,) bool, ``boundary``
(P, 2) and ``boundary_valid`` (P,) bool, points on the contours of the garment mask (L_d,
``losses.boundary_points``); ``anchor_uv`` and ``region_uv`` (R_c, 2); ``index``, the sample's
index in the whole data set.

Inputs are encoded on the fly (in DataLoader workers), or read from a cache that ``precompute``
writes once: (N, C, R', R') uint8 (value * 255, so at most 1/510 off the float encoding), memory
mapped, keyed by the data set's hash, its shards, the resolution and the encoder's source. Both
measured by ``scripts/benchmark_data.py``: the cache feeds 1.3-2x the samples/s of encoding on the
fly at the same worker count and costs under half the CPU per item (0.4 against 0.9 ms at 128 px),
so it is the default (``inputs="auto"``) wherever its file stays under ``CACHE_LIMIT_BYTES``.
"""

import hashlib
import json
from pathlib import Path
from typing import Literal

import numpy as np
import torch
from torch.utils.data import DataLoader, Dataset

from garmentkit import body2d
from garmentkit.atomic import atomic_path
from garmentkit.cache_keys import source_version
from garmentkit.camera import from_pixels
from garmentkit.data.shards import ShardSet
from garmentkit.errors import InputError
from garmentkit.model.losses import boundary_points
from garmentkit.paths import cache_dir

#: Points per item on the garment-mask contour (fixed, so items batch).
BOUNDARY_POINTS = 256
#: ``inputs="auto"`` caches up to this size (2000 samples at 128 px: 0.5 GiB; the paper's 100k at
#: 256 px would be 104 GiB, so such sets encode on the fly).
CACHE_LIMIT_BYTES = 8 * 2**30
#: Cache files of ``precompute`` hold the input times this, rounded, as uint8.
_QUANTUM = 255.0


def encode_sample(sample: dict[str, np.ndarray], resolution: int) -> np.ndarray:
    """The network input (C, resolution, resolution) float32 of a stored sample."""
    body = body2d.Body2D(sample["keypoints"], sample["visibility"], sample["person_mask"].shape[-1], sample["person_mask"])
    return body2d.encode(body, resolution)


def default_cache_folder() -> Path:
    return cache_dir() / "inputs"


def cache_bytes(shards: ShardSet, resolution: int) -> int:
    """Size of the ``precompute`` file of ``shards`` at ``resolution``."""
    return len(shards) * body2d.CHANNELS * resolution * resolution


def cache_file(shards: ShardSet, resolution: int, folder: Path | None = None) -> Path:
    """Where ``precompute`` keeps the inputs of ``shards`` at ``resolution``."""
    encoder = source_version(body2d)
    members = hashlib.sha256(json.dumps([[s.path.name, s.count] for s in shards.shards]).encode()).hexdigest()[:10]
    name = f"{shards.garment}-{shards.config_hash}-{members}-r{resolution}-enc{encoder}.npy"
    return Path(folder if folder is not None else default_cache_folder()) / name


class _Encoded(Dataset):
    """The inputs alone, for ``precompute`` (encoded in DataLoader workers)."""

    def __init__(self, shards: ShardSet, resolution: int) -> None:
        self.shards, self.resolution = shards, resolution

    def __len__(self) -> int:
        return len(self.shards)

    def __getitem__(self, i: int) -> np.ndarray:
        return np.rint(encode_sample(self.shards.sample(i), self.resolution) * _QUANTUM).astype(np.uint8)


def precompute(shards: ShardSet, resolution: int, folder: Path | None = None, workers: int = 0) -> Path:
    """The cache file of ``shards``' inputs at ``resolution``; encoded (with ``workers`` DataLoader
    workers) and written atomically only when it is not there yet."""
    target = cache_file(shards, resolution, folder)
    if target.is_file():
        return target
    loader = DataLoader(_Encoded(shards, resolution), batch_size=64, num_workers=workers, collate_fn=np.stack)
    try:
        with atomic_path(target) as tmp:
            out = np.lib.format.open_memmap(tmp, mode="w+", dtype=np.uint8,
                                            shape=(len(shards), body2d.CHANNELS, resolution, resolution))
            start = 0
            for batch in loader:
                out[start:start + len(batch)] = batch
                start += len(batch)
            out.flush()
            del out
    except OSError as exc:
        raise InputError(f"cannot write the input cache {target}: {exc.strerror or exc}; give another cache folder "
                         "or encode inputs on the fly") from None
    return target


class SyntheticDataset(Dataset):
    """Items of ``shards`` for training at ``resolution`` (default: the stored one).

    ``inputs``: ``"cache"`` reads them from the ``precompute`` file in ``cache_folder`` (made first,
    with ``workers`` processes, if it is not there), ``"encode"`` encodes each item, ``"auto"``
    caches when the file would be at most ``CACHE_LIMIT_BYTES``.
    """

    def __init__(self, shards: ShardSet, resolution: int | None = None, boundary_count: int = BOUNDARY_POINTS,
                 inputs: Literal["auto", "cache", "encode"] = "auto", cache_folder: Path | None = None, workers: int = 0) -> None:
        if inputs not in ("auto", "cache", "encode"):
            raise ValueError(f"inputs must be auto, cache or encode, not {inputs!r}")
        self.shards = shards
        self.resolution = resolution or shards.resolution
        self.boundary_count = boundary_count
        if inputs == "auto":
            inputs = "cache" if cache_bytes(shards, self.resolution) <= CACHE_LIMIT_BYTES else "encode"
        self.cache = precompute(shards, self.resolution, cache_folder, workers) if inputs == "cache" else None
        self._inputs: np.ndarray | None = None  # the memory-mapped cache, opened per process

    def __len__(self) -> int:
        return len(self.shards)

    def __getstate__(self) -> dict:
        return {**self.__dict__, "_inputs": None}  # workers map the cache themselves

    def _input(self, i: int, sample: dict[str, np.ndarray]) -> torch.Tensor:
        if self.cache is None:
            return torch.from_numpy(encode_sample(sample, self.resolution))
        if self._inputs is None:
            self._inputs = np.load(self.cache, mmap_mode="r")
        return torch.from_numpy(np.multiply(self._inputs[i], np.float32(1 / _QUANTUM), dtype=np.float32))

    def __getitem__(self, i: int) -> dict[str, torch.Tensor]:
        sample = self.shards.sample(i)
        boundary, valid = boundary_points(sample["garment_mask"], self.boundary_count)
        keypoints = torch.from_numpy(sample["keypoints"])
        return {
            "input": self._input(i, sample),
            "delta": torch.from_numpy(sample["delta"]),
            "camera": torch.from_numpy(sample["camera"]),
            "keypoints_uv": from_pixels(keypoints, self.shards.resolution),
            "visibility": torch.from_numpy(sample["visibility"]),
            "garment_uv": torch.from_numpy(sample["garment_uv"]),
            "garment_visible": torch.from_numpy(sample["garment_visible"]),
            "boundary": torch.from_numpy(boundary),
            "boundary_valid": torch.from_numpy(valid),
            "anchor_uv": torch.from_numpy(sample["anchor_uv"]),
            "region_uv": torch.from_numpy(sample["region_uv"]),
            "index": torch.from_numpy(sample["sample_index"]),
        }
