"""A garment's ``torso_reach`` (how far down the torso it goes, from its template) reaches the clothing
segmenter: a short top's mask keeps off the trunk and legs well below its hem, a T-shirt's is as
before; the built-in bundles' reach is the one their templates give."""

from pathlib import Path

import numpy as np
import pytest

from garmentkit.api import detect
from garmentkit.components import load_body_model, load_garment
from garmentkit.frontend import clothing
from garmentkit.frontend.clothing import REACH_LIMIT_MARGIN, SkinClothingSegmenter, _axis_position, _groups, _pixel_centres
from garmentkit.frontend.parts import part_map
from garmentkit.garment.derive import torso_reach

ASTRONAUT = Path(__file__).resolve().parents[1] / "garmentkit" / "assets" / "astronaut.jpg"


@pytest.fixture(scope="module")
def inputs():
    """The segmenter's inputs for the astronaut (a white suit down to the legs), as the front end makes them."""
    seen = {}
    original = SkinClothingSegmenter.segment

    def spy(self, rgb, keypoints, visibility, person, classes, reach=None):
        seen.update(rgb=rgb, keypoints=keypoints, visibility=visibility, person=person, classes=classes, reach=reach)
        return original(self, rgb, keypoints, visibility, person, classes, reach)

    with pytest.MonkeyPatch.context() as patch:
        patch.setattr(SkinClothingSegmenter, "segment", spy)
        detect(ASTRONAUT, "tshirt").clothing_mask
    return seen


def test_the_front_end_hands_the_garment_s_reach_to_the_segmenter(inputs):
    assert inputs["reach"] == load_garment("tshirt").spec.torso_reach == pytest.approx(1.04, abs=0.05)


def test_a_short_top_keeps_off_the_body_below_its_hem(inputs):
    args = [inputs[k] for k in ("rgb", "keypoints", "visibility", "person", "classes")]
    size = inputs["person"].shape[0]
    along = _axis_position(inputs["keypoints"], _pixel_centres(size, size))
    short, unknown = (SkinClothingSegmenter().segment(*args, reach) for reach in (0.4, None))
    _, legs, trunk = _groups(part_map(inputs["keypoints"], size))
    below = (trunk | legs) & (along > 0.4 + REACH_LIMIT_MARGIN + 0.05)  # past the limit (the sleeves may go on)
    assert unknown[below].sum() > 0.1 * unknown.sum()  # the suit goes on below: found without a reach
    assert short[below].sum() == 0 and short.sum() > 0.05 * unknown.sum()
    assert np.array_equal(SkinClothingSegmenter().segment(*args, 1.04), unknown)  # a T-shirt's reach changes nothing here


def test_the_built_in_garments_reach_is_their_templates():
    body = load_body_model()
    for name in ("tshirt", "longsleeve", "sleeveless", "dress"):
        bundle = load_garment(name)
        assert bundle.spec.torso_reach == torso_reach(bundle.vertices, bundle.binding, body), name
    assert clothing.TORSO_CORE[1] < load_garment("tshirt").spec.torso_reach
