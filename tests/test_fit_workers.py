"""A clip's frames fitted by worker processes (``video.fit_processes``) give the fits the clip's own
process gives, in order, with frames without a person in between (``retargeting.fit_workers``)."""

import cv2
import numpy as np
import pytest

from garmentkit.components import retargeter as load_retargeter
from garmentkit.config import load_config
from garmentkit.paths import ASSETS_DIR
from garmentkit.retargeting.tracking import ClipTracker

#: No time budget binds: every frame runs its iteration caps, so the two ways must agree exactly.
UNBOUNDED = ["refine.frame_time_budget_s=60", "refine.time_budget_s=60"]


def _clip(processes: int, frames: list[np.ndarray]) -> list:
    cfg = load_config(["garment=tshirt", *UNBOUNDED])
    with ClipTracker(load_retargeter(cfg), cfg.video, rate=25.0, processes=processes) as tracker:
        done = [f for t, rgb in enumerate(frames) for f in tracker.push(t, t, rgb)]
        return done + tracker.finish()


@pytest.mark.slow
def test_worker_processes_fit_the_frames_as_this_process_does():
    photo = cv2.cvtColor(cv2.imread(str(ASSETS_DIR / "astronaut.jpg")), cv2.COLOR_BGR2RGB)
    shifted = np.roll(photo, 12, axis=1)  # the person moved
    blank = np.full_like(photo, 255)  # nobody there: the frame after it is fitted as a photo again
    frames = [photo, shifted, photo, blank, shifted, photo]
    here, workers = _clip(1, frames), _clip(2, frames)
    assert [f.frame for f in workers] == list(range(len(frames)))
    assert isinstance(workers[3].result, str) and isinstance(here[3].result, str)
    for a, b in ((a, b) for a, b in zip(here, workers) if not isinstance(a.result, str)):
        assert a.result.iterations == b.result.iterations
        np.testing.assert_array_equal(a.result.vertices, b.result.vertices)
        np.testing.assert_allclose(a.result.photo_camera.rotation, b.result.photo_camera.rotation, atol=1e-12)
        assert b.result.bundle is not None and b.result.detection is not None and b.result.image is b.rgb
