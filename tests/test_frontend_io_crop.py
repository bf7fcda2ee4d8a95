"""Image loading (grey, RGBA, 16-bit, palette, EXIF, masks, bad files) and the crop transform."""

import numpy as np
import pytest
from PIL import Image

from garmentkit.errors import InputError
from garmentkit.frontend.clothing import boundary_points
from garmentkit.frontend.crop import CropTransform, square_around, transfer, whole_image
from garmentkit.frontend.image_io import load_image, load_mask


def _picture() -> np.ndarray:
    rgb = np.zeros((40, 60, 3), np.uint8)
    rgb[5:15, 10:30] = (200, 30, 40)
    rgb[20:35, 40:55] = (20, 180, 90)
    return rgb


def test_grey_rgba_palette_and_16_bit_load_as_rgb(tmp_path):
    rgb = _picture()
    grey = rgb.mean(axis=2).astype(np.uint8)
    Image.fromarray(grey).save(tmp_path / "grey.png")
    Image.fromarray((grey.astype(np.uint16) * 257)).save(tmp_path / "grey16.png")
    rgba = np.dstack([rgb, np.full(grey.shape, 255, np.uint8)])
    rgba[:, :30, 3] = 0
    Image.fromarray(rgba).save(tmp_path / "rgba.png")
    Image.fromarray(rgb).convert("P", palette=Image.Palette.ADAPTIVE, colors=8).save(tmp_path / "palette.png")
    for name in ("grey.png", "grey16.png"):
        loaded = load_image(tmp_path / name)
        assert loaded.shape == (40, 60, 3) and loaded.dtype == np.uint8
        assert np.abs(loaded[..., 0].astype(int) - grey).max() <= 1
    loaded = load_image(tmp_path / "rgba.png")
    assert (loaded[:, :30] == 0).all() and (loaded[20:35, 40:55] == (20, 180, 90)).all()
    assert np.abs(load_image(tmp_path / "palette.png").astype(int) - rgb).max() <= 2


def test_exif_rotation_is_applied(tmp_path):
    rgb = _picture()
    stored = Image.fromarray(np.ascontiguousarray(np.rot90(rgb, 1)))  # orientation 6: show rotated 90 clockwise
    exif = stored.getexif()
    exif[0x0112] = 6
    stored.save(tmp_path / "rotated.jpg", exif=exif.tobytes(), quality=95)
    loaded = load_image(tmp_path / "rotated.jpg")
    assert loaded.shape == rgb.shape
    assert np.abs(loaded.astype(int) - rgb).mean() < 8


@pytest.mark.parametrize("content, message", [(None, "image not found"), (b"plain text", "not an image file")])
def test_missing_and_non_image_files(tmp_path, content, message):
    path = tmp_path / "photo.jpg"
    if content is not None:
        path.write_bytes(content)
    with pytest.raises(InputError, match=message):
        load_image(path)


def test_truncated_jpeg(tmp_path):
    Image.fromarray(np.random.default_rng(0).integers(0, 255, (200, 300, 3), dtype=np.uint8)).save(tmp_path / "full.jpg")
    data = (tmp_path / "full.jpg").read_bytes()
    (tmp_path / "cut.jpg").write_bytes(data[: len(data) // 2])
    with pytest.raises(InputError, match="corrupt or truncated"):
        load_image(tmp_path / "cut.jpg")


def test_mask_files(tmp_path):
    mask = np.zeros((40, 60), np.uint8)
    mask[10:20, 5:25] = 1  # a 0/1 label image
    Image.fromarray(mask).save(tmp_path / "labels.png")
    assert (load_mask(tmp_path / "labels.png", (40, 60)) == (mask > 0)).all()
    with pytest.raises(InputError, match="but the image is 30x20"):
        load_mask(tmp_path / "labels.png", (20, 30))
    Image.fromarray(np.zeros((40, 60), np.uint8)).save(tmp_path / "empty.png")
    with pytest.raises(InputError, match="empty"):
        load_mask(tmp_path / "empty.png", (40, 60))


def test_crop_maps_points_and_pixels_both_ways():
    crop = CropTransform(x0=-10, y0=20, side=80, size=256)
    points = np.array([[-10.0, 20.0], [30.0, 60.0], [70.0, 100.0]])
    assert np.allclose(crop.to_crop(points), [[0, 0], [128, 128], [256, 256]])
    assert np.allclose(crop.to_image(crop.to_crop(points)), points, atol=1e-4)
    image = np.zeros((120, 100), np.uint8)
    image[50:54, 40:44] = 255  # a block centred on pixel corner (42, 52)
    block = crop.extract(image)
    ys, xs = np.nonzero(block > 127)
    centre = np.array([xs.mean() + 0.5, ys.mean() + 0.5])
    assert np.allclose(centre, crop.to_crop([42.0, 52.0]), atol=0.6)
    assert block[:, :30].max() == 0  # left of the photo: zero padding
    back = crop.paste(block.astype(np.float32) / 255, image.shape) > 0.5
    assert (back[50:54, 40:44]).all() and back.sum() < 30


def test_bool_extract_transfer_and_big_downscale():
    mask = np.zeros((1000, 1500), bool)
    mask[200:800, 600:900] = True
    small = whole_image(1500, 1000, 150).extract(mask)
    assert small.dtype == bool and abs(small.sum() - 600 * 300 / 100) < 30
    a, b = CropTransform(0, 0, 1500, 150), CropTransform(500, 100, 600, 300)
    moved = transfer(a.extract(mask).astype(np.float32), a, b) > 0.5
    assert abs(moved.sum() - b.extract(mask).sum()) < 0.05 * b.extract(mask).sum()
    box = square_around((100, 50, 200, 450), 1.25, 256)
    assert box.side == 500 and box.box == (-100, 0, 400, 500)


def test_boundary_points_trace_outer_and_inner_contours():
    ring = np.zeros((64, 64), bool)
    ring[10:50, 10:50] = True
    ring[25:35, 25:35] = False
    points = boundary_points(ring)
    assert points.shape[1] == 2 and len(points) > 4 * 39 + 4 * 9
    assert points.min() >= 10 and points.max() <= 50
