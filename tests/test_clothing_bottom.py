"""Where a top's clothing mask must stop above a bottom of another colour (``clothing._bottom_start``):
at the slice of the torso axis where the bottom's colour takes over, not at pixels of that colour in
a striped or printed top (a rendered T-shirt with black stripes over navy shorts lost its stripes when
the cut went pixel by pixel); and where a tunic reaching past the hips in its own colour ends
(``clothing._top_end``: long shirts over dark trousers were cut at the hips); and where a bottom of the
top's main colour in another mix of colours begins, or a coat over one ends (``clothing._pattern_bounds``:
a leopard print under a black vest was taken for the vest down to the hips, a coat over patterned
trousers was cut at them); and where a belt ends a top over a bottom of its own palette
(``clothing._belt_start``: a checked top over a checked skirt ran down to the hips)."""

import numpy as np
import pytest

from garmentkit.frontend import colour
from garmentkit.frontend import skin
from garmentkit.frontend.clothing import BOTTOM_STEP, LONG_TOP_LIMIT, UPPER_LIMIT, _belt_start, _bottom_start, _pattern_bounds, _top_end

SIZE = 200
TOP, BOTTOM = (200, 150, 110), (60, 135, 110)  # Lab: a light top, a dark bottom of another colour


def _scene(bottom_from: float, stripes: bool, lowest: float = 1.2) -> tuple[np.ndarray, np.ndarray, colour.Gaussian, colour.Gaussian]:
    """A body whose torso axis runs down the rows (0.5 at the top row, ``lowest`` at the bottom): the
    top's colour down to ``bottom_from``, the bottom's below; ``stripes``: every other column of the top
    is the bottom's colour. Returns the Lab image, the axis position, the top and bottom colour models."""
    along = np.repeat(np.linspace(0.5, lowest, SIZE, dtype=np.float32)[:, None], SIZE, axis=1)
    lab = np.empty((SIZE, SIZE, 3), np.uint8)
    lab[:] = TOP
    if stripes:
        lab[:, ::2] = BOTTOM
    lab[along > bottom_from] = BOTTOM
    noise = np.random.default_rng(0).normal(0, 3, lab.shape)
    lab = np.clip(lab + noise, 0, 255).astype(np.uint8)
    top = colour.fit(lab[:, 1::2][along[:, 1::2] < 0.7])  # odd columns: the top's own colour
    bottom = colour.fit(lab[along > lowest - 0.05])
    return lab, along, top, bottom


@pytest.mark.parametrize("stripes", [False, True])
def test_the_cut_starts_where_the_bottom_s_colour_takes_over(stripes):
    lab, along, top, bottom = _scene(0.9, stripes)
    start = _bottom_start(lab, along, np.ones((SIZE, SIZE), bool), top, bottom)
    assert start == pytest.approx(0.9, abs=BOTTOM_STEP + 0.01)


def test_a_top_reaching_past_the_limit_is_not_cut():
    lab, along, top, bottom = _scene(UPPER_LIMIT + 0.05, stripes=True)
    assert _bottom_start(lab, along, np.ones((SIZE, SIZE), bool), top, bottom) is None


@pytest.mark.parametrize("bottom_from", [1.35, 1.5])
def test_a_tunic_ends_where_the_bottom_s_colour_takes_over(bottom_from):
    lab, along, top, bottom = _scene(bottom_from, stripes=False, lowest=1.8)
    assert _bottom_start(lab, along, np.ones((SIZE, SIZE), bool), top, bottom) is None
    assert _top_end(lab, along, np.ones((SIZE, SIZE), bool), top, bottom) == pytest.approx(bottom_from, abs=BOTTOM_STEP + 0.01)


def test_a_top_ending_at_the_limit_goes_no_further_and_none_past_the_longest():
    lab, along, top, bottom = _scene(UPPER_LIMIT, stripes=False, lowest=1.8)
    assert _top_end(lab, along, np.ones((SIZE, SIZE), bool), top, bottom) == pytest.approx(UPPER_LIMIT)
    lab, along, top, bottom = _scene(1.78, stripes=False, lowest=1.8)
    assert _top_end(lab, along, np.ones((SIZE, SIZE), bool), top, bottom) <= LONG_TOP_LIMIT + 1e-6


