"""Paired comparison of two benchmark methods photo by photo (2D error on the garment's synthetic set):
medians, and on how many photos the first is lower; the worst photo of the second.

Usage: ``.venv/bin/python scripts/compare_methods_per_photo.py tshirt longsleeve [--a crnet-full+refine]
[--b bodyfit+clothing] [--root outputs/benchmark]`` (after ``garmentkit benchmark garment=G``).
"""

import argparse
import json
from pathlib import Path

import numpy as np


def per_photo(results: Path, report: dict, method: str) -> dict[str, dict]:
    """The stored records of ``method`` by photo name, from the results folder the report names."""
    folder = report.get("results_folders", {}).get(method)
    if folder is None:
        raise SystemExit(f"error: the report names no results of {method}: rerun `garmentkit benchmark garment={report['garment']}` "
                         "(it resumes and rewrites the report)")
    return {p.stem: json.loads(p.read_text()) for p in (results / folder).glob("*.json")}


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("garments", nargs="+")
    parser.add_argument("--a", default="crnet-full+refine")
    parser.add_argument("--b", default="bodyfit+clothing")
    parser.add_argument("--root", type=Path, default=Path("outputs/benchmark"))
    args = parser.parse_args()
    for garment in args.garments:
        report = args.root / garment / "benchmark.json"
        if not report.is_file():
            raise SystemExit(f"error: {report} not found: run `garmentkit benchmark garment={garment}` first")
        summary = json.loads(report.read_text())
        results = args.root / garment / "results" / summary["set"]
        a, b = per_photo(results, summary, args.a), per_photo(results, summary, args.b)
        names = sorted(n for n in a if a[n].get("detected") and b.get(n, {}).get("detected"))
        x = np.array([a[n]["error_2d_pct"] for n in names])
        y = np.array([b[n]["error_2d_pct"] for n in names])
        worst = names[int(np.argmax(y))]
        print(f"{garment}: {len(names)} photos; median 2D error {args.a} {np.median(x):.2f} %, {args.b} {np.median(y):.2f} %; "
              f"{args.a} lower on {np.mean(x < y) * 100:.0f} % of photos; {args.b}'s worst photo {worst}: "
              f"{a[worst]['error_2d_pct']:.1f} vs {y.max():.1f} %")


if __name__ == "__main__":
    main()
