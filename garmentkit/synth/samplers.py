"""Random body shapes, natural body poses and weak-perspective cameras for synthetic samples.

Every sampler draws from a ``numpy.random.Generator`` it is given, so a sample is a pure function of
its seed. Distributions come from the ``synth`` config section (``conf/synth/default.yaml``).

Pose (anny's ``local-ref`` parameterization, shared DESIGN.md section 3): each entry of the
``(B, 104, 4, 4)`` pose is a rotation about world-aligned axes at the bone's head, applied in the
frame its parent carries; identity is the A-pose. Angles are drawn per degree of freedom from a
triangular distribution ``[min, mode, max]`` (degrees, relative to the A-pose), the left and right
limbs independently; the right side's rotations are the mirror images of left-side ones. Global
orientation stays in the camera (its yaw covers the full circle), so the body, and so ``ΔM``, is
always in the canonical frame.
"""

import math
import types
import numpy as np
import torch

from garmentkit.body.model import BodyModel
from garmentkit.errors import ConfigError

#: Mirror across the body's sagittal plane (x -> -x).
MIRROR = np.diag([-1.0, 1.0, 1.0])
_X, _Y, _Z = np.eye(3)
#: Share of a spine or neck angle taken by each bone, root end first.
SPINE_BONES = {"spine05": 0.1, "spine04": 0.2, "spine03": 0.25, "spine02": 0.25, "spine01": 0.2}
NECK_BONES = {"neck01": 0.3, "neck02": 0.3, "neck03": 0.2, "head": 0.2}
ARM_MODES = ("down", "out", "raised")
LEG_MODES = ("standing", "walking", "crouching")
TRUNK_DOFS = ("spine_flexion", "spine_side", "spine_twist", "neck_flexion", "neck_side", "neck_twist")
ARM_DOFS = ("clavicle_raise", "shoulder_raise", "shoulder_forward", "shoulder_twist", "elbow_bend")
#: Arm angles whose ranges depend on the arm's mode (the others are shared by all modes).
ARM_MODE_DOFS = ("shoulder_raise", "shoulder_forward", "elbow_bend")
LEG_DOFS = ("hip_forward", "hip_side", "hip_twist", "knee_bend")


def axis_rotation(axis: np.ndarray, degrees: float) -> np.ndarray:
    """(3, 3) rotation by ``degrees`` about the unit ``axis`` (right-handed)."""
    x, y, z = axis / np.linalg.norm(axis)
    cross = np.array([[0.0, -z, y], [z, 0.0, -x], [-y, x, 0.0]])
    angle = math.radians(degrees)
    return np.eye(3) + math.sin(angle) * cross + (1.0 - math.cos(angle)) * cross @ cross


def triangular(rng: np.random.Generator, spec: list[float]) -> float:
    """One draw from a ``[min, mode, max]`` triangular distribution (a point when min == max)."""
    low, mode, high = spec
    return float(low) if high <= low else float(rng.triangular(low, mode, high))


class ShapeSampler:
    """Adult bodies of both genders: anny's age-conditioned Beta distributions (calibrated on WHO
    data), widened by a share of uniform draws so heights and weights cover their whole range."""

    def __init__(self, body: BodyModel, cfg) -> None:
        if body.name != "anny":
            raise ConfigError(f"synth: the shape sampler knows anny's phenotypes, not body model '{body.name}'")
        from anny.shape_distribution import SimpleShapeDistribution

        model = types.SimpleNamespace(dtype=torch.float64, device=torch.device("cpu"), phenotype_labels=body.shape_names)
        self._dist = SimpleShapeDistribution(model)
        self.cfg = cfg
        self.names = list(body.shape_names)

    def _beta(self, rng: np.random.Generator, name: str, male: bool, age: float) -> float:
        group = "boys" if male else "girls"
        dist = getattr(self._dist, f"{group}_conditional_{name}_distribution")
        alpha, beta = (float(v) for v in dist.get_distribution_params(torch.tensor([age], dtype=torch.float64)))
        return float(rng.beta(alpha, beta))

    def sample(self, rng: np.random.Generator) -> np.ndarray:
        """(S,) float32 shape vector in ``body.shape_names`` order."""
        cfg = self.cfg
        years = rng.uniform(*cfg.age_years)
        age = float(self._dist.morphological_age_mapping.morphological_to_anny_age(torch.tensor([years], dtype=torch.float64))[0])
        gender = rng.uniform(*cfg.gender)  # anny: 0 male, 1 female
        values = {"age": age, "gender": gender}
        wide = rng.uniform() < cfg.uniform_fraction
        for name in ("height", "weight", "muscle", "proportions"):
            values[name] = rng.uniform() if wide else self._beta(rng, name, gender <= 0.5, age)
        values["height"] = float(np.clip(values["height"], *cfg.height))
        values["weight"] = float(np.clip(values["weight"], *cfg.weight))
        return np.array([values[n] for n in self.names], dtype=np.float32)


