"""Compare settings on the benchmark's development set (``benchmark.config.DEV_SEED``), never on the
test set: each ``--variant`` is a space-separated list of overrides; the benchmark stage runs the
given methods on the dev photos for each and the mean measures are printed side by side. Its sets
and reports go to ``<output_dir>/benchmark-dev``, apart from the test set's.

Usage: ``.venv/bin/python scripts/tune_on_dev_set.py --garment tshirt --photos 20
--methods crnet-full,crnet-full+refine --variant "" --variant "refine.iterations=[20,20,30]" [common overrides]``
"""

import argparse
import shlex
from pathlib import Path

from garmentkit.benchmark.config import DEV_SEED
from garmentkit.benchmark.report import SYNTHETIC_MEASURES
from garmentkit.benchmark.stage import BenchmarkStage
from garmentkit.components import load_garment, stage_context
from garmentkit.config import load_config


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--garment", default="tshirt")
    parser.add_argument("--photos", type=int, default=20)
    parser.add_argument("--methods", default="crnet-full,crnet-full+refine")
    parser.add_argument("--variant", action="append", default=[], help="overrides of one variant ('' = as configured)")
    parser.add_argument("overrides", nargs="*", help="overrides common to all variants (e.g. benchmark.train_images=DIR)")
    args = parser.parse_args()
    reports = Path(load_config(args.overrides).output_dir) / "benchmark-dev"  # never over the test set's reports
    common = [f"garment={args.garment}", f"benchmark.seed={DEV_SEED}", f"benchmark.num_images={args.photos}", f"benchmark.dir={reports}",
              f"benchmark.methods=[{args.methods}]", "benchmark.clips=0", "benchmark.figure_photos=0", *args.overrides]
    bundle = load_garment(args.garment)
    for variant in args.variant or [""]:
        result = BenchmarkStage(stage_context(load_config([*common, *shlex.split(variant)]), progress=False)).run(bundle)
        print(f"variant [{variant or 'as configured'}] ({result.summary['synthetic'][args.methods.split(',')[0]]['detected']} detected)")
        for method, entry in result.summary["synthetic"].items():
            cells = "  ".join(f"{title} {entry[key]['mean']:.{digits}f}" for key, title, digits in SYNTHETIC_MEASURES)
            print(f"  {method:24s} {cells}  s/image {entry['seconds']:.2f}")


if __name__ == "__main__":
    main()
