"""Retarget every built-in garment (or those given) onto every photo of a folder; print per-photo
L_c, L_d (feed-forward -> refined), silhouette IoU with the clothing mask and the share inside the
person mask, a summary line per garment (the means, photos below 90 % inside), and write the table as JSON.

    .venv/bin/python scripts/measure_retarget.py ../shared/realdata --garments tshirt dress --json out.json
"""

import argparse
import json
import tempfile
from pathlib import Path

from garmentkit.config import load_config
from garmentkit.errors import InputError
from garmentkit.frontend.image_io import load_image
from garmentkit.retargeting.config import ExportConfig
from garmentkit.retargeting.export import export
from garmentkit.components import retargeter as load_retargeter
from garmentkit.train.real import IMAGE_SUFFIXES


def measure(folder: Path, garment: str, overrides: list[str]) -> list[dict]:
    retargeter = load_retargeter(load_config([f"garment={garment}", *overrides]))
    rows = []
    for photo in sorted(p for p in folder.iterdir() if p.suffix.lower() in IMAGE_SUFFIXES):
        try:
            result = retargeter.run(load_image(photo))
        except InputError as exc:
            rows.append({"photo": photo.name, "garment": garment, "error": str(exc)})
            continue
        with tempfile.TemporaryDirectory() as tmp:
            done = export(result.state(), retargeter.bundle, ExportConfig(), retargeter.loss_cfg, Path(tmp) / "out")
        m = done.summary["measures"]
        rows.append({"photo": photo.name, "garment": garment, "before": result.before, "after": result.after,
                     "iterations": result.iterations, "seconds": result.seconds,
                     "silhouette": m["silhouette"], "silhouette_feed_forward": m["silhouette_feed_forward"]})
    return rows


def summary_line(garment: str, rows: list[dict]) -> str:
    """Means over the photos (refined), how many lie less than 90 % inside the person, and on how many
    refinement did not lower L_c / L_d: what settings are compared by on a folder of real photos."""
    if not rows:
        return f"{garment}: no photo retargeted"
    mean = lambda values: sum(values) / len(values)
    inside = [r["silhouette"]["inside_person"] for r in rows]
    return (f"{garment}: {len(rows)} photos; refined means L_c {mean([r['after']['Lc_pct'] for r in rows]):.2f} %, "
            f"L_d {mean([r['after']['Ld_pct'] for r in rows]):.2f} %, IoU {mean([r['silhouette']['silhouette_iou'] for r in rows]):.3f}, "
            f"inside person {mean(inside):.3f} ({sum(v < 0.9 for v in inside)} below 0.90); L_c not lower on "
            f"{sum(r['after']['Lc_pct'] >= r['before']['Lc_pct'] for r in rows)}, L_d not lower on "
            f"{sum(r['after']['Ld_pct'] >= r['before']['Ld_pct'] for r in rows)}")


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("folder", type=Path)
    parser.add_argument("--garments", nargs="+", default=["tshirt", "longsleeve", "sleeveless", "dress"])
    parser.add_argument("--json", type=Path)
    parser.add_argument("overrides", nargs="*")
    args = parser.parse_args()
    rows = [row for garment in args.garments for row in measure(args.folder, garment, args.overrides)]
    print("| garment | photo | L_c % ff -> refined | L_d % ff -> refined | IoU ff -> refined | inside person ff -> refined | refine s |")
    print("|---|---|---|---|---|---|---|")
    for r in rows:
        if "error" in r:
            print(f"| {r['garment']} | {r['photo']} | {r['error']} | | | | |")
            continue
        b, a, s, f = r["before"], r["after"], r["silhouette"], r["silhouette_feed_forward"]
        print(f"| {r['garment']} | {r['photo']} | {b['Lc_pct']:.2f} -> {a['Lc_pct']:.2f} | {b['Ld_pct']:.2f} -> {a['Ld_pct']:.2f} | "
              f"{f['silhouette_iou']:.2f} -> {s['silhouette_iou']:.2f} | {f['inside_person']:.2f} -> {s['inside_person']:.2f} | "
              f"{r['seconds'].get('refine', 0):.2f} |")
    for garment in args.garments:
        print(summary_line(garment, [r for r in rows if r["garment"] == garment and "error" not in r]))
    if args.json:
        args.json.write_text(json.dumps(rows, indent=1) + "\n")


if __name__ == "__main__":
    main()
