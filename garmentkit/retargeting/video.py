"""Retarget a whole video clip (or ``video.max_frames`` of it), frame by frame, made coherent in time.

Every ``video.every``-th frame goes through ``tracking.ClipTracker``: its person is followed from the
previous frame (one detector pass, ``Frontend.follow``), its keypoints filtered over time, its garment
refined as a video frame, and the garment and camera averaged over a centred window of frames
(``video.smooth_sigma``); a frame without a person is skipped (it cuts the window). Frames are
streamed: only the window and every ``viewer_stride``-th frame's mesh and photo (for the viewer) are
held, so a clip of thousands of frames fits in memory. One folder is written atomically:

- ``overlay.mp4``: the garment drawn over each frame (skipped frames plain), at the clip's fps / stride;
- ``frames/NNNNN.obj``: the garment in that frame's photo camera frame (``PhotoCamera.to_mesh_frame``),
  in the template's vertex order, so frames compare vertex to vertex (NNNNN = overlay frame);
- ``cameras.json``: each frame's ``PhotoCamera.as_json()`` (null where skipped);
- ``viewer.html``: the frames played in the browser, textured, over each frame's photo (``viewing``);
- ``video.json``: per-frame timings and L_c / L_d before and after refinement (of the frame's own fit,
  before the window), the skipped frames,
  ``warnings`` (per frame and for the clip: frames without clothing found, fitted with L_c alone),
  frames per second, and the temporal stability (paper Eq. 9, ``metrics.temporal_stability``) of
  the canonical garment M = template + ΔM (the paper's measure) and of the exported camera-frame meshes.
"""

import json
import math
import os
import time
from collections.abc import Callable, Iterator, Sequence
from dataclasses import dataclass, field
from pathlib import Path

import cv2
import numpy as np
import torch

from garmentkit.atomic import write_folder_atomic
from garmentkit.errors import GarmentkitError, InputError
from garmentkit.garment.obj_output import write_obj
from garmentkit.metrics import temporal_stability
from garmentkit.retargeting.config import VideoConfig
from garmentkit.retargeting.drawing import overlay, render_in_photo
from garmentkit.photo import has_clothing
from garmentkit.retargeting.export import NO_CLOTHING_WARNING, check_output_folder
from garmentkit.retargeting.retargeter import Retargeted, Retargeter
from garmentkit.retargeting.tracking import ClipFrame, ClipTracker
from garmentkit.retargeting.viewing import clip_photo, write_clip_result_viewer

VIDEO_SUFFIXES = frozenset({".mp4", ".avi", ".mov", ".mkv", ".webm"})
OVERLAY_FILE, SUMMARY_FILE, CAMERAS_FILE, FRAMES_DIR = "overlay.mp4", "video.json", "cameras.json", "frames"
#: Frame rate assumed when the container does not say.
FALLBACK_FPS = 25.0


def _quiet_ffmpeg() -> None:
    """Keep FFmpeg's own log lines ("moov atom not found") off stderr, so a bad clip is one error
    line. OpenCV reads this when it first uses FFmpeg; set OPENCV_FFMPEG_LOGLEVEL to see them."""
    os.environ.setdefault("OPENCV_FFMPEG_LOGLEVEL", "-8")  # AV_LOG_QUIET


def is_video(path: Path) -> bool:
    """Whether ``path`` names a video clip (by its suffix)."""
    return Path(path).suffix.lower() in VIDEO_SUFFIXES


