"""Making one shard: its samples' random generators (a pure function of seed, garment, shard and
sample index) and the stacked arrays the sample generator gives for them."""

import zlib
from pathlib import Path

import numpy as np

from garmentkit.synth.shard_files import PACKED, shard_path, write_shard

def sample_rngs(seed: int, garment: str, shard: int, count: int) -> list[np.random.Generator]:
    """One independent generator per sample of a shard."""
    garment_key = zlib.crc32(garment.encode())
    return [np.random.default_rng(np.random.SeedSequence(seed, spawn_key=(garment_key, shard, j))) for j in range(count)]


def make_shard(generator, cfg, shard: int, count: int) -> dict[str, np.ndarray]:
    """The stacked arrays of one shard."""
    per = cfg.synth.samples_per_shard
    samples = generator.generate(sample_rngs(int(cfg.seed), generator.bundle.name, shard, count))
    arrays = {name: np.stack([s.arrays[name] for s in samples]) for name in samples[0].arrays}
    for name in PACKED:
        arrays[name] = np.packbits(arrays[name], axis=-1)
    arrays["sample_index"] = np.arange(shard * per, shard * per + count, dtype=np.int64)
    return arrays


def make_and_write(generator, cfg, shard: int, count: int, folder: str) -> int:
    """Make shard ``shard`` (``count`` samples) and write it into ``folder``; the count."""
    write_shard(shard_path(Path(folder), shard), make_shard(generator, cfg, shard, count))
    return count

