"""The synthetic-to-real bridge in numbers: the front end on rendered photos with exact ground truth.

    .venv/bin/python scripts/measure_bridge.py [--photos 80] [--seed 1000] [--garment tshirt] [--yaw 45]

Prints keypoint error (median and 90th percentile, % of the person's box height and pixels of the
256 network crop) and clothing-mask IoU, for framings from small to tight, with and without the
second detection pass, against the calibrated keypoints (``body2d.body_keypoints_3d``) and the plain
body keypoints.
The seed differs from ``calibrate_keypoints.py``'s, so the calibration is measured on new photos.
"""

import dataclasses


from garmentkit.components import build_frontend, sample_generator
from garmentkit.config import load_config
from garmentkit.seam.measure import measure
from garmentkit.seam.options import bridge_parser

#: Camera zoom relative to the network crop's framing (the person fills about 87 % of it at 1).
FRAMINGS = {"tiny (zoom 0.15-0.25)": {"zoom": (0.15, 0.25), "shift": 0.35},
            "small (zoom 0.3-0.5)": {"zoom": (0.3, 0.5), "shift": 0.3},
            "crop-like (zoom 0.75-1)": {"zoom": (0.75, 1.0), "shift": 0.1},
            "tight (zoom 1-1.25, cut off)": {"zoom": (1.0, 1.25), "shift": 0.1}}


def main() -> None:
    parser = bridge_parser(__doc__, photos=80, seed=1000)
    args = parser.parse_args()
    cfg = load_config([f"garment={args.garment}", f"synth.camera.yaw=[{-args.yaw},{args.yaw}]", "synth.camera.upper_body_share=0"])
    generator = sample_generator(cfg)
    two = build_frontend(cfg)
    one = dataclasses.replace(two, settings=dataclasses.replace(cfg.detect, second_pass=False))
    print(f"{'framing':<30}{'passes':<8}{'found':>7}{'flip':>5}{'med %':>7}{'p90 %':>7}{'med px':>7}{'p90 px':>7}"
          f"{'IoU':>6}   plain keypoints: med % / p90 %")
    for framing, options in FRAMINGS.items():
        for variant, frontend in (("two", two), ("one", one)):
            s = measure(frontend, generator, args.photos, args.seed, **options).summary()
            print(f"{framing:<30}{variant:<8}{s['found']:>4}/{s['photos']:<3}{s['flipped']:>4}{s['median_pct']:>7.2f}{s['p90_pct']:>7.2f}"
                  f"{s['median_px256']:>7.2f}{s['p90_px256']:>7.2f}{s['median_iou']:>6.2f}   "
                  f"{s['plain_median_pct']:.2f} / {s['plain_p90_pct']:.2f}", flush=True)


if __name__ == "__main__":
    main()
