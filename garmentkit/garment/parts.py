"""The garments in one OBJ: connected components grouped into parts, each described by the body
region it covers, and the user's choice among them (``--part``)."""

from dataclasses import dataclass
from pathlib import Path

import numpy as np
from scipy.spatial import cKDTree

from garmentkit.body.model import PART_NAMES, BodyModel
from garmentkit.errors import InputError
from garmentkit.garment.obj_input import ObjMesh, components
from garmentkit.geometry import MeshQuery

#: A component with at least this share of the vertices is a garment of its own (a part); smaller
#: ones (pockets, collars) join the nearest part, and those under ``DROP_SHARE`` (buttons) are dropped.
PART_SHARE = 0.10
DROP_SHARE = 0.01
#: Body region of each body part (side suffix removed), in the order regions are named.
_REGION_OF_PART = {"head": "head", "neck": "upper body", "torso": "upper body", "shoulder": "upper body",
                   "upperarm": "upper body", "forearm": "upper body", "pelvis": "hips", "thigh": "legs",
                   "calf": "legs", "hand": "hands", "foot": "feet"}
_REGION_ORDER = ("head", "upper body", "hips", "legs", "hands", "feet")
MAIN_REGION_SHARE = 0.35  # a region is named when this share of the part lies over it


@dataclass
class Part:
    """One garment in the OBJ: its vertex ids (file order) and the body region it covers."""

    vertices: np.ndarray
    region: str
    height: float


def describe_region(points: np.ndarray, body: BodyModel, query: MeshQuery) -> str:
    """Body regions (e.g. "upper body", "hips and legs") covered by canonical-frame ``points``;
    the torso below the midpoint of hips and shoulders counts as hips."""
    near = query.closest(points.astype(np.float32))
    corner = body.faces[near.faces, near.barycentric.argmax(axis=1)]
    keypoints = dict(zip(body.keypoint_names, body.rest_keypoints))
    waist_z = (keypoints["left_hip"][2] + keypoints["left_shoulder"][2]) / 2
    regions = []
    for part_id, z in zip(body.vertex_parts[corner], points[:, 2]):
        part = PART_NAMES[part_id].removesuffix("_l").removesuffix("_r")
        regions.append("hips" if part == "torso" and z < waist_z else _REGION_OF_PART[part])
    share = {r: regions.count(r) / len(regions) for r in set(regions)}
    main = [r for r in _REGION_ORDER if share.get(r, 0.0) >= MAIN_REGION_SHARE] or [max(share, key=share.get)]
    return " and ".join(main)


def split_parts(mesh: ObjMesh, placed: np.ndarray, body: BodyModel, query: MeshQuery, notes: list[str]) -> list[Part]:
    """Garment-sized components as parts; mid-sized ones joined to the nearest part, tiny ones dropped."""
    pieces = components(mesh)
    sizes = np.array([len(p) for p in pieces])
    is_part = sizes >= PART_SHARE * len(mesh.vertices)
    is_part[np.argmax(sizes)] = True
    tiny = ~is_part & (sizes < DROP_SHARE * len(mesh.vertices))
    if tiny.any():
        notes.append(f"dropped {tiny.sum()} tiny piece(s) ({sizes[tiny].sum()} vertices, each under {DROP_SHARE:.0%} of the mesh)")
    groups = [[p] for p, big in zip(pieces, is_part) if big]
    trees = [cKDTree(placed[g[0]]) for g in groups]
    small = [p for p, big, drop in zip(pieces, is_part, tiny) if not big and not drop]
    for piece in small:
        nearest = int(np.argmin([tree.query(placed[piece])[0].min() for tree in trees]))
        groups[nearest].append(piece)
    if small:
        notes.append(f"joined {len(small)} small piece(s) to the nearest garment part")
    parts = []
    for group in groups:
        ids = np.sort(np.concatenate(group))
        parts.append(Part(ids, describe_region(placed[ids], body, query), float(placed[ids, 2].mean())))
    return parts


def _parts_list(parts: list[Part]) -> str:
    return "; ".join(f"{i}: {len(p.vertices)} vertices, {p.region}" for i, p in enumerate(parts))


def choose_part(parts: list[Part], part: str | None, path: Path) -> int | None:
    """Index of the part to import: ``part`` is an index, "top" or "bottom" (highest or lowest);
    None when the OBJ holds one garment."""
    if len(parts) == 1 and part in (None, "0", "top", "bottom"):
        return None
    if part is None:
        raise InputError(f"{path} holds {len(parts)} garments ({_parts_list(parts)}); pass --part K to pick one")
    heights = [p.height for p in parts]
    named = {"top": int(np.argmax(heights)), "bottom": int(np.argmin(heights))}
    if part in named:
        return named[part]
    if part.isdigit() and int(part) < len(parts):
        return int(part)
    raise InputError(f"--part '{part}' does not name a part of {path} ({_parts_list(parts)}); "
                     "use an index, 'top' or 'bottom'")
