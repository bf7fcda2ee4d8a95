"""The front end on hard photos: grey, RGBA, 16-bit, EXIF-rotated, very large, tiny, cut off,
several people, a user's box or mask; checked against a render's exact ground truth."""

import numpy as np
import pytest
from PIL import Image

from garmentkit.components import build_frontend, sample_generator
from garmentkit import body2d
from garmentkit.config import load_config
from garmentkit.errors import ConfigError, InputError
from garmentkit.frontend.image_io import load_image, load_mask
from garmentkit.plugins.hookspecs import ComponentSpec, hookimpl
from garmentkit.plugins.manager import plugin_manager
from garmentkit.seam.photos import render_photo

pytestmark = pytest.mark.slow
CLASSES = ["upper_clothes"]


@pytest.fixture(scope="module")
def frontend():
    return build_frontend(load_config([]))


@pytest.fixture(scope="module")
def photo():
    generator = sample_generator(load_config(["garment=tshirt", "synth.camera.yaw=[-10,10]", "synth.camera.roll=[0,0,0]",
                                            "synth.pose.neck_twist=[-5,0,5]"]))  # facing the camera
    return render_photo(generator, np.random.default_rng(3), zoom=(0.9, 0.9), shift=0.0)


@pytest.fixture(scope="module")
def truth(photo, body):
    return body2d.body_keypoints_3d(photo.keypoints, body.keypoint_names)


def _height(photo) -> float:
    ys = np.flatnonzero(photo.person_mask.any(axis=1))
    return float(ys.max() + 1 - ys.min())


def _median_error(result, truth, scale=1.0, offset=(0.0, 0.0)) -> float:
    return float(np.median(np.linalg.norm(result.keypoints - (truth * scale + offset), axis=1)))


def test_plain_render_matches_ground_truth(frontend, photo, truth):
    result = frontend.run(photo.image, CLASSES)
    assert _median_error(result, truth) < 0.03 * _height(photo)
    iou = (result.clothing_mask & photo.garment_mask).sum() / (result.clothing_mask | photo.garment_mask).sum()
    assert iou > 0.75
    assert result.body2d.size == 256 and result.body2d.person_mask.shape == (256, 256)
    assert np.allclose(result.crop.to_image(result.body2d.keypoints), result.keypoints, atol=1e-3)
    assert len(result.boundary) > 50 and result.boundary.max() <= 256


def test_file_variants_detect_the_same_person(tmp_path, frontend, photo, truth):
    rgb = photo.image
    grey = (rgb.astype(np.float32) @ [0.299, 0.587, 0.114]).astype(np.uint8)
    Image.fromarray(grey).save(tmp_path / "grey.png")
    Image.fromarray(grey.astype(np.uint16) * 257).save(tmp_path / "grey16.png")
    Image.fromarray(np.dstack([rgb, np.where(photo.person_mask, 255, 0).astype(np.uint8)])).save(tmp_path / "cutout.png")
    stored = Image.fromarray(np.ascontiguousarray(np.rot90(rgb, -1)))  # orientation 8: show rotated 90 counter-clockwise
    exif = stored.getexif()
    exif[0x0112] = 8
    stored.save(tmp_path / "rotated.jpg", exif=exif.tobytes(), quality=92)
    for name in ("grey.png", "grey16.png", "cutout.png", "rotated.jpg"):
        result = frontend.run(load_image(tmp_path / name), CLASSES)
        assert _median_error(result, truth) < 0.04 * _height(photo), name


def test_very_large_photo_keeps_full_resolution(frontend, photo, truth):
    big = np.kron(photo.image, np.ones((8, 8, 1), np.uint8))  # 4096 x 4096
    result = frontend.run(big, CLASSES)
    assert result.person_mask.shape == big.shape[:2] and result.clothing_mask.shape == big.shape[:2]
    assert _median_error(result, truth, scale=8.0) < 0.03 * _height(photo) * 8
    small = frontend.run(photo.image, CLASSES)
    assert abs(result.clothing_mask.sum() / 64 - small.clothing_mask.sum()) < 0.1 * small.clothing_mask.sum()


