"""Body-only synthetic samples for the universal model: the synthesize stage's body shapes, poses
and framings (``synth.shape``, ``synth.pose``, ``synth.camera``, ``PersonFramer``) without a garment,
so no deformation solve: a sample costs a batched body-model pass and one ray cast of the mask.

Each sample is a pure function of ``(universal.seed, index)``. Samples are written in shards of
``universal.samples_per_shard`` (``shard_00000.npz``, atomically) under a folder named by a hash of
everything that shapes them, so an interrupted run resumes with the shards it lacks, and slices of
shards (``shards``) can be made by separate jobs into one shared folder. Per sample (K keypoints of
``body2d.KEYPOINT_NAMES``):

===========  ==============  ====================================================
key          shape           meaning
===========  ==============  ====================================================
uv           (K, 2)          keypoints, normalised crop coordinates (detector convention)
seen         (K,) bool       ``body2d.seen`` of the sample's ``Body2D``
mask         (R*R/8,) uint8  person mask at ``render_size`` R, ``np.packbits``
keypoints3d  (K, 3)          the posed body's keypoints (canonical frame, detector convention)
angles       (P,)            pose angles, ``PoseSampler.angle_names`` order (degrees)
shape        (S,)            body shape, ``body.shape_names`` order
camera       (6,)            ``garmentkit.camera`` layout, on the crop
===========  ==============  ====================================================
"""

import hashlib
import json
import multiprocessing
from collections.abc import Callable, Iterator
from dataclasses import asdict
from pathlib import Path

import numpy as np
import torch

from garmentkit import body2d
from garmentkit.atomic import write_atomic
from garmentkit.body.model import BodyModel
from garmentkit.body.poses import PoseSampler
from garmentkit.camera import project, rotation_matrix, to_pixels
from garmentkit.render.raycast import Mesh, Scene, weak_perspective_rays
from garmentkit.synth.body_surface import BodySurfaces
from garmentkit.synth.framing import PersonFramer
from garmentkit.worker_processes import children_threads
from garmentkit.synth.samplers import CameraSampler

#: Bodies per body-model pass.
BATCH = 64
KEYS = ("uv", "seen", "mask", "keypoints3d", "angles", "shape", "camera")


def samples_hash(cfg) -> str:
    """A short hash of what shapes the samples (not their count: more shards extend a set)."""
    u = cfg.universal
    key = {"body": cfg.body.model, "pose": asdict(cfg.synth.pose), "shape": asdict(cfg.synth.shape),
           "camera": asdict(cfg.synth.camera), "crop_padding": cfg.detect.crop_padding, "seed": u.seed,
           "render_size": u.render_size, "samples_per_shard": u.samples_per_shard, "version": 1}
    return hashlib.sha256(json.dumps(key, sort_keys=True).encode()).hexdigest()[:10]


