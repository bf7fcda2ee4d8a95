"""Synthetic-to-real bridge: the real detector on rendered photos with exact ground truth."""

import dataclasses

import numpy as np
import pytest

from garmentkit.components import build_frontend, sample_generator
from garmentkit.config import load_config
from garmentkit.seam.measure import measure
from garmentkit.seam.photos import render_photo

pytestmark = pytest.mark.slow
FRONTAL = ["garment=tshirt", "synth.camera.yaw=[-45,45]", "synth.camera.upper_body_share=0"]  # full-body photos


@pytest.fixture(scope="module")
def generator():
    return sample_generator(load_config(FRONTAL))


def test_render_ground_truth_is_consistent(generator):
    photo = render_photo(generator, np.random.default_rng(0), zoom=(0.9, 0.9), shift=0.0)
    assert photo.image.shape == (512, 512, 3)
    assert photo.garment_mask.sum() > 2000 and (photo.garment_mask <= photo.person_mask).all()
    names = list(generator.body.keypoint_names)
    xy = np.round(photo.keypoints[[names.index(n) for n in ("left_hip", "right_hip", "left_knee")]]).astype(int)
    assert photo.person_mask[xy[:, 1], xy[:, 0]].all()  # projected keypoints fall on the rendered body
    ys, xs = np.nonzero(photo.person_mask)
    assert 0.6 * 512 < max(np.ptp(ys), np.ptp(xs)) < 0.95 * 512  # zoom 0.9 of the network crop's framing


def test_detector_on_renders_within_bounds(generator):
    cfg = load_config(FRONTAL)
    two = build_frontend(cfg)
    tiny = {"zoom": (0.15, 0.25), "shift": 0.35}  # people 65-110 px tall in a 512 photo
    s = measure(two, generator, count=12, seed=7, **tiny).summary()
    assert s["found"] == 12 and s["flipped"] <= 1
    assert s["median_pct"] < 2.0 and s["p90_pct"] < 5.0  # % of the person's box height
    assert s["median_px256"] < 4.0  # pixels of the 256 network crop
    assert s["median_iou"] > 0.85
    assert s["median_pct"] < s["plain_median_pct"]  # the calibration moves keypoints towards the detector's
    one = dataclasses.replace(two, settings=dataclasses.replace(cfg.detect, second_pass=False))
    single = measure(one, generator, count=12, seed=7, **tiny).summary()
    assert s["p90_pct"] <= single["p90_pct"] + 0.3  # the second pass does not make small people worse
