"""The synthetic data set on disk: shards, manifest, resume, local workers, and reading it back.

Layout: ``<synth.dir or output_dir/synth>/<garment>/<config hash>/`` holds ``config.json`` (what the
hash covers), ``manifest.json`` (counts, array shapes, names) and ``shard-NNNNN.npz`` files. The
hash covers everything that changes a sample (garment files, body model, seed, the synth section
except ``num_samples``/``workers``/``shards``/``dir``, ``detect.crop_padding``), so a changed config
gets a new folder and never mixes with old shards, and raising ``num_samples`` reuses every
finished shard. Shard ``i`` holds samples ``i * samples_per_shard ...``; sample ``j`` of shard
``i`` is a pure function of (seed, garment, i, j). Shards are written atomically; one that exists
with the expected sample count is finished and skipped. Arrays are plain ``.npz`` (read with
``allow_pickle=False``); masks are bit-packed along their last axis (``load_shard`` unpacks them).
"""

import functools
import hashlib
import json
import math
import multiprocessing
import os
import zlib
from collections.abc import Callable, Iterator
from contextlib import contextmanager
from dataclasses import dataclass
from pathlib import Path

import numpy as np
from omegaconf import DictConfig, OmegaConf
from tqdm import tqdm

from garmentkit import body2d
from garmentkit.atomic import atomic_path, write_text_atomic
from garmentkit.body.model import BodyModel
from garmentkit.body.poses import PoseSampler
from garmentkit.components import load_body_model
from garmentkit.errors import ConfigError, InputError
from garmentkit.garment.bundle import GarmentBundle, load_bundle
from garmentkit.synth.sample import SampleGenerator

FORMAT_VERSION = 1
CONFIG_FILE = "config.json"
MANIFEST_FILE = "manifest.json"
PACKED = ("person_mask", "garment_mask")
#: Synth keys that do not change any sample, so they stay out of the hash.
UNHASHED = ("num_samples", "workers", "shards", "dir")
THREAD_VARIABLES = ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS")


@dataclass(frozen=True)
class Plan:
    """Where a data set lives and which shards a run makes."""

    folder: Path
    key: dict
    shard_sizes: list[int]  # samples in each shard of the whole data set
    selected: list[int]  # shards this run is responsible for


def _file_digest(path: Path) -> str:
    return hashlib.sha256(Path(path).read_bytes()).hexdigest()


def dataset_key(cfg: DictConfig, bundle) -> dict:
    """Everything a sample depends on (hashed into the folder name)."""
    synth = OmegaConf.to_container(cfg.synth, resolve=True)
    return {
        "format_version": FORMAT_VERSION,
        "garment": bundle.name,
        "garment_files": {name: _file_digest(bundle.file(name)) for name in (bundle.spec.template, bundle.spec.derived)},
        "body_model": cfg.body.model,
        "seed": int(cfg.seed),
        "crop_padding": float(cfg.detect.crop_padding),
        "synth": {k: v for k, v in synth.items() if k not in UNHASHED},
    }


def config_hash(key: dict) -> str:
    return hashlib.sha256(json.dumps(key, sort_keys=True).encode()).hexdigest()[:12]


def parse_shards(spec: str, count: int) -> list[int]:
    """Shard indices from ``all``, ``7``, ``3-7`` or ``0-9,20-29`` (ranges inclusive)."""
    if str(spec).strip() == "all":
        return list(range(count))
    chosen: set[int] = set()
    for part in str(spec).split(","):
        try:
            low, _, high = part.strip().partition("-")
            first, last = int(low), int(high or low)
        except ValueError:
            raise ConfigError(f"bad value for config key 'synth.shards': '{spec}' (use all, 7, 3-7 or 0-9,20-29)") from None
        if not 0 <= first <= last < count:
            raise ConfigError(f"bad value for config key 'synth.shards': '{part.strip()}' is not a range within 0-{count - 1} ({count} shards)")
        chosen.update(range(first, last + 1))
    return sorted(chosen)


def plan(cfg: DictConfig, bundle) -> Plan:
    """The data set folder and the shards of this run, from the config."""
    synth = cfg.synth
    key = dataset_key(cfg, bundle)
    root = Path(synth.dir) if synth.dir else Path(cfg.output_dir) / "synth"
    per = synth.samples_per_shard
    count = math.ceil(synth.num_samples / per)
    sizes = [min(per, synth.num_samples - i * per) for i in range(count)]
    return Plan(root / bundle.name / config_hash(key), key, sizes, parse_shards(synth.shards, count))


def shard_path(folder: Path, index: int) -> Path:
    return Path(folder) / f"shard-{index:05d}.npz"


def sample_rngs(seed: int, garment: str, shard: int, count: int) -> list[np.random.Generator]:
    """One independent generator per sample of a shard."""
    garment_key = zlib.crc32(garment.encode())
    return [np.random.default_rng(np.random.SeedSequence(seed, spawn_key=(garment_key, shard, j))) for j in range(count)]


def shard_samples(path: Path) -> int:
    """Samples in a finished shard, or 0 if it is missing or unreadable."""
    try:
        with np.load(path, allow_pickle=False) as data:
            return len(data["sample_index"])
    except (OSError, ValueError, KeyError, EOFError, zlib.error):
        return 0