@dataclass(frozen=True)
class Clip:
    """A video file that opens and has at least one frame: frame rate, (width, height), and the
    frame count its container reports (an estimate for some formats)."""

    path: Path
    fps: float
    size: tuple[int, int]
    frame_count: int

    @classmethod
    def open(cls, path: Path) -> "Clip":
        """The clip at ``path``; ``InputError`` when it is missing, not a video, damaged or empty."""
        path = Path(path)
        if not path.is_file():
            raise InputError(f"{path}: no such video file")
        _quiet_ffmpeg()
        capture = cv2.VideoCapture(str(path))
        try:
            if not capture.isOpened():
                raise InputError(f"{path}: not a readable video (not a video file, damaged, or without frames)")
            ok, frame = capture.read()
            if not ok or frame is None:
                raise InputError(f"{path}: the video has no frames that can be decoded")
            fps, count = capture.get(cv2.CAP_PROP_FPS), int(capture.get(cv2.CAP_PROP_FRAME_COUNT))
        finally:
            capture.release()
        fps = fps if math.isfinite(fps) and fps > 0 else FALLBACK_FPS
        return cls(path, fps, (frame.shape[1], frame.shape[0]), max(count, 1))

    def planned(self, every: int, max_frames: int) -> int:
        """How many frames ``frames(every, max_frames)`` should give (from the reported count)."""
        count = -(-self.frame_count // every)
        return min(count, max_frames) if max_frames else count

    def frames(self, every: int, max_frames: int) -> Iterator[tuple[int, np.ndarray]]:
        """(index in the clip, (H, W, 3) uint8 RGB) of every ``every``-th frame, at most
        ``max_frames`` (0: all); stops at the first frame that cannot be decoded."""
        capture = cv2.VideoCapture(str(self.path))
        try:
            index = taken = 0
            while not max_frames or taken < max_frames:
                if index % every:
                    if not capture.grab():
                        return
                else:
                    ok, frame = capture.read()
                    if not ok or frame is None:
                        return
                    yield index, cv2.cvtColor(frame, cv2.COLOR_BGR2RGB)
                    taken += 1
                index += 1
        finally:
            capture.release()


@dataclass
class VideoOptions:
    """How each frame is retargeted and drawn: refinement on or off, which person, the texture (BGR)
    and the garment's opacity in the overlay."""

    refine: bool = True
    person: int | None = None
    box: Sequence[float] | None = None
    texture: np.ndarray | None = None
    alpha: float = 0.8


class RunningStability:
    """Eq. 9 (``metrics.temporal_stability``) of a garment sequence fed frame by frame, holding only
    the last two frames: each interior frame's value of every run of consecutive frames (a frame
    without a garment, or a gap in the frame numbers, breaks the sequence)."""

    def __init__(self) -> None:
        self.last: list[tuple[int, np.ndarray]] = []
        self.values: dict[int, float] = {}

    def push(self, frame: int, vertices: np.ndarray | None) -> None:
        """The garment (M, 3) of ``frame`` (None: none found there)."""
        if vertices is None or (self.last and frame != self.last[-1][0] + 1):
            self.last = []
        if vertices is None:
            return
        self.last = [*self.last[-2:], (frame, np.asarray(vertices, np.float64))]
        if len(self.last) == 3:
            value = float(temporal_stability(torch.from_numpy(np.stack([v for _, v in self.last])))[0])
            if math.isfinite(value):
                self.values[self.last[1][0]] = value

    def result(self) -> dict:
        """The value of each interior frame and their mean (None when no frame has one)."""
        mean = float(np.mean(list(self.values.values()))) if self.values else None
        return {"mean": mean, "frames": len(self.values), "per_frame": [{"frame": f, "value": v} for f, v in self.values.items()]}


def stability(vertices: dict[int, np.ndarray]) -> dict:
    """``RunningStability`` of garments by frame number (the frames in order)."""
    meter = RunningStability()
    for frame in sorted(vertices):
        meter.push(frame, vertices[frame])
    return meter.result()


@dataclass
class Track:
    """What the frames gave so far: a record per frame, Eq. 9 of the garment in the canonical frame
    and in its photo camera frame, the cameras, and for the viewer every ``viewer_stride``-th frame's
    mesh (camera frame) and photo (``viewing.clip_photo``), so a long clip is not held in memory."""

    viewer_stride: int
    records: list[dict] = field(default_factory=list)
    canonical: RunningStability = field(default_factory=RunningStability)
    camera: RunningStability = field(default_factory=RunningStability)
    cameras: list[dict | None] = field(default_factory=list)
    meshes: dict[int, np.ndarray] = field(default_factory=dict)
    photos: dict[int, bytes] = field(default_factory=dict)

    @property
    def retargeted(self) -> int:
        """Frames with a garment so far."""
        return sum(r["skipped"] is None for r in self.records)


@dataclass
class VideoResult:
    """The folder written and the ``video.json`` content."""

    folder: Path
    summary: dict


def check_video_folder(out: Path) -> None:
    """Refuse a folder that holds anything but an earlier video result (it is replaced whole)."""
    check_output_folder(out, SUMMARY_FILE, "video result")


def overlay_size(size: tuple[int, int], longest: int) -> tuple[int, int]:
    """(width, height) of the overlay video: ``size`` scaled down to ``longest``, even numbers (codecs want them)."""
    scale = min(1.0, longest / max(size))
    return tuple(max(2, 2 * round(side * scale / 2)) for side in size)


def _open_writer(path: Path, fps: float, size: tuple[int, int]) -> cv2.VideoWriter:
    writer = cv2.VideoWriter(str(path), cv2.VideoWriter_fourcc(*"mp4v"), fps, size)
    if not writer.isOpened():
        raise GarmentkitError(f"OpenCV cannot write {path.name} with the mp4v codec")
    return writer


def count_frames(path: Path) -> int:
    """Frames a video file decodes to (0 when it does not open)."""
    capture = cv2.VideoCapture(str(path))
    count = 0
    while capture.isOpened() and capture.grab():
        count += 1
    capture.release()
    return count


def _draw(result: Retargeted, options: VideoOptions, size: tuple[int, int]) -> np.ndarray:
    """BGR overlay of the garment on the frame at ``size``."""
    rgb, mask = render_in_photo(result.vertices, result.bundle, result.photo_camera, size, options.texture)
    return cv2.cvtColor(overlay(result.image, rgb, mask, options.alpha), cv2.COLOR_RGB2BGR)


def _record(frame: int, clip_frame: int, result: Retargeted | str, warm: bool, seconds: dict[str, float]) -> dict:
    if isinstance(result, str):
        return {"frame": frame, "clip_frame": clip_frame, "skipped": result, "seconds": seconds}
    # a frame without clothing found is fitted like a photo without: L_c alone, with the warning
    clothing = has_clothing(result.detection)
    return {"frame": frame, "clip_frame": clip_frame, "skipped": None, "mesh": f"{FRAMES_DIR}/{frame:05d}.obj",
            "warm_start": warm, "detection_pass": result.detection.detection_pass,
            "seconds": {**result.seconds, **seconds}, "before": result.before,
            "after": result.after, "iterations": result.iterations, "clothing_found": clothing,
            "warnings": [] if clothing else [NO_CLOTHING_WARNING]}


def clip_warnings(records: list[dict]) -> list[str]:
    """The clip's warnings (``video.json``): the retargeted frames without clothing found."""
    bare = [r["frame"] for r in records if r["skipped"] is None and not r["clothing_found"]]
    if not bare:
        return []
    shown = ", ".join(map(str, bare[:10])) + (", ..." if len(bare) > 10 else "")
    return [f"{len(bare)} of the {sum(r['skipped'] is None for r in records)} retargeted frames (frames {shown}) had no "
            "clothing found on the person: fitted with the contact points alone (L_c; no silhouette term L_d, their "
            "L_d counts as 0 in mean_losses); check overlay.mp4 there"]


def _keep(track: Track, frame: int, result: Retargeted, staging: Path) -> None:
    """Measure and store the frame's garment (both frames) and camera, and write its mesh."""
    mesh = result.photo_camera.to_mesh_frame(result.vertices)
    track.canonical.push(frame, result.vertices)
    track.camera.push(frame, mesh)
    track.cameras.append({"frame": frame, "camera": result.photo_camera.as_json()})
    if frame % track.viewer_stride == 0 or not track.meshes:  # (the first one also gives the viewer its garment)
        track.meshes[frame] = mesh.astype(np.float32)
    write_obj(staging / FRAMES_DIR / f"{frame:05d}.obj", mesh, result.bundle.faces)


def _write_frame(track: Track, done: ClipFrame, options: VideoOptions, writer: cv2.VideoWriter, size: tuple[int, int],
                 staging: Path) -> None:
    """Draw one (smoothed) frame into the overlay, keep its garment and record it."""
    tick = time.perf_counter()
    if done.frame % track.viewer_stride == 0:
        track.photos[done.frame] = clip_photo(done.rgb)
    if isinstance(done.result, str):
        writer.write(cv2.cvtColor(cv2.resize(done.rgb, size, interpolation=cv2.INTER_AREA), cv2.COLOR_RGB2BGR))
        track.cameras.append({"frame": done.frame, "camera": None})
        track.canonical.push(done.frame, None)
        track.camera.push(done.frame, None)
    else:
        writer.write(_draw(done.result, options, size))
        _keep(track, done.frame, done.result, staging)
    track.records.append(_record(done.frame, done.clip_frame, done.result, done.warm, {"draw_and_write": time.perf_counter() - tick}))


def _run_frames(retargeter: Retargeter, clip: Clip, cfg: VideoConfig, options: VideoOptions, staging: Path,
                on_frame: Callable[[dict], None] | None) -> tuple[Track, float]:
    """Retarget (``tracking.ClipTracker``), draw and write every frame into ``staging``; the track
    and the seconds it took."""
    (staging / FRAMES_DIR).mkdir()
    size = overlay_size(clip.size, cfg.overlay_side)
    writer = _open_writer(staging / OVERLAY_FILE, clip.fps / cfg.every, size)
    track = Track(viewer_stride=max(1, math.ceil(clip.planned(cfg.every, cfg.max_frames) / cfg.viewer_frames)))
    began = time.perf_counter()

    def write(frames: list[ClipFrame]) -> None:
        for done in frames:
            _write_frame(track, done, options, writer, size, staging)
            if on_frame is not None:
                on_frame(track.records[-1])

    try:
        with ClipTracker(retargeter, cfg, clip.fps / cfg.every, options.refine, options.person, options.box,
                         processes=cfg.fit_processes) as tracker:
            for frame, (clip_frame, rgb) in enumerate(clip.frames(cfg.every, cfg.max_frames)):
                write(tracker.push(frame, clip_frame, rgb))
            write(tracker.finish())
    finally:
        writer.release()
    return track, time.perf_counter() - began


def _mean_losses(records: list[dict], when: str) -> dict[str, float]:
    found = [r[when] for r in records if r["skipped"] is None]
    return {key: float(np.mean([m[key] for m in found])) for key in found[0]}


def _summary(retargeter: Retargeter, clip: Clip, cfg: VideoConfig, options: VideoOptions, track: Track, seconds: float) -> dict:
    records = track.records
    size = overlay_size(clip.size, cfg.overlay_side)
    return {
        "clip": str(clip.path), "garment": retargeter.bundle.name, "model": retargeter.predictor.name, "checkpoint": str(retargeter.checkpoint),
        "refined": options.refine and retargeter.refine_cfg.enabled, "clip_fps": clip.fps, "clip_frames": clip.frame_count,
        "coherence": {"warm_start": cfg.warm_start, "smooth_sigma_frames": cfg.smooth_sigma,
                      "keypoint_filter": {"min_cutoff_hz": cfg.keypoint_min_cutoff_hz, "beta": cfg.keypoint_beta}},
        "clip_size": {"width": clip.size[0], "height": clip.size[1]}, "every": cfg.every, "max_frames": cfg.max_frames,
        "overlay": {"file": OVERLAY_FILE, "fps": clip.fps / cfg.every, "width": size[0], "height": size[1], "frames": len(records)},
        "frames": len(records), "retargeted": track.retargeted,
        "skipped": [{"frame": r["frame"], "clip_frame": r["clip_frame"], "reason": r["skipped"]} for r in records if r["skipped"]],
        "seconds": seconds, "frames_per_second": len(records) / seconds if seconds > 0 else None,
        "mean_losses": {"before": _mean_losses(records, "before"), "after": _mean_losses(records, "after"),
                        "note": "before: at the start of each frame's refinement, i.e. the previous frame's refined heads "
                                "when warm-started (CRNet's own heads on the first frame and after a skip)"},
        "temporal_stability": _stability_summary(track),
        "warnings": clip_warnings(records),
        "per_frame": records,
    }


def _stability_summary(track: Track) -> dict:
    """Eq. 9 on the canonical garment (the paper's measure: the main number) and on the exported meshes."""
    return {
        "main": "canonical",
        "definition": "paper Eq. 9, mean over vertices (lower bound 1; the paper reports 1.37 with online refinement); "
                      "vertices that moved < 1 um between t-1 and t+1 are left out; skipped frames break the sequence",
        "canonical": {"what": "the 3D garment M = template + deltaM (canonical frame): the paper's measure",
                      **track.canonical.result()},
        "camera": {"what": "the exported meshes (frames/*.obj, each frame's photo camera frame; weak perspective, so "
                           "the camera's scale and shift are in K, not in these vertices)", **track.camera.result()},
    }


def retarget_video(retargeter: Retargeter, clip: Clip, cfg: VideoConfig, out: Path, options: VideoOptions,
                   on_frame: Callable[[dict], None] | None = None) -> VideoResult:
    """Retarget ``clip`` frame by frame into the folder ``out`` (replacing an earlier video result
    there atomically); ``on_frame`` gets each frame's record. ``InputError``, with nothing written,
    when no frame has a person."""
    check_video_folder(out)
    summary: dict = {}

    def build(staging: Path) -> None:
        track, seconds = _run_frames(retargeter, clip, cfg, options, staging, on_frame)
        if not track.retargeted:
            raise InputError(f"{clip.path}: no person found in any of the {len(track.records)} frames looked at "
                             f"(first frame: {track.records[0]['skipped']})")
        decoded = count_frames(staging / OVERLAY_FILE)
        if decoded != len(track.records):
            raise GarmentkitError(f"{OVERLAY_FILE} was written with {len(track.records)} frames but reads back {decoded}")
        summary.update(_summary(retargeter, clip, cfg, options, track, seconds))
        (staging / CAMERAS_FILE).write_text(json.dumps({"frames": track.cameras}, indent=1) + "\n")
        (staging / SUMMARY_FILE).write_text(json.dumps(summary, indent=1) + "\n")
        write_clip_result_viewer(staging, retargeter.bundle, options.texture, track.meshes, track.cameras, track.photos,
                                 track.viewer_stride)

    return VideoResult(write_folder_atomic(Path(out), build), summary)