def test_tiny_person_in_a_big_photo(frontend, photo, truth):
    canvas = np.empty((2048, 2048, 3), np.uint8)
    canvas[:] = photo.image[0, 0]
    small = photo.image[::2, ::2]  # person about 200 px tall: 10 % of the photo
    canvas[1500:1756, 300:556] = small
    result = frontend.run(canvas, CLASSES)
    assert _median_error(result, truth, scale=0.5, offset=(300, 1500)) < 0.05 * _height(photo) / 2


def test_person_cut_off_at_the_edge(frontend, photo, truth):
    hips = truth[[body2d.KP["left_hip"], body2d.KP["right_hip"]], 1].mean()
    top = photo.image[: int(hips + 0.1 * _height(photo))]
    result = frontend.run(top, CLASSES)
    ankles = [body2d.KP[n] for n in ("left_ankle", "right_ankle", "left_heel", "right_heel")]
    assert (result.visibility[ankles] == 0).all()  # outside the photo: not seen
    assert result.visibility[[body2d.KP["left_knee"], body2d.KP["right_knee"]]].max() < 0.7
    upper = [body2d.KP[n] for n in ("nose", "left_shoulder", "right_shoulder")]
    assert np.linalg.norm(result.keypoints[upper] - truth[upper], axis=1).max() < 0.05 * _height(photo)
    assert result.clothing_mask.sum() > 0.5 * photo.garment_mask[: top.shape[0]].sum()


def test_people_choice_box_and_user_mask(tmp_path, frontend, photo, truth):
    pair = np.concatenate([photo.image, photo.image[:, ::-1]], axis=1)  # two (faceless: not counted) people
    seen = len(frontend.run(pair, CLASSES).people)
    with pytest.raises(InputError, match=f"{seen} people seen"):
        frontend.run(pair, CLASSES, person=5)
    for box, right in (((512, 0, 1024, 512), True), ((0, 0, 512, 512), False)):
        assert (frontend.run(pair, CLASSES, box=box).keypoints[body2d.KP["nose"], 0] > 512) == right
    Image.fromarray(photo.garment_mask.astype(np.uint8) * 255).save(tmp_path / "mask.png")
    mask = load_mask(tmp_path / "mask.png", photo.image.shape[:2])
    given = frontend.run(photo.image, CLASSES, mask=mask)
    assert given.clothing_source == "mask file"
    assert (given.clothing_mask ^ photo.garment_mask).sum() < 0.03 * photo.garment_mask.sum()
    with pytest.raises(InputError, match="no person found inside --box"):
        frontend.run(np.zeros((300, 300, 3), np.uint8), CLASSES, box=(0, 0, 100, 100))


class _WholePersonPlugin:
    """A third-party clothing segmenter plugged in through the hook: all of the person is clothing. Its
    ``segment`` predates the garment's ``reach`` and goes on working without it."""

    class Segmenter:
        def segment(self, rgb, keypoints, visibility, person, classes):
            return person.copy()

    @hookimpl
    def register_components(self, register):
        register(ComponentSpec("clothing_segmenter", "whole_person", self.Segmenter, "all of the person"))


def test_plugin_segmenter_is_selected_by_config(photo):
    manager = plugin_manager()
    plugin = _WholePersonPlugin()
    manager.register(plugin, name="test-whole-person")
    try:
        frontend = build_frontend(load_config(["detect.clothing=whole_person"]))
        result = frontend.run(photo.image, CLASSES)
    finally:
        manager.unregister(plugin)
    assert result.clothing_source == "whole_person"
    assert (result.clothing_mask == result.person_mask).mean() > 0.99
    with pytest.raises(ConfigError, match="unknown clothing_segmenter 'whole_person'"):
        build_frontend(load_config(["detect.clothing=whole_person"]))
