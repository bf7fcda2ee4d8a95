"""The default texture of a garment: a woven tartan, drawn thread by thread (no image assets).

Warp (columns) and weft (rows) are dyed in the same sett of coloured stripes and interlaced in a
2/2 twill: at each texel the thread on top shows, which gives the plaid its blended crossings and
the diagonal twill lines. The image tiles (the sett divides its size) and is the same on every run.
"""

from pathlib import Path

import cv2
import numpy as np

#: Half of a symmetric sett: (BGR colour, threads); it is mirrored to a full repeat of 64 threads.
HALF_SETT = (((92, 50, 28), 12), ((58, 88, 40), 10), ((92, 50, 28), 2), ((210, 214, 218), 2),
             ((92, 50, 28), 2), ((150, 104, 52), 4))
#: One thread per texel: on the built-in atlases (0.6-0.9 of the texture per metre of garment) a
#: 512 px texture gives threads of 2-3 mm and a sett of 14-20 cm.
SIZE = 512


def _sett() -> np.ndarray:
    """(64, 3) colour of each thread of one repeat."""
    half = [np.tile(np.array(color, np.float32), (count, 1)) for color, count in HALF_SETT]
    return np.concatenate(half + half[::-1])


def fabric_texture(size: int = SIZE) -> np.ndarray:
    """(size, size, 3) BGR ``uint8`` tartan; ``size`` must be a multiple of the sett (64 threads)."""
    sett = _sett()
    shade = 1.0 + 0.05 * np.random.default_rng(0).standard_normal((2, len(sett), 1)).astype(np.float32)  # uneven yarn
    threads = np.arange(size) % len(sett)
    warp, weft = (sett * shade[0])[threads][None, :], (sett * shade[1])[threads][:, None]
    x, y = np.meshgrid(np.arange(size), np.arange(size))
    warp_on_top = (x + y) % 4 < 2  # 2/2 twill: diagonal lines
    crossing = 0.94 + 0.06 * ((x + y) % 2)  # each float a little darker where it dips under
    image = np.where(warp_on_top[..., None], warp, weft) * crossing[..., None]
    return np.clip(image, 0, 255).astype(np.uint8)


def write_fabric_texture(path: Path) -> Path:
    """Write ``fabric_texture()`` as a PNG (best compression: about 65 KB)."""
    if not cv2.imwrite(str(path), fabric_texture(), [cv2.IMWRITE_PNG_COMPRESSION, 9]):
        raise OSError(f"could not write {path}")
    return Path(path)
