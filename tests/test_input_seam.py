"""The seam between synthetic and real 2D input: a synthetic sample rendered as a photo and run
through the real front end gives an encoded ``s`` close to the sample's own ``s`` (one visibility
rule on both sides, ``body2d.seen``). Measured on 30 photos (``scripts/measure_input_seam.py``):
limb channels drawn in both or neither 0.93, soft IoU of limbs drawn in both median 0.71, person-mask
IoU median 0.96; the bounds below leave room for the detector's noise on 8 photos."""

import numpy as np
import pytest

from garmentkit import body2d
from garmentkit.components import build_frontend, sample_generator
from garmentkit.config import load_config
from garmentkit.seam.inputs import compare_inputs, measure_seam

pytestmark = pytest.mark.slow


def test_a_rendered_sample_encodes_like_its_own_input():
    cfg = load_config(["garment=tshirt"])
    found = measure_seam(sample_generator(cfg), build_frontend(cfg), count=8, seed=5)
    assert len(found) >= 7
    agrees = np.mean([f.limb_agrees.mean() for f in found])
    overlap = np.concatenate([f.limb_overlap[~np.isnan(f.limb_overlap)] for f in found])
    assert agrees > 0.85  # per limb channel: drawn in both or in neither
    assert np.median(overlap) > 0.5  # soft IoU of the limbs drawn in both
    assert np.median([f.mask_iou for f in found]) > 0.9  # the person-mask channel


def test_compare_inputs_measures_per_channel():
    keypoints = np.tile([[40.0, 40.0]], (len(body2d.KEYPOINT_NAMES), 1))
    keypoints[:, 1] += np.arange(len(keypoints)) * 2
    mask = np.zeros((128, 128), bool)
    mask[30:90, 30:60] = True
    seen = np.ones(len(keypoints), np.float32)
    a = body2d.encode(body2d.Body2D(keypoints, seen, 128, mask), 128)
    same = compare_inputs(a, a)
    assert same.limb_agrees.all() and np.nanmin(same.limb_overlap) == pytest.approx(1.0) and same.mask_iou == 1.0
    hidden = seen.copy()
    hidden[body2d.KP["left_wrist"]] = 0.3  # below the threshold: that limb is not drawn
    b = body2d.encode(body2d.Body2D(keypoints, hidden, 128, mask), 128)
    other = compare_inputs(a, b)
    assert (~other.limb_agrees).sum() == 1 and not other.limb_agrees[body2d.LIMBS.index(("left_elbow", "left_wrist"))]


def test_a_seen_limb_is_drawn_at_full_strength_whatever_its_score():
    keypoints = np.tile([[64.0, 64.0]], (len(body2d.KEYPOINT_NAMES), 1))
    keypoints[body2d.KP["left_elbow"]] = [90.0, 100.0]
    low = np.full(len(keypoints), body2d.VISIBILITY_THRESHOLD, np.float32)
    high = np.ones(len(keypoints), np.float32)
    limb = body2d.LIMBS.index(("left_shoulder", "left_elbow"))
    dim, bright = (body2d.encode(body2d.Body2D(keypoints, v, 128), 128)[limb] for v in (low, high))
    assert np.array_equal(dim, bright) and bright.max() == pytest.approx(1.0)
    outside = keypoints.copy()
    outside[body2d.KP["left_elbow"]] = [140.0, 100.0]  # out of the crop: not seen
    assert body2d.encode(body2d.Body2D(outside, high, 128), 128)[limb].max() == 0.0
