"""The clothing mask on real photos, against people's annotations (``../shared/realdata-masks``):
the knits the skin-colour model took for skin (brown, beige, gold: IoU 0.00-0.13 before GrabCut)
are found, so are sleeves as grey as the wall beside them, a tunic over trousers down to its hem,
collars above the shoulder line, and a dress below the waist."""

import json
from pathlib import Path

import cv2
import numpy as np
import pytest

from garmentkit.api import detect
from garmentkit.benchmark.annotated import mask_agreement
from garmentkit.frontend.clothing import NECK_LINE, _axis_position, _pixel_centres
from garmentkit.frontend.grabcut import grabcut

REALDATA = Path(__file__).resolve().parents[2] / "shared" / "realdata-masks"
TRAIN_PHOTOS = REALDATA.parent / "realdata-train" / "images"
#: Photo -> the clothing-mask IoU it must reach: knits (0.000, 0.004, 0.004, 0.125 with the skin model
#: alone), then long sleeves GrabCut gave to the street beside them (0.64, 0.39, 0.68 when the cut saw
#: the street), a man whose shoes joined his jumper once it no longer did (0.82), and tops over a
#: skirt of another colour that GrabCut took back from the waist's colour split (0.66, 0.62), and a
#: blue shirt worn as a tunic over black trousers whose thighs are the shirt's colour (0.63 when the
#: bottom's colour was read on the thighs alone), a black vest over leopard trousers and a light coat
#: over patterned ones (0.73, 0.80 before the colour mixes were compared), and a checked top over a
#: checked skirt below a yellow belt (0.48 before the belt ended it).
HARD_GARMENTS = {"ccp_0279": 0.7, "ccp_0847": 0.6, "ccp_0986": 0.6, "ccp_0407": 0.75,
                 "ccp_0932": 0.8, "ccp_0705": 0.8, "ccp_0260": 0.85, "ccp_0810": 0.9,
                 "ccp_0680": 0.85, "ccp_0967": 0.7, "ccp_0612": 0.8, "ccp_0570": 0.9,
                 "ccp_0717": 0.9, "ccp_0441": 0.8}
#: Photos whose garment rises above the shoulder line: a turtleneck, shirt collars, a crew neck
#: (0.78, 0.73, 0.75, 0.83 of it found when the head's part was background from the shoulder line up).
COLLARS = ("ccp_0389", "ccp_0217", "ccp_0651", "ccp_0815")


@pytest.mark.slow
@pytest.mark.skipif(not REALDATA.is_dir(), reason="needs /work/shared/realdata-masks")
@pytest.mark.parametrize("photo", sorted(HARD_GARMENTS))
def test_hard_garments_are_found_on_real_photos(photo):
    garment = json.loads((REALDATA / "labels.json").read_text())[photo]["garment"]
    detection = detect(REALDATA / f"{photo}.jpg", garment)
    truth = cv2.imread(str(REALDATA / f"{photo}_garment.png"), cv2.IMREAD_GRAYSCALE) > 0
    agreement = mask_agreement(detection.clothing_mask, truth)
    assert agreement["iou"] >= HARD_GARMENTS[photo], agreement
    assert agreement["precision"] > 0.7, agreement  # found, and not by spilling over the person (0986: 0.75, a skirt of like stripes)


@pytest.mark.slow
@pytest.mark.skipif(not REALDATA.is_dir(), reason="needs /work/shared/realdata-masks")
@pytest.mark.parametrize("photo", COLLARS)
def test_a_collar_above_the_shoulder_line_is_found(photo):
    garment = json.loads((REALDATA / "labels.json").read_text())[photo]["garment"]
    detection = detect(REALDATA / f"{photo}.jpg", garment)
    truth = cv2.imread(str(REALDATA / f"{photo}_garment.png"), cv2.IMREAD_GRAYSCALE) > 0
    along = _axis_position(detection.keypoints, _pixel_centres(*truth.shape))
    collar = truth & (along < 0.0) & (along > -NECK_LINE)
    assert collar.sum() > 1000 and detection.clothing_mask[collar].mean() > 0.95
    assert detection.clothing_mask[along < -NECK_LINE].sum() < 20  # the head above the line stays out


