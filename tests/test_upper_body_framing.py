"""Upper-body framings (``synth.camera.upper_body_share``): synthetic samples seen in a photo that ends
at a cut across the torso, framed the way the front end frames such photos."""


import numpy as np
import pytest

from garmentkit.body2d import KEYPOINT_NAMES, KP
from garmentkit.components import build_frontend, load_garment
from garmentkit.config import load_config
from garmentkit.frontend.crop import square_around
from garmentkit.frontend.passes import SEEN
from garmentkit.paths import BUILTIN_GARMENTS_DIR
from garmentkit.seam.photos import render_photo
from garmentkit.synth.shard_making import sample_rngs
from garmentkit.synth.sample import SampleGenerator

GARMENT = "tshirt"
#: Upper-body framings only and no framing jitter: the framing rule alone is checked.
UPPER = [f"garment={GARMENT}", "synth.camera.upper_body_share=1", "synth.camera.scale_jitter=0", "synth.camera.shift_jitter=0"]
CHEST_UP = UPPER + ["synth.camera.yaw=[-30,30]", "synth.camera.upper_body_cut=[0.4,0.6]"]  # frontal, cut above the hips
FRONTAL = UPPER + ["synth.camera.yaw=[-45,45]"]


@pytest.fixture(scope="module")
def make(body):
    if not (BUILTIN_GARMENTS_DIR / GARMENT / "garment.yaml").is_file():
        pytest.skip(f"built-in garment {GARMENT} is not in garments/")
    bundle, cache = load_garment(GARMENT), {}

    def generator(overrides: list[str]) -> SampleGenerator:
        key = tuple(overrides)
        if key not in cache:
            cache[key] = SampleGenerator(bundle, body, load_config(overrides))
        return cache[key]

    return generator


def _samples(generator: SampleGenerator, count: int, shard: int = 0):
    return generator.generate(sample_rngs(0, GARMENT, shard, count))


def _cut_px(sample, size: int) -> float:
    return (sample.cut + 1) / 2 * size


def test_nothing_is_seen_below_the_photo_edge(make):
    generator = make(UPPER[:2])  # all round, jittered
    size = generator.synth.resolution
    for sample in _samples(generator, 16):
        a, cut = sample.arrays, _cut_px(sample, size)
        assert sample.cut is not None and size / 2 < cut <= size
        below = a["keypoints"][:, 1] >= cut
        assert below.any() and not a["visibility"][below].any()
        rows = np.arange(size) + 0.5 >= cut  # pixel rows whose centre lies past the edge
        assert not a["person_mask"][rows].any() and not a["garment_mask"][rows].any()
        assert np.flatnonzero(a["person_mask"].any(axis=1)).max() == np.flatnonzero(~rows).max()  # the body reaches the edge
        assert (a["garment_uv"][a["garment_visible"], 1] < sample.cut).all()
        assert a["garment_visible"].any() and a["visibility"].sum() >= 3


def test_the_front_end_rule_reframes_a_sample_onto_its_own_crop(make):
    """Framing is a fixed point: the front end's crop (``square_around`` the box of the seen
    keypoints and the person mask, ``PosePass.extent``) of a sample's own input is that crop, and
    below the cut it holds only the padding."""
    generator = make(UPPER)
    size, padding = generator.synth.resolution, 1.15
    assert load_config(UPPER).detect.crop_padding == padding
    for sample in _samples(generator, 16):
        a = sample.arrays
        ys, xs = np.nonzero(a["person_mask"])
        seen = a["keypoints"][a["visibility"] > 0]
        points = np.concatenate([seen, [[xs.min(), ys.min()], [xs.max() + 1, ys.max() + 1]]])
        crop = square_around((*points.min(axis=0), *points.max(axis=0)), padding, size)
        assert abs(crop.side - size) <= 2 and abs(crop.x0) <= 1.5 and abs(crop.y0) <= 1.5
        box_height, box_width = ys.max() + 1 - ys.min(), xs.max() + 1 - xs.min()
        margin = size - (ys.max() + 1)  # empty crop below the photo's edge
        assert abs(margin - (size - box_height) / 2) <= 1.5  # centred: the same padding above and below
        assert abs(max(box_height, box_width) * padding - size) <= 2.5


def test_chest_up_frontal_views_show_head_and_shoulders_not_hips(make):
    generator = make(CHEST_UP)
    samples = _samples(generator, 16)
    vis = np.stack([s.arrays["visibility"] for s in samples])
    assert not vis[:, [KP["left_hip"], KP["right_hip"], KP["left_knee"], KP["right_knee"], KP["left_ankle"], KP["right_ankle"]]].any()
    assert vis[:, [KP["left_shoulder"], KP["right_shoulder"]]].mean() >= 0.9
    head = [KP[n] for n in ("nose", "left_eye", "right_eye", "left_ear", "right_ear")]
    assert vis[:, KP["nose"]].mean() >= 0.9 and vis[:, head].any(axis=1).all()  # eyes and ears hide as the head turns
    size = generator.synth.resolution
    for s in samples:  # the cut lies 40-60 % of the way from the shoulders to the hips
        shoulder, hip = (s.arrays["keypoints"][[KP[f"left_{j}"], KP[f"right_{j}"]], 1].mean() for j in ("shoulder", "hip"))
        assert 0.39 < (_cut_px(s, size) - shoulder) / (hip - shoulder) < 0.61


