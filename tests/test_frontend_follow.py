"""``Frontend.follow``: a video frame detected from the previous frame's person in one pass, and
the fall-back to a full ``run`` when that pass finds nobody or somebody else."""

from pathlib import Path

import cv2
import numpy as np
import pytest

from garmentkit.components import build_frontend
from garmentkit.config import load_config
from garmentkit.errors import InputError
from garmentkit.frontend.detect import nearest_person

DANCE = Path(__file__).resolve().parents[2] / "shared" / "realdata-train" / "video" / "musepose_dance.mp4"
CLASSES = ["upper_clothes"]

pytestmark = pytest.mark.skipif(not DANCE.is_file(), reason=f"{DANCE} is not beside the checkout")


@pytest.fixture(scope="module")
def frames() -> list[np.ndarray]:
    """The dance clip's frames 0 and 2 at half size (540 x 960), RGB."""
    capture = cv2.VideoCapture(str(DANCE))
    frames = [cv2.cvtColor(cv2.resize(capture.read()[1], (540, 960), interpolation=cv2.INTER_AREA), cv2.COLOR_BGR2RGB)
              for _ in range(3)]
    capture.release()
    return [frames[0], frames[2]]


@pytest.fixture(scope="module")
def frontend():
    return build_frontend(load_config([]))


def test_the_next_frame_is_followed_in_one_pass_and_agrees_with_a_full_run(frontend, frames):
    first = frontend.run(frames[0], CLASSES)
    followed = frontend.follow(frames[1], CLASSES, first)
    full = frontend.run(frames[1], CLASSES)
    assert followed.detection_pass == "followed" and set(followed.timings_ms) == {"followed_pass", "clothing", "total"}
    seen = (followed.visibility >= 0.5) & (full.visibility >= 0.5)
    x0, y0, x1, y1 = full.person_box
    shift = np.linalg.norm(followed.keypoints[seen] - full.keypoints[seen], axis=1)
    assert seen.sum() >= 10 and np.median(shift) < 0.02 * max(x1 - x0, y1 - y0)
    union = (followed.clothing_mask | full.clothing_mask).sum()
    assert (followed.clothing_mask & full.clothing_mask).sum() / union > 0.8


def test_a_person_who_moved_away_is_found_again_by_a_full_run(frontend, frames):
    height, width = frames[0].shape[:2]
    left = np.full((height, 2 * width, 3), 128, np.uint8)
    right = left.copy()
    left[:, :width], right[:, width:] = frames[0], frames[1]
    first = frontend.run(left, CLASSES)
    again = frontend.follow(right, CLASSES, first)
    assert again.detection_pass != "followed" and again.person_box[0] > width * 0.8


def test_a_frame_without_anybody_raises_the_front_ends_error(frontend, frames):
    first = frontend.run(frames[0], CLASSES)
    with pytest.raises(InputError, match="no person found"):
        frontend.follow(np.full_like(frames[1], 200), CLASSES, first)


def test_in_a_crowd_the_followed_person_is_kept_when_a_larger_one_walks_in(frontend, frames):
    """The tracked person steps aside as a larger passer-by walks in beside them: the one-pass follow
    stays on the tracked person (a fresh detection would take the largest)."""
    height, width = frames[0].shape[:2]
    small = cv2.resize(frames[0], (int(width * 0.75), int(height * 0.75)), interpolation=cv2.INTER_AREA)

    def canvas(x_small: int, big: bool) -> np.ndarray:
        image = np.full((height, 3 * width, 3), 128, np.uint8)
        if big:
            image[:, :width] = frames[1]
        image[height - small.shape[0]:, x_small:x_small + small.shape[1]] = small
        return image

    first = frontend.run(canvas(2 * width - 250, big=False), CLASSES)
    assert first.person_box[0] > width
    again = frontend.follow(canvas(2 * width - 200, big=True), CLASSES, first)
    assert again.detection_pass == "followed" and again.person_box[0] > 1.5 * width
    assert frontend.run(canvas(2 * width - 200, big=True), CLASSES).person_box[0] < width  # a fresh look takes the larger one


def test_a_fresh_look_after_a_lost_follow_takes_the_person_nearest_the_last_box():
    class Seen:
        def __init__(self, box):
            self.box = box

    people = [Seen((0, 0, 500, 900)), Seen((1200, 300, 1500, 900))]  # largest first
    assert nearest_person(people, (1150, 280, 1450, 890)) == 1
    assert nearest_person(people, (10, 0, 480, 880)) == 0
