"""Throughput of ``garmentkit synthesize``: samples/s per garment, and where the time goes.

Usage: ``.venv/bin/python scripts/benchmark_synth.py [--samples 96] [--garments tshirt dress] [overrides]``

For each garment it reports (1) the end-to-end rate of the real command path
(``garmentkit.synth.dataset.synthesize``, what the synthesize stage runs, with ``synth.workers`` processes, into a temporary folder,
counting once each worker has finished a shard, so start-up is left out), and (2) a per-stage
profile of one single-threaded process: body model, deformation solve, ray casting, the rest.
Timings depend on what else runs on the machine; the script prints the load average with them.
"""

import argparse
import cProfile
import os
import pstats
import tempfile
from functools import partial
import time

from garmentkit.config import load_config
from garmentkit.components import load_body_model, load_garment, sample_generator
from garmentkit.synth.dataset import synthesize
from garmentkit.synth.shard_making import sample_rngs

#: Profile entries (file suffix, function name) reported as stages.
STAGES = {
    "body model forward": ("body/anny_model.py", "forward"),
    "deformation solve": ("synth/solver.py", "solve"),
    "  of it: linear solves": ("~", "<method 'solve' of 'SuperLU' objects>"),
    "  of it: collision queries": ("synth/collide.py", "planes"),
    "  of it: ARAP rotations": ("synth/arap.py", "fit_rotations"),
    "ray casting (masks, visibility)": ("render/raycast.py", "cast"),
}


def end_to_end(overrides: list[str], samples: int) -> float:
    """Samples/s of the real command path, from the first finished shard on (so worker start-up
    and first-call costs are left out). Whole shards only, as many per worker, so no worker idles at
    the end."""
    with tempfile.TemporaryDirectory() as folder:
        workers = load_config(overrides).synth.workers
        shards = 6 * workers
        per = max(1, samples // shards)
        cfg = load_config([*overrides, f"synth.dir={folder}", f"synth.num_samples={per * (shards + workers)}",
                           f"synth.samples_per_shard={per}"])
        stamps: list[tuple[float, int]] = []
        synthesize(cfg, load_garment(cfg.garment), partial(load_body_model, cfg.body.model), progress=False,
                   on_shard=lambda count: stamps.append((time.perf_counter(), count)))
        first = workers - 1  # once every worker has finished a shard
        done = sum(count for _, count in stamps[first + 1:])
        return done / (stamps[-1][0] - stamps[first][0])


def stage_profile(overrides: list[str], samples: int) -> tuple[float, dict[str, float]]:
    """Single-process ms/sample and ms/sample per stage."""
    import torch

    torch.set_num_threads(1)
    cfg = load_config(overrides)
    generator = sample_generator(cfg)
    rngs = sample_rngs(int(cfg.seed), cfg.garment, 10_000, samples)
    generator.generate(rngs[:2])
    profile = cProfile.Profile()
    start = time.perf_counter()
    profile.enable()
    generator.generate(rngs)
    profile.disable()
    total = (time.perf_counter() - start) / samples * 1000
    stats = pstats.Stats(profile).stats
    stages = {}
    for label, (suffix, name) in STAGES.items():
        stages[label] = sum(v[3] for (file, _, func), v in stats.items() if file.endswith(suffix) and func == name) / samples * 1000
    return total, stages


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--samples", type=int, default=96, help="samples timed per garment")
    parser.add_argument("--garments", nargs="+", default=["tshirt", "longsleeve", "sleeveless", "dress"])
    parser.add_argument("--no-profile", action="store_true", help="skip the single-process stage profile")
    parser.add_argument("overrides", nargs="*", help="config overrides, key=value")
    args = parser.parse_args()
    cfg = load_config(args.overrides)
    print(f"resolution {cfg.synth.resolution} px, {cfg.synth.workers} workers, {os.cpu_count()} CPUs, "
          f"load average {os.getloadavg()[0]:.1f} at start")
    for garment in args.garments:
        overrides = [f"garment={garment}", *args.overrides]
        rate = end_to_end(overrides, args.samples)
        line = f"{garment:<11} {rate:6.1f} samples/s end to end ({cfg.synth.workers} workers)"
        if not args.no_profile:
            total, stages = stage_profile(overrides, max(8, args.samples // 4))
            parts = ", ".join(f"{label.strip()} {ms:.1f}" for label, ms in stages.items())
            line += f"; one process {total:.0f} ms/sample (profiled): {parts} ms"
        print(line + f" [load {os.getloadavg()[0]:.1f}]", flush=True)


if __name__ == "__main__":
    main()
