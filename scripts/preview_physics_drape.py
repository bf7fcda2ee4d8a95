"""Picture and numbers: the training synthesis next to the benchmark's physics drape of the same samples.

Each row is one synthetic sample (fixed seeds): the synthesis solver's garment and the Newton
Style3D drape started from it, from the front and from the side, with how far the physics moved
the garment and the share of its vertices inside the body.

Usage: ``.venv/bin/python scripts/preview_physics_drape.py [--garment tshirt] [--count 3] [--png docs/physics_vs_synthesis.png]``
"""

import argparse
from pathlib import Path

import cv2
import numpy as np

from garmentkit.render.raycast import Mesh, render

BODY, SYNTH, PHYSICS = (0.78, 0.72, 0.66), (0.35, 0.55, 0.85), (0.85, 0.45, 0.3)


def _view(body: np.ndarray, body_faces: np.ndarray, garment: np.ndarray, faces: np.ndarray, color, yaw: float, text: str) -> np.ndarray:
    image = render([Mesh(body, body_faces, BODY), Mesh(garment, faces, color)], yaw_deg=yaw, size=320).image.copy()
    cv2.putText(image, text, (8, 20), cv2.FONT_HERSHEY_SIMPLEX, 0.5, (0, 0, 0), 1, cv2.LINE_AA)
    return image


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--garment", default="tshirt")
    parser.add_argument("--count", type=int, default=3)
    parser.add_argument("--seed", type=int, default=20261216)
    parser.add_argument("--png", type=Path, default=Path("docs/physics_vs_synthesis.png"))
    args = parser.parse_args()
    from garmentkit.benchmark.cloth import drape  # after parsing: --help does not import torch
    from garmentkit.benchmark.config import ClothConfig
    from garmentkit.components import sample_generator
    from garmentkit.config import load_config

    generator = sample_generator(load_config([f"garment={args.garment}"]))
    bundle, body_faces = generator.bundle, generator.body.faces
    rows = []
    for k in range(args.count):
        sample = generator.generate([np.random.default_rng([args.seed, k])])[0]
        result = drape(bundle.vertices, sample.garment_vertices, bundle.faces, sample.body_vertices, body_faces, ClothConfig())
        moved = np.linalg.norm(result.vertices - sample.garment_vertices, axis=1) * 1000
        print(f"sample {k}: physics moved the garment {moved.mean():.1f} mm on average (95th percentile {np.percentile(moved, 95):.1f}); "
              f"inside the body {100 * result.inside_before:.2f} % -> {100 * result.inside_after:.2f} %; {result.seconds:.1f} s")
        views = []
        for yaw, side in ((0.0, "front"), (90.0, "side")):
            views.append(_view(sample.body_vertices, body_faces, sample.garment_vertices, bundle.faces, SYNTH, yaw, f"training synthesis, {side}"))
            views.append(_view(sample.body_vertices, body_faces, result.vertices, bundle.faces, PHYSICS, yaw,
                               f"physics, {side} (moved {moved.mean():.0f} mm)"))
        rows.append(np.concatenate(views, axis=1))
    args.png.parent.mkdir(parents=True, exist_ok=True)
    cv2.imwrite(str(args.png), cv2.cvtColor(np.concatenate(rows, axis=0), cv2.COLOR_RGB2BGR))
    print(f"wrote {args.png}")


if __name__ == "__main__":
    main()
