"""Temporal stability (paper Eq. 9) and per-frame accuracy on rendered motion clips, and on a real clip.

A rendered clip is a pure function of ``(benchmark.seed, index)``: one body shape moving smoothly
(eased) between two poses of the synthesize stage's distribution, the garment shaped on every
frame by the synthesis solver (the physics drape of the photos would add its own frame-to-frame
settling), one camera and look for the whole clip. Each clip is retargeted as ``retarget CLIP``
does (``tracking.ClipTracker``: the person followed, each frame refined, keypoints filtered,
garment and camera smoothed over ``video.smooth_sigma`` frames), feed-forward and refined, and
scored per frame against the truth (2D error, 3D error: smoothing that lags real motion shows up
there); Eq. 9 is taken on the canonical garments, the truth's own value next to it (a smooth but
not straight motion is above 1 too). The refined row also scores each frame retargeted alone, as a
photo (``single_photo_*``): what the clip's coherence costs or gains per frame.
"""

import math
import time
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import torch
from tqdm import tqdm

from garmentkit import body2d
from garmentkit.benchmark.dataset import SET_VERSION
from garmentkit.benchmark.methods import REFINED
from garmentkit.benchmark.results import MethodStore
from garmentkit.benchmark.scoring import PhotoTruth
from garmentkit.camera import Camera
from garmentkit.errors import InputError
from garmentkit.garment.bundle import GarmentBundle
from garmentkit.retargeting.retargeter import Retargeter
from garmentkit.retargeting.config import VideoConfig
from garmentkit.retargeting.tracking import ClipTracker
from garmentkit.retargeting.video import Clip, stability
from garmentkit.seam.photos import Look, draw_person
from garmentkit.synth.sample import SampleGenerator

#: Rendered clips draw from this stream of the benchmark seed (photos use streams 0, 1, ...).
CLIP_STREAM = 1_000_000
#: Zoom of a clip's camera from the synthetic crop framing (the person a little smaller, as in the photos).
CLIP_ZOOM = 0.85
#: Frames per second the rendered clips stand for (the keypoint filter's time base).
DEFAULT_RATE = 25.0
#: Part of the stored clips' key: 2, the clips retargeted by ``ClipTracker`` and scored per frame.
CLIPS_VERSION = 2
#: The ``video`` settings that change a clip's result (part of the stored clips' key).
SMOOTHING_KEYS = ("warm_start", "smooth_sigma", "keypoint_min_cutoff_hz", "keypoint_beta")


@dataclass
class RenderedClip:
    """A clip's frames (RGB uint8), its true garments (T, M, 3, canonical frame), bodies (T, N, 3)
    and camera (6,) on the whole frame."""

    frames: list[np.ndarray]
    garments: np.ndarray
    bodies: np.ndarray
    camera: np.ndarray

    def truths(self, bundle: GarmentBundle, body_faces: np.ndarray) -> list[PhotoTruth]:
        """Each frame's ``PhotoTruth``, for scoring."""
        size = (self.frames[0].shape[1], self.frames[0].shape[0])
        return [PhotoTruth.of({"garment_vertices": g, "body_vertices": b, "camera": self.camera}, size, bundle, body_faces)
                for g, b in zip(self.garments, self.bodies)]


def render_clip(generator: SampleGenerator, seed: int, index: int, count: int, size: int) -> RenderedClip:
    """Clip ``index`` of ``count`` frames (see the module docstring)."""
    rng = np.random.default_rng([seed, CLIP_STREAM + index])
    body, poses = generator.body, generator.poses
    shape = torch.from_numpy(body.sample_shape(rng, generator.synth.shape))[None]
    start, end = poses.sample(rng), poses.sample(rng)
    ease = (1.0 - np.cos(np.pi * np.linspace(0.0, 1.0, count))) / 2.0
    angles = start + ease[:, None] * (end - start)
    with torch.no_grad():
        state = body.forward(poses.transforms(angles), shape.expand(count, -1))
    bodies, transforms = state.vertices.numpy(), state.bone_transforms.numpy()
    garments = np.stack([generator.solver.solve(bodies[t], transforms[t]).vertices for t in range(count)]).astype(np.float32)
    keypoints = body2d.body_keypoints_3d(state.keypoints[0].numpy(), list(body.keypoint_names))
    points = np.concatenate([bodies[:, ::8].reshape(-1, 3), garments[:, ::8].reshape(-1, 3)])
    camera, _ = generator.framer.frame(rng, points, keypoints)
    camera = Camera(camera.euler, camera.translation * CLIP_ZOOM, camera.scale * CLIP_ZOOM)
    look = Look.draw(rng, size, varied=True)
    frames = [draw_person(body, generator.bundle, bodies[t], garments[t], camera, look, size)[0] for t in range(count)]
    return RenderedClip(frames, garments, bodies, camera.as_vector()[0].numpy())


