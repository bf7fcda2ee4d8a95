"""What refinement does where the truth is known: synthetic photos (``frontend.bridge.render_photo``)
run through ``retarget``, feed-forward against refined: 3D vertex error to the true garment (mm),
share of garment vertices inside the true body (penetration, deeper than 3 mm), mean edge-length
change from the template (%), and silhouette IoU with the true visible garment mask.

Usage: ``.venv/bin/python scripts/measure_refine_synthetic.py [--photos 12] [--garment tshirt] [--seed 7]``
"""

import argparse

import numpy as np

from garmentkit.components import load_body_model, sample_generator
from garmentkit.config import load_config
from garmentkit.errors import InputError
from garmentkit.frontend.bridge import render_photo
from garmentkit.geometry import MeshQuery
from garmentkit.retarget.drawing import drawn_size, render_in_photo
from garmentkit.retarget.export import masks_measures
from garmentkit.retarget.retargeter import Retargeter

PENETRATION_M = 0.003


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--photos", type=int, default=12)
    parser.add_argument("--garment", default="tshirt")
    parser.add_argument("--seed", type=int, default=7)
    parser.add_argument("overrides", nargs="*", help="config overrides, e.g. refine.rigidity_weight=10")
    args = parser.parse_args()
    cfg = load_config([f"garment={args.garment}", "refine.time_budget_s=10", *args.overrides])
    retargeter, generator, body = Retargeter(cfg), sample_generator(cfg), load_body_model(cfg.body.model)
    rng = np.random.default_rng(args.seed)
    rows = []
    for _ in range(args.photos):
        photo = render_photo(generator, rng)
        try:
            result = retargeter.run(photo.image)
        except InputError:
            continue
        state, truth = result.state(), photo.sample.garment_vertices
        body_query = MeshQuery(photo.sample.body_vertices, body.faces)
        row = {}
        for name, vertices, camera in (("ff", state.feed_forward_vertices, state.photo_camera(feed_forward=True)),
                                       ("refined", state.vertices, state.photo_camera())):
            _, mask = render_in_photo(vertices, retargeter.bundle, camera, drawn_size(state.image_size))
            row[name] = {"vertex_error_mm": 1000 * float(np.linalg.norm(vertices - truth, axis=1).mean()),
                         "penetration_pct": 100 * float((body_query.signed_distance(vertices) < -PENETRATION_M).mean()),
                         "iou_true": masks_measures(mask, photo.garment_mask, photo.person_mask)["silhouette_iou"]}
        row["ff"]["edge_change_pct"], row["refined"]["edge_change_pct"] = result.before["edge_change_pct"], result.after["edge_change_pct"]
        rows.append(row)
    print(f"{len(rows)} synthetic photos of the {args.garment} (seed {args.seed}); mean feed-forward -> refined:")
    for key in ("vertex_error_mm", "penetration_pct", "edge_change_pct", "iou_true"):
        ff, ref = (np.mean([r[m][key] for r in rows]) for m in ("ff", "refined"))
        print(f"  {key:18s} {ff:7.2f} -> {ref:7.2f}")


if __name__ == "__main__":
    main()
