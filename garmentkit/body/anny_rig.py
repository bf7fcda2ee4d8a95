"""anny's (MakeHuman's) rig by role: which bones are which limb, spine and neck, and their parts."""

import numpy as np

from garmentkit.body.model import Rig

#: The bone of each limb role (``.L``/``.R`` suffixes added).
LIMB_BONES = {"clavicle": "clavicle", "upperarm": "upperarm01", "forearm": "lowerarm01", "thigh": "upperleg01", "calf": "lowerleg01"}
#: Share of a spine or neck angle taken by each bone, root end first.
SPINE_BONES = {"spine05": 0.1, "spine04": 0.2, "spine03": 0.25, "spine02": 0.25, "spine01": 0.2}
NECK_BONES = {"neck01": 0.3, "neck02": 0.3, "neck03": 0.2, "head": 0.2}
_HEAD_PREFIXES = ("tongue", "oris", "levator", "special", "orbicularis", "temporalis", "oculi", "risorius")


def part_of_bone(bone: str) -> str:
    """Body part a bone of the MakeHuman/anny rig belongs to (see ``body.model.PART_NAMES``)."""
    side = "_l" if bone.endswith(".L") else "_r" if bone.endswith(".R") else ""
    base = bone.split(".")[0]
    if base in ("head", "eye", "jaw") or base.startswith(_HEAD_PREFIXES):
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


def _mirror_label(label: str) -> str:
    """The bone on the other side (``upperleg01.L`` <-> ``upperleg01.R``); central bones map to themselves."""
    if label.endswith(".L"):
        return label[:-2] + ".R"
    if label.endswith(".R"):
        return label[:-2] + ".L"
    return label


def anny_rig(labels: list[str]) -> Rig:
    """The ``Rig`` of anny's bones ``labels``."""
    index = {name: i for i, name in enumerate(labels)}
    mirror = np.array([index.get(_mirror_label(b), i) for i, b in enumerate(labels)], dtype=np.int64)
    return Rig(
        limbs={role: (index[f"{bone}.L"], index[f"{bone}.R"]) for role, bone in LIMB_BONES.items()},
        spine={index[b]: share for b, share in SPINE_BONES.items()},
        neck={index[b]: share for b, share in NECK_BONES.items()},
        mirror=mirror,
    )