class PoseSampler:
    """Natural poses as ``(B, J, 4, 4)`` anny pose parameters, from per-joint angle ranges.

    ``sample`` returns the drawn angles (a flat vector, names in ``angle_names``); ``transforms``
    turns angles into pose parameters, so a stored sample's body can be rebuilt exactly.
    """

    angle_names: tuple[str, ...] = (
        *TRUNK_DOFS, *(f"{side}_{dof}" for side in ("left", "right") for dof in ARM_DOFS + LEG_DOFS),
        "left_arm_mode", "right_arm_mode", "leg_mode",
    )

    def __init__(self, body: BodyModel, cfg) -> None:
        self.cfg = cfg
        labels = list(body.bone_labels)
        self.bone_count = len(labels)
        missing = [b for b in ("upperarm01.L", "lowerarm01.L", "upperleg01.L", "lowerleg01.L", "clavicle.L", *SPINE_BONES, *NECK_BONES) if b not in labels]
        if missing:
            raise ConfigError(f"synth: the pose sampler needs anny's rig; body model '{body.name}' lacks bones {missing}")
        index = {name: i for i, name in enumerate(labels)}
        self._index = index
        #: (left, right) bone index of each rotated limb bone.
        self._limbs = {name: (index[f"{name}.L"], index[f"{name}.R"]) for name in ("clavicle", "upperarm01", "lowerarm01", "upperleg01", "lowerleg01")}
        joints = dict(zip(labels, body.rest_joints))
        upper_arm = joints["lowerarm01.L"] - joints["upperarm01.L"]
        self._arm_axis = upper_arm / np.linalg.norm(upper_arm)
        self._elbow_axis = np.cross(self._arm_axis, -_Y)  # positive bend brings the forearm forward
        thigh = joints["lowerleg01.L"] - joints["upperleg01.L"]
        self._thigh_axis = thigh / np.linalg.norm(thigh)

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

    def _side(self, angles: dict[str, float], side: str) -> dict[int, np.ndarray]:
        """Left-side-convention rotations of one side's bones, by bone index."""
        a = {dof: angles[f"{side}_{dof}"] for dof in ARM_DOFS + LEG_DOFS}
        shoulder = (axis_rotation(-_X, a["shoulder_forward"]) @ axis_rotation(-_Y, a["shoulder_raise"])
                    @ axis_rotation(self._arm_axis, a["shoulder_twist"]))
        hip = axis_rotation(-_X, a["hip_forward"]) @ axis_rotation(-_Y, a["hip_side"]) @ axis_rotation(self._thigh_axis, a["hip_twist"])
        bone = {name: pair[0 if side == "left" else 1] for name, pair in self._limbs.items()}
        return {
            bone["clavicle"]: axis_rotation(-_Y, a["clavicle_raise"]),
            bone["upperarm01"]: shoulder,
            bone["lowerarm01"]: axis_rotation(self._elbow_axis, a["elbow_bend"]),
            bone["upperleg01"]: hip,
            bone["lowerleg01"]: axis_rotation(_X, a["knee_bend"]),
        }

    def transforms(self, angles: np.ndarray) -> torch.Tensor:
        """(B, J, 4, 4) float32 pose parameters for (B, len(angle_names)) angle vectors."""
        angles = np.atleast_2d(angles)
        pose = np.tile(np.eye(4, dtype=np.float32), (len(angles), self.bone_count, 1, 1))
        for b, row in enumerate(angles):
            named = dict(zip(self.angle_names, row.tolist()))
            for bones, prefix in ((SPINE_BONES, "spine"), (NECK_BONES, "neck")):
                for bone, share in bones.items():
                    rot = (axis_rotation(_X, share * named[f"{prefix}_flexion"])
                           @ axis_rotation(_Y, share * named[f"{prefix}_side"])
                           @ axis_rotation(_Z, share * named[f"{prefix}_twist"]))
                    pose[b, self._index[bone], :3, :3] = rot
            for side in ("left", "right"):
                for bone, rot in self._side(named, side).items():
                    pose[b, bone, :3, :3] = rot if side == "left" else MIRROR @ rot @ MIRROR
        return torch.from_numpy(pose)


class CameraSampler:
    """Weak-perspective cameras (``garmentkit.camera``): yaw over the full circle, natural pitch and
    roll, scale and translation framing the person the way the image front end crops it (a square
    around the person's box, its longer side times ``detect.crop_padding``), with a little jitter."""

    def __init__(self, cfg, crop_padding: float) -> None:
        self.cfg = cfg
        self.crop_padding = crop_padding

    def sample_euler(self, rng: np.random.Generator) -> np.ndarray:
        """(3,) yaw, pitch, roll in radians."""
        cfg = self.cfg
        degrees = [rng.uniform(*cfg.yaw), triangular(rng, cfg.pitch), triangular(rng, cfg.roll)]
        return np.radians(degrees).astype(np.float32)

    def frame(self, rng: np.random.Generator, extent: np.ndarray) -> tuple[np.ndarray, float]:
        """Translation (2,) and scale for a person whose unit-scale projection spans ``extent``
        (x0, y0, x1, y1): the crop side [-1, 1] covers its longer side times the padding."""
        cfg = self.cfg
        centre = np.array([(extent[0] + extent[2]) / 2, (extent[1] + extent[3]) / 2])
        side = max(extent[2] - extent[0], extent[3] - extent[1]) * self.crop_padding
        scale = 2.0 / side * (1.0 + rng.uniform(-cfg.scale_jitter, cfg.scale_jitter))
        shift = rng.uniform(-cfg.shift_jitter, cfg.shift_jitter, size=2)
        return (-scale * centre + shift).astype(np.float32), float(scale)
