"""Shards made in local worker processes: one process per core, each with its own sample generator
and one thread for OpenMP/BLAS (set in the environment the workers start with)."""

import functools
import multiprocessing
from collections.abc import Callable, Iterator
from pathlib import Path

from garmentkit.body.model import BodyModel
from garmentkit.garment.bundle import load_bundle
from garmentkit.synth.sample import SampleGenerator
from garmentkit.synth.shard_making import make_and_write
from garmentkit.worker_processes import children_threads


class ShardWorker:
    """What a worker process keeps between shards: the config, the garment's folder, the body
    model's factory and the sample generator, built on the first shard (so a failure reaches the
    parent as that task's exception rather than a pool that keeps restarting workers)."""

    def __init__(self, cfg, bundle_dir: str, body_factory: Callable[[], BodyModel]) -> None:
        self.cfg = cfg
        self.bundle_dir = bundle_dir
        self.body_factory = body_factory

    @functools.cached_property
    def generator(self) -> SampleGenerator:
        import torch

        torch.set_num_threads(1)
        return SampleGenerator(load_bundle(Path(self.bundle_dir)), self.body_factory(), self.cfg)

    def run(self, shard: int, count: int, folder: str) -> int:
        return make_and_write(self.generator, self.cfg, shard, count, folder)


#: The worker of this process (in a worker process: set by the pool's initializer).
_process_worker: ShardWorker | None = None


def _start_worker(cfg, bundle_dir: str, body_factory: Callable[[], BodyModel]) -> None:
    global _process_worker
    _process_worker = ShardWorker(cfg, bundle_dir, body_factory)


def _run_shard(job: tuple[int, int, str]) -> int:
    return _process_worker.run(*job)


def made_in_pool(cfg, bundle_dir: Path, body_factory: Callable[[], BodyModel], jobs: list[tuple[int, int, str]],
                 workers: int) -> Iterator[int]:
    """Make each ``(shard, count, folder)`` job in ``workers`` spawned processes; yields each
    finished shard's sample count as it lands."""
    with children_threads(1), multiprocessing.get_context("spawn").Pool(
            workers, _start_worker, (cfg, str(bundle_dir), body_factory)) as pool:
        yield from pool.imap_unordered(_run_shard, jobs)
