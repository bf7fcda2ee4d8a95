"""A clip's frames in, temporally coherent results out: the person followed, each frame refined as a
video frame (afresh from CRNet's own prediction, or from the previous frame's refined camera or
heads: ``video.warm_start``), its keypoints filtered over time (``OneEuroFilter``), and
the fitted garment and camera smoothed over a centred window of frames (``WindowSmoother``).

``ClipTracker.push`` takes the frames in order and gives back the frames whose window is complete
(``video.smooth_sigma`` frames: k = ceil(3 sigma) frames later, plus the one being detected);
``finish`` gives the rest. The CLI's
``retarget CLIP``, the benchmark's clips and the Python API's ``Fitter.clip`` all use it.
"""

import time
from collections import deque
from collections.abc import Sequence
from concurrent.futures import Future, ThreadPoolExecutor
from dataclasses import dataclass, replace

import numpy as np

from garmentkit.errors import InputError
from garmentkit.frontend.detect import DetectionResult
from garmentkit.retargeting.config import VideoConfig
from garmentkit.retargeting.fit_workers import FitWorkers
from garmentkit.retargeting.photo_camera import PhotoCamera
from garmentkit.retargeting.retargeter import Retargeted, Retargeter
from garmentkit.retargeting.smoothing import OneEuroFilter, WindowSmoother
from garmentkit.rotations import nearest_rotation


@dataclass
class ClipFrame:
    """One frame looked at: its number among them (``frame``) and in the clip, the RGB image, and its
    result (smoothed; its ``before`` / ``after`` / ``seconds`` are the frame's own fit's) or why it was
    skipped; ``warm``: refinement started from the previous frame's."""

    frame: int
    clip_frame: int
    rgb: np.ndarray
    result: Retargeted | str
    warm: bool


def _values(frame: ClipFrame) -> dict[str, np.ndarray] | None:
    if isinstance(frame.result, str):
        return None
    camera = frame.result.photo_camera
    return {"vertices": frame.result.vertices.astype(np.float64), "rotation": camera.rotation,
            "focal": np.array([camera.focal]), "principal": camera.principal}


def _smoothed(frame: ClipFrame, values: dict[str, np.ndarray]) -> ClipFrame:
    result = frame.result
    camera = PhotoCamera(nearest_rotation(values["rotation"]), float(values["focal"][0]), values["principal"],
                         result.photo_camera.image_size)
    return replace(frame, result=replace(result, vertices=values["vertices"].astype(np.float32), photo_camera=camera))


