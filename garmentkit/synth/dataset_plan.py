"""Where a garment's synthetic data set lives and which shards a run makes.

The folder is ``<synth.dir or output_dir/synth>/<garment>/<config hash>/``. The hash covers
everything that changes a sample (garment files, body model, seed, the synth section except
``num_samples``/``workers``/``engine``/``shards``/``dir``, ``detect.crop_padding``), so a changed config gets
a new folder and never mixes with old shards, and raising ``num_samples`` reuses every finished
shard. Shard ``i`` holds samples ``i * samples_per_shard ...``; a run makes the slice ``synth.shards``.
"""

import dataclasses
import hashlib
import json
import math
from dataclasses import dataclass
from pathlib import Path

from garmentkit.errors import ConfigError

#: Part of the hash: raise it when the stored arrays change meaning.
FORMAT_VERSION = 1
#: Synth keys that do not change any sample, so they stay out of the hash.
UNHASHED = ("num_samples", "workers", "engine", "shards", "dir")


@dataclass(frozen=True)
class Plan:
    """Where a data set lives and which shards a run makes."""

    folder: Path
    key: dict
    shard_sizes: list[int]  # samples in each shard of the whole data set
    selected: list[int]  # shards this run is responsible for


def _file_digest(path: Path) -> str:
    return hashlib.sha256(Path(path).read_bytes()).hexdigest()


def dataset_key(cfg, bundle) -> dict:
    """Everything a sample depends on (hashed into the folder name)."""
    synth = dataclasses.asdict(cfg.synth)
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


def parse_shards(spec: str, count: int, key: str = "synth.shards") -> list[int]:
    """Shard indices from ``all``, ``7``, ``3-7`` or ``0-9,20-29`` (ranges inclusive); ``key``: the
    config key named in errors."""
    if str(spec).strip() == "all":
        return list(range(count))
    chosen: set[int] = set()
    for part in str(spec).split(","):
        try:
            low, _, high = part.strip().partition("-")
            first, last = int(low), int(high or low)
        except ValueError:
            raise ConfigError(f"bad value for config key '{key}': '{spec}' (use all, 7, 3-7 or 0-9,20-29)") from None
        if not 0 <= first <= last < count:
            raise ConfigError(f"bad value for config key '{key}': '{part.strip()}' is not a range within 0-{count - 1} ({count} shards)")
        chosen.update(range(first, last + 1))
    return sorted(chosen)


def plan(cfg, bundle) -> Plan:
    """The data set folder and the shards of this run, from the config."""
    synth = cfg.synth
    key = dataset_key(cfg, bundle)
    root = Path(synth.dir) if synth.dir else Path(cfg.output_dir) / "synth"
    per = synth.samples_per_shard
    count = math.ceil(synth.num_samples / per)
    sizes = [min(per, synth.num_samples - i * per) for i in range(count)]
    return Plan(root / bundle.name / config_hash(key), key, sizes, parse_shards(synth.shards, count))

