"""Speed of ``retarget`` on this CPU: CRNet forward, the whole retarget of a photo in-process
(detection, CRNet, refinement; export timed apart) and as a fresh ``garmentkit retarget`` process.

Usage: ``.venv/bin/python scripts/benchmark_retarget.py [PHOTO ...] [--garment tshirt] [--repeats 3]``
(default photo: the embedded astronaut). Reports medians and the load average (the machine may be
shared: run it when it is quiet).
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
from garmentkit.retarget.config import ExportConfig
from garmentkit.retarget.export import export
from garmentkit.retarget.retargeter import Retargeter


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


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("photos", nargs="*", type=Path, default=[ASSETS_DIR / "astronaut.jpg"])
    parser.add_argument("--garment", default="tshirt")
    parser.add_argument("--repeats", type=int, default=3)
    args = parser.parse_args()
    retargeter = Retargeter(load_config([f"garment={args.garment}"]))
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
