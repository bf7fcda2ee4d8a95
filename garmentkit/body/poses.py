"""Natural body poses: per-joint angle ranges on the bones of a body model's ``Rig``.

Every draw comes from a ``numpy.random.Generator`` it is given, so a pose is a pure function of its
seed. Distributions come from the ``synth.pose`` config section (``config_schema.SynthPoseConfig``).

Pose parameters (``BodyModel.forward``): each entry of the ``(B, J, 4, 4)`` pose is a rotation
about world-aligned axes at the bone's head, applied in the frame its parent carries; identity is
the A-pose. Angles are drawn per degree of freedom from a triangular distribution
``[min, mode, max]`` (degrees, relative to the A-pose), the left and right limbs independently; the
right side's rotations are the mirror images of left-side ones. Global orientation stays in the
camera (its yaw covers the full circle), so the body, and so ``ΔM``, is always in the canonical frame.
"""

import numpy as np
import torch

from garmentkit.body.model import BodyModel

#: Mirror across the body's sagittal plane (x -> -x).
MIRROR = np.diag([-1.0, 1.0, 1.0])
_X, _Y, _Z = np.eye(3)
ARM_MODES = ("down", "out", "raised")
LEG_MODES = ("standing", "walking", "crouching")
TRUNK_DOFS = ("spine_flexion", "spine_side", "spine_twist", "neck_flexion", "neck_side", "neck_twist")
ARM_DOFS = ("clavicle_raise", "shoulder_raise", "shoulder_forward", "shoulder_twist", "elbow_bend")
#: Arm angles whose ranges depend on the arm's mode (the others are shared by all modes).
ARM_MODE_DOFS = ("shoulder_raise", "shoulder_forward", "elbow_bend")
LEG_DOFS = ("hip_forward", "hip_side", "hip_twist", "knee_bend")


def _cross_matrix(axis: np.ndarray) -> torch.Tensor:
    """(3, 3) float32 cross-product matrix of the unit vector along ``axis``."""
    unit = np.asarray(axis, np.float64) / np.linalg.norm(axis)
    return torch.tensor([[0.0, -unit[2], unit[1]], [unit[2], 0.0, -unit[0]], [-unit[1], unit[0], 0.0]], dtype=torch.float32)


def triangular(rng: np.random.Generator, spec: list[float]) -> float:
    """One draw from a ``[min, mode, max]`` triangular distribution (a point when min == max)."""
    low, mode, high = spec
    return float(low) if high <= low else float(rng.triangular(low, mode, high))


