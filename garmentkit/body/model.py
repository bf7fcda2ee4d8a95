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
from typing import Any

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


#: Limb roles of a ``Rig``, each a (left, right) pair of bones.
LIMB_ROLES = ("clavicle", "upperarm", "forearm", "thigh", "calf")


@dataclass(frozen=True)
class Rig:
    """Bones by role, so code that poses or skins needs no body model's bone names.

    limbs: role (``LIMB_ROLES``) -> (left bone, right bone), each the bone whose head is that joint
    (upperarm: the shoulder, forearm: the elbow, thigh: the hip, calf: the knee);
    spine, neck: bone -> its share of a spine or neck angle, root end first (shares sum to 1);
    mirror: (J,) the bone on the other side of each bone (itself for central bones).
    """

    limbs: dict[str, tuple[int, int]]
    spine: dict[int, float]
    neck: dict[int, float]
    mirror: np.ndarray

    def __post_init__(self) -> None:
        missing = [role for role in LIMB_ROLES if role not in self.limbs]
        if missing:
            raise ValueError(f"rig lacks limb roles {missing}")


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
        orientation and translation; each rotation is about world-aligned axes at the bone's head,
        applied in the frame its parent carries), or None. shape: (B, S) in [0, 1], or None for canonical.
        """

    def keypoints_and_points(self, pose: torch.Tensor, shape: torch.Tensor, points: torch.Tensor
                             ) -> tuple[torch.Tensor, torch.Tensor]:
        """(B, K, 3) keypoints and (B, N, 3) body vertices ``points`` (N,) of ``forward(pose, shape)``,
        differentiable: what a body fit needs each step. A model may give them without the whole
        surface (anny does, about 2x faster a step: 19-21 against 10 ms); this default slices ``forward``."""
        state = self.forward(pose, shape)
        return state.keypoints, state.vertices[:, points]

    @property
    @abstractmethod
    def bone_parts(self) -> list[str]:
        """The body part (``PART_NAMES``) each bone belongs to, in ``bone_labels`` order."""

    @property
    @abstractmethod
    def rig(self) -> Rig:
        """The bones the pose sampler and the garment skinning drive, by role."""

    @abstractmethod
    def sample_shape(self, rng: np.random.Generator, cfg: Any) -> np.ndarray:
        """(S,) float32 shape parameters of one random adult, in ``shape_names`` order, from the
        ``synth.shape`` config section (ages, gender, clip ranges of height and weight)."""

    @functools.cached_property
    def vertex_parts(self) -> np.ndarray:
        """(V,) int64 index into ``PART_NAMES`` of each body vertex (dominant skinning bone)."""
        bone_part = np.array([PART_NAMES.index(part) for part in self.bone_parts])
        return bone_part[self.skinning_weights.argmax(axis=1)]

    def identity_pose(self, batch: int = 1) -> torch.Tensor:
        """(B, J, 4, 4) identity pose parameters: the canonical A-pose."""
        return torch.eye(4).expand(batch, len(self.bone_labels), 4, 4).clone()
