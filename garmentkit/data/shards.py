"""A finished synthetic data set opened read-only: ``ShardSet.open(folder)``.

Opening reads ``manifest.json`` and the zip directory and ``.npy`` headers of each finished shard
(shards are uncompressed ``.npz``), and checks them against the manifest; it never creates, writes or
locks anything. ``sample(i)`` then reads just that sample's bytes of each array (one positioned
read per array), so memory stays flat at any data-set size and shuffled access costs the same as
sequential access: 14-21k samples/s shuffled, against 4-7k/s for whole ``load_shard`` files read in
order (``scripts/benchmark_data.py``), which a shuffled epoch would have to reload for almost every
sample once the set outgrows a small cache of shards. A shard whose structure is broken (truncated, not a
zip, arrays of the wrong shape) is an ``InputError`` naming the file; shards the manifest lists as
missing are left out.
"""

import bisect
import functools
import json
import math
import zipfile
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from garmentkit.body2d import KEYPOINT_NAMES
from garmentkit.errors import InputError
from garmentkit.garment.bundle import GarmentBundle
from garmentkit.synth.shard_files import FORMAT_VERSION, MANIFEST_FILE, PACKED, shard_path

#: What a reader needs from ``manifest.json``.
_MANIFEST_KEYS = ("num_shards", "samples_per_shard", "num_samples", "missing_shards", "arrays", "garment",
                  "vertex_count", "resolution", "keypoint_names")
#: A zip local file header: where its name and extra-field lengths are, and its size before them.
_LENGTHS_AT, _LOCAL_HEADER = 26, 30
_HEADER_READERS = {(1, 0): np.lib.format.read_array_header_1_0, (2, 0): np.lib.format.read_array_header_2_0}


@dataclass(frozen=True)
class Layout:
    """One array of a sample as stored: dtype and per-sample shape (masks: packed bits)."""

    dtype: np.dtype
    shape: tuple[int, ...]

    @functools.cached_property
    def nbytes(self) -> int:
        return math.prod(self.shape) * self.dtype.itemsize


@dataclass(frozen=True)
class Shard:
    """A finished shard: its file, sample count and the file offset of each array's data."""

    path: Path
    count: int
    offsets: dict[str, int]


def _first_line(exc: BaseException) -> str:
    text = str(exc).strip()
    return text.splitlines()[0] if text else type(exc).__name__


def _read_manifest(folder: Path) -> dict:
    if not folder.is_dir():
        raise InputError(f"no synthetic data set at {folder}; make it first with `garmentkit synthesize` "
                         "and the same garment and synth.* settings")
    path = folder / MANIFEST_FILE
    if not path.is_file():
        raise InputError(f"{folder} has no {MANIFEST_FILE}; it is not a synthesize folder (run `garmentkit synthesize`)")
    try:
        manifest = json.loads(path.read_text())
        if manifest.get("format_version") != FORMAT_VERSION:
            raise ValueError(f"format version {manifest.get('format_version')}, this garmentkit reads {FORMAT_VERSION}")
        missing = [key for key in _MANIFEST_KEYS if key not in manifest]
        if missing:
            raise ValueError(f"no {', '.join(missing)}")
        _layout(manifest)
    except (OSError, ValueError, AttributeError, KeyError, TypeError) as exc:
        raise InputError(f"cannot read {path}: {_first_line(exc)}") from None
    if list(manifest["keypoint_names"]) != list(KEYPOINT_NAMES):
        raise InputError(f"{folder} was made with other keypoint names than this garmentkit's; re-run synthesize")
    return manifest


def _layout(manifest: dict) -> dict[str, Layout]:
    return {name: Layout(np.dtype(spec["dtype"]), tuple(spec["shape"])) for name, spec in manifest["arrays"].items()}


def _scan_shard(path: Path, count: int, layout: dict[str, Layout]) -> Shard:
    """The data offsets of a shard's arrays, checked against the manifest's layout."""
    try:
        size = path.stat().st_size
        offsets = {}
        with zipfile.ZipFile(path) as archive, open(path, "rb") as handle:
            members = {info.filename: info for info in archive.infolist()}
            for name, expected in layout.items():
                info = members.get(f"{name}.npy")
                if info is None:
                    raise ValueError(f"no array '{name}'")
                if info.compress_type != zipfile.ZIP_STORED:
                    raise ValueError(f"array '{name}' is compressed")
                handle.seek(info.header_offset + _LENGTHS_AT)
                lengths = np.frombuffer(handle.read(4), "<u2")
                handle.seek(info.header_offset + _LOCAL_HEADER + int(lengths.sum()))
                read_header = _HEADER_READERS.get(np.lib.format.read_magic(handle))
                if read_header is None:
                    raise ValueError(f"array '{name}' has an unknown .npy version")
                shape, fortran, dtype = read_header(handle)
                if fortran or dtype != expected.dtype or shape != (count, *expected.shape):
                    raise ValueError(f"array '{name}' is {dtype} {shape}, expected {expected.dtype} {(count, *expected.shape)}")
                offsets[name] = handle.tell()
                if offsets[name] + count * expected.nbytes > size:
                    raise ValueError(f"array '{name}' runs past the end of the file")
    except (OSError, ValueError, zipfile.BadZipFile, EOFError) as exc:
        raise InputError(f"shard {path} is truncated or corrupt ({_first_line(exc)}); delete it and re-run "
                         "`garmentkit synthesize` to remake it") from None
    return Shard(path, count, offsets)