def make_shard(generator, cfg: DictConfig, shard: int, count: int) -> dict[str, np.ndarray]:
    """The stacked arrays of one shard."""
    per = cfg.synth.samples_per_shard
    samples = generator.generate(sample_rngs(int(cfg.seed), generator.bundle.name, shard, count))
    arrays = {name: np.stack([s.arrays[name] for s in samples]) for name in samples[0].arrays}
    for name in PACKED:
        arrays[name] = np.packbits(arrays[name], axis=-1)
    arrays["sample_index"] = np.arange(shard * per, shard * per + count, dtype=np.int64)
    return arrays


def write_shard(path: Path, arrays: dict[str, np.ndarray]) -> None:
    """Write atomically, readable by all (a data set on shared storage serves many users)."""
    with atomic_path(path) as tmp:
        with open(tmp, "wb") as handle:
            np.savez(handle, **arrays)
        os.chmod(tmp, 0o644)


def _make_and_write(generator, cfg: DictConfig, shard: int, count: int, folder: str) -> int:
    write_shard(shard_path(Path(folder), shard), make_shard(generator, cfg, shard, count))
    return count


def load_shard(path: Path) -> dict[str, np.ndarray]:
    """All arrays of a shard, masks unpacked to bool (n, R, R)."""
    with np.load(path, allow_pickle=False) as data:
        arrays = {name: data[name] for name in data.files}
    for name in PACKED:
        arrays[name] = np.unpackbits(arrays[name], axis=-1).astype(bool)
    return arrays


def _prepare_folder(p: Plan) -> None:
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


class _ShardWorker:
    """What a worker process keeps between shards: the config, the garment's folder and the sample
    generator, built on the first shard (so a failure reaches the parent as that task's exception
    rather than a pool that keeps restarting workers)."""

    def __init__(self, config: dict, bundle_dir: str) -> None:
        self.cfg = OmegaConf.create(config)
        self.bundle_dir = bundle_dir

    @functools.cached_property
    def generator(self) -> SampleGenerator:
        import torch

        torch.set_num_threads(1)
        return SampleGenerator(load_bundle(Path(self.bundle_dir)), load_body_model(self.cfg.body.model), self.cfg)

    def run(self, shard: int, count: int, folder: str) -> int:
        return _make_and_write(self.generator, self.cfg, shard, count, folder)


#: The worker of this process (in a worker process: set by the pool's initializer).
_process_worker: _ShardWorker | None = None


def _start_worker(config: dict, bundle_dir: str) -> None:
    global _process_worker
    _process_worker = _ShardWorker(config, bundle_dir)


def _run_shard(job: tuple[int, int, str]) -> int:
    return _process_worker.run(*job)


@contextmanager
def _single_threaded_children() -> Iterator[None]:
    """One thread per worker process for OpenMP (open3d) and BLAS: with a process per core, their
    own thread pools would oversubscribe the cores (measured: twice the time per sample)."""
    saved = {name: os.environ.get(name) for name in THREAD_VARIABLES}
    os.environ.update({name: "1" for name in THREAD_VARIABLES})
    try:
        yield
    finally:
        for name, value in saved.items():
            if value is None:
                os.environ.pop(name, None)
            else:
                os.environ[name] = value


def dataset_info(cfg: DictConfig, bundle: GarmentBundle, body: BodyModel) -> dict:
    """Names and array layout that readers of the data set need (stored in the manifest)."""
    return {
        "garment": bundle.name,
        "resolution": cfg.synth.resolution,
        "vertex_count": len(bundle.vertices),
        "keypoint_names": list(body2d.KEYPOINT_NAMES),
        "shape_names": list(body.shape_names),
        "pose_angle_names": list(PoseSampler.angle_names),
        "region_names": [str(n) for n in bundle.binding.region_names],
        "packed_masks": list(PACKED),
    }


def synthesize(cfg: DictConfig, bundle: GarmentBundle, body: BodyModel, progress: bool = True,
               on_shard: Callable[[int], None] | None = None) -> tuple[Path, dict, int]:
    """Make the missing shards of this run's selection of ``bundle``'s data set; return the folder,
    the manifest and how many samples this call made. ``on_shard(samples)`` is called as each shard
    is written (e.g. to time a run)."""
    p = plan(cfg, bundle)
    _prepare_folder(p)
    todo = [(i, p.shard_sizes[i], str(p.folder)) for i in p.selected
            if shard_samples(shard_path(p.folder, i)) != p.shard_sizes[i]]
    bar = tqdm(total=sum(job[1] for job in todo), unit="sample", disable=not progress or not todo,
               desc=f"synthesize {bundle.name}", dynamic_ncols=True)
    workers = min(cfg.synth.workers, len(todo))
    with bar:
        if workers <= 1:
            generator = SampleGenerator(bundle, body, cfg)
            for job in todo:
                count = _make_and_write(generator, cfg, *job)
                bar.update(count)
                if on_shard:
                    on_shard(count)
        else:
            initargs = (OmegaConf.to_container(cfg, resolve=True), str(bundle.path))
            with _single_threaded_children(), multiprocessing.get_context("spawn").Pool(workers, _start_worker, initargs) as pool:
                for count in pool.imap_unordered(_run_shard, todo):
                    bar.update(count)
                    if on_shard:
                        on_shard(count)
    return p.folder, write_manifest(p, dataset_info(cfg, bundle, body)), sum(job[1] for job in todo)
