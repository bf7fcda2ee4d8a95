"""A batch on this machine: in this process, or in N spawned worker processes, each loading the
models once and taking its share of the cores as threads (N workers never oversubscribe them)."""

import multiprocessing
from collections.abc import Iterator
from concurrent.futures import ProcessPoolExecutor, as_completed
from dataclasses import replace

from garmentkit.batch.inputs import Job
from garmentkit.batch.worker import Settings, Worker
from garmentkit.worker_processes import children_threads, cores, end_with_parent


#: The worker of this process (in a worker process: set by the pool's initializer).
_process_worker: Worker | None = None


def _start_worker(settings: Settings) -> None:
    global _process_worker
    end_with_parent()  # the batch's process writes the summary; an export cut short leaves only a hidden staging folder
    _process_worker = Worker(settings)


def _run_job(job: Job) -> str:
    return _process_worker.run(job)


def run_local(settings: Settings, jobs: list[Job], processes: int = 1) -> Iterator[str]:
    """Run ``jobs`` here (``processes`` <= 1) or in ``processes`` spawned workers sharing the cores;
    yields each photo's status as it finishes. Stopping early cancels the photos not started."""
    if processes <= 1:
        worker = Worker(settings)
        yield from (worker.run(job) for job in jobs)
        return
    threads = max(1, cores() // processes)
    pool = ProcessPoolExecutor(processes, multiprocessing.get_context("spawn"), _start_worker,
                               (replace(settings, threads=threads),))
    try:
        with children_threads(threads):  # the workers start on the first submit, with this environment
            futures = [pool.submit(_run_job, job) for job in jobs]
        for future in as_completed(futures):
            yield future.result()
    finally:
        pool.shutdown(wait=True, cancel_futures=True)
