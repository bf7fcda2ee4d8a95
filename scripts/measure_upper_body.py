"""Upper-body framings vs the front end: does a synthetic waist/chest-up sample frame the person the
way the front end frames a photo that ends at the same cut?

    .venv/bin/python scripts/measure_upper_body.py [--photos 40] [--seed 2000] [--garment tshirt] [--yaw 45] [--jitter]

Each photo is a synthetic sample (``synth.camera.upper_body_share=1``) rendered by
``seam.photos.render_photo`` with the sample's own camera (zoom 1, no shift: the photo is the
sample's crop at 512 px), then cut at the sample's cut row (``Sample.cut``): the photo ends there, as
a real waist-up photo does. The real front end runs on it; printed per framing: the crop side of the
front end over the sample's (1 = same scale), its centre offset and the person-mask box height ratio
(front end / sample) in pixels of the 256 network crop, and the keypoint distance (both seen; 256
crop pixels), left/right flips counted apart. Last: keypoints truly below the cut that the front
end calls seen (it places them inside the photo), by name, and how far below the edge they truly
are. The same for full-body samples on uncut photos, as a reference. ``--jitter`` keeps the
synthetic framing jitter (off by default: the framing rule alone).
"""

from dataclasses import dataclass

import numpy as np

from garmentkit.body2d import KEYPOINT_NAMES, KP
from garmentkit.frontend.passes import SEEN
from garmentkit.seam.options import bridge_parser

PHOTO = 256 * 2  # photo side: the sample's crop at twice the network resolution
NET = 256  # network crop, pixels
_SWAP = [KP[n.replace("left_", "@").replace("right_", "left_").replace("@", "right_")] for n in KEYPOINT_NAMES]


@dataclass
class Agreement:
    side_ratio: float  # front end's crop side / the sample's
    centre_px: float  # distance of the crop centres, 256 px
    mask_height_ratio: float  # person-mask box height, front end / sample
    errors: np.ndarray  # keypoint distances (both seen), 256 px
    flipped: bool
    below_seen: list[tuple[str, float]]  # keypoints truly below the cut the front end calls seen: name, depth (256 px)


def _box(mask: np.ndarray) -> tuple[int, int, int, int]:
    ys, xs = np.nonzero(mask)
    return xs.min(), ys.min(), xs.max() + 1, ys.max() + 1


def agreement(photo, result) -> Agreement:
    """Compare the front end's framing (``result``) of a sample's photo cut at its cut (if any) with the sample's."""
    sample, cut_row = photo.sample, len(photo.image)  # the photo ends at the sample's cut
    a = sample.arrays
    to_net = NET / a["person_mask"].shape[0]
    side = result.crop.side / PHOTO
    centre = (np.array([result.crop.x0, result.crop.y0]) + result.crop.side / 2 - PHOTO / 2) * NET / PHOTO
    fe_box, syn_box = _box(result.body2d.person_mask), _box(a["person_mask"])
    height = (fe_box[3] - fe_box[1]) / ((syn_box[3] - syn_box[1]) * to_net)
    truth, found = a["keypoints"] * to_net, result.body2d.keypoints
    both = (a["visibility"] > 0) & (result.body2d.visibility >= SEEN)
    errors = np.linalg.norm(found - truth, axis=1)[both]
    swapped = np.linalg.norm(found[_SWAP] - truth, axis=1)[both]
    flipped = bool(len(errors) and swapped.mean() < 0.5 * errors.mean())
    depth = truth[:, 1] - cut_row * NET / PHOTO
    below = [(KEYPOINT_NAMES[k], float(depth[k])) for k in np.flatnonzero((depth >= 0) & (result.body2d.visibility >= SEEN))]
    return Agreement(side, float(np.linalg.norm(centre)), height, errors, flipped, below)


def measure(frontend, generator, count: int, seed: int) -> list[Agreement]:
    """``Agreement`` of the photos of ``count`` samples (photo ``i`` drawn from ``default_rng([seed, i])``)
    the front end finds a person on."""
    from garmentkit.seam.detections import DetectedRenders

    renders = DetectedRenders(generator, frontend, count, seed, seed_each=True, size=PHOTO, zoom=(1.0, 1.0), shift=0.0)
    return [agreement(photo, result) for photo, result in renders]


def summary(found: list[Agreement], photos: int) -> dict[str, float]:
    kept = [r for r in found if not r.flipped]
    side = np.array([r.side_ratio for r in found])
    height = np.array([r.mask_height_ratio for r in found])
    errors = np.concatenate([r.errors for r in kept]) if kept else np.zeros(1)
    return {"photos": photos, "found": len(found), "flipped": len(found) - len(kept),
            "side_median": float(np.median(side)), "side_p10": float(np.percentile(side, 10)), "side_p90": float(np.percentile(side, 90)),
            "side_worst": float(side[np.argmax(np.abs(side - 1))]),
            "centre_median": float(np.median([r.centre_px for r in found])), "centre_p90": float(np.percentile([r.centre_px for r in found], 90)),
            "height_median": float(np.median(height)), "height_worst": float(height[np.argmax(np.abs(height - 1))]),
            "kp_median": float(np.median(errors)), "kp_p90": float(np.percentile(errors, 90)),
            "below_seen": [b for r in found for b in r.below_seen]}


def _below(items: list[tuple[str, float]]) -> str:
    """'N (name xK, ...; depth med/max px)' of keypoints seen by the front end but below the cut."""
    if not items:
        return "0"
    names, counts = np.unique([n for n, _ in items], return_counts=True)
    depths = [d for _, d in items]
    listed = ", ".join(f"{n} x{c}" for n, c in sorted(zip(names, counts), key=lambda t: -t[1]))
    return f"{len(items)} ({listed}; {np.median(depths):.0f} / {max(depths):.0f} px below)"


def main() -> None:
    parser = bridge_parser(__doc__, photos=40, seed=2000)
    parser.add_argument("--jitter", action="store_true", help="keep the synthetic framing jitter")
    args = parser.parse_args()
    from garmentkit.components import build_frontend, sample_generator  # after parsing: --help does not import torch
    from garmentkit.config import load_config

    base = [f"garment={args.garment}", f"synth.camera.yaw=[{-args.yaw},{args.yaw}]"]
    if not args.jitter:
        base += ["synth.camera.scale_jitter=0", "synth.camera.shift_jitter=0"]
    frontend = build_frontend(load_config(base))
    print(f"{'framing':<26}{'found':>7}{'flip':>5}  {'crop side fe/syn: med [p10, p90] worst':<40}{'centre px med/p90':<19}"
          f"{'mask h: med worst':<19}{'kp px med/p90':<15}seen by the front end but below the cut")
    for name, share in (("upper body (cut photo)", 1), ("full body (reference)", 0)):
        generator = sample_generator(load_config(base + [f"synth.camera.upper_body_share={share}"]))
        s = summary(measure(frontend, generator, args.photos, args.seed), args.photos)
        print(f"{name:<26}{s['found']:>4}/{s['photos']:<3}{s['flipped']:>4}  "
              f"{s['side_median']:.3f} [{s['side_p10']:.3f}, {s['side_p90']:.3f}] {s['side_worst']:.3f}{'':<14}"
              f"{s['centre_median']:5.1f} / {s['centre_p90']:<9.1f}{s['height_median']:.3f} {s['height_worst']:.3f}{'':<7}"
              f"{s['kp_median']:5.2f} / {s['kp_p90']:<7.2f}{_below(s['below_seen'])}", flush=True)


if __name__ == "__main__":
    main()