class PoseSampler:
    """Natural poses as ``(B, J, 4, 4)`` pose parameters of any body model, from per-joint angle
    ranges applied to the bones of its ``Rig``.

    ``sample`` returns the drawn angles (a flat vector, names in ``angle_names``); ``transforms``
    turns angles into pose parameters, so a stored sample's body can be rebuilt exactly.
    """

    angle_names: tuple[str, ...] = (
        *TRUNK_DOFS, *(f"{side}_{dof}" for side in ("left", "right") for dof in ARM_DOFS + LEG_DOFS),
        "left_arm_mode", "right_arm_mode", "leg_mode",
    )

    def __init__(self, body: BodyModel, cfg) -> None:
        self.cfg = cfg
        self.bone_count = len(body.bone_labels)
        self._rig = rig = body.rig
        joints = body.rest_joints
        left = {role: bones[0] for role, bones in rig.limbs.items()}
        upper_arm = joints[left["forearm"]] - joints[left["upperarm"]]
        self._arm_axis = upper_arm / np.linalg.norm(upper_arm)
        self._elbow_axis = np.cross(self._arm_axis, -_Y)  # positive bend brings the forearm forward
        thigh = joints[left["calf"]] - joints[left["thigh"]]
        self._thigh_axis = thigh / np.linalg.norm(thigh)
        factors = self._rotation_factors()
        bones = [bone for bone, _, _ in factors]
        assert len(set(bones)) == len(bones), "a bone posed twice"
        padded = [axes + [(_X, None, 0.0)] * (3 - len(axes)) for _, _, axes in factors]
        self._factor_bone = torch.tensor(bones)
        self._factor_mirrored = torch.tensor([mirrored for _, mirrored, _ in factors])
        self._factor_angle = torch.tensor([[len(self.angle_names) if name is None else self.angle_names.index(name) for _, name, _ in axes]
                                           for axes in padded])
        self._factor_share = torch.tensor([[share for _, _, share in axes] for axes in padded], dtype=torch.float32)
        self._factor_cross = torch.stack([torch.stack([_cross_matrix(axis) for axis, _, _ in axes]) for axes in padded])  # (R, 3, 3, 3)
        self._factor_cross_squared = self._factor_cross @ self._factor_cross

    def sample(self, rng: np.random.Generator) -> np.ndarray:
        """(len(angle_names),) float32 angles in degrees; the ``*_mode`` entries are indices into
        ARM_MODES and LEG_MODES.

        Arms: each arm draws a mode (down, out, raised) and that mode's angles. Legs: a mode
        (standing, walking, crouching) is drawn, then a random leg takes the mode's ``lead`` ranges
        and the other its ``trail`` ranges, each leg drawing its own angles.
        """
        cfg = self.cfg
        values = {name: triangular(rng, getattr(cfg, name)) for name in TRUNK_DOFS}
        for side in ("left", "right"):
            arm = int(rng.choice(len(ARM_MODES), p=np.asarray(cfg.arm_modes) / np.sum(cfg.arm_modes)))
            values[f"{side}_arm_mode"] = float(arm)
            for dof in ARM_DOFS:
                owner = getattr(cfg, ARM_MODES[arm]) if dof in ARM_MODE_DOFS else cfg
                values[f"{side}_{dof}"] = triangular(rng, getattr(owner, dof))
            for dof in ("hip_side", "hip_twist"):
                values[f"{side}_{dof}"] = triangular(rng, getattr(cfg, dof))
        mode = int(rng.choice(len(LEG_MODES), p=np.asarray(cfg.leg_modes) / np.sum(cfg.leg_modes)))
        legs = getattr(cfg, LEG_MODES[mode])
        lead = "left" if rng.uniform() < 0.5 else "right"
        for side in ("left", "right"):
            role = "lead" if side == lead else "trail"
            values[f"{side}_hip_forward"] = triangular(rng, getattr(legs, f"{role}_hip"))
            values[f"{side}_knee_bend"] = triangular(rng, getattr(legs, f"{role}_knee"))
        values["spine_flexion"] += triangular(rng, legs.spine_flexion)
        values["leg_mode"] = float(mode)
        return np.array([values[n] for n in self.angle_names], dtype=np.float32)

    def _rotation_factors(self) -> list[tuple[int, bool, list[tuple[np.ndarray, str, float]]]]:
        """Each posed bone, whether it is a right-side bone (posed in the left side's convention,
        then mirrored), and its rotation as a product of axis rotations: (axis, angle name, share)."""
        rig, factors = self._rig, []
        for bones, prefix in ((rig.spine, "spine"), (rig.neck, "neck")):
            for bone, share in bones.items():
                factors.append((bone, False, [(axis, f"{prefix}_{dof}", share) for axis, dof in ((_X, "flexion"), (_Y, "side"), (_Z, "twist"))]))
        for side in ("left", "right"):
            bone = {role: pair[0 if side == "left" else 1] for role, pair in rig.limbs.items()}
            mirrored = side == "right"
            factors += [
                (bone["clavicle"], mirrored, [(-_Y, f"{side}_clavicle_raise", 1.0)]),
                (bone["upperarm"], mirrored, [(-_X, f"{side}_shoulder_forward", 1.0), (-_Y, f"{side}_shoulder_raise", 1.0),
                                              (self._arm_axis, f"{side}_shoulder_twist", 1.0)]),
                (bone["forearm"], mirrored, [(self._elbow_axis, f"{side}_elbow_bend", 1.0)]),
                (bone["thigh"], mirrored, [(-_X, f"{side}_hip_forward", 1.0), (-_Y, f"{side}_hip_side", 1.0),
                                           (self._thigh_axis, f"{side}_hip_twist", 1.0)]),
                (bone["calf"], mirrored, [(_X, f"{side}_knee_bend", 1.0)]),
            ]
        return factors

    def transforms(self, angles: np.ndarray | torch.Tensor) -> torch.Tensor:
        """(B, J, 4, 4) float32 pose parameters for (B, len(angle_names)) angle vectors; differentiable
        in the angles when they are a tensor (the body fit optimises them). Every bone's rotation is
        made at once: Rodrigues on all factors (``_rotation_factors``), three factors a bone."""
        angles = torch.as_tensor(angles, dtype=torch.float32)
        angles = angles[None] if angles.ndim == 1 else angles
        padded = torch.cat([angles, angles.new_zeros(len(angles), 1)], dim=1)  # the last column: a factor of no rotation
        theta = torch.deg2rad(padded[:, self._factor_angle] * self._factor_share)[..., None, None]  # (B, R, 3, 1, 1)
        factors = torch.eye(3) + theta.sin() * self._factor_cross + (1.0 - theta.cos()) * self._factor_cross_squared
        rotations = factors[:, :, 0] @ factors[:, :, 1] @ factors[:, :, 2]  # (B, R, 3, 3)
        mirror = torch.from_numpy(MIRROR).float()
        rotations = torch.where(self._factor_mirrored[:, None, None], mirror @ rotations @ mirror, rotations)
        blocks = torch.eye(3).expand(len(angles), self.bone_count, 3, 3).index_copy(1, self._factor_bone, rotations)
        pose = torch.zeros(len(angles), self.bone_count, 4, 4)
        pose[..., 3, 3] = 1.0
        return torch.cat([torch.cat([blocks, pose[..., :3, 3:]], dim=-1), pose[..., 3:, :]], dim=-2)
