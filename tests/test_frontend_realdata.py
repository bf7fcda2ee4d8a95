"""The image front end on real photos (../shared/realdata; skipped when absent)."""

from pathlib import Path

import cv2
import numpy as np
import pytest

from garmentkit.components import build_frontend
from garmentkit.body2d import KP
from garmentkit.config import load_config
from garmentkit.frontend.image_io import load_image

REALDATA = Path(__file__).resolve().parents[2] / "shared" / "realdata"
PHOTOS = sorted(p.name for p in REALDATA.glob("*") if p.suffix.lower() in (".jpg", ".png")) if REALDATA.is_dir() else []
A_POSE = ["female-1-casual_0.jpg", "female-4-sport_0.jpg", "male-1-sport_0.jpg", "male-5-outdoor_0.jpg"] + [
    p for p in PHOTOS if p.startswith("1256")]
SHORT_SLEEVES = ["female-4-sport_0.jpg", "male-1-sport_0.jpg", "125611494541823_m.png", "125611499386915_m.png"]
LONG_SLEEVES = ["male-5-outdoor_0.jpg", "125611512232214_m.png"]
#: Garment classes to look for: the group photo shows women in dresses, the others tops.
CLASSES = {"COCO_val2014_000000000536.jpg": ["upper_clothes", "dress"]}
#: The largest woman in the group photo hides her torso behind her arm and a bag: check the next one.
PERSON = {"COCO_val2014_000000000536.jpg": 1}

pytestmark = [pytest.mark.slow, pytest.mark.skipif(not PHOTOS, reason=f"no real photos in {REALDATA}")]


@pytest.fixture(scope="module")
def results():
    frontend = build_frontend(load_config([]))
    cache = {}

    def get(name: str):
        if name not in cache:
            rgb = load_image(REALDATA / name)
            cache[name] = (rgb, frontend.run(rgb, CLASSES.get(name, ["upper_clothes"]), person=PERSON.get(name)))
        return cache[name]

    return get


def _point(result, name):
    return result.keypoints[KP[name]]


def _disc_share(mask, centre, radius):
    disc = np.zeros(mask.shape, np.uint8)
    cv2.circle(disc, tuple(int(round(v)) for v in centre), max(1, int(round(radius))), 1, -1)
    return float(mask[disc > 0].mean())


@pytest.mark.parametrize("name", PHOTOS)
def test_person_torso_and_clothing(results, name):
    _, result = results(name)
    ls, rs, lh, rh = (_point(result, n) for n in ("left_shoulder", "right_shoulder", "left_hip", "right_hip"))
    assert max(ls[1], rs[1]) < min(lh[1], rh[1])  # shoulders above hips
    cloth, person = result.clothing_mask, result.person_mask
    assert cloth.sum() > 0.05 * person.sum()
    assert (cloth & person).sum() >= 0.95 * cloth.sum()
    top, bottom = ls + 0.35 * (lh - ls), rs + 0.35 * (rh - rs)  # belly: below a neckline, above the hips
    belly = np.array([top, bottom, rs + 0.95 * (rh - rs), ls + 0.95 * (lh - ls)])
    core = (belly - belly.mean(axis=0)) * np.array([0.6, 1.0]) + belly.mean(axis=0)
    inside = np.zeros(cloth.shape, np.uint8)
    cv2.fillPoly(inside, [np.round(core).astype(np.int32)], 1)
    assert cloth[inside > 0].mean() > 0.6, "the torso is not covered by the clothing mask"
    eyes = np.linalg.norm(_point(result, "left_eye") - _point(result, "right_eye"))
    assert _disc_share(cloth, _point(result, "nose"), max(eyes, 3.0)) < 0.05, "the face is in the clothing mask"


@pytest.mark.parametrize("name", A_POSE)
def test_a_pose_arms_and_sleeves(results, name):
    _, result = results(name)
    assert _point(result, "left_shoulder")[0] > _point(result, "right_shoulder")[0]  # facing the camera
    for side in ("left", "right"):
        shoulder, elbow, wrist = (_point(result, f"{side}_{j}") for j in ("shoulder", "elbow", "wrist"))
        assert shoulder[1] < elbow[1] and shoulder[1] < wrist[1]  # arms down (one hand waves in 125611512232214)
        assert result.visibility[[KP[f"{side}_elbow"], KP[f"{side}_wrist"]]].min() > 0.5
        arm = np.linalg.norm(elbow - shoulder)
        assert _disc_share(result.person_mask, (shoulder + elbow) / 2, 0.1 * arm) > 0.8
        assert _disc_share(result.clothing_mask, shoulder + 0.25 * (elbow - shoulder), 0.1 * arm) > 0.5, "no sleeve"
        forearm = _disc_share(result.clothing_mask, elbow + 0.6 * (wrist - elbow), 0.08 * arm)
        if name in SHORT_SLEEVES:
            assert forearm < 0.3, "bare forearm taken for clothing"
        if name in LONG_SLEEVES:
            assert forearm > 0.5, "long sleeve missed"


@pytest.mark.skipif("COCO_val2014_000000000536.jpg" not in PHOTOS, reason="group photo absent")
def test_group_photo_counts_three_people_and_each_is_found(results):
    rgb, result = results("COCO_val2014_000000000536.jpg")
    assert len(result.people) == 3
    frontend = build_frontend(load_config([]))
    noses = [frontend.run(rgb, ["upper_clothes"], person=i).keypoints[KP["nose"]] for i in range(3)]
    xs = sorted(float(n[0]) for n in noses)
    assert min(np.diff(xs)) > 50, f"two person indices gave the same person: {xs}"
