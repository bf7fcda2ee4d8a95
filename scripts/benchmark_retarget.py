"""Speed of ``retarget`` on this CPU: CRNet forward, the whole retarget of a photo in-process
(detection, CRNet, refinement; export timed apart), as a fresh ``garmentkit retarget`` process,
and with ``--clip`` the frames per second of a video, refined and feed-forward. ``--api``: the Python
API's ``garmentkit.load`` once, then ``fitter(photo)`` on each photo path (the first call, then the
second and later ones).

Usage: ``.venv/bin/python scripts/benchmark_retarget.py [PHOTO ...] [--garment tshirt] [--repeats 3]
[--clip CLIP.mp4 [--frames 30]] [--api]`` (default photo: the embedded astronaut). Reports medians and the
load average (the machine may be shared: run it when it is quiet).
"""

import argparse
import os
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import torch

from garmentkit.config import load_config
from garmentkit.frontend.image_io import load_image
from garmentkit.paths import ASSETS_DIR
from garmentkit.photo import as_batch, photo_arrays
from garmentkit.retargeting.config import ExportConfig, VideoConfig
from garmentkit.retargeting.export import export
from garmentkit.components import retargeter as load_retargeter
from garmentkit.retargeting.retargeter import Retargeter
from garmentkit.retargeting.video import Clip, VideoOptions, retarget_video


def crnet_forward_ms(retargeter: Retargeter, photo) -> float:
    """Median forward time of one image (eval, no grad) over 50 calls after 5 warm-ups."""
    batch = as_batch(photo_arrays(retargeter.detect(photo), retargeter.resolution))
    times = []
    with torch.no_grad():
        for i in range(55):
            tick = time.perf_counter()
            retargeter.model(batch["inputs"])
            if i >= 5:
                times.append(time.perf_counter() - tick)
    return 1000 * statistics.median(times)


def video_speed(retargeter: Retargeter, clip_path: Path, frames: int) -> None:
    """Frames per second, per-step medians and temporal stability of ``clip_path``, refined and not."""
    clip = Clip.open(clip_path)
    for refine in (True, False):
        with tempfile.TemporaryDirectory() as tmp:
            done = retarget_video(retargeter, clip, VideoConfig(max_frames=frames), Path(tmp) / "out", VideoOptions(refine=refine))
        s = done.summary
        records = [r for r in s["per_frame"] if r["skipped"] is None]
        keys = [k for k in records[-1]["seconds"]]
        parts = ", ".join(f"{k} {1000 * statistics.median(r['seconds'].get(k, 0.0) for r in records):.0f} ms" for k in keys)
        passes = sorted({r.get("detection_pass", "?") for r in records})
        b, a = s["mean_losses"]["before"], s["mean_losses"]["after"]
        print(f"video {clip_path.name}, {s['frames']} frames, {'refined' if refine else 'feed-forward'}: "
              f"{s['frames_per_second']:.2f} frames/s (per frame: {parts}); stability {s['temporal_stability']['canonical']['mean']:.3f}; "
              f"L_c {b['Lc_pct']:.2f} -> {a['Lc_pct']:.2f} %, L_d {b['Ld_pct']:.2f} -> {a['Ld_pct']:.2f} %; detection passes {passes}")


def api_speed(photos: list[Path], garment: str, overrides: list[str]) -> None:
    """``garmentkit.load`` and the first ``fitter(photo)``, then each photo again: seconds per photo."""
    import garmentkit

    tick = time.perf_counter()
    fitter = garmentkit.load(garment, overrides=overrides)
    loaded = time.perf_counter() - tick
    tick = time.perf_counter()
    fitter(photos[0])
    first = time.perf_counter() - tick
    later = []
    for photo in photos:
        tick = time.perf_counter()
        fit = fitter(photo)
        later.append(time.perf_counter() - tick)
        print(f"  {photo.name}: {later[-1]:.2f} s (refine {fit.retargeted.seconds.get('refine', 0.0):.2f} s, "
              f"iterations {'/'.join(map(str, fit.retargeted.iterations))})")
    print(f"python API: load {loaded:.2f} s, first photo {first:.2f} s; later photos {statistics.median(later):.2f} s median, "
          f"{max(later):.2f} s max over {len(later)} (detect + CRNet + refine, refinement on)")
    print(f"load average: {os.getloadavg()[0]:.2f}")


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("photos", nargs="*", type=Path, default=[ASSETS_DIR / "astronaut.jpg"])
    parser.add_argument("--garment", default="tshirt")
    parser.add_argument("--repeats", type=int, default=3)
    parser.add_argument("--clip", type=Path, help="also time this video clip (frames per second)")
    parser.add_argument("--frames", type=int, default=30, help="frames of --clip to retarget")
    parser.add_argument("--set", action="append", default=[], metavar="KEY=VALUE", help="a config override (repeatable)")
    parser.add_argument("--video-only", action="store_true", help="time only --clip")
    parser.add_argument("--api", action="store_true", help="time only the Python API (load once, then each photo)")
    args = parser.parse_args()
    if args.api:
        return api_speed(args.photos, args.garment, args.set)
    retargeter = load_retargeter(load_config([f"garment={args.garment}", *args.set]))
    if args.clip is not None:
        retargeter.run(load_image(args.photos[0]))  # warm-up
        video_speed(retargeter, args.clip, args.frames)
        if args.video_only:
            return
    images = [load_image(p) for p in args.photos]
    print(f"CRNet forward: {crnet_forward_ms(retargeter, images[0]):.1f} ms (one image, {torch.get_num_threads()} threads)")
    retargeter.run(images[0])  # warm-up
    whole, steps, exported = [], {}, []
    for _ in range(args.repeats):
        for image in images:
            tick = time.perf_counter()
            result = retargeter.run(image)
            whole.append(time.perf_counter() - tick)
            for name, seconds in result.seconds.items():
                steps.setdefault(name, []).append(seconds)
            with tempfile.TemporaryDirectory() as tmp:
                tick = time.perf_counter()
                export(result.state(), retargeter.bundle, ExportConfig(), retargeter.loss_cfg, Path(tmp) / "out")
                exported.append(time.perf_counter() - tick)
    parts = ", ".join(f"{k} {1000 * statistics.median(v):.0f} ms" for k, v in steps.items())
    print(f"retarget in-process (detect + CRNet + refine): {statistics.median(whole):.2f} s median ({parts}); "
          f"export {statistics.median(exported):.2f} s")
    fresh = []
    with tempfile.TemporaryDirectory() as tmp:
        for i in range(args.repeats):
            tick = time.perf_counter()
            subprocess.run([sys.executable, "-m", "garmentkit", "retarget", str(args.photos[0]), f"garment={args.garment}",
                            "--out", str(Path(tmp) / f"o{i}")], check=True, capture_output=True)
            fresh.append(time.perf_counter() - tick)
    print(f"retarget as a fresh process (incl. export): {statistics.median(fresh):.1f} s median")
    print(f"load average: {os.getloadavg()[0]:.2f}")


if __name__ == "__main__":
    main()
