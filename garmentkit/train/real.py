"""Real photos for the self-supervised losses: each photo run once through the front end, cached.

``RealImages.from_folder(folder, bundle, frontend, detect, resolution)`` detects the person in every
image of the folder (with the front end ``frontend()`` gives, built only when a photo is not cached)
and keeps what ``L_c`` and ``L_d`` need: the
encoded input ``s``, the keypoints in normalised crop coordinates with their scores, and points on
the estimated clothing silhouette. Results are cached per photo (keyed by its bytes, the garment's
segmentation classes, the ``detect`` config, the resolution and the encoder's source) under
``paths.cache_dir() / "real"``, so a second run does not detect again. Photos with no usable
person are skipped and counted; a folder with none is an ``InputError``.
"""

import hashlib
import json
from collections.abc import Callable
from dataclasses import asdict, dataclass
from pathlib import Path

import numpy as np
import torch
from tqdm import tqdm

from garmentkit import body2d, photo
from garmentkit.atomic import atomic_path
from garmentkit.cache_keys import source_version
from garmentkit.errors import InputError
from garmentkit.frontend.config import DetectConfig
from garmentkit.frontend.detect import Frontend
from garmentkit.frontend.image_io import IMAGE_SUFFIXES, load_image
from garmentkit.garment.bundle import GarmentBundle
from garmentkit.paths import cache_dir
from garmentkit.photo import photo_arrays


@dataclass
class RealImages:
    """Stacked arrays of the usable photos of a folder."""

    names: list[str]
    inputs: np.ndarray  # (N, C, R, R) float32
    keypoints_uv: np.ndarray  # (N, K, 2)
    visibility: np.ndarray  # (N, K)
    boundary: np.ndarray  # (N, P, 2)
    boundary_valid: np.ndarray  # (N, P) bool
    skipped: list[str]  # photos without a usable person, with the reason

    def __len__(self) -> int:
        return len(self.names)

    def batch(self, index: np.ndarray) -> dict[str, torch.Tensor]:
        """The photos at ``index`` as a batch of tensors."""
        return {key: torch.from_numpy(getattr(self, key)[index]) for key in
                ("inputs", "keypoints_uv", "visibility", "boundary", "boundary_valid")}

    @classmethod
    def from_folder(cls, folder: Path, bundle: GarmentBundle, frontend: Callable[[], Frontend], detect: DetectConfig,
                    resolution: int, progress: bool = True) -> "RealImages":
        """The usable photos of ``folder``; ``detect`` is the section ``frontend()`` was built with (it keys the cache)."""
        folder = Path(folder)
        if not folder.is_dir():
            raise InputError(f"train.real_images: {folder} is not a folder")
        paths = sorted(p for p in folder.iterdir() if p.suffix.lower() in IMAGE_SUFFIXES)
        if not paths:
            raise InputError(f"train.real_images: no images ({', '.join(IMAGE_SUFFIXES)}) in {folder}")
        items, skipped = [], []
        key = json.dumps([list(bundle.spec.segmentation_classes), bundle.spec.torso_reach, asdict(detect), resolution,
                          source_version(body2d), source_version(photo)])
        for path in tqdm(paths, desc="real photos", unit="photo", disable=not progress, dynamic_ncols=True):
            digest = hashlib.sha256(path.read_bytes() + key.encode()).hexdigest()[:24]
            cached = cache_dir() / "real" / f"{digest}.npz"
            if not cached.is_file():
                try:
                    arrays = _detect(frontend(), path, bundle, resolution)
                except InputError as exc:
                    skipped.append(f"{path.name}: {exc}")
                    continue
                with atomic_path(cached) as tmp, open(tmp, "wb") as handle:
                    np.savez(handle, **arrays)
            with np.load(cached, allow_pickle=False) as data:
                items.append((path.name, {k: data[k] for k in data.files}))
        if not items:
            raise InputError(f"train.real_images: no usable person in any of the {len(paths)} images of {folder}")
        stack = {k: np.stack([arrays[k] for _, arrays in items]) for k in items[0][1]}
        return cls([name for name, _ in items], skipped=skipped, **stack)


def _detect(frontend, path: Path, bundle: GarmentBundle, resolution: int) -> dict[str, np.ndarray]:
    """One photo's arrays; ``InputError`` if unreadable, without a person or without clothing."""
    spec = bundle.spec
    return photo_arrays(frontend.run(load_image(path), spec.segmentation_classes, reach=spec.torso_reach), resolution)
