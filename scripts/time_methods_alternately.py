"""Speed-up of one benchmark method over another, timed alternately on the same photos in one run.

The benchmark's table compares seconds stored by different runs (body fits are kept from the run that
made them), and this machine's speed drifts between runs by up to 50 %; timing both methods photo by
photo in one process cancels the drift. Uses the benchmark's set and methods (``benchmark.methods``
of the two), so it measures exactly the table's rows.

Usage: ``.venv/bin/python scripts/time_methods_alternately.py dress --photos 12 [--a crnet-full+refine]
[--b bodyfit+clothing] [overrides, e.g. benchmark.train_images=../shared/realdata-train/images]``
"""

import argparse
import statistics

from garmentkit.benchmark.methods import Methods
from garmentkit.benchmark.stage import benchmark_root
from garmentkit.benchmark.sources import SyntheticSource
from garmentkit.components import build_frontend, sample_generator, stage_context
from garmentkit.config import load_config
from garmentkit.errors import InputError
from garmentkit.photo import require_clothing


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("garment")
    parser.add_argument("--photos", type=int, default=12)
    parser.add_argument("--a", default="crnet-full+refine")
    parser.add_argument("--b", default="bodyfit+clothing")
    parser.add_argument("overrides", nargs="*")
    args = parser.parse_intermixed_args()
    cfg = load_config([f"garment={args.garment}", f"benchmark.methods=[{args.b},{args.a}]", *args.overrides])
    generator = sample_generator(cfg)
    source = SyntheticSource(cfg, generator, benchmark_root(cfg, generator.bundle))
    source.photos.build(generator)
    methods, frontend = Methods(stage_context(cfg, progress=False), generator), build_frontend(cfg)
    if methods.unavailable:
        raise SystemExit(f"error: {methods.unavailable}")
    seconds: dict[str, list[float]] = {args.a: [], args.b: []}
    for name in source.names[:args.photos]:
        image = source.image(name)
        try:
            detection = frontend.run(image, generator.bundle.spec.segmentation_classes)
            require_clothing(detection)
        except InputError:
            continue
        for method in (args.a, args.b):
            seconds[method].append(methods.run([method], image, detection)[method].seconds)
    if not seconds[args.a]:
        raise SystemExit(f"error: no person detected on the first {args.photos} photos of the {args.garment} set")
    a, b = (statistics.mean(seconds[m]) for m in (args.a, args.b))
    print(f"{args.garment}: {len(seconds[args.a])} photos; {args.b} {b:.2f} s, {args.a} {a:.2f} s per image: {b / a:.1f}x")


if __name__ == "__main__":
    main()
