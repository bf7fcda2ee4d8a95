"""The synthetic-to-real bridge in numbers: the front end on rendered photos with exact ground truth.

    .venv/bin/python scripts/measure_bridge.py [--photos 120] [--seed 1000] [--garment tshirt]

Prints keypoint error (median and 90th percentile, % of the person's box height and pixels of the
256 network crop) and clothing-mask IoU, for framings from small to tight, with and without the
second detection pass, against calibrated and plain body keypoints (``body2d.body_keypoints_3d``).
The seed differs from ``calibrate_keypoints.py``'s, so the calibration is measured on new photos.
"""

import argparse
import dataclasses

from omegaconf import OmegaConf

from garmentkit.body.model import load_body_model
from garmentkit.config import load_config
from garmentkit.frontend.bridge import measure
from garmentkit.frontend.detect import Frontend
from garmentkit.garment.bundle import load_garment

FRAMINGS = {"small (25-45 % of the photo)": {"height": (0.25, 0.45), "shift": 0.3},
            "medium (60-90 %)": {"height": (0.6, 0.9), "shift": 0.12},
            "tight (90-110 %, cut off)": {"height": (0.9, 1.1), "shift": 0.1}}


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--photos", type=int, default=120, help="per framing")
    parser.add_argument("--seed", type=int, default=1000)
    parser.add_argument("--garment", default="tshirt")
    args = parser.parse_args()
    cfg = load_config([f"garment={args.garment}"])
    body, bundle = load_body_model(), load_garment(args.garment)
    two = Frontend.from_config(cfg)
    one = dataclasses.replace(two, settings=OmegaConf.merge(cfg.detect, {"second_pass": False}))
    print(f"{'framing':<30}{'variant':<26}{'found':>7}{'flip':>5}{'med %':>7}{'p90 %':>7}{'med px':>7}{'p90 px':>7}{'IoU':>6}")
    for framing, options in FRAMINGS.items():
        for variant, frontend, calibrated in (("two passes, calibrated", two, True), ("one pass, calibrated", one, True),
                                              ("two passes, plain kp", two, False)):
            s = measure(frontend, body, bundle, args.photos, args.seed, calibrated=calibrated, **options).summary()
            print(f"{framing:<30}{variant:<26}{s['found']:>4}/{s['photos']:<3}{s['flipped']:>4}{s['median_pct']:>7.2f}{s['p90_pct']:>7.2f}"
                  f"{s['median_px256']:>7.2f}{s['p90_px256']:>7.2f}{s['median_iou']:>6.2f}", flush=True)


if __name__ == "__main__":
    main()
