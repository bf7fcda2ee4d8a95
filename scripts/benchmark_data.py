"""Throughput of the training data path (``garmentkit.data``): samples/s, as a Markdown table.

Usage: ``.venv/bin/python scripts/benchmark_data.py [SHARD_FOLDER] [--samples 2048] [--resolutions 128 96]
[--workers 0 1 2]``

Rows: raw reads (``ShardSet.sample`` in shuffled order, and whole ``load_shard`` files for
comparison); ``SyntheticDataset`` items through a ``DataLoader`` (batch 32, shuffled) with inputs
encoded on the fly, for each worker count; the one-off ``precompute``; and items read from that
cache. DataLoader rates start after the first batch (worker start-up left out) and run over
several epochs with persistent workers; without workers they are timed at torch's thread count
and at one thread (collating beside an idle multi-threaded pool is slow on a busy machine).
Without a folder it synthesizes a small tshirt set into a temporary folder first; the cache
always goes to a temporary folder. Timings depend on what else runs on the machine: the load
average is printed with them.
"""

import argparse
import os
import tempfile
from functools import partial
import time
from pathlib import Path

import numpy as np
import torch
from torch.utils.data import DataLoader

from garmentkit.components import load_body_model, load_garment
from garmentkit.config import load_config
from garmentkit.data import ShardSet, SyntheticDataset
from garmentkit.synth.dataset import synthesize
from garmentkit.synth.shard_files import load_shard

BATCH = 32


def make_small_set(folder: str) -> Path:
    cfg = load_config(["garment=tshirt", "synth.num_samples=128", "synth.samples_per_shard=32",
                       f"synth.workers={min(2, os.cpu_count() or 1)}", f"synth.dir={folder}"])
    path, _, _ = synthesize(cfg, load_garment("tshirt"), partial(load_body_model, cfg.body.model), progress=False)
    return path


def raw_reads(shards: ShardSet, samples: int) -> float:
    order = np.random.default_rng(0).integers(0, len(shards), samples)
    start = time.perf_counter()
    for i in order:
        shards.sample(int(i))
    return samples / (time.perf_counter() - start)


def shard_loads(shards: ShardSet) -> float:
    start = time.perf_counter()
    for path in shards.shard_files:
        load_shard(path)
    return len(shards) / (time.perf_counter() - start)


def loader_rate(dataset: SyntheticDataset, workers: int, threads: int, samples: int) -> float:
    torch.set_num_threads(threads)
    loader = DataLoader(dataset, batch_size=BATCH, shuffle=True, num_workers=workers,
                        persistent_workers=workers > 0, generator=torch.Generator().manual_seed(0))
    seen, start = 0, None
    while seen < samples:
        for batch in loader:
            if start is None:
                start = time.perf_counter()
                continue
            seen += len(batch["index"])
            if seen >= samples:
                break
    return seen / (time.perf_counter() - start)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("folder", nargs="?", type=Path, help="a finished shard folder (default: make a small one)")
    parser.add_argument("--samples", type=int, default=2048, help="samples timed per DataLoader row")
    parser.add_argument("--resolutions", type=int, nargs="+", default=[128, 96])
    parser.add_argument("--workers", type=int, nargs="+", default=[0, 1, 2])
    args = parser.parse_args()
    with tempfile.TemporaryDirectory() as scratch:
        shards = ShardSet.open(args.folder or make_small_set(scratch))
        print(f"{shards.folder}: {len(shards)} samples, {len(shards.shards)} shards, stored at {shards.resolution} px, "
              f"{shards.vertex_count} vertices; batch {BATCH}; load average before {os.getloadavg()}\n")
        threads = torch.get_num_threads()
        # in-process loading also at one torch thread: the batch is collated beside the main thread's pool
        runs = [(w, t) for w in args.workers for t in ([threads, 1] if w == 0 and threads > 1 else [threads])]
        rows = [("raw reads, ShardSet.sample (shuffled)", "-", 0, threads, raw_reads(shards, min(args.samples, 4 * len(shards)))),
                ("raw reads, whole load_shard files", "-", 0, threads, shard_loads(shards))]
        for resolution in args.resolutions:
            on_the_fly = SyntheticDataset(shards, resolution, inputs="encode")
            rows += [("encode on the fly", resolution, w, t, loader_rate(on_the_fly, w, t, args.samples)) for w, t in runs]
            torch.set_num_threads(threads)
            start = time.perf_counter()
            cached = SyntheticDataset(shards, resolution, inputs="cache", cache_folder=Path(scratch), workers=max(args.workers))
            rows.append((f"precompute once ({cached.cache.stat().st_size / 2**20:.0f} MiB)", resolution,
                         max(args.workers), threads, len(shards) / (time.perf_counter() - start)))
            rows += [("precomputed cache", resolution, w, t, loader_rate(cached, w, t, args.samples)) for w, t in runs]
        print("| data path | resolution | workers | torch threads | samples/s |\n| --- | --- | --- | --- | --- |")
        for name, resolution, workers, torch_threads, rate in rows:
            print(f"| {name} | {resolution} | {workers} | {torch_threads} | {rate:.0f} |")
        print(f"\nload average after: {os.getloadavg()}")


if __name__ == "__main__":
    main()
