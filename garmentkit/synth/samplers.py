"""Random body shapes and weak-perspective cameras for synthetic samples (poses: ``body.poses``).

Every sampler draws from a ``numpy.random.Generator`` it is given, so a sample is a pure function of
its seed. Distributions come from the ``synth`` config section (``config_schema.SynthConfig``).
"""

import numpy as np

from garmentkit.body.model import BodyModel
from garmentkit.body.poses import triangular


class ShapeSampler:
    """Adult bodies from the body model's own shape prior (``BodyModel.sample_shape``)."""

    def __init__(self, body: BodyModel, cfg) -> None:
        self.body, self.cfg = body, cfg

    def sample(self, rng: np.random.Generator) -> np.ndarray:
        """(S,) float32 shape vector in ``body.shape_names`` order."""
        return self.body.sample_shape(rng, self.cfg)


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
