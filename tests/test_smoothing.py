"""The temporal filters of clips (``retargeting.smoothing``) and the rotation average of the tracker."""

import numpy as np
import pytest

from garmentkit.retargeting.smoothing import OneEuroFilter, WindowSmoother, gaussian_weights
from garmentkit.rotations import nearest_rotation


def _smoother(sigma: float) -> WindowSmoother:
    return WindowSmoother(sigma, lambda item: None if item[1] is None else {"x": np.asarray(item[1], float)},
                          lambda item, values: (item[0], values["x"]))


def _run(smoother: WindowSmoother, items: list) -> list:
    out = []
    for item in items:
        out += smoother.push(item)
    return out + smoother.finish()


def test_one_euro_keeps_a_still_signal_and_follows_a_fast_one_closer_than_a_slow_one():
    still = OneEuroFilter(rate=25, min_cutoff=1.0, beta=1.0)
    assert all(np.allclose(still(np.array([3.0, -1.0])), [3.0, -1.0]) for _ in range(10))

    def lag(beta: float) -> float:
        f = OneEuroFilter(rate=25, min_cutoff=1.0, beta=beta)
        values = [f(np.array([0.1 * t])) for t in range(50)]  # a ramp: 2.5 units/s
        return float(0.1 * 49 - values[-1][0])

    assert 0 < lag(10.0) < lag(0.0)  # the faster the signal, the higher the cutoff: less lag
    f = OneEuroFilter(rate=25, min_cutoff=1.0, beta=0.0)
    f(np.zeros(2))
    f.reset()
    assert np.allclose(f(np.ones(2)), 1.0)  # after a reset the first value passes unchanged


def test_the_window_keeps_straight_motion_order_and_count_and_delays_by_k():
    sigma = 1.5
    k = len(gaussian_weights(sigma)) // 2
    smoother = _smoother(sigma)
    line = [(t, [2.0 * t, 1.0]) for t in range(12)]
    early = [out for item in line[: k + 1] for out in smoother.push(item)]
    assert [t for t, _ in early] == [0]  # frame 0 leaves once frame k is in
    out = early + [o for item in line[k + 1:] for o in smoother.push(item)] + smoother.finish()
    assert [t for t, _ in out] == list(range(12))
    for t, x in out[k:-k]:  # interior: a symmetric window leaves a straight line where it is
        assert x == pytest.approx([2.0 * t, 1.0])


def test_the_window_smooths_jitter_and_stops_at_a_frame_without_a_result():
    rng = np.random.default_rng(0)
    noisy = [(t, [rng.normal()]) for t in range(30)]
    out = _run(_smoother(1.5), noisy)
    assert np.std([x[0] for _, x in out]) < 0.6 * np.std([x[0] for _, x in noisy])
    gap = [(0, [0.0]), (1, [0.0]), (2, None), (3, [10.0]), (4, [10.0])]
    out = _run(_smoother(2.0), gap)
    assert [t for t, _ in out] == [0, 1, 2, 3, 4] and out[2][1] is None
    assert [x[0] for t, x in out if x is not None] == [0.0, 0.0, 10.0, 10.0]  # nothing leaks across the gap


def test_sigma_zero_passes_every_item_at_once():
    smoother = _smoother(0.0)
    assert smoother.push((0, [1.0]))[0][1] == pytest.approx([1.0])


def test_the_mean_of_rotations_is_a_rotation_and_a_rotation_stays_itself():
    angle = 0.3
    rotation = np.array([[np.cos(angle), -np.sin(angle), 0], [np.sin(angle), np.cos(angle), 0], [0, 0, 1]])
    assert np.allclose(nearest_rotation(rotation), rotation)
    other = np.array([[1, 0, 0], [0, np.cos(angle), -np.sin(angle)], [0, np.sin(angle), np.cos(angle)]])
    mean = nearest_rotation((rotation + other) / 2)
    assert np.allclose(mean @ mean.T, np.eye(3)) and np.linalg.det(mean) == pytest.approx(1.0)