def _mean(values: list[float]) -> float | None:
    return float(np.mean(values)) if values else None


def clip_scores(retargeter: Retargeter, frames: list[np.ndarray], refine: bool, video: VideoConfig,
                truths: list[PhotoTruth] | None = None, single_photos: bool = False, rate: float = DEFAULT_RATE) -> dict:
    """Eq. 9 of the garments ``retargeter`` gives frame by frame (``ClipTracker``, ``video``; frames
    at ``rate`` per second), frames per second, the mean L_c of the frames' fits, and with ``truths``
    the mean per-frame 2D / 3D error (and with ``single_photos`` the same of each frame retargeted alone)."""
    done, tick = [], time.perf_counter()
    with ClipTracker(retargeter, video, rate=rate, refine=refine, processes=video.fit_processes) as tracker:
        for t, frame in enumerate(frames):
            done += tracker.push(t, t, frame)
        done += tracker.finish()
    seconds = time.perf_counter() - tick
    found = [f for f in done if not isinstance(f.result, str)]
    record = {"stability": stability({f.frame: f.result.vertices for f in found})["mean"], "frames": len(frames),
              "retargeted": len(found), "frames_per_second": len(frames) / seconds if seconds > 0 else math.nan,
              "Lc_pct": _mean([f.result.after["Lc_pct"] for f in found])}
    if truths is not None:
        scores = [truths[f.frame].score(f.result.vertices, f.result.photo_camera, retargeter.bundle) for f in found]
        record.update(error_2d_pct=_mean([s["error_2d_pct"] for s in scores]), vertex_error_mm=_mean([s["vertex_error_mm"] for s in scores]))
    if truths is not None and single_photos:
        alone = []
        for t, frame in enumerate(frames):
            try:
                result = retargeter.run(frame, refine=refine)
            except InputError:
                continue
            alone.append(truths[t].score(result.vertices, result.photo_camera, retargeter.bundle))
        record.update(single_photo_error_2d_pct=_mean([s["error_2d_pct"] for s in alone]),
                      single_photo_vertex_error_mm=_mean([s["vertex_error_mm"] for s in alone]))
    return record


def true_stability(clip: RenderedClip) -> float | None:
    """Eq. 9 of the clip's true garments."""
    return stability({t: g.astype(np.float64) for t, g in enumerate(clip.garments)})["mean"]


def measure_stability(bench, generator: SampleGenerator, methods, results: Path, progress: bool = True) -> dict[str, dict]:
    """Per clip (``rendered-NN``, and ``real-<name>`` for ``benchmark.real_clip``): Eq. 9 (and on
    the rendered clips the per-frame errors) of the main CRNet ablation feed-forward and refined, and
    Eq. 9 of the truth where known; stored per clip (``benchmark.results.MethodStore``), so a rerun
    measures only what is missing."""
    name = methods.main_ablation()
    if name is None or not (bench.clips or bench.real_clip):
        return {}
    rows = {f"crnet-{name}": False, f"crnet-{name}{REFINED}": True}
    video = methods.cfg.video
    clip_key = {"seed": bench.seed, "size": bench.size, "frames": bench.clip_frames, "set_version": SET_VERSION,
                "clips_version": CLIPS_VERSION, "video": {k: getattr(video, k) for k in SMOOTHING_KEYS}}
    stores = {m: MethodStore(results, "clips", m, methods.key(m), clip_key) for m in rows}
    wanted = [f"rendered-{i:02d}" for i in range(bench.clips)]
    if bench.real_clip:
        wanted.append(f"real-{Path(bench.real_clip).stem}")
    for clip_name in tqdm(wanted, desc="temporal stability", unit="clip", disable=not progress, dynamic_ncols=True):
        pending = [m for m in rows if not stores[m].done(clip_name)]
        if not pending:
            continue
        if clip_name.startswith("rendered-"):
            clip = render_clip(generator, bench.seed, int(clip_name.removeprefix("rendered-")), bench.clip_frames, bench.size)
            frames, truth, truths = clip.frames, true_stability(clip), clip.truths(generator.bundle, generator.surfaces.raycast)
            rate = DEFAULT_RATE
        else:
            real = Clip.open(Path(bench.real_clip))
            frames, truth, truths, rate = [rgb for _, rgb in real.frames(1, bench.clip_frames)], None, None, real.fps
        for m in pending:
            record = clip_scores(methods.retargeter(name), frames, rows[m], video, truths, single_photos=rows[m], rate=rate)
            stores[m].save(clip_name, {**record, "truth_stability": truth})
    return {clip_name: {m: store.load(clip_name).record for m, store in stores.items()} for clip_name in wanted}
