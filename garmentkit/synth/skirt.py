"""Garment skinning for the synthesize solver, with skirts that hang as one tube.

Off the skirt, each garment vertex follows the body bones with the binding's weights. From just
above the hips down (over ``skirt_blend_m``), a skirt's or dress's weights move onto one leg per
sample: its front onto the leg further forward, its back onto the other (the sides mixed), so the
legs push the skirt out as one tube instead of tearing it apart between them.
"""

import numpy as np
import scipy.sparse as sp

from garmentkit.body.model import BodyModel
from garmentkit.garment.bundle import GarmentBundle

#: Garment kinds whose lower part hangs from the hips as one tube.
SKIRT_KINDS = ("dress", "skirt", "top")
#: Canonical depth (Y) over which a skirt's weights go from its front leg's to its back leg's, metres.
SKIRT_FRONT_DEPTH = 0.2
#: Height above the hip joints where a skirt's weights start to move onto the legs, metres.
SKIRT_TOP = 0.05
LEG_PARTS = ("thigh", "calf", "foot")


def skirt_blend(bundle: GarmentBundle, body: BodyModel, blend_depth: float) -> np.ndarray:
    """(M,) share of each vertex's skinning that follows one leg: 0 above the hips, rising
    smoothly to 1 ``blend_depth`` lower; all 0 for garments that are not skirts."""
    template = bundle.vertices.astype(np.float64)
    if bundle.spec.kind not in SKIRT_KINDS or blend_depth <= 0:
        return np.zeros(len(template))
    names = list(body.keypoint_names)
    hip_z = (body.rest_keypoints[names.index("left_hip"), 2] + body.rest_keypoints[names.index("right_hip"), 2]) / 2
    ramp = np.clip((hip_z + SKIRT_TOP - template[:, 2]) / blend_depth, 0.0, 1.0)
    return ramp * ramp * (3 - 2 * ramp)  # smoothstep: no crease where the blend starts


class GarmentSkinning:
    """Blended bone transforms of a garment's vertices for a posed body (see module docstring)."""

    def __init__(self, bundle: GarmentBundle, body: BodyModel, blend: np.ndarray) -> None:
        if list(bundle.binding.bone_labels) != list(body.bone_labels):
            raise ValueError(f"garment '{bundle.name}' was bound to another rig than body model '{body.name}'")
        template = bundle.vertices.astype(np.float64)
        weights = bundle.binding.dense_skin_weights().astype(np.float64)
        parts, rig = body.bone_parts, body.rig
        legs = {side: [i for i, part in enumerate(parts) if part in {f"{p}_{side}" for p in LEG_PARTS}] for side in "lr"}
        front = np.clip(0.5 - template[:, 1] / SKIRT_FRONT_DEPTH, 0.0, 1.0)  # 1 at the front (-Y)
        self._base = sp.csr_matrix((1 - blend[:, None]) * weights)
        self._front, self._back = {}, {}  # the skirt's share, both legs' weight moved onto one
        for side, other in (("l", "r"), ("r", "l")):
            moved = weights.copy()
            moved[:, rig.mirror[legs[other]]] += weights[:, legs[other]]
            moved[:, legs[other]] = 0.0
            self._front[side] = sp.csr_matrix((blend * front)[:, None] * moved)
            self._back[side] = sp.csr_matrix((blend * (1 - front))[:, None] * moved)
        self._knees = list(rig.limbs["calf"])
        self._knee_heads = body.rest_joints[self._knees].astype(np.float64)
        #: The bone with the largest weight at each vertex.
        self.main_bone = weights.argmax(axis=1)

    def transforms(self, bone_transforms: np.ndarray) -> np.ndarray:
        """(M, 3, 4) blended bone transform of each garment vertex: a skirt's front follows the leg
        whose knee is further forward, its back the other leg (the binding's weights elsewhere)."""
        knees = np.einsum("kab,kb->ka", bone_transforms[self._knees, :3, :3], self._knee_heads) + bone_transforms[self._knees, :3, 3]
        ahead, behind = ("l", "r") if knees[0, 1] <= knees[1, 1] else ("r", "l")  # the body faces -Y
        flat = bone_transforms[:, :3, :].reshape(len(bone_transforms), 12)
        blended = self._base @ flat + self._front[ahead] @ flat + self._back[behind] @ flat
        return blended.reshape(-1, 3, 4)
