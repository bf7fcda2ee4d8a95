"""Orthographic ray-cast rendering with open3d: shaded images, masks, depth and visibility.

Cameras look along a view direction in the canonical frame (Z up). ``render`` takes a view by its
yaw in degrees, in the sense of ``garmentkit.camera`` (the camera that sees the body turned by
``yaw``: 0 looks at the body's front, from -Y towards +Y; -90 at the body's left side, +X).
``weak_perspective_rays`` gives the pixel rays of a ``garmentkit.camera`` crop, and ``Scene`` casts
any rays (visibility of points, masks).
"""

from dataclasses import dataclass

import numpy as np

from garmentkit.o3d import open3d


@dataclass
class Mesh:
    """A triangle mesh to draw, with one RGB colour in [0, 1]."""

    vertices: np.ndarray
    faces: np.ndarray
    color: tuple[float, float, float] = (0.7, 0.7, 0.7)


@dataclass
class Render:
    """Per-pixel results of one view: ``mesh_id`` is -1 on the background."""

    image: np.ndarray  # (H, W, 3) uint8 RGB
    depth: np.ndarray  # (H, W) float32, inf on background
    mesh_id: np.ndarray  # (H, W) int64
    triangle_id: np.ndarray  # (H, W) int64, -1 on background
    barycentric: np.ndarray  # (H, W, 2) float32, see ``Hits``
    pixels_per_metre: float
    origin: np.ndarray  # (2,) canonical-frame (u, v) at the image centre


