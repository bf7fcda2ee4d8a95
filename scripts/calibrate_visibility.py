"""Calibrate the one visibility rule of ``garmentkit.body2d`` on bridge renders.

Usage: ``.venv/bin/python scripts/calibrate_visibility.py [--photos 60] [overrides]``

Renders synthetic samples as photos (``seam.photos.render_photo``, the sample's own framing,
all views; upper-body samples end at their cut, so keypoints below it are truly out of the photo),
runs the real front end on each, and prints, for several score thresholds, how often the detector's
seen/not-seen agrees with the synthetic rule (a keypoint is seen when it is in the photo), over all
keypoints and over those out of the photo.
"""

import argparse

import numpy as np

from garmentkit import body2d

THRESHOLDS = (0.1, 0.3, 0.5, 0.7, 0.9)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--photos", type=int, default=60)
    parser.add_argument("--seed", type=int, default=11)
    parser.add_argument("overrides", nargs="*", help="config overrides, key=value")
    args = parser.parse_args()
    from garmentkit.components import build_frontend, sample_generator  # after parsing: --help does not import torch
    from garmentkit.config import load_config
    from garmentkit.seam.detections import DetectedRenders

    cfg = load_config(["garment=tshirt", *args.overrides])
    generator, frontend = sample_generator(cfg), build_frontend(cfg)
    in_photo, scores = [], []
    for photo, result in DetectedRenders(generator, frontend, args.photos, args.seed, zoom=(1.0, 1.0), shift=0.0):
        in_photo.append(photo.sample.arrays["visibility"] > 0.5)
        scores.append(result.visibility)
    in_photo, scores = np.array(in_photo), np.array(scores)
    print(f"{len(scores)} of {args.photos} photos detected; {(~in_photo).sum()} keypoints out of the photo")
    print("| threshold | agreement, all keypoints | agreement, keypoints out of the photo |")
    print("|---|---|---|")
    for t in THRESHOLDS:
        seen = scores >= t
        print(f"| {t:.1f} | {(seen == in_photo).mean():.3f} | {(~seen[~in_photo]).mean() if (~in_photo).any() else float('nan'):.3f} |")
    per_keypoint = ((scores >= body2d.VISIBILITY_THRESHOLD) == in_photo).mean(axis=0)
    print("per keypoint at the configured threshold:", ", ".join(f"{n} {a:.2f}" for n, a in zip(body2d.KEYPOINT_NAMES, per_keypoint)))


if __name__ == "__main__":
    main()