#: Unannotated photos (``realdata-train``) where a rule made for another photo misfired: a black tank top over
#: black shorts ran down the shorts to bare shins (the tunic rule, before it asked for clothed shins), and a
#: navy dress seen from behind, a black studded one, were cut at the waist (the colour-mix rule, before it
#: asked the thighs for a colour of their own). Photo -> the bounds (lower, upper) of how far down the
#: torso axis the mask reaches (its 99th percentile).
MISFIRES = {"4dhumans_pexels-anete-lusina-4793258": (0.9, 1.3), "musepose_ubc_91BjuE6irxS_f0200_back": (1.05, 9.0),
            "ootd_dresscode_053228_0": (1.05, 9.0)}


@pytest.mark.slow
@pytest.mark.skipif(not TRAIN_PHOTOS.is_dir(), reason="needs /work/shared/realdata-train")
@pytest.mark.parametrize("photo", sorted(MISFIRES))
def test_a_top_s_mask_ends_where_the_photo_says(photo):
    detection = detect(next(TRAIN_PHOTOS.glob(f"{photo}.*")), "tshirt")
    along = _axis_position(detection.keypoints, _pixel_centres(*detection.clothing_mask.shape))[detection.clothing_mask]
    reaches, may_reach = MISFIRES[photo]
    assert np.quantile(along, 0.99) > reaches
    assert np.quantile(along, 0.99) < may_reach


def test_grabcut_follows_colour_from_its_seeds_and_keeps_to_the_person():
    """A square 'garment' of one colour on a person of another: seeded with a few garment pixels
    and a first guess that misses half of it, GrabCut finds all of it and nothing outside the person."""
    rgb = np.full((96, 96, 3), (40, 120, 40), np.uint8)  # background
    person = np.zeros((96, 96), bool)
    person[10:90, 25:70] = True
    rgb[person] = (200, 160, 140)  # skin
    garment = np.zeros_like(person)
    garment[30:60, 25:70] = True
    rgb[garment] = (90, 60, 40)  # a brown top
    guess = np.zeros_like(person)
    guess[30:45, 25:70] = True
    sure = np.zeros_like(person)
    sure[40:44, 40:50] = True
    never = np.zeros_like(person)
    never[12:18, 40:50] = True  # the face
    found = grabcut(rgb, person, guess, sure, never)
    assert mask_agreement(found, garment)["iou"] > 0.95
    assert not (found & ~person).any() and not (found & never).any()
    assert (grabcut(rgb, np.zeros_like(person), guess, sure, never) == guess).all()  # no person: the guess back


def test_grabcut_sees_the_person_alone():
    """A sleeve at the person's edge coloured like the wall beside it is kept (the street's colours
    used to pull the background model and make keeping it costly), and the cut is the same whatever
    lies outside the person mask."""
    rgb = np.full((96, 96, 3), (128, 128, 128), np.uint8)  # a grey wall
    person = np.zeros((96, 96), bool)
    person[10:90, 30:66] = True
    person[30:70, 26:30] = True  # a thin arm down the left side
    rgb[person] = (200, 160, 140)  # skin
    garment = np.zeros_like(person)
    garment[30:60, 26:66] = True
    garment[60:70, 26:30] = True
    rgb[30:60, 30:66] = (70, 70, 150)  # a blue top...
    rgb[30:70, 26:30] = (128, 128, 128)  # ...whose long sleeve, in shade, is the wall's grey
    sure = np.zeros_like(person)
    sure[38:52, 40:56] = True
    never = np.zeros_like(person)
    never[12:18, 42:54] = True  # the face
    found = grabcut(rgb, person, garment, sure, never)  # the skin model's first guess had the sleeve
    assert mask_agreement(found, garment)["iou"] > 0.95
    street = np.random.default_rng(0).integers(0, 256, rgb.shape, np.uint8)
    assert (grabcut(np.where(person[..., None], rgb, street), person, garment, sure, never) == found).all()
