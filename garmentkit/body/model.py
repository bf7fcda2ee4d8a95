"""The body-model interface every stage uses, and how to get the configured one.

Frame and units (shared by every body model and garment bundle): metres, Z up, the body faces -Y,
the character's left is +X, pelvis at the origin. The **canonical pose is the A-pose**: it is the
anny/MakeHuman rest pose (identity pose parameters), the pose MakeHuman's own clothes (and so most
OBJs users bring from that ecosystem) are modelled in, and arms at about 45 degrees keep the
sleeves off the torso, so contact and skinning transfer stay unambiguous under the armpit. A
T-pose would need a re-posed template and re-posed user garments for no gain.
"""

import functools
from abc import ABC, abstractmethod
from dataclasses import dataclass

import numpy as np
import torch

#: Body parts, in label order, assigned to each body vertex from its dominant skinning bone.
PART_NAMES: tuple[str, ...] = (
    "head", "neck", "torso", "pelvis",
    "shoulder_l", "upperarm_l", "forearm_l", "hand_l",
    "shoulder_r", "upperarm_r", "forearm_r", "hand_r",
    "thigh_l", "calf_l", "foot_l",
    "thigh_r", "calf_r", "foot_r",
)


@dataclass
class BodyState:
    """A batch of posed and shaped bodies.

    vertices: (B, V, 3) body surface; keypoints: (B, K, 3) in ``keypoint_names`` order;
    bone_transforms: (B, J, 4, 4) transform of each bone from the canonical body (canonical pose and
    shape) to this one, for skinning garments; identity for the canonical body.
    """

    vertices: torch.Tensor
    keypoints: torch.Tensor
    bone_transforms: torch.Tensor


class BodyModel(ABC):
    """A parametric body in the canonical frame (see module docstring)."""

    name: str
    #: Bone names, in the order of skinning-weight columns and pose parameters.
    bone_labels: list[str]
    #: Names of the 3D keypoints the regressor gives (COCO-17 order first).
    keypoint_names: list[str]
    #: Names of the shape parameters, each in [0, 1].
    shape_names: list[str]

    @property
    @abstractmethod
    def faces(self) -> np.ndarray:
        """(F, 3) int64 triangles of the body surface."""

    @property
    @abstractmethod
    def rest_vertices(self) -> np.ndarray:
        """(V, 3) float32 body surface in the canonical pose and canonical shape."""

    @property
    @abstractmethod
    def rest_joints(self) -> np.ndarray:
        """(J, 3) float32 bone heads in the canonical pose and shape."""

    @property
    @abstractmethod
    def rest_keypoints(self) -> np.ndarray:
        """(K, 3) float32 keypoints in the canonical pose and shape."""

    @property
    @abstractmethod
    def skinning_weights(self) -> np.ndarray:
        """(V, J) float32 linear-blend-skinning weights (rows sum to 1)."""

    @property
    @abstractmethod
    def keypoint_regressor(self) -> np.ndarray:
        """(K, V) float32 linear regressor from body vertices to keypoints."""

    @property
    @abstractmethod
    def canonical_shape(self) -> np.ndarray:
        """(S,) float32 shape parameters of the canonical body."""

    @abstractmethod
    def forward(self, pose: torch.Tensor | None = None, shape: torch.Tensor | None = None) -> BodyState:
        """Pose and shape a batch of bodies.

        pose: (B, J, 4, 4) local bone transforms (identity = canonical A-pose; entry 0 is global
        orientation and translation), or None. shape: (B, S) in [0, 1], or None for canonical.
        """

    @property
    def vertex_parts(self) -> np.ndarray:
        """(V,) int64 index into ``PART_NAMES`` of each body vertex (dominant skinning bone)."""
        bone_part = np.array([PART_NAMES.index(part_of_bone(b)) for b in self.bone_labels])
        return bone_part[self.skinning_weights.argmax(axis=1)]

    def identity_pose(self, batch: int = 1) -> torch.Tensor:
        """(B, J, 4, 4) identity pose parameters: the canonical A-pose."""
        return torch.eye(4).expand(batch, len(self.bone_labels), 4, 4).clone()


def part_of_bone(bone: str) -> str:
    """Body part a bone of the MakeHuman/anny rig belongs to (see ``PART_NAMES``)."""
    side = "_l" if bone.endswith(".L") else "_r" if bone.endswith(".R") else ""
    base = bone.split(".")[0]
    if base in ("head", "eye", "jaw") or base.startswith(("tongue", "oris", "levator", "special", "orbicularis", "temporalis", "oculi", "risorius")):
        return "head"
    if base.startswith("neck"):
        return "neck"
    if base in ("root", "pelvis"):
        return "pelvis"
    if base.startswith(("spine", "breast")):
        return "torso"
    if base in ("clavicle", "shoulder01"):
        return "shoulder" + side
    if base.startswith("upperarm"):
        return "upperarm" + side
    if base.startswith("lowerarm"):
        return "forearm" + side
    if base.startswith(("wrist", "finger", "metacarpal")):
        return "hand" + side
    if base.startswith("upperleg"):
        return "thigh" + side
    if base.startswith("lowerleg"):
        return "calf" + side
    if base.startswith(("foot", "toe")):
        return "foot" + side
    raise ValueError(f"bone '{bone}' has no body part")


@functools.cache
def load_body_model(name: str = "anny") -> BodyModel:
    """The body model registered under ``name``, built once per process."""
    from garmentkit.plugins.registry import component

    return component("body_model", name)()
