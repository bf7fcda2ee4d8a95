"""Orthographic ray-cast rendering with open3d: shaded images, masks, depth and visibility.

Cameras look along a view direction in the canonical frame (Z up). A view is given by its yaw in
degrees: 0 looks at the body's front (from -Y towards +Y), 90 at the body's left side.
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
    pixels_per_metre: float
    origin: np.ndarray  # (2,) canonical-frame (u, v) at the image centre


def view_basis(yaw_deg: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(right, up, forward) unit vectors of a camera at ``yaw_deg`` around the Z axis."""
    yaw = np.deg2rad(yaw_deg)
    forward = np.array([-np.sin(yaw), np.cos(yaw), 0.0])  # yaw 0: looking along +Y at the front
    up = np.array([0.0, 0.0, 1.0])
    right = np.cross(forward, up)
    return right, up, forward


def render(meshes: list[Mesh], yaw_deg: float = 0.0, size: int = 512, margin: float = 0.08,
           background: tuple[int, int, int] = (255, 255, 255)) -> Render:
    """Render ``meshes`` orthographically, framed to fit them all, with Lambert shading."""
    o3d = open3d()
    scene = o3d.t.geometry.RaycastingScene()
    for mesh in meshes:
        scene.add_triangles(o3d.core.Tensor(np.asarray(mesh.vertices, np.float32)),
                            o3d.core.Tensor(np.asarray(mesh.faces, np.uint32)))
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
    rays = np.concatenate([origins, np.broadcast_to(forward, origins.shape)], axis=-1).astype(np.float32)
    hit = scene.cast_rays(o3d.core.Tensor(rays))
    mesh_id = hit["geometry_ids"].numpy().astype(np.int64)
    miss = mesh_id == scene.INVALID_ID
    mesh_id[miss] = -1
    triangle_id = hit["primitive_ids"].numpy().astype(np.int64)
    triangle_id[miss] = -1
    depth = hit["t_hit"].numpy().astype(np.float32)
    normals = hit["primitive_normals"].numpy()
    light = -forward + np.array([0.3, 0.0, 0.6]) @ np.eye(3)
    light /= np.linalg.norm(light)
    shade = 0.35 + 0.65 * np.abs(normals @ light)
    image = np.empty((size, size, 3), dtype=np.float32)
    image[:] = np.array(background, np.float32) / 255
    for i, mesh in enumerate(meshes):
        sel = mesh_id == i
        image[sel] = shade[sel, None] * np.asarray(mesh.color, np.float32)
    return Render(
        image=(image.clip(0, 1) * 255).astype(np.uint8), depth=depth, mesh_id=mesh_id,
        triangle_id=triangle_id, pixels_per_metre=float(scale), origin=centre,
    )


def project(points: np.ndarray, frame: Render, yaw_deg: float) -> np.ndarray:
    """Pixel (x, y) of canonical-frame ``points`` in a ``render`` made at ``yaw_deg``."""
    right, up, _ = view_basis(yaw_deg)
    size = frame.image.shape[0]
    x = (points @ right - frame.origin[0]) * frame.pixels_per_metre + size / 2 - 0.5
    y = -(points @ up - frame.origin[1]) * frame.pixels_per_metre + size / 2 - 0.5
    return np.stack([x, y], axis=1)
