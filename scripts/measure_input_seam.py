"""The seam of the 2D input: synthetic samples rendered as photos (``seam.photos.render_photo``,
the sample's own framing; upper-body samples end at their cut), run through the real front end and
encoded, against the sample's own encoded input (``seam.inputs.compare_inputs``). The front end's
keypoints and person mask are taken into the sample's crop (the photo is that crop at 512 px), so
the crop jitter of the synthetic camera does not count, only what the detector sees.

Usage: ``.venv/bin/python scripts/measure_input_seam.py [--photos 40] [overrides]``
"""

import argparse

import numpy as np


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--photos", type=int, default=40)
    parser.add_argument("--seed", type=int, default=5)
    parser.add_argument("overrides", nargs="*")
    args = parser.parse_args()
    from garmentkit.components import build_frontend, sample_generator  # after parsing: --help does not import torch
    from garmentkit.config import load_config
    from garmentkit.seam.inputs import measure_seam

    cfg = load_config(["garment=tshirt", *args.overrides])
    found = measure_seam(sample_generator(cfg), build_frontend(cfg), args.photos, args.seed)
    agrees = np.stack([f.limb_agrees for f in found])
    overlap = np.concatenate([f.limb_overlap[~np.isnan(f.limb_overlap)] for f in found])
    masks = np.array([f.mask_iou for f in found])
    print(f"{len(found)} of {args.photos} photos detected")
    print(f"limb channels drawn in both or neither: {agrees.mean():.3f} (per photo min {agrees.mean(axis=1).min():.3f})")
    print(f"soft IoU of limbs drawn in both: median {np.median(overlap):.3f}, p10 {np.percentile(overlap, 10):.3f}")
    print(f"person-mask IoU: median {np.median(masks):.3f}, p10 {np.percentile(masks, 10):.3f}")


if __name__ == "__main__":
    main()
