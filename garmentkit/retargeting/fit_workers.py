"""A clip's frames fitted side by side in worker processes.

With ``video.warm_start=none`` (the default) a frame's fit (CRNet and its refinement) needs nothing
but the frame's own detection, so ``video.fit_processes`` spawned workers, each holding the same
model, fit frames in parallel while the clip's process detects the next frames (in order: following
the person needs the previous detection) and smooths and draws the finished ones. A refinement is
many small tensor operations on one thread: in one process it leaves the second core mostly to the
detection, here both cores fit.
"""

import multiprocessing
from concurrent.futures import Future, ProcessPoolExecutor
from dataclasses import replace

import numpy as np

from garmentkit.frontend.detect import DetectionResult
from garmentkit.retargeting.retargeter import Retargeted, Retargeter
from garmentkit.worker_processes import children_threads, end_with_parent

#: The retargeter of this process (in a worker: set by the pool's initializer).
_worker: Retargeter | None = None


def _start(cfg, bundle, checkpoint, body) -> None:
    global _worker
    end_with_parent()
    _worker = Retargeter(cfg, bundle, None, checkpoint, body)


def _fit(detection: DetectionResult, refine: bool, as_frame: bool) -> Retargeted:
    """The frame's fit without what the clip's process has already (its bundle, image, detection)."""
    return replace(_worker.fit(None, detection, refine, frame=as_frame), bundle=None, detection=None, heads=None)


class FitWorkers:
    """``processes`` spawned workers, each fitting frames with a copy of ``retargeter``'s model and
    settings; ``submit`` a frame's detection, take its ``Retargeted`` from ``result``."""

    def __init__(self, retargeter: Retargeter, processes: int) -> None:
        self.retargeter = retargeter
        checkpoint, body = retargeter.given
        with children_threads(1):  # the workers start on the first submit, with this environment
            self.pool = ProcessPoolExecutor(processes, multiprocessing.get_context("spawn"), _start,
                                            (retargeter.cfg, retargeter.bundle, checkpoint, body))

    def submit(self, detection: DetectionResult, refine: bool, as_frame: bool) -> Future:
        """Fit a frame (refined as a video frame, ``RefineConfig.frame_iterations``, or as a photo)."""
        detection.clothing  # waits for a deferred clothing mask: the worker gets the masks themselves
        with children_threads(1):
            return self.pool.submit(_fit, detection, refine, as_frame)

    def result(self, future: Future, rgb: np.ndarray, detection: DetectionResult) -> Retargeted:
        """The submitted frame's fit, made whole again."""
        return replace(future.result(), bundle=self.retargeter.bundle, image=rgb, detection=detection)

    def close(self) -> None:
        """End the workers (frames not started are dropped)."""
        self.pool.shutdown(wait=True, cancel_futures=True)
