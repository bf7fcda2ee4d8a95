"""Weak-perspective cameras for synthetic samples, with upper-body framings (body shapes come from
``BodyModel.sample_shape``, poses from ``body.poses``).

Every sampler draws from a ``numpy.random.Generator`` it is given, so a sample is a pure function of
its seed. Distributions come from the ``synth`` config section (``config_schema.SynthConfig``).
"""

import numpy as np

from garmentkit.body.poses import triangular


class CameraSampler:
    """Weak-perspective cameras (``garmentkit.camera``): yaw over the full circle, natural pitch and
    roll, scale and translation framing the person the way the image front end crops it (a square
    around the person's box, its longer side times ``detect.crop_padding``), with a little jitter.

    Upper-body framings (a share ``upper_body_share`` of the cameras): the person is seen in a photo
    whose bottom edge cuts the torso at ``upper_body_cut`` (0 at the shoulders, 1 at the hips, in
    image height). The front end only sees what lies above that edge (``PosePass.extent``: seen
    keypoints and person mask, both stopping at the photo's edge), so the crop is the same square
    around the person's part above the cut, reaching below it by the padding; there the crop is
    outside the photo and empty (``SampleGenerator`` blanks the masks and hides the keypoints).
    """

    def __init__(self, cfg, crop_padding: float) -> None:
        self.cfg = cfg
        self.crop_padding = crop_padding

    def sample_euler(self, rng: np.random.Generator) -> np.ndarray:
        """(3,) yaw, pitch, roll in radians."""
        cfg = self.cfg
        degrees = [rng.uniform(*cfg.yaw), triangular(rng, cfg.pitch), triangular(rng, cfg.roll)]
        return np.radians(degrees).astype(np.float32)

    def jitter(self, rng: np.random.Generator) -> tuple[float, np.ndarray]:
        """The framing's random part: a scale factor and a (2,) shift in normalised crop units."""
        cfg = self.cfg
        factor = 1.0 + rng.uniform(-cfg.scale_jitter, cfg.scale_jitter)
        return factor, rng.uniform(-cfg.shift_jitter, cfg.shift_jitter, size=2)

    def place(self, extent: np.ndarray, factor: float, shift: np.ndarray) -> tuple[np.ndarray, float]:
        """Translation (2,) and scale for a person whose unit-scale projection spans ``extent``
        (x0, y0, x1, y1): the crop side [-1, 1] covers its longer side times the padding (and
        ``factor``), centred on it (plus ``shift``), like ``frontend.crop.square_around``."""
        centre = np.array([(extent[0] + extent[2]) / 2, (extent[1] + extent[3]) / 2])
        side = max(extent[2] - extent[0], extent[3] - extent[1]) * self.crop_padding
        scale = 2.0 / side * factor
        return (-scale * centre + shift).astype(np.float32), float(scale)

    def frame(self, rng: np.random.Generator, extent: np.ndarray) -> tuple[np.ndarray, float]:
        """``place`` with a ``jitter`` drawn from ``rng``."""
        return self.place(extent, *self.jitter(rng))

    def upper_body_cut(self, rng: np.random.Generator) -> float | None:
        """Where an upper-body framing's photo ends, as a fraction from the shoulders (0) to the hips
        (1), or None for a full-body framing. Draws nothing when ``upper_body_share`` is 0 (every
        random stream stays as without upper-body framings), else always two numbers."""
        share = self.cfg.upper_body_share
        if share <= 0:
            return None
        upper = rng.uniform() < share
        fraction = float(rng.uniform(*self.cfg.upper_body_cut))
        return fraction if upper else None

    @staticmethod
    def cut_extent(points: np.ndarray, cut: float) -> np.ndarray | None:
        """(x0, y0, x1, y1) of the (N, 2) camera-plane ``points`` (x right, y down) above the line
        y = ``cut``, its bottom on that line: the person's box in a photo ending there (the person
        mask reaches the photo's edge). None if no point lies above it."""
        above = points[points[:, 1] < cut]
        if len(above) == 0:
            return None
        return np.array([above[:, 0].min(), above[:, 1].min(), above[:, 0].max(), cut], dtype=points.dtype)
