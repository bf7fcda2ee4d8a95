"""Derive a garment's binding to the body (contacts, anchors, skinning) and its classes."""

import numpy as np
import torch

from garmentkit import body2d
from garmentkit.body.model import PART_NAMES, BodyModel
from garmentkit.body.poses import PoseSampler
from garmentkit.errors import InputError
from garmentkit.garment.binding import GarmentBinding
from garmentkit.geometry import MeshQuery

#: Keypoints (``body2d.KEYPOINT_NAMES``, the detector's convention) an anchor on each body part may
#: use: the part's own joints plus enough others to span 3D, so a region centroid is an exact affine
#: combination in the canonical pose.
_TRUNK = ["left_shoulder", "right_shoulder", "left_hip", "right_hip", "nose"]
_ANCHOR_KEYPOINTS: dict[str, list[str]] = {
    "head": _TRUNK, "neck": _TRUNK, "torso": _TRUNK, "pelvis": _TRUNK + ["left_knee", "right_knee"],
    "shoulder_l": ["left_shoulder", "left_elbow", "right_shoulder", "left_hip", "nose"],
    "shoulder_r": ["right_shoulder", "right_elbow", "left_shoulder", "right_hip", "nose"],
    "upperarm_l": ["left_shoulder", "left_elbow", "right_shoulder", "left_hip"],
    "upperarm_r": ["right_shoulder", "right_elbow", "left_shoulder", "right_hip"],
    "forearm_l": ["left_elbow", "left_wrist", "left_shoulder", "left_hip"],
    "forearm_r": ["right_elbow", "right_wrist", "right_shoulder", "right_hip"],
    "hand_l": ["left_wrist", "left_elbow", "left_shoulder"],
    "hand_r": ["right_wrist", "right_elbow", "right_shoulder"],
    "thigh_l": ["left_hip", "left_knee", "right_hip", "left_shoulder"],
    "thigh_r": ["right_hip", "right_knee", "left_hip", "right_shoulder"],
    "calf_l": ["left_knee", "left_ankle", "left_hip", "left_heel"],
    "calf_r": ["right_knee", "right_ankle", "right_hip", "right_heel"],
    "foot_l": ["left_ankle", "left_heel", "left_big_toe", "left_knee"],
    "foot_r": ["right_ankle", "right_heel", "right_big_toe", "right_knee"],
}
MIN_REGION_CONTACTS = 3
#: Poses the contact anchors are fitted over, and the weight of their sum-to-one row.
ANCHOR_POSES = 64
_AFFINE_ROW_WEIGHT = 100.0
#: Segmentation classes of each kind a user may name ("other": inferred from the geometry).
KIND_CLASSES = {"top": ["upper_clothes"], "dress": ["upper_clothes", "dress"], "skirt": ["skirt"], "pants": ["pants"]}
#: Share of a garment's vertices that must lie over a body region for it to count as covered.
MIN_COVER_SHARE = 0.05


def anchor_weights(targets: np.ndarray, keypoints: np.ndarray, names: list[str], allowed: list[str]) -> np.ndarray:
    """Affine weights (sum 1) over all ``names``, nonzero only on ``allowed``, whose combination of
    ``keypoints`` (P, K, 3) best gives ``targets`` (P, 3) over all P poses (least squares)."""
    ids = [names.index(n) for n in allowed]
    system = keypoints[:, ids].transpose(0, 2, 1).reshape(-1, len(ids)).astype(np.float64)
    rhs = np.asarray(targets, np.float64).reshape(-1)
    system = np.vstack([system, np.full((1, len(ids)), _AFFINE_ROW_WEIGHT)])  # sum-to-one constraint
    rhs = np.append(rhs, _AFFINE_ROW_WEIGHT)
    solution, *_ = np.linalg.lstsq(system, rhs, rcond=None)
    weights = np.zeros(len(names), dtype=np.float64)
    weights[ids] = solution
    weights /= weights.sum()
    return weights.astype(np.float32)


def anchor_poses(body: BodyModel, pose_cfg, count: int = ANCHOR_POSES) -> tuple[np.ndarray, np.ndarray]:
    """Body vertices (P, V, 3) and ``body2d`` keypoints (P, K, 3) in the canonical pose and ``count``
    natural poses drawn from ``pose_cfg`` (the ``synth.pose`` section the training data uses; fixed
    seed) to fit anchors over."""
    sampler = PoseSampler(body, pose_cfg)
    rng = np.random.default_rng(0)
    angles = np.stack([sampler.sample(rng) for _ in range(count)])
    with torch.no_grad():
        state = body.forward(torch.cat([body.identity_pose(1), sampler.transforms(angles)]))
    return state.vertices.numpy(), body2d.body_keypoints_3d(state.keypoints.numpy(), body.keypoint_names)


def _transfer_skinning(body: BodyModel, faces: np.ndarray, bary: np.ndarray, k: int) -> tuple[np.ndarray, np.ndarray]:
    tri = body.faces[faces]  # (M, 3) body vertex ids
    dense = np.einsum("mc,mcj->mj", bary, body.skinning_weights[tri])
    bones = np.argsort(-dense, axis=1)[:, :k]
    weights = np.take_along_axis(dense, bones, axis=1).clip(min=0.0)
    weights /= weights.sum(axis=1, keepdims=True)
    return bones.astype(np.int64), weights.astype(np.float32)


