"""Compare video settings on rendered clips of the development seed (``benchmark.config.DEV_SEED``,
never the benchmark's test clips) and on real clips: per variant (space-separated ``video.*``
or ``refine.*`` overrides), Eq. 9, the per-frame 2D / 3D error against the truth and frames per second; the frames
retargeted alone as photos once, for reference. Variants run alternately, clip by clip.

Usage: ``.venv/bin/python scripts/tune_video.py --garment tshirt --clips 3 --frames 30
--variant "video.smooth_sigma=0 video.keypoint_min_cutoff_hz=0" --variant "" [--real CLIP.mp4 --real-frames 60]``
"""

import argparse
import shlex
from pathlib import Path

import numpy as np

from garmentkit.benchmark.clips import clip_scores, render_clip, true_stability
from garmentkit.benchmark.config import DEV_SEED
from garmentkit.components import retargeter as load_retargeter, sample_generator
from garmentkit.config import load_config
from garmentkit.retargeting.video import Clip


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--garment", default="tshirt")
    parser.add_argument("--clips", type=int, default=3)
    parser.add_argument("--frames", type=int, default=30)
    parser.add_argument("--size", type=int, default=256)
    parser.add_argument("--real", action="append", default=[], help="a real clip (Eq. 9 and L_c only)")
    parser.add_argument("--real-frames", type=int, default=60)
    parser.add_argument("--variant", action="append", default=[], help="video.* / refine.* overrides of one variant ('' = as configured)")
    args = parser.parse_args()
    variants = args.variant or [""]
    configs = {v: load_config([f"garment={args.garment}", *shlex.split(v)]) for v in variants}
    retargeters = {v: load_retargeter(configs[v]) for v in variants}
    generator = sample_generator(configs[variants[0]])
    totals: dict[str, list[dict]] = {v: [] for v in variants}
    for index in range(args.clips):
        clip = render_clip(generator, DEV_SEED, index, args.frames, args.size)
        truths = clip.truths(generator.bundle, generator.surfaces.raycast)
        print(f"dev clip {index} (truth Eq. 9 {true_stability(clip):.3f})", flush=True)
        for n, variant in enumerate(variants):
            record = clip_scores(retargeters[variant], clip.frames, True, configs[variant].video, truths, single_photos=n == 0)
            totals[variant].append(record)
            single = (f"; alone as photos 2D {record['single_photo_error_2d_pct']:.2f} %, 3D {record['single_photo_vertex_error_mm']:.1f} mm"
                      if n == 0 else "")
            print(f"  [{variant or 'as configured'}] Eq. 9 {record['stability']:.3f}, 2D {record['error_2d_pct']:.2f} %, "
                  f"3D {record['vertex_error_mm']:.1f} mm, {record['frames_per_second']:.2f} frames/s{single}", flush=True)
    for path in args.real:
        real = Clip.open(Path(path))
        frames = [rgb for _, rgb in real.frames(1, args.real_frames)]
        print(f"real clip {Path(path).name} ({len(frames)} frames)", flush=True)
        for variant in variants:
            record = clip_scores(retargeters[variant], frames, True, configs[variant].video, rate=real.fps)
            print(f"  [{variant or 'as configured'}] Eq. 9 {record['stability']:.3f}, L_c {record['Lc_pct']:.2f} %, "
                  f"{record['frames_per_second']:.2f} frames/s", flush=True)
    for variant, records in totals.items():
        if records:
            print(f"mean [{variant or 'as configured'}] Eq. 9 {np.mean([r['stability'] for r in records]):.3f}, "
                  f"2D {np.mean([r['error_2d_pct'] for r in records]):.2f} %, 3D {np.mean([r['vertex_error_mm'] for r in records]):.1f} mm; "
                  f"alone 2D {np.mean([r['single_photo_error_2d_pct'] for r in totals[variants[0]]]):.2f} %")


if __name__ == "__main__":
    main()
