"""Temporal stability (paper Eq. 9) on rendered motion clips and on a real clip.

A rendered clip is a pure function of ``(benchmark.seed, index)``: one body shape moving smoothly
(eased) between two poses of the synthesize stage's distribution, the garment shaped on every
frame by the synthesis solver (the physics drape of the photos would add its own frame-to-frame
settling), one camera and look for the whole clip. Each clip is retargeted as ``retarget CLIP``
does (``Retargeter.run(previous=...)``: the person followed, refinement warm-started), feed-forward
and refined, and Eq. 9 is taken on the canonical garments; the truth's own value is reported next
to it (a smooth but not straight motion is above 1 too).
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
from garmentkit.camera import Camera
from garmentkit.errors import InputError
from garmentkit.retargeting.retargeter import Retargeter
from garmentkit.retargeting.video import Clip, stability
from garmentkit.seam.photos import Look, draw_person
from garmentkit.synth.sample import SampleGenerator

#: Rendered clips draw from this stream of the benchmark seed (photos use streams 0, 1, ...).
CLIP_STREAM = 1_000_000
#: Zoom of a clip's camera from the synthetic crop framing (the person a little smaller, as in the photos).
CLIP_ZOOM = 0.85


@dataclass
class RenderedClip:
    """A clip's frames (RGB uint8) and its true garments (T, M, 3), canonical frame."""

    frames: list[np.ndarray]
    garments: np.ndarray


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
    camera, _ = generator.frame_camera(rng, points, keypoints)
    camera = Camera(camera.euler, camera.translation * CLIP_ZOOM, camera.scale * CLIP_ZOOM)
    look = Look.draw(rng, size, varied=True)
    frames = [draw_person(body, generator.bundle, bodies[t], garments[t], camera, look, size)[0] for t in range(count)]
    return RenderedClip(frames, garments)


def clip_stability(retargeter: Retargeter, frames: list[np.ndarray], refine: bool) -> dict:
    """Eq. 9 of the garments ``retargeter`` gives frame by frame (video mode), and frames per second."""
    vertices, previous, tick = {}, None, time.perf_counter()
    for t, frame in enumerate(frames):
        try:
            previous = retargeter.run(frame, refine=refine, previous=previous)
        except InputError:
            previous = None
            continue
        vertices[t] = previous.vertices.astype(np.float64)
    seconds = time.perf_counter() - tick
    measured = stability(vertices)
    return {"stability": measured["mean"], "frames": len(frames), "retargeted": len(vertices),
            "frames_per_second": len(frames) / seconds if seconds > 0 else math.nan}


def true_stability(clip: RenderedClip) -> float | None:
    """Eq. 9 of the clip's true garments."""
    return stability({t: g.astype(np.float64) for t, g in enumerate(clip.garments)})["mean"]


def measure_stability(bench, generator: SampleGenerator, methods, results: Path, progress: bool = True) -> dict[str, dict]:
    """Per clip (``rendered-NN``, and ``real-<name>`` for ``benchmark.real_clip``): Eq. 9 of the
    main CRNet ablation feed-forward and refined, and of the truth where known; stored per clip
    (``benchmark.results.MethodStore``), so a rerun measures only what is missing."""
    name = methods.main_ablation()
    if name is None or not (bench.clips or bench.real_clip):
        return {}
    rows = {f"crnet-{name}": False, f"crnet-{name}{REFINED}": True}
    clip_key = {"seed": bench.seed, "size": bench.size, "frames": bench.clip_frames, "set_version": SET_VERSION}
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
            frames, truth = clip.frames, true_stability(clip)
        else:
            frames, truth = [rgb for _, rgb in Clip.open(Path(bench.real_clip)).frames(1, bench.clip_frames)], None
        for m in pending:
            stores[m].save(clip_name, {**clip_stability(methods.retargeter(name), frames, rows[m]), "truth_stability": truth})
    return {clip_name: {m: store.load(clip_name).record for m, store in stores.items()} for clip_name in wanted}
