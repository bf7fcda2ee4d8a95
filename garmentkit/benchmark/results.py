"""Per-method, per-photo benchmark results on disk, so an interrupted benchmark resumes.

A method's results on one photo source live in ``<results>/<source>/<method>-<hash>/`` (the hash
covers what the result depends on: ``Methods.key`` and the source's own key); photo ``name`` is
``<name>.json`` (scores and seconds; written last, atomically: it marks the photo done) and
``<name>.npz`` (the garment and camera, for figures).
"""

import json
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from garmentkit.atomic import write_atomic, write_text_atomic
from garmentkit.frontend.crop import CropTransform
from garmentkit.retargeting.photo_camera import PhotoCamera
from garmentkit.synth.dataset_plan import config_hash


@dataclass
class StoredResult:
    """One method on one photo: ``record`` (``detected``, scores, seconds) and, if detected, its garment."""

    record: dict
    vertices: np.ndarray | None = None
    camera: PhotoCamera | None = None
    camera_vector: np.ndarray | None = None  # (6,) the method's camera on the detection crop


class MethodStore:
    """The results of one method on one photo source."""

    def __init__(self, root: Path, source: str, method: str, *keys: dict) -> None:
        """``keys``: what the results depend on, merged into one hash; a name in two of them is a
        bug (one would silently hide the other), so it raises ``ValueError``."""
        merged: dict = {}
        for key in keys:
            shared = merged.keys() & key.keys()
            if shared:
                raise ValueError(f"result key parts share {sorted(shared)}")
            merged.update(key)
        self.folder = Path(root) / source / f"{method.replace('+', '_')}-{config_hash(merged)}"

    def done(self, name: str) -> bool:
        return (self.folder / f"{name}.json").is_file()

    def save(self, name: str, record: dict, vertices: np.ndarray | None = None, camera: np.ndarray | None = None,
             crop: CropTransform | None = None, image_size: tuple[int, int] | None = None) -> None:
        """Write one photo's result (arrays first, the record last)."""
        self.folder.mkdir(parents=True, exist_ok=True)
        if vertices is not None:
            arrays = {"vertices": np.asarray(vertices, np.float32), "camera": np.asarray(camera, np.float32),
                      "crop": np.array([crop.x0, crop.y0, crop.side, crop.size]), "image_size": np.array(image_size)}
            write_atomic(self.folder / f"{name}.npz", lambda path: np.savez(path, **arrays))
        write_text_atomic(self.folder / f"{name}.json", json.dumps(record) + "\n")

    def stale(self, name: str, scoring: int) -> bool:
        """Whether the photo's stored record was detected and scored by another scoring version."""
        record = json.loads((self.folder / f"{name}.json").read_text())
        return bool(record.get("detected")) and record.get("scoring") != scoring

    def update(self, name: str, record: dict) -> None:
        """Replace the photo's record (its garment stays)."""
        write_text_atomic(self.folder / f"{name}.json", json.dumps(record) + "\n")

    def load(self, name: str, arrays: bool = False) -> StoredResult:
        record = json.loads((self.folder / f"{name}.json").read_text())
        if not arrays or not record.get("detected"):
            return StoredResult(record)
        with np.load(self.folder / f"{name}.npz", allow_pickle=False) as data:
            camera = PhotoCamera.of(data["camera"], CropTransform(*(int(v) for v in data["crop"])),
                                    tuple(int(v) for v in data["image_size"]))
            return StoredResult(record, data["vertices"], camera, data["camera"])
