"""Synthetic photos: the synthesize stage's samples rendered as 'photos' with exact ground truth
(keypoints, person and visible-garment masks, camera), for the front end to run on: to measure it
(``seam.measure``), to calibrate the synthetic keypoints to the detector's convention
(``scripts/calibrate_keypoints.py``) and as the benchmark's photos (``benchmark.dataset``).

A photo: one ``synth.sample.SampleGenerator`` sample (body shape and pose from the synth samplers,
the garment deformed by the synth solver, the synth camera) drawn as a skin-coloured body with
painted shorts and a coloured garment, Lambert-shaded by ``render.raycast`` on a plain or textured
background, zoomed and shifted to frame the person from small to cut off. Varied looks (the
benchmark's) add fabric prints (``render.prints``), a random light and sensor noise.
"""

from collections.abc import Callable
from dataclasses import dataclass

import cv2
import numpy as np
import torch

from garmentkit.body.model import PART_NAMES
from garmentkit.camera import Camera, project, rotation_matrix, to_pixels
from garmentkit.render.prints import Print, contrasting
from garmentkit.render.raycast import Light, Mesh, Scene, mesh_colours, shade, weak_perspective_rays
from garmentkit.synth.sample import Sample, SampleGenerator

SKIN_TONES = ((0.93, 0.78, 0.67), (0.86, 0.67, 0.54), (0.76, 0.57, 0.42), (0.58, 0.40, 0.28), (0.40, 0.27, 0.19))
#: Painted on the body so legs are not bare from hip to toe (pelvis and thighs: shorts).
SHORTS_PARTS = ("pelvis", "thigh_l", "thigh_r")
#: Share of varied looks (``Look.draw(varied=True)``) whose garment has a print.
PRINTED_SHARE = 0.6


@dataclass
class SyntheticPhoto:
    """A rendered photo and its ground truth in its pixels (corner-based, like the front end)."""

    image: np.ndarray  # (H, S, 3) uint8 RGB (H = S, or fewer rows for an upper-body photo)
    keypoints: np.ndarray  # (K, 2) projected body keypoints, ``body.keypoint_names`` order
    person_mask: np.ndarray  # (H, S) bool body or garment
    garment_mask: np.ndarray  # (H, S) bool visible garment pixels
    sample: Sample  # the synthetic sample drawn (its arrays are in its own crop, before the zoom)
    garment_vertices: np.ndarray  # (M, 3) the garment drawn (the sample's own unless ``render_photo(garment=...)``)
    camera: np.ndarray  # (6,) the photo's camera (``garmentkit.camera`` layout, normalised photo coordinates)


def background(rng: np.random.Generator, size: int) -> np.ndarray:
    """(S, S, 3) uint8: a plain colour, or smooth colour noise with a few stripes and boxes."""
    base = rng.uniform(40, 230, size=3)
    if rng.uniform() < 0.4:
        return np.broadcast_to(base.astype(np.uint8), (size, size, 3)).copy()
    noise = cv2.resize(rng.uniform(-60, 60, size=(6, 6, 3)).astype(np.float32), (size, size), interpolation=cv2.INTER_CUBIC)
    image = (base + noise).clip(0, 255).astype(np.uint8)
    for _ in range(rng.integers(2, 7)):
        colour = tuple(int(v) for v in rng.uniform(20, 235, size=3))
        p0, p1 = rng.integers(0, size, size=2), rng.integers(0, size, size=2)
        if rng.uniform() < 0.5:
            cv2.line(image, tuple(map(int, p0)), tuple(map(int, p1)), colour, int(rng.integers(2, 12)))
        else:
            cv2.rectangle(image, tuple(map(int, p0)), tuple(map(int, p1)), colour, -1)
    return cv2.GaussianBlur(image, (3, 3), 0)


def _garment_colour(rng: np.random.Generator) -> tuple[float, float, float]:
    hsv = np.array([[[rng.uniform(0, 180), rng.uniform(80, 255), rng.uniform(60, 240)]]], np.uint8)
    return tuple(float(v) / 255 for v in cv2.cvtColor(hsv, cv2.COLOR_HSV2RGB)[0, 0])


@dataclass
class Look:
    """How a photo's person is dressed, lit and where they stand: skin, shorts and garment colours
    (RGB in [0, 1]), the garment's print (None: plain), the light, the background (S, S, 3) uint8
    and the sensor noise (grey-level standard deviation, and the seed of its pattern)."""

    skin: tuple[float, float, float]
    shorts: tuple[float, float, float]
    cloth: tuple[float, float, float]
    backdrop: np.ndarray
    pattern: Print | None = None
    light: Light = Light()
    noise: float = 0.0
    noise_seed: int = 0

    @classmethod
    def draw(cls, rng: np.random.Generator, size: int, varied: bool = False) -> "Look":
        """A random look; ``varied`` adds prints (on about 60 % of garments), a random light and
        sensor noise (the plain looks draw the same random numbers as before these existed)."""
        skin, shorts, cloth = SKIN_TONES[rng.integers(len(SKIN_TONES))], _garment_colour(rng), _garment_colour(rng)
        look = cls(skin, shorts, cloth, background(rng, size))
        if varied:
            look.pattern = Print.draw(rng, contrasting(rng, cloth)) if rng.uniform() < PRINTED_SHARE else None
            look.light, look.noise, look.noise_seed = Light.draw(rng), float(rng.uniform(0.0, 4.0)), int(rng.integers(2**31))
        return look


