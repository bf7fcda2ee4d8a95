"""How a synthetic photo frames its person: the camera that sees a posed person the way the image
front end crops a photo (``CameraSampler``), and which keypoints that photo shows. Shared by the
garment samples (``synth.sample``), the benchmark's clips and the universal model's body-only samples."""

import numpy as np
import torch

from garmentkit import body2d
from garmentkit.camera import Camera, to_camera
from garmentkit.synth.samplers import CameraSampler


class PersonFramer:
    """Cameras framing a person (``cameras``) in a square crop of ``resolution`` pixels."""

    def __init__(self, cameras: CameraSampler, resolution: int) -> None:
        self.cameras, self.resolution = cameras, resolution
        self._shoulders = [body2d.KP[n] for n in ("left_shoulder", "right_shoulder")]
        self._hips = [body2d.KP[n] for n in ("left_hip", "right_hip")]

    def frame(self, rng: np.random.Generator, points: np.ndarray, keypoints: np.ndarray) -> tuple[Camera, float | None]:
        """A camera seeing ``points`` (the person: body and garment) framed like the detector's crop,
        and for an upper-body framing the photo's bottom edge (normalised crop y), else None.

        Draws: Euler angles, framing jitter, then (if ``upper_body_share`` > 0) the framing choice,
        so full-body samples are the same as without upper-body framings. The cut lies at the drawn
        fraction from the shoulders' to the hips' image height (``keypoints``: ``KEYPOINT_NAMES``)."""
        euler = torch.from_numpy(self.cameras.sample_euler(rng))[None]
        unit = Camera(euler, torch.zeros(1, 2), torch.ones(1))
        seen = to_camera(torch.from_numpy(points)[None], unit)[0, :, :2].numpy()
        factor, shift = self.cameras.jitter(rng)
        fraction = self.cameras.upper_body_cut(rng)
        extent, cut = np.concatenate([seen.min(0), seen.max(0)]), None
        if fraction is not None:
            joints = to_camera(torch.from_numpy(keypoints)[None], unit)[0, :, 1].numpy()
            shoulder, hip = float(joints[self._shoulders].mean()), float(joints[self._hips].mean())
            line = shoulder + fraction * (hip - shoulder)
            upper = self.cameras.cut_extent(seen, line) if hip > shoulder else None
            if upper is not None:  # else (hips not below the shoulders in the image: not seen so far) full body
                extent, cut = upper, line
        translation, scale = self.cameras.place(extent, factor, shift)
        cut_y = None if cut is None else float(scale * cut + translation[1])
        return Camera(euler, torch.from_numpy(translation)[None], torch.tensor([scale])), cut_y

    def keypoint_visibility(self, pixels: np.ndarray, cut_px: float | None) -> np.ndarray:
        """(K,) the detector-convention score (``body2d``'s one visibility rule): 1 for keypoints in
        the photo (inside the crop and above the photo's bottom edge ``cut_px``, if any), else 0.
        Self-occlusion does not count: the detector scores an occluded keypoint as there."""
        in_photo = ((pixels >= 0) & (pixels < self.resolution)).all(axis=1)
        if cut_px is not None:
            in_photo &= pixels[:, 1] < cut_px
        return in_photo.astype(np.float32)
