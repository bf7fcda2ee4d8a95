"""The viewer page of a result (``garmentkit.viewer``) from what the export and the video writer hold:
the garment's poses in their photo cameras and, for a clip, its GLB and each frame's photo."""

from pathlib import Path

import cv2
import numpy as np

from garmentkit.garment.bundle import GarmentBundle
from garmentkit.garment.uv import UVMap
from garmentkit.retargeting.glb import garment_glb, glb_source
from garmentkit.retargeting.photo_camera import PhotoCamera
from garmentkit.retargeting.result import RetargetState
from garmentkit.viewer.results import write_clip_viewer, write_photo_viewer
from garmentkit.viewer.scene import Frame, Garment, Pose

#: Longest side of a clip frame's photo in its viewer (JPEG).
CLIP_PHOTO_SIDE = 480


def _pose(camera: PhotoCamera, vertices: np.ndarray) -> Pose:
    return Pose(camera.to_mesh_frame(vertices), camera.as_json())


def write_result_viewer(folder: Path, state: RetargetState, bundle: GarmentBundle, uvmap: UVMap | None) -> Path:
    """``viewer.html`` of the photo result in ``folder`` (its ``garment.glb`` written with ``uvmap``):
    the refined garment (when refined) and the feed-forward one, each in its own camera."""
    poses = {"feed-forward": _pose(state.photo_camera(feed_forward=True), state.feed_forward_vertices)}
    if state.measures.get("refined"):
        poses = {"refined": _pose(state.photo_camera(), state.vertices), **poses}
    return write_photo_viewer(folder, poses, glb_source(bundle.vertices, bundle.faces, uvmap))


def clip_photo(rgb: np.ndarray) -> bytes:
    """A clip frame (RGB) as its viewer's JPEG, at most ``CLIP_PHOTO_SIDE`` pixels long."""
    scale = min(1.0, CLIP_PHOTO_SIDE / max(rgb.shape[:2]))
    small = cv2.resize(rgb, (round(rgb.shape[1] * scale), round(rgb.shape[0] * scale)), interpolation=cv2.INTER_AREA)
    return cv2.imencode(".jpg", cv2.cvtColor(small, cv2.COLOR_RGB2BGR), [cv2.IMWRITE_JPEG_QUALITY, 85])[1].tobytes()


def write_clip_result_viewer(folder: Path, bundle: GarmentBundle, texture: np.ndarray | None, meshes: dict[int, np.ndarray],
                             cameras: list[dict], photos: dict[int, bytes], stride: int = 1) -> Path:
    """``viewer.html`` of the clip result in ``folder``: every ``stride``-th frame of ``cameras``
    (``cameras.json``'s entries, one per frame) with its mesh (``meshes``, mesh frame, by frame)
    textured with ``texture`` (BGR) through the bundle's UVs, over its photo (``clip_photo``, by frame)."""
    glb = garment_glb(meshes[min(meshes)], bundle.faces, bundle.uv, texture)
    frames = [Frame(photos.get(entry["frame"]), {"garment": Pose(meshes[entry["frame"]], entry["camera"])} if entry["camera"] else {})
              for entry in cameras[::stride]]
    return write_clip_viewer(folder, Garment(glb, glb_source(bundle.vertices, bundle.faces, bundle.uv)), frames, stride)
