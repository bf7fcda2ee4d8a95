"""Body models. Everything else talks to the body only through ``BodyModel``."""

from garmentkit.body.model import BodyModel, BodyState, Rig

__all__ = ["BodyModel", "BodyState", "Rig"]
