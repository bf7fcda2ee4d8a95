"""Temporal filters of a clip's results: the detector's keypoints as they arrive (One-Euro), and the
fitted garment and camera over a centred window of frames (a Gaussian in time, streamed).

Per-frame fits jitter (the keypoints, each frame's own refinement), and the paper's temporal
stability (Eq. 9) counts that jitter as zig-zag. ``OneEuroFilter`` (Casiez et al., CHI 2012, as pose
trackers use it) smooths the keypoints before CRNet sees them: strongly when they barely move,
hardly when they move fast, so real motion does not lag. ``WindowSmoother`` then averages each
frame's garment (canonical vertices) and photo camera with its neighbours ``-k..k`` (Gaussian
weights of ``sigma`` frames, cut at the clip's ends and at frames without a person): zero-phase,
so it does not lag either, and it holds only ``2k + 1`` frames, whatever the clip's length.
"""

import math
from collections import deque
from collections.abc import Callable
from dataclasses import dataclass
from typing import Generic, TypeVar

import numpy as np

Item = TypeVar("Item")


class OneEuroFilter:
    """One-Euro filter of an array signal sampled at ``rate`` Hz: a low-pass whose cutoff
    ``min_cutoff + beta * |speed|`` (Hz) rises with the signal's own (filtered) speed, per element."""

    def __init__(self, rate: float, min_cutoff: float, beta: float, derivative_cutoff: float = 1.0) -> None:
        self.rate, self.min_cutoff, self.beta, self.derivative_cutoff = float(rate), float(min_cutoff), float(beta), float(derivative_cutoff)
        self.value: np.ndarray | None = None
        self.speed: np.ndarray | None = None

    def _alpha(self, cutoff: np.ndarray | float) -> np.ndarray | float:
        tau = 1.0 / (2.0 * math.pi * np.asarray(cutoff))
        return 1.0 / (1.0 + tau * self.rate)

    def reset(self) -> None:
        """Forget the past (a frame without the person: the next one starts afresh)."""
        self.value = self.speed = None

    def __call__(self, signal: np.ndarray) -> np.ndarray:
        """The filtered ``signal`` (any shape; the same shape every call until ``reset``)."""
        signal = np.asarray(signal, np.float64)
        if self.value is None or self.value.shape != signal.shape:
            self.value, self.speed = signal.copy(), np.zeros_like(signal)
            return signal.copy()
        speed = (signal - self.value) * self.rate
        self.speed = self.speed + self._alpha(self.derivative_cutoff) * (speed - self.speed)
        alpha = self._alpha(self.min_cutoff + self.beta * np.abs(self.speed))
        self.value = self.value + alpha * (signal - self.value)
        return self.value.copy()


def gaussian_weights(sigma: float) -> np.ndarray:
    """(2k + 1,) weights of offsets -k..k, k = ceil(3 sigma) (sigma 0: the single weight 1)."""
    if sigma <= 0:
        return np.ones(1)
    k = math.ceil(3.0 * sigma)
    return np.exp(-0.5 * (np.arange(-k, k + 1) / sigma) ** 2)


@dataclass
class _Slot(Generic[Item]):
    item: Item
    values: dict[str, np.ndarray] | None  # None: a frame without a result (it breaks the window)


class WindowSmoother(Generic[Item]):
    """Streams items (one per frame, in order) out again, each with its ``values(item)`` (a dict of
    arrays; None for a frame without a result, which passes unchanged and cuts the windows) replaced
    by the Gaussian-weighted mean over its window of neighbours (``gaussian_weights``), renormalised
    where the window is cut by the clip's ends or such a frame. ``combine(item, values)`` makes the
    smoothed item. An item leaves ``k`` frames after it came in (``finish`` releases the last ones)."""

    def __init__(self, sigma: float, values: Callable[[Item], dict[str, np.ndarray] | None],
                 combine: Callable[[Item, dict[str, np.ndarray]], Item]) -> None:
        self.weights = gaussian_weights(sigma)
        self.k = len(self.weights) // 2
        self.values, self.combine = values, combine
        self.window: deque[_Slot[Item]] = deque()
        self.pending = 0  # index in ``window`` of the next slot to release

    def push(self, item: Item) -> list[Item]:
        """Add the next frame's item; the items now ready, in order."""
        self.window.append(_Slot(item, self.values(item)))
        ready = []
        while self.pending < len(self.window) and len(self.window) - 1 - self.pending >= self.k:
            ready.append(self._release())
        return ready

    def finish(self) -> list[Item]:
        """The items still held (the clip ended)."""
        ready = []
        while self.pending < len(self.window):
            ready.append(self._release())
        return ready

    def _release(self) -> Item:
        centre = self.window[self.pending]
        released = centre.item if centre.values is None else self.combine(centre.item, self._mean(self.pending))
        self.pending += 1
        while self.pending > self.k:  # keep k frames before the next one to release
            self.window.popleft()
            self.pending -= 1
        return released

    def _mean(self, index: int) -> dict[str, np.ndarray]:
        """The weighted mean around ``window[index]``, over the run of frames with results that holds it."""
        low = index
        while low > 0 and index - low < self.k and self.window[low - 1].values is not None:
            low -= 1
        high = index
        while high + 1 < len(self.window) and high - index < self.k and self.window[high + 1].values is not None:
            high += 1
        weights = self.weights[self.k + low - index: self.k + high - index + 1]
        weights = weights / weights.sum()
        slots = [self.window[i].values for i in range(low, high + 1)]
        return {key: np.tensordot(weights, np.stack([s[key] for s in slots]), axes=1) for key in slots[0]}
