"""Typed config of the evaluate stage (``evaluate``)."""

from dataclasses import dataclass


@dataclass
class EvaluateConfig:
    """``garmentkit evaluate``: held-out synthetic shards always; real photos when a folder is given."""

    real_images: str = ""  # photos never trained on: mean L_c and L_d of the run on them ("": none)