def bind_garment(vertices: np.ndarray, body: BodyModel, contact_threshold: float, skin_k: int, pose_cfg,
                 free: np.ndarray | None = None) -> GarmentBinding:
    """Bind a canonical-frame garment to ``body``; raises ``InputError`` if nothing touches it.

    ``pose_cfg`` is the ``synth.pose`` section whose poses the contact anchors are fitted over;
    ``free`` (M,) bool marks vertices that must not be contacts even when close (free hems).
    """
    query = MeshQuery(body.rest_vertices, body.faces)
    near = query.closest(vertices)
    tri = body.faces[near.faces]
    corner = tri[np.arange(len(tri)), near.barycentric.argmax(axis=1)]
    parts = body.vertex_parts[corner]
    bones, weights = _transfer_skinning(body, near.faces, near.barycentric, skin_k)

    close = near.distance <= contact_threshold
    contact = np.flatnonzero(close if free is None else close & ~free)
    if len(contact) == 0:
        raise InputError(
            f"no garment vertex is within {contact_threshold * 1000:.0f} mm of the body "
            f"(closest is {near.distance.min() * 1000:.0f} mm): it is not on the body"
        )
    region_names, region_of_contact, region_weights = [], np.zeros(len(contact), dtype=np.int64), []
    keypoint_names = list(body2d.KEYPOINT_NAMES)
    posed_vertices, posed_keypoints = anchor_poses(body, pose_cfg)
    for part_id in np.unique(parts[contact]):
        members = parts[contact] == part_id
        if members.sum() < MIN_REGION_CONTACTS:
            region_of_contact[members] = -1
            continue
        part = PART_NAMES[part_id]
        corners = posed_vertices[:, body.faces[near.faces[contact[members]]]]  # (P, C, 3, 3)
        centroids = np.einsum("cv,pcvd->pd", near.barycentric[contact[members]], corners) / members.sum()
        region_of_contact[members] = len(region_names)
        region_names.append(part)
        region_weights.append(anchor_weights(centroids, posed_keypoints, keypoint_names, _ANCHOR_KEYPOINTS[part]))
    keep = region_of_contact >= 0
    contact, region_of_contact = contact[keep], region_of_contact[keep]
    if len(contact) == 0:
        raise InputError("the garment touches the body in too few places to derive contact regions")
    return GarmentBinding(
        contact_vertices=contact.astype(np.int64),
        contact_body_faces=near.faces[contact],
        contact_body_barycentric=near.barycentric[contact],
        contact_region=region_of_contact,
        region_names=np.array(region_names),
        region_keypoint_weights=np.stack(region_weights),
        keypoint_names=np.array(keypoint_names),
        skin_bones=bones,
        skin_weights=weights,
        bone_labels=np.array(body.bone_labels),
        vertex_parts=parts.astype(np.int64),
        part_names=np.array(PART_NAMES),
        body_distance=near.distance.astype(np.float32),
    )


def infer_kind(vertices: np.ndarray, binding: GarmentBinding, body: BodyModel) -> tuple[str, list[str]]:
    """Garment kind and segmentation classes from the body parts it covers.

    It covers the upper body when at least ``MIN_COVER_SHARE`` of its vertices lie above the
    midpoint of hips and shoulders (a waistband over the lower spine does not count), and the legs
    when that share of its vertices lies over each thigh. A garment over the thighs is a
    skirt/dress when it spans the gap between the legs in front at mid-thigh height (one tube),
    and trousers when each leg has its own tube.
    """
    names = [str(n) for n in binding.part_names]
    share = np.bincount(binding.vertex_parts, minlength=len(names)) / len(binding.vertex_parts)
    keypoints = dict(zip(body.keypoint_names, body.rest_keypoints))
    hip_z = (keypoints["left_hip"][2] + keypoints["right_hip"][2]) / 2
    knee_z = (keypoints["left_knee"][2] + keypoints["right_knee"][2]) / 2
    chest_z = (hip_z + (keypoints["left_shoulder"][2] + keypoints["right_shoulder"][2]) / 2) / 2
    upper = bool((vertices[:, 2] > chest_z).mean() >= MIN_COVER_SHARE)
    legs = all(share[names.index(p)] >= MIN_COVER_SHARE for p in ("thigh_l", "thigh_r"))
    if not legs:
        return ("top" if upper else "other"), ["upper_clothes"]
    mid_thigh = hip_z + 0.6 * (knee_z - hip_z)
    band = (np.abs(vertices[:, 2] - mid_thigh) < 0.04) & (np.abs(vertices[:, 0]) < 0.025)
    tube = bool(band.any())
    if tube:
        return ("dress", ["upper_clothes", "dress"]) if upper else ("skirt", ["skirt"])
    return ("other", ["upper_clothes", "pants"]) if upper else ("pants", ["pants"])


def torso_reach(vertices: np.ndarray, binding: GarmentBinding, body: BodyModel) -> float:
    """How far down the body the garment's body (not its sleeves) reaches on the rest body, along the
    shoulder-to-hip axis: 0 at the shoulders, 1 at the hips (a crop top ~0.4, a T-shirt ~1.05, a dress
    past 1.2). The clothing segmenter takes no sure-garment seed below it (``GarmentSpec.torso_reach``)."""
    keypoints = dict(zip(body.keypoint_names, body.rest_keypoints))
    shoulder_z = (keypoints["left_shoulder"][2] + keypoints["right_shoulder"][2]) / 2
    hip_z = (keypoints["left_hip"][2] + keypoints["right_hip"][2]) / 2
    body_part = ~binding.sleeve_vertices()
    lowest = float(vertices[body_part, 2].min()) if body_part.any() else float(vertices[:, 2].min())
    return round(float((shoulder_z - lowest) / (shoulder_z - hip_z)), 3)
