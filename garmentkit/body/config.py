"""The ``body`` config section: which registered body model to use."""

from dataclasses import dataclass


@dataclass
class BodyConfig:
    """Which registered body model to use."""

    model: str = "anny"  # registered body_model plugin