def test_share_zero_keeps_the_full_body_samples(make):
    none, half = _samples(make([f"garment={GARMENT}", "synth.camera.upper_body_share=0"]), 12, shard=1), \
        _samples(make([f"garment={GARMENT}", "synth.camera.upper_body_share=0.5"]), 12, shard=1)
    assert all(s.cut is None for s in none)
    full = [(a, b) for a, b in zip(none, half) if b.cut is None]
    assert 2 <= len(full) <= 10  # both framings occur
    for a, b in full:  # the framing choice is drawn last: full-body samples are the same with any share
        assert a.arrays.keys() == b.arrays.keys()
        assert all(np.array_equal(a.arrays[k], b.arrays[k]) for k in a.arrays)


#: Front end vs synthetic framing on cut photos (``scripts/measure_upper_body.py`` measures more).
SIDE_TOLERANCE = 0.10  # crop side, front end / synthetic (measured 0.93-1.00 on 40 photos)
HEIGHT_TOLERANCE = 0.15  # person-mask box height in the 256 crop, front end / synthetic
CENTRE_PX = 8.0  # crop centres, 256 px
KEYPOINT_MEDIAN_PX, KEYPOINT_P90_PX = 6.0, 14.0  # keypoints seen by both, 256 px (frontal views, no flips)
_SWAP = [KP[n.replace("left_", "@").replace("right_", "left_").replace("@", "right_")] for n in KEYPOINT_NAMES]


@pytest.mark.slow
def test_the_front_end_frames_a_cut_photo_like_the_synthetic_sample(make):
    """The seam: a synthetic upper-body sample rendered as a photo with its own camera (the photo is
    its crop at 512 px) and cut at its cut row, as a real waist-up photo ends; the real front end's
    network crop of it must match the sample's framing."""
    generator, photo_size, net = make(FRONTAL), 512, 256
    frontend = build_frontend(load_config(FRONTAL))
    errors = []
    for i in range(6):
        photo = render_photo(generator, np.random.default_rng([31, i]), size=photo_size, zoom=(1.0, 1.0), shift=0.0)
        sample, cut_row = photo.sample, len(photo.image)  # the photo ends at the sample's cut
        assert cut_row == int(round(_cut_px(sample, photo_size)))
        result = frontend.run(photo.image, generator.bundle.spec.segmentation_classes)
        crop, a = result.crop, sample.arrays
        to_net = net / a["person_mask"].shape[0]
        assert abs(crop.side / photo_size - 1) < SIDE_TOLERANCE
        centre = (np.array([crop.x0, crop.y0]) + crop.side / 2 - photo_size / 2) * net / photo_size
        assert np.linalg.norm(centre) < CENTRE_PX
        assert crop.y0 + crop.side > cut_row  # the crop reaches past the photo's edge (padding)
        fe_rows, syn_rows = np.flatnonzero(result.body2d.person_mask.any(axis=1)), np.flatnonzero(a["person_mask"].any(axis=1))
        ratio = (fe_rows.max() + 1 - fe_rows.min()) / ((syn_rows.max() + 1 - syn_rows.min()) * to_net)
        assert abs(ratio - 1) < HEIGHT_TOLERANCE
        # (MediaPipe may call a hip just below the edge seen, placing it inside the photo: not checked here)
        truth, both = a["keypoints"] * to_net, (result.body2d.visibility >= SEEN) & (a["visibility"] > 0)
        error = np.linalg.norm(result.body2d.keypoints - truth, axis=1)[both]
        if np.linalg.norm(result.body2d.keypoints[_SWAP] - truth, axis=1)[both].mean() < 0.5 * error.mean():
            continue  # a left/right flip of the detector, not a framing error
        errors.append(error)
    errors = np.concatenate(errors)
    assert len(errors) >= 20
    assert np.median(errors) < KEYPOINT_MEDIAN_PX and np.percentile(errors, 90) < KEYPOINT_P90_PX


def test_the_photo_edge_is_neither_silhouette_nor_outside_the_person(make):
    """Refinement and the body fit on a waist-up photo: below its bottom edge nothing was seen, so
    the containment distance is zero there and no L_d / person contour point lies on the edge
    (they would pull the garment's hem up to the photo's edge)."""
    from garmentkit.photo import EDGE_MARGIN_PX, in_photo, outside_distance, photo_arrays

    generator = make(CHEST_UP)
    photo = render_photo(generator, np.random.default_rng([31, 2]), size=512, zoom=(1.0, 1.0), shift=0.0)
    result = build_frontend(load_config(CHEST_UP)).run(photo.image, generator.bundle.spec.segmentation_classes)
    size = result.body2d.size
    seen = in_photo(result, size)
    assert seen.any(axis=1).sum() < size  # the crop reaches past the photo's bottom edge
    assert (outside_distance(result)[~seen] == 0).all()
    arrays = photo_arrays(result, 64)
    valid = arrays["boundary"][arrays["boundary_valid"]]
    rows = (valid[:, 1] + 1.0) * size / 2.0
    last_row = np.flatnonzero(seen.any(axis=1)).max() + 1
    assert len(valid) > 50 and (rows < last_row - EDGE_MARGIN_PX + 0.5).all()