class BodySampleMaker:
    """Everything that stays fixed while body-only samples are made."""

    def __init__(self, body: BodyModel, cfg) -> None:
        self.body, self.u = body, cfg.universal
        self.poses = PoseSampler(body, cfg.synth.pose)
        self.shape_cfg = cfg.synth.shape
        self.framer = PersonFramer(CameraSampler(cfg.synth.camera, cfg.detect.crop_padding), self.u.render_size)
        self.faces = BodySurfaces.of(body).raycast
        self.names = list(body.keypoint_names)

    def make(self, start: int, count: int) -> dict[str, np.ndarray]:
        """Samples ``start`` .. ``start + count - 1`` as arrays with a leading sample axis."""
        out: dict[str, list[np.ndarray]] = {key: [] for key in KEYS}
        for first in range(start, start + count, BATCH):
            rngs = [np.random.default_rng([self.u.seed, i]) for i in range(first, min(first + BATCH, start + count))]
            shapes = np.stack([self.body.sample_shape(rng, self.shape_cfg) for rng in rngs]).astype(np.float32)
            angles = np.stack([self.poses.sample(rng) for rng in rngs]).astype(np.float32)
            with torch.no_grad():
                state = self.body.forward(self.poses.transforms(angles), torch.from_numpy(shapes))
            for i, rng in enumerate(rngs):
                sample = self._one(rng, state.vertices[i].numpy(), state.keypoints[i].numpy())
                for key, value in {**sample, "angles": angles[i], "shape": shapes[i]}.items():
                    out[key].append(value)
        return {key: np.stack(values) for key, values in out.items()}

    def _one(self, rng: np.random.Generator, vertices: np.ndarray, body_keypoints: np.ndarray) -> dict[str, np.ndarray]:
        size = self.u.render_size
        keypoints3d = body2d.body_keypoints_3d(body_keypoints, self.names).astype(np.float32)
        camera, cut = self.framer.frame(rng, vertices, keypoints3d)
        uv = project(torch.from_numpy(keypoints3d)[None], camera)[0]
        pixels = to_pixels(uv, size).numpy()
        cut_px = None if cut is None else float(to_pixels(torch.tensor(cut), size))
        seen = body2d.seen(body2d.Body2D(pixels.astype(np.float32), self.framer.keypoint_visibility(pixels, cut_px), size))
        origins, forward = weak_perspective_rays(rotation_matrix(camera.euler)[0].numpy(), float(camera.scale[0]),
                                                 camera.translation[0].numpy(), size)
        mask = (Scene([Mesh(vertices, self.faces)]).cast(origins, forward).mesh_id >= 0).reshape(size, size)
        if cut_px is not None:  # below the photo's edge nothing is seen
            mask[np.arange(size) + 0.5 >= cut_px] = False
        return {"uv": uv.numpy().astype(np.float32), "seen": seen, "mask": np.packbits(mask),
                "keypoints3d": keypoints3d, "camera": camera.as_vector()[0].numpy().astype(np.float32)}


def shard_path(folder: Path, shard: int) -> Path:
    return Path(folder) / f"shard_{shard:05d}.npz"


def write_shard(maker: BodySampleMaker, folder: Path, shard: int) -> int:
    """Make shard ``shard`` and write it atomically; returns its sample count."""
    per = maker.u.samples_per_shard
    arrays = maker.make(shard * per, per)
    write_atomic(shard_path(folder, shard), lambda tmp: np.savez(tmp, **arrays))
    return per


#: The maker of this worker process (set by the pool's initializer).
_worker: BodySampleMaker | None = None


def _start_worker(cfg, body_factory: Callable[[], BodyModel]) -> None:
    global _worker
    torch.set_num_threads(1)
    _worker = BodySampleMaker(body_factory(), cfg)


def _run(job: tuple[int, str]) -> int:
    return write_shard(_worker, Path(job[1]), job[0])


def make_shards(cfg, body_factory: Callable[[], BodyModel], folder: Path, shards: list[int]) -> Iterator[int]:
    """Make the ``shards`` missing from ``folder`` (``universal.workers`` processes; one: in this
    process); yields each finished shard's sample count."""
    missing = [s for s in shards if not shard_path(folder, s).is_file()]
    if cfg.universal.workers == 1 or len(missing) <= 1:
        maker = BodySampleMaker(body_factory(), cfg) if missing else None
        for shard in missing:
            yield write_shard(maker, folder, shard)
        return
    with children_threads(1), multiprocessing.get_context("spawn").Pool(cfg.universal.workers, _start_worker, (cfg, body_factory)) as pool:
        yield from pool.imap_unordered(_run, [(s, str(folder)) for s in missing])


def load_shards(folder: Path, shards: list[int]) -> dict[str, np.ndarray]:
    """The ``shards`` of ``folder`` concatenated (masks stay packed)."""
    parts = []
    for shard in shards:
        with np.load(shard_path(folder, shard)) as data:
            parts.append({key: data[key] for key in KEYS})
    return {key: np.concatenate([p[key] for p in parts]) for key in KEYS}
