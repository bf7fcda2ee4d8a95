"""How much of the true garment the body hides on the benchmark's rendered photos.

Per photo of a benchmark set: the true garment drawn alone by its true camera against the rendered
(visible) garment mask, and the front end's clothing mask against that visible mask. On rendered
photos the clothing containment pulls at exactly the hidden share (docs/method.md, "Why the clothing
terms cost accuracy on rendered photos").

    .venv/bin/python scripts/measure_hidden_garment.py --garment tshirt <output_dir>/benchmark-dev/tshirt/set-*
"""

import argparse
from pathlib import Path

import numpy as np

from garmentkit.api import Fitter
from garmentkit.benchmark.annotated import mask_agreement
from garmentkit.benchmark.config import BenchmarkConfig
from garmentkit.benchmark.dataset import BenchmarkSet
from garmentkit.components import load_garment
from garmentkit.config import load_config
from garmentkit.frontend.crop import CropTransform
from garmentkit.retargeting.drawing import render_in_photo
from garmentkit.retargeting.photo_camera import PhotoCamera


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("folder", type=Path, help="a benchmark set's folder (NNNNN.png + NNNNN.npz)")
    parser.add_argument("--garment", default="tshirt")
    args = parser.parse_args()
    bundle = load_garment(args.garment)
    fitter = Fitter(load_config([f"garment={args.garment}"]), refine=False)
    count = len(list(args.folder.glob("*.npz")))
    photos = BenchmarkSet(args.folder, BenchmarkConfig(num_images=count))
    hidden, clothing = [], []
    for index in range(count):
        photo = photos.load(index)
        height, width = photo.image.shape[:2]
        camera = PhotoCamera.of(photo.truth["camera"], CropTransform(0, 0, width, width), (width, height))
        _, alone = render_in_photo(photo.truth["garment_vertices"], bundle, camera, (width, height))
        seen = photo.truth["garment_mask"]
        hidden.append(float((alone & ~seen).sum() / max(int(alone.sum()), 1)))
        clothing.append(mask_agreement(fitter.retargeter.detect(photo.image).clothing_mask, seen))
    print(f"{args.garment}, {count} photos: the body hides {np.mean(hidden):.3f} of the garment's silhouette "
          f"(at most {np.max(hidden):.3f}); the clothing mask against the visible garment: "
          + ", ".join(f"{key} {np.mean([c[key] for c in clothing]):.3f}" for key in ("iou", "precision", "recall")))


if __name__ == "__main__":
    main()
