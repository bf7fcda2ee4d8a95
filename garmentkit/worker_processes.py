"""What pools of spawned worker processes need (shards, batch photos, video frames): their thread
pools sized to their share of the cores, and an end with the parent process."""

import multiprocessing
import multiprocessing.connection
import os
import signal
import threading
from collections.abc import Iterator
from contextlib import contextmanager

THREAD_VARIABLES = ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS")


def cores() -> int:
    """The CPU cores this process may use."""
    return len(os.sched_getaffinity(0))


@contextmanager
def children_threads(threads: int) -> Iterator[None]:
    """OpenMP (open3d) and BLAS thread pools of ``threads`` in the processes started inside: with a
    process per core, their own pools would oversubscribe the cores (measured: twice the time per sample)."""
    saved = {name: os.environ.get(name) for name in THREAD_VARIABLES}
    os.environ.update({name: str(threads) for name in THREAD_VARIABLES})
    try:
        yield
    finally:
        for name, value in saved.items():
            if value is None:
                os.environ.pop(name, None)
            else:
                os.environ[name] = value


def _exit_with_parent() -> None:
    multiprocessing.connection.wait([multiprocessing.parent_process().sentinel])
    os._exit(1)


def end_with_parent() -> None:
    """(In a worker's initializer.) Ctrl-C ends this worker at once (the parent handles it), and so
    does its parent's end (killed: no worker is left behind to write beside a rerun's)."""
    signal.signal(signal.SIGINT, signal.SIG_DFL)
    threading.Thread(target=_exit_with_parent, daemon=True).start()