def view_basis(yaw_deg: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(right, up, forward) unit vectors of the camera at ``yaw_deg`` (``garmentkit.camera``'s yaw:
    its depth axis, the third row of ``rotation_matrix``, is (sin yaw, cos yaw, 0))."""
    yaw = np.deg2rad(yaw_deg)
    forward = np.array([np.sin(yaw), np.cos(yaw), 0.0])  # yaw 0: looking along +Y at the front
    up = np.array([0.0, 0.0, 1.0])
    right = np.cross(forward, up)
    return right, up, forward


@dataclass
class Hits:
    """First hit of each ray: ``mesh_id`` and ``triangle_id`` are -1 and ``depth`` inf on a miss."""

    depth: np.ndarray  # (N,) float32 distance along the ray
    mesh_id: np.ndarray  # (N,) int64 index into the scene's meshes
    triangle_id: np.ndarray  # (N,) int64
    normals: np.ndarray  # (N, 3) float32 flat normal of the hit triangle
    barycentric: np.ndarray  # (N, 2) float32 (b1, b2): the hit is (1 - b1 - b2) p0 + b1 p1 + b2 p2


#: Visibility rays of surface points start this far towards the viewer (off their own surface), metres.
VISIBILITY_OFFSET = 0.002


class Scene:
    """Meshes to ray cast, all in one open3d BVH (one traversal per ray)."""

    def __init__(self, meshes: list[Mesh]) -> None:
        o3d = open3d()
        self.meshes = meshes
        self._scene = o3d.t.geometry.RaycastingScene()
        for mesh in meshes:
            self._scene.add_triangles(o3d.core.Tensor(np.asarray(mesh.vertices, np.float32)),
                                      o3d.core.Tensor(np.asarray(mesh.faces, np.uint32)))

    def cast(self, origins: np.ndarray, direction: np.ndarray) -> Hits:
        """Cast rays from ``origins`` (N, 3) along ``direction`` ((3,) or (N, 3)): the first hit of each."""
        return self._first(origins, np.broadcast_to(np.asarray(direction, np.float32), origins.shape))

    def unoccluded(self, points: np.ndarray, forward: np.ndarray, offset: float = VISIBILITY_OFFSET) -> np.ndarray:
        """(N,) bool: points on the scene's surfaces that a viewer looking along ``forward`` (3,) sees
        (a ray from each, started ``offset`` towards the viewer off its own surface, hits nothing)."""
        forward = np.asarray(forward, np.float32)
        return self.cast(np.asarray(points, np.float32) - forward * offset, -forward).mesh_id < 0

    def _first(self, origins: np.ndarray, directions: np.ndarray) -> Hits:
        """First hit of each ray on any mesh."""
        o3d = open3d()
        rays = o3d.core.Tensor(np.concatenate([origins, directions], axis=-1).astype(np.float32))
        hit = self._scene.cast_rays(rays)
        depth = hit["t_hit"].numpy()
        found = np.isfinite(depth)
        return Hits(depth, np.where(found, hit["geometry_ids"].numpy().astype(np.int64), -1),
                    np.where(found, hit["primitive_ids"].numpy().astype(np.int64), -1),
                    np.where(found[:, None], hit["primitive_normals"].numpy(), 0).astype(np.float32),
                    np.where(found[:, None], hit["primitive_uvs"].numpy(), 0).astype(np.float32))


@dataclass(frozen=True)
class Light:
    """A directional light from near the viewer plus ambient light: a surface of colour c with
    normal n is drawn ``tint * c * (ambient + (1 - ambient) |n . l|)``, ``l`` the unit vector of
    ``offset - forward`` (world frame; the default: from the upper left of the viewer)."""

    offset: tuple[float, float, float] = (0.3, 0.0, 0.6)
    ambient: float = 0.35
    tint: tuple[float, float, float] = (1.0, 1.0, 1.0)

    @classmethod
    def draw(cls, rng: np.random.Generator) -> "Light":
        """A random light: from the side or above, dim to bright ambient, warm to cool, darker or brighter."""
        offset = (rng.uniform(-0.9, 0.9), rng.uniform(-0.3, 0.3), rng.uniform(-0.2, 1.0))
        warmth, exposure = rng.uniform(-1, 1), rng.uniform(0.75, 1.2)
        tint = np.array([1.0, 0.96, 0.9]) ** warmth if warmth > 0 else np.array([0.9, 0.95, 1.0]) ** -warmth
        return cls(offset, float(rng.uniform(0.15, 0.5)), tuple(float(t) for t in tint * exposure))

    def apply(self, colours: np.ndarray, normals: np.ndarray, forward: np.ndarray) -> np.ndarray:
        """(N, 3) lit ``colours`` (N, 3) of surfaces with ``normals`` (N, 3) seen along ``forward``."""
        light = -np.asarray(forward, np.float64) + np.asarray(self.offset)
        light /= np.linalg.norm(light)
        brightness = self.ambient + (1 - self.ambient) * np.abs(normals @ light)
        return colours * brightness[:, None] * np.asarray(self.tint, np.float32)


def mesh_colours(hits: Hits, colors: list[tuple[float, float, float]]) -> np.ndarray:
    """(N, 3) float32 the colour of the mesh each ray hit (``colors`` by mesh id; 0 on a miss)."""
    colours = np.zeros((len(hits.mesh_id), 3), np.float32)
    for i, color in enumerate(colors):
        colours[hits.mesh_id == i] = np.asarray(color, np.float32)
    return colours


def shade(hits: Hits, forward: np.ndarray, colours: np.ndarray, size: int, background: tuple[int, int, int],
          light: Light = Light()) -> np.ndarray:
    """(size, size, 3) uint8 RGB of a ``size`` x ``size`` grid of hits: each hit's surface colour
    ``colours`` (N, 3; ``mesh_colours`` for one colour per mesh) lit by ``light``, the background elsewhere."""
    image = np.empty((size * size, 3), dtype=np.float32)
    image[:] = np.array(background, np.float32) / 255
    hit = hits.mesh_id >= 0
    image[hit] = light.apply(colours[hit], hits.normals[hit], forward)
    return (image.clip(0, 1) * 255).astype(np.uint8).reshape(size, size, 3)


def render(meshes: list[Mesh], yaw_deg: float = 0.0, size: int = 512, margin: float = 0.08,
           background: tuple[int, int, int] = (255, 255, 255)) -> Render:
    """Render ``meshes`` orthographically, framed to fit them all, with Lambert shading."""
    right, up, forward = view_basis(yaw_deg)
    points = np.concatenate([m.vertices for m in meshes])
    u, v = points @ right, points @ up
    centre = np.array([(u.min() + u.max()) / 2, (v.min() + v.max()) / 2])
    extent = max(u.max() - u.min(), v.max() - v.min()) * (1 + 2 * margin)
    scale = size / extent
    grid = (np.arange(size) + 0.5 - size / 2) / scale
    gu, gv = np.meshgrid(grid + centre[0], -grid + centre[1])
    depth_start = points @ forward
    origins = (gu[..., None] * right + gv[..., None] * up + (depth_start.min() - 1.0) * forward)
    hits = Scene(meshes).cast(origins.reshape(-1, 3).astype(np.float32), forward)
    return Render(
        image=shade(hits, forward, mesh_colours(hits, [m.color for m in meshes]), size, background),
        depth=hits.depth.reshape(size, size), mesh_id=hits.mesh_id.reshape(size, size),
        triangle_id=hits.triangle_id.reshape(size, size), barycentric=hits.barycentric.reshape(size, size, 2), pixels_per_metre=float(scale), origin=centre,
    )


def weak_perspective_rays(rotation: np.ndarray, scale: float, translation: np.ndarray, size: int,
                          distance: float = 10.0) -> tuple[np.ndarray, np.ndarray]:
    """Rays through the pixel centres of a ``size`` x ``size`` crop seen by a weak-perspective camera
    (``garmentkit.camera``: ``uv = scale * (rotation @ X)[:2] + translation``, uv in [-1, 1]).

    Returns origins (size * size, 3), ``distance`` in front of the image plane through the canonical
    origin, row-major from the top-left pixel, and the view direction (3,).
    """
    rotation = np.asarray(rotation, np.float64)
    uv = (np.arange(size) + 0.5) * (2.0 / size) - 1.0
    gx, gy = np.meshgrid((uv - translation[0]) / scale, (uv - translation[1]) / scale)
    camera_points = np.stack([gx.ravel(), gy.ravel(), np.full(gx.size, -distance)], axis=1)
    return (camera_points @ rotation).astype(np.float32), rotation[2].astype(np.float32)


def frame_pixels(points: np.ndarray, frame: Render, yaw_deg: float) -> np.ndarray:
    """Pixel (x, y) of canonical-frame ``points`` in a ``render`` made at ``yaw_deg``."""
    right, up, _ = view_basis(yaw_deg)
    size = frame.image.shape[0]
    x = (points @ right - frame.origin[0]) * frame.pixels_per_metre + size / 2 - 0.5
    y = -(points @ up - frame.origin[1]) * frame.pixels_per_metre + size / 2 - 0.5
    return np.stack([x, y], axis=1)
