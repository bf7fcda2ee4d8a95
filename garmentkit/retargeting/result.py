"""What an export is made from, saved in its folder so ``garmentkit export`` can redo it.

``RetargetState`` holds a retargeted photo without the network: the garment's name, the photo,
the fitted and feed-forward garments (canonical frame), both cameras (CRNet's, on the detection
crop), the crop, the keypoints and masks, and the measures. ``save`` writes it into an export folder
(``state.npz``, ``photo.jpg``, ``person_mask.png``, ``clothing_mask.png``, the measures in
``result.json``); ``load`` reads it back.
"""

import json
from dataclasses import dataclass, field
from pathlib import Path

import cv2
import numpy as np

from garmentkit.errors import InputError
from garmentkit.frontend.crop import CropTransform
from garmentkit.retargeting.photo_camera import PhotoCamera

STATE_FILE, PHOTO_FILE, RESULT_FILE = "state.npz", "photo.jpg", "result.json"
PERSON_MASK_FILE, CLOTHING_MASK_FILE = "person_mask.png", "clothing_mask.png"


@dataclass
class RetargetState:
    """A retargeted photo, as export needs it (see the module docstring)."""

    garment: str
    image: np.ndarray  # (H, W, 3) uint8 RGB
    vertices: np.ndarray  # (M, 3) fitted garment, canonical frame
    camera: np.ndarray  # (6,)
    feed_forward_vertices: np.ndarray
    feed_forward_camera: np.ndarray
    crop: CropTransform
    keypoints: np.ndarray  # (K, 2) photo pixels
    visibility: np.ndarray  # (K,)
    person_mask: np.ndarray  # (H, W) bool
    clothing_mask: np.ndarray  # (H, W) bool
    measures: dict = field(default_factory=dict)  # before/after, iterations, seconds, refined, detection

    @property
    def image_size(self) -> tuple[int, int]:
        return self.image.shape[1], self.image.shape[0]

    def photo_camera(self, feed_forward: bool = False) -> PhotoCamera:
        """The fitted (or feed-forward) camera in the photo's pixels."""
        return PhotoCamera.of(self.feed_forward_camera if feed_forward else self.camera, self.crop, self.image_size)

    def save(self, folder: Path) -> list[Path]:
        """Write the state files into ``folder`` (a staging folder: not atomic by itself)."""
        folder = Path(folder)
        np.savez(folder / STATE_FILE, vertices=self.vertices, camera=self.camera, feed_forward_vertices=self.feed_forward_vertices,
                 feed_forward_camera=self.feed_forward_camera, keypoints=self.keypoints, visibility=self.visibility,
                 crop=np.array([self.crop.x0, self.crop.y0, self.crop.side, self.crop.size]))
        cv2.imwrite(str(folder / PHOTO_FILE), cv2.cvtColor(self.image, cv2.COLOR_RGB2BGR), [cv2.IMWRITE_JPEG_QUALITY, 95])
        cv2.imwrite(str(folder / PERSON_MASK_FILE), self.person_mask.astype(np.uint8) * 255)
        cv2.imwrite(str(folder / CLOTHING_MASK_FILE), self.clothing_mask.astype(np.uint8) * 255)
        return [folder / n for n in (STATE_FILE, PHOTO_FILE, PERSON_MASK_FILE, CLOTHING_MASK_FILE)]

    @classmethod
    def load(cls, folder: Path) -> "RetargetState":
        """The state of an export folder; ``InputError`` when it is not one or is damaged."""
        folder = Path(folder)
        if not (folder / STATE_FILE).is_file() or not (folder / RESULT_FILE).is_file():
            raise InputError(f"{folder} is not a retarget result (no {STATE_FILE} / {RESULT_FILE})")
        try:
            with np.load(folder / STATE_FILE, allow_pickle=False) as data:
                arrays = {k: data[k] for k in data.files}
            result = json.loads((folder / RESULT_FILE).read_text())
            photo = cv2.imread(str(folder / PHOTO_FILE), cv2.IMREAD_COLOR)
            person = cv2.imread(str(folder / PERSON_MASK_FILE), cv2.IMREAD_GRAYSCALE)
            clothing = cv2.imread(str(folder / CLOTHING_MASK_FILE), cv2.IMREAD_GRAYSCALE)
            if photo is None or person is None or clothing is None:
                raise ValueError("a picture is missing or unreadable")
            x0, y0, side, size = (int(v) for v in arrays["crop"])
            return cls(garment=result["garment"], image=cv2.cvtColor(photo, cv2.COLOR_BGR2RGB), vertices=arrays["vertices"],
                       camera=arrays["camera"], feed_forward_vertices=arrays["feed_forward_vertices"],
                       feed_forward_camera=arrays["feed_forward_camera"], crop=CropTransform(x0, y0, side, size),
                       keypoints=arrays["keypoints"], visibility=arrays["visibility"], person_mask=person > 127,
                       clothing_mask=clothing > 127, measures=result.get("measures", {}))
        except (OSError, ValueError, KeyError, TypeError) as exc:
            raise InputError(f"retarget result {folder} is damaged ({' '.join(str(exc).split())[:100]})") from None
