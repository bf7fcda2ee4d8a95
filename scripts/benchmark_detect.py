"""Time the front end per image on this CPU: detection (people + two pose passes) plus masks.

    .venv/bin/python scripts/benchmark_detect.py [--size 512] [--repeats 3] [IMAGE ...]

Images default to the photos in ../shared/realdata (or rendered ones when that folder is absent),
each centre-cropped square and resized to ``--size``. Prints per-stage medians in milliseconds.
"""

import argparse
from pathlib import Path

import cv2
import numpy as np

from garmentkit.errors import InputError
from garmentkit.frontend.image_io import load_image

REALDATA = Path(__file__).resolve().parents[2] / "shared" / "realdata"


def _images(paths: list[Path], size: int) -> list[tuple[str, np.ndarray]]:
    if not paths and REALDATA.is_dir():
        paths = sorted(p for p in REALDATA.iterdir() if p.suffix.lower() in (".jpg", ".png"))
    if paths:
        images = [(p.name, load_image(p)) for p in paths]
    else:
        from garmentkit.components import sample_generator
        from garmentkit.config import load_config
        from garmentkit.seam.photos import render_photo

        rng, generator = np.random.default_rng(0), sample_generator(load_config(["garment=tshirt"]))
        images = [(f"render-{i}", render_photo(generator, rng).image) for i in range(8)]
    squares = []
    for name, rgb in images:
        h, w = rgb.shape[:2]
        side = min(h, w)
        square = rgb[(h - side) // 2:(h - side) // 2 + side, (w - side) // 2:(w - side) // 2 + side]
        squares.append((name, cv2.resize(square, (size, size), interpolation=cv2.INTER_AREA)))
    return squares


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("images", nargs="*", type=Path)
    parser.add_argument("--size", type=int, default=512)
    parser.add_argument("--repeats", type=int, default=3)
    args = parser.parse_args()
    from garmentkit.components import build_frontend  # after parsing: --help does not import torch
    from garmentkit.config import load_config

    frontend = build_frontend(load_config([]))
    images = _images(args.images, args.size)
    frontend.run(images[0][1], ["upper_clothes"])  # warm-up
    stages: dict[str, list[float]] = {}
    print(f"{'image':<34}{'total ms':>9}  (people+1st pass / 2nd pass / clothing)")
    for name, rgb in images:
        runs = []
        for _ in range(args.repeats):
            try:
                runs.append(frontend.run(rgb, ["upper_clothes"]).timings_ms)
            except InputError as exc:
                print(f"{name:<34}  skipped: {exc}")
                break
        if not runs:
            continue
        best = min(runs, key=lambda t: t["total"])
        for key, value in best.items():
            stages.setdefault(key, []).append(value)
        print(f"{name:<34}{best['total']:>9.0f}  ({best['people_and_first_pass']:.0f} / {best['second_pass']:.0f} / {best['clothing']:.0f})")
    print("median over images: " + ", ".join(f"{k} {np.median(v):.0f} ms" for k, v in stages.items()))


if __name__ == "__main__":
    main()