def _leopard(bottom_from: float, bottom_mix: bool) -> tuple[np.ndarray, np.ndarray, list[np.ndarray], list[colour.Gaussian], int]:
    """A black top (0.5 to ``bottom_from`` on the torso axis) over a bottom whose pixels are half black,
    a quarter grey and a quarter white at random (``bottom_mix``) or all black. Returns the Lab image,
    the axis position, the torso's and thighs' sample pixels, the colour clusters of both and how many
    are the torso's."""
    along = np.repeat(np.linspace(0.5, 1.6, SIZE, dtype=np.float32)[:, None], SIZE, axis=1)
    lab = np.full((SIZE, SIZE, 3), (40, 128, 128), np.uint8)
    rng = np.random.default_rng(1)
    if bottom_mix:
        spot = rng.integers(0, 4, (SIZE, SIZE))
        lab[(along > bottom_from) & (spot == 0)] = (190, 128, 125)
        lab[(along > bottom_from) & (spot == 1)] = (120, 129, 123)
    lab = np.clip(lab + rng.normal(0, 3, lab.shape), 0, 255).astype(np.uint8)
    samples = [lab[along < 0.8], lab[along > max(1.3, bottom_from)]]
    torso = colour.clusters(samples[0], 3)
    return lab, along, samples, torso + colour.clusters(samples[1], 3), len(torso)


@pytest.mark.parametrize("bottom_from", [0.9, 1.4])
def test_a_bottom_in_another_mix_of_the_top_s_colour_is_found(bottom_from):
    lab, along, samples, models, torso_count = _leopard(bottom_from, bottom_mix=True)
    start, end = _pattern_bounds(lab, along, np.ones((SIZE, SIZE), bool), samples, models, torso_count)
    if bottom_from < UPPER_LIMIT:  # the bottom begins above the hip limit: the top stops there
        assert start == pytest.approx(bottom_from, abs=BOTTOM_STEP + 0.01) and end == UPPER_LIMIT
    else:  # a coat reaching past it goes on to where the print begins
        assert start is None and end == pytest.approx(bottom_from, abs=BOTTOM_STEP + 0.01)


def test_one_colour_top_to_toe_has_no_pattern_bounds():
    lab, along, samples, models, torso_count = _leopard(0.9, bottom_mix=False)
    assert _pattern_bounds(lab, along, np.ones((SIZE, SIZE), bool), samples, models, torso_count) == (None, UPPER_LIMIT)


def test_hair_on_a_one_colour_dress_is_no_pattern():
    """A navy dress seen from behind, brown hair over its upper back: the torso's mix (navy and brown)
    differs from the thighs' (navy alone), but the thighs bring no colour of their own, so the dress is
    not cut where the hair ends (it was, at the waist, on a photo of ``realdata-train``)."""
    along = np.repeat(np.linspace(0.5, 1.6, SIZE, dtype=np.float32)[:, None], SIZE, axis=1)
    lab = np.full((SIZE, SIZE, 3), (45, 132, 118), np.uint8)
    lab[(along < 0.8) & (np.arange(SIZE)[None] < SIZE // 2)] = (90, 140, 150)  # hair over half the upper back
    lab = np.clip(lab + np.random.default_rng(3).normal(0, 3, lab.shape), 0, 255).astype(np.uint8)
    samples = [lab[along < 0.8], lab[along > 1.3]]
    torso = colour.clusters(samples[0], 3)
    models = torso + colour.clusters(samples[1], 3)
    assert _pattern_bounds(lab, along, np.ones((SIZE, SIZE), bool), samples, models, len(torso)) == (None, UPPER_LIMIT)


@pytest.mark.parametrize("band, found", [((200, 135, 185), True), (tuple(skin.PRIOR.mean.astype(int)), False), (None, False)])
def test_a_belt_ends_a_top_over_a_bottom_of_its_own_palette(band, found):
    """A black-and-white check top to toe with a band at 0.55-0.6 of the torso axis: a yellow belt is
    found at its top; a band of skin (a forearm across the waist) and no band are not belts."""
    along = np.repeat(np.linspace(0.3, 1.3, SIZE, dtype=np.float32)[:, None], SIZE, axis=1)
    check = (np.arange(SIZE)[:, None] // 6 + np.arange(SIZE)[None] // 6) % 2 == 0
    lab = np.where(check[..., None], np.uint8(230), np.uint8(25)).repeat(3, axis=2)
    lab[..., 1:] = 128
    if band is not None:
        lab[(along > 0.55) & (along <= 0.6)] = band
    lab = np.clip(lab + np.random.default_rng(2).normal(0, 3, lab.shape), 0, 255).astype(np.uint8)
    models = colour.clusters(lab[along < 0.5], 3) + colour.clusters(lab[along > 0.7], 3)
    start = _belt_start(lab, along, np.ones((SIZE, SIZE), bool), models, skin.PRIOR)
    if found:
        assert start == pytest.approx(0.55, abs=BOTTOM_STEP + 0.01)
    else:
        assert start is None