class ClipTracker:
    """Retargets a clip's frames in order with ``retargeter`` (``cfg``: the ``video`` section;
    ``rate``: frames per second of the frames pushed). Detection runs one frame ahead on a thread of
    its own (following the person needs only the previous frame's detection), so it overlaps the
    previous frame's refinement and drawing on the other core. Refined frames that start afresh
    (``video.warm_start=none``) are fitted by ``processes`` worker processes side by side
    (``retargeting.fit_workers``; 1: in this process). Spawned workers run the main script's top
    level again, so only a program whose main script is garmentkit's own (the CLI, the benchmark,
    ``video.fit_processes``) asks for them by default. Use it in a ``with`` block (or call
    ``close``) so that thread and those processes end with it."""

    def __init__(self, retargeter: Retargeter, cfg: VideoConfig, rate: float, refine: bool = True,
                 person: int | None = None, box: Sequence[float] | None = None, processes: int = 1) -> None:
        self.retargeter, self.cfg, self.refine, self.person, self.box = retargeter, cfg, refine, person, box
        self.keypoints = (OneEuroFilter(rate, cfg.keypoint_min_cutoff_hz, cfg.keypoint_beta)
                          if cfg.keypoint_min_cutoff_hz > 0 else None)
        self.scale = 1.0  # the followed person's box side (pixels) when the filter started: its unit
        self.smoother: WindowSmoother[ClipFrame] = WindowSmoother(cfg.smooth_sigma, _values, _smoothed)
        self.detector = ThreadPoolExecutor(max_workers=1, thread_name_prefix="garmentkit-detect")
        self.detected: deque[tuple[int, int, np.ndarray, Future]] = deque()
        self.processes = processes if refine and cfg.warm_start == "none" else 1
        self.workers = FitWorkers(retargeter, self.processes) if self.processes > 1 else None
        #: frames whose fit is under way: (frame, clip frame, rgb, detection or why skipped, its seconds,
        #: the fit or its future, whether it started from the previous frame's)
        self.fitting: deque[tuple[int, int, np.ndarray, DetectionResult | str, float, Retargeted | Future | None, bool]] = deque()
        self.last_detection: DetectionResult | None = None  # the detection thread's own
        self.previous: Retargeted | None = None
        self.followed = False  # the frame before was fitted

    def __enter__(self) -> "ClipTracker":
        return self

    def __exit__(self, *_) -> None:
        self.close()

    def close(self) -> None:
        """End the detection thread and the fit workers (pending frames are dropped)."""
        self.detector.shutdown(wait=True, cancel_futures=True)
        if self.workers is not None:
            self.workers.close()

    def push(self, frame: int, clip_frame: int, rgb: np.ndarray) -> list[ClipFrame]:
        """Take the next frame; the frames now ready (smoothed), in order."""
        self.detected.append((frame, clip_frame, rgb, self.detector.submit(self._detect, rgb)))
        ready = []
        while len(self.detected) > 1:  # one detection stays in flight while the frames before it are fitted
            self._start_fit()
            while len(self.fitting) > (self.processes if self.workers is not None else 0):
                ready += self._finish_fit()
        return ready

    def finish(self) -> list[ClipFrame]:
        """The frames still held (the clip ended)."""
        while self.detected:
            self._start_fit()
        ready = []
        while self.fitting:
            ready += self._finish_fit()
        return ready + self.smoother.finish()

    def _start_fit(self) -> None:
        """Start fitting the oldest detected frame: on a worker, or here (warm-started from the previous fit)."""
        frame, clip_frame, rgb, future = self.detected.popleft()
        detection, seconds = future.result()
        warm = self.cfg.warm_start != "none" and self.previous is not None and self.previous.heads is not None
        fit: Retargeted | Future | None
        if isinstance(detection, str):
            fit = None  # skipped: nobody found
        elif self.workers is not None:  # refined as a video frame after a fitted frame, as here
            fit = self.workers.submit(detection, self.refine, as_frame=self.followed)
        else:
            fit = self.retargeter.fit(rgb, detection, self.refine, self.previous, self.cfg.warm_start)
        self.previous = fit if isinstance(fit, Retargeted) else None
        self.followed = fit is not None
        self.fitting.append((frame, clip_frame, rgb, detection, seconds, fit, warm))

    def _finish_fit(self) -> list[ClipFrame]:
        """Pass the oldest frame's fit (or why it was skipped) to the window."""
        frame, clip_frame, rgb, detection, seconds, fit, warm = self.fitting.popleft()
        if isinstance(detection, str):
            return self.smoother.push(ClipFrame(frame, clip_frame, rgb, detection, False))
        result = self.workers.result(fit, rgb, detection) if isinstance(fit, Future) else fit
        result.seconds = {"detect": seconds, **result.seconds}
        return self.smoother.push(ClipFrame(frame, clip_frame, rgb, result, warm))

    def _detect(self, rgb: np.ndarray) -> tuple[DetectionResult | str, float]:
        """(On the detection thread, in frame order.) The frame's detection, following the last one,
        with its keypoints filtered, or why the frame is skipped (the front end's message); seconds."""
        tick = time.perf_counter()
        try:
            detection = self.retargeter.detect(rgb, None, self.person, self.box, self.last_detection)
        except InputError as exc:
            self.last_detection = None
            if self.keypoints is not None:
                self.keypoints.reset()
            return str(exc), time.perf_counter() - tick
        self.last_detection = self._filtered(detection)
        return self.last_detection, time.perf_counter() - tick

    def _filtered(self, detection: DetectionResult) -> DetectionResult:
        """The detection with its keypoints filtered over time; the filter restarts when the person
        was found afresh (not followed from the previous frame: maybe somebody else)."""
        if self.keypoints is None or not np.isfinite(detection.keypoints).all():
            return detection
        if detection.detection_pass != "followed":
            self.keypoints.reset()
            box = detection.person_box
            self.scale = max(box[2] - box[0], box[3] - box[1], 1.0)
        keypoints = (self.keypoints(detection.keypoints / self.scale) * self.scale).astype(detection.keypoints.dtype)
        body = replace(detection.body2d, keypoints=detection.crop.to_crop(keypoints).astype(detection.body2d.keypoints.dtype))
        return replace(detection, keypoints=keypoints, body2d=body)