class ShardSet:
    """The finished shards of one synthetic data set (or a split of them), read-only.

    ``len`` counts samples; ``sample(i)`` returns the stored arrays of sample ``i`` (masks unpacked
    to bool (R, R); ``sample_index`` is its index in the whole data set).
    """

    def __init__(self, folder: Path, manifest: dict, shards: list[Shard]) -> None:
        self.folder = folder
        self.manifest = manifest
        self.shards = tuple(shards)
        self.layout = _layout(manifest)
        self._starts = np.cumsum([0] + [s.count for s in self.shards]).tolist()

    @classmethod
    def open(cls, folder: Path, bundle: GarmentBundle | None = None) -> "ShardSet":
        """The finished shards in ``folder`` (``<synth dir>/<garment>/<hash>``); with ``bundle``, check
        that they are of that garment and vertex count."""
        folder = Path(folder)
        manifest = _read_manifest(folder)
        garment, vertices = manifest["garment"], int(manifest["vertex_count"])
        if bundle is not None and garment != bundle.name:
            raise InputError(f"{folder} holds shards of garment '{garment}', not '{bundle.name}'")
        if bundle is not None and vertices != len(bundle.vertices):
            raise InputError(f"{folder} holds '{garment}' shards with {vertices} vertices, but garment '{bundle.name}' "
                             f"has {len(bundle.vertices)} (its template changed; re-run synthesize)")
        per, total, missing = int(manifest["samples_per_shard"]), int(manifest["num_samples"]), set(manifest["missing_shards"])
        finished = [i for i in range(int(manifest["num_shards"])) if i not in missing]
        if not finished:
            raise InputError(f"no finished shards in {folder}; run `garmentkit synthesize garment={garment} "
                             f"synth.dir={folder.parent.parent} ...`")
        layout, shards = _layout(manifest), []
        for i in finished:
            path = shard_path(folder, i)
            if not path.is_file():
                raise InputError(f"shard {path} is finished in {MANIFEST_FILE} but missing; re-run `garmentkit synthesize`")
            shards.append(_scan_shard(path, min(per, total - i * per), layout))
        return cls(folder, manifest, shards)

    @property
    def garment(self) -> str:
        return self.manifest["garment"]

    @property
    def vertex_count(self) -> int:
        return int(self.manifest["vertex_count"])

    @property
    def resolution(self) -> int:
        """Side of the stored crops (keypoints are pixels of it, masks are R x R)."""
        return int(self.manifest["resolution"])

    @property
    def config_hash(self) -> str:
        return self.folder.name

    @property
    def shard_files(self) -> tuple[Path, ...]:
        return tuple(s.path for s in self.shards)

    def __len__(self) -> int:
        return self._starts[-1]

    def split(self, validation_shards: int) -> tuple["ShardSet", "ShardSet"]:
        """(train, validation): validation holds the last ``validation_shards`` shards, so the two
        never overlap and the split does not change while earlier shards stay finished."""
        if not 0 <= validation_shards < len(self.shards):
            raise InputError(f"cannot hold out {validation_shards} of the {len(self.shards)} finished shards of "
                             f"{self.folder} for validation (use 0..{len(self.shards) - 1})")
        cut = len(self.shards) - validation_shards
        return (ShardSet(self.folder, self.manifest, list(self.shards[:cut])),
                ShardSet(self.folder, self.manifest, list(self.shards[cut:])))

    def sample(self, i: int) -> dict[str, np.ndarray]:
        """The arrays of sample ``i`` (0 <= i < len)."""
        if not 0 <= i < len(self):
            raise IndexError(f"sample {i} of {len(self)}")
        k = bisect.bisect_right(self._starts, i) - 1
        shard, row = self.shards[k], i - self._starts[k]
        arrays = {}
        with open(shard.path, "rb", buffering=0) as handle:
            for name, layout in self.layout.items():
                buffer = bytearray(layout.nbytes)
                handle.seek(shard.offsets[name] + row * layout.nbytes)
                if handle.readinto(buffer) != layout.nbytes:
                    raise InputError(f"shard {shard.path} was truncated while reading it; re-run `garmentkit synthesize`")
                arrays[name] = np.frombuffer(buffer, layout.dtype).reshape(layout.shape)
        for name in PACKED:
            arrays[name] = np.unpackbits(arrays[name], axis=-1, count=self.resolution).astype(bool)
        return arrays
