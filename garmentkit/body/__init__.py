"""Body models. Everything else talks to the body only through ``BodyModel``."""

from garmentkit.body.model import BodyModel, BodyState, load_body_model

__all__ = ["BodyModel", "BodyState", "load_body_model"]