def draw_person(body, bundle, body_vertices: np.ndarray, garment_vertices: np.ndarray, camera: Camera, look: Look,
                size: int) -> tuple[np.ndarray, np.ndarray]:
    """The body (skin, painted shorts) wearing the garment seen by ``camera`` (a batch of one) on the
    look's background: RGB (S, S, 3) uint8 and the mesh id of each pixel (S, S): -1 background,
    0 and 1 body, 2 garment."""
    painted = np.isin(body.vertex_parts[body.faces], [PART_NAMES.index(p) for p in SHORTS_PARTS]).all(axis=1)
    meshes = [Mesh(body_vertices, body.faces[~painted], look.skin), Mesh(body_vertices, body.faces[painted], look.shorts),
              Mesh(garment_vertices, bundle.faces, look.cloth)]
    rotation = rotation_matrix(camera.euler)[0].numpy()
    origins, direction = weak_perspective_rays(rotation, float(camera.scale[0]), camera.translation[0].numpy(), size)
    hits = Scene(meshes).cast(origins, direction)
    colours = mesh_colours(hits, [m.color for m in meshes])
    if look.pattern is not None:
        cloth = hits.mesh_id == 2
        rest = _surface_points(bundle.vertices, bundle.faces, hits.triangle_id[cloth], hits.barycentric[cloth])
        colours[cloth] = look.pattern.colours(look.cloth, rest, bundle.vertices)
    image = shade(hits, direction, colours, size, (0, 0, 0), look.light)
    mesh_id = hits.mesh_id.reshape(size, size)
    image[mesh_id < 0] = look.backdrop[mesh_id < 0]
    if look.noise > 0:
        noise = np.random.default_rng(look.noise_seed).normal(0.0, look.noise, image.shape)
        image = (image + noise).clip(0, 255).astype(np.uint8)
    return image, mesh_id


def _surface_points(vertices: np.ndarray, faces: np.ndarray, triangles: np.ndarray, barycentric: np.ndarray) -> np.ndarray:
    """(N, 3) points on a mesh from hit triangles and their (b1, b2) barycentric coordinates (``Hits``)."""
    corners = vertices[faces[triangles]]
    b1, b2 = barycentric[:, :1], barycentric[:, 1:]
    return (1 - b1 - b2) * corners[:, 0] + b1 * corners[:, 1] + b2 * corners[:, 2]


def render_photo(generator: SampleGenerator, rng: np.random.Generator, size: int = 512,
                 zoom: tuple[float, float] = (0.75, 1.0), shift: float = 0.1,
                 garment: Callable[[Sample], np.ndarray] | None = None, varied: bool = False) -> SyntheticPhoto:
    """One photo of a fresh synthetic sample; its camera is zoomed by a draw from ``zoom`` (1 = the
    network crop's framing; below 1 the person is smaller) and moved up to ``shift`` off-centre.
    An upper-body sample's photo ends at its cut line (``Sample.cut``): the image is that many rows
    high, as a waist-up photo is. ``garment`` gives the garment to draw (M, 3) for the sample (the
    benchmark's physics drape); by default the synthesis result. ``varied``: prints, lighting and
    noise too (``Look.draw``)."""
    body, bundle = generator.body, generator.bundle
    sample = generator.generate([rng])[0]
    worn = sample.garment_vertices if garment is None else np.asarray(garment(sample), np.float32)
    camera = Camera.from_vector(torch.from_numpy(sample.arrays["camera"])[None])
    factor = rng.uniform(*zoom)
    offset = torch.from_numpy(rng.uniform(-shift, shift, size=2)).float()
    camera = Camera(camera.euler, camera.translation * factor + offset, camera.scale * factor)
    image, mesh_id = draw_person(body, bundle, sample.body_vertices, worn, camera, Look.draw(rng, size, varied), size)
    keypoints = photo_keypoints(body, sample.body_vertices, camera, size)
    rows = size
    if sample.cut is not None:  # the cut line in this photo's pixels: y scales and shifts like the camera
        rows = int(np.clip(round(float(to_pixels(torch.tensor(sample.cut * factor + float(offset[1])), size))), 8, size))
    return SyntheticPhoto(image[:rows], keypoints, mesh_id[:rows] >= 0, mesh_id[:rows] == 2, sample, worn,
                          camera.as_vector()[0].numpy().astype(np.float32))


def photo_keypoints(body, body_vertices: np.ndarray, camera: Camera, size: int) -> np.ndarray:
    """(K, 2) the body's keypoints (``body.keypoint_names``) in the pixels of a ``size`` photo."""
    keypoints_3d = body.keypoint_regressor @ body_vertices
    return to_pixels(project(torch.from_numpy(keypoints_3d).float()[None], camera), size)[0].numpy()
