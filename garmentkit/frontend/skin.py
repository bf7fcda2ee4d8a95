"""A per-photo skin-colour model seeded from the face and the hands."""

import cv2
import numpy as np

from garmentkit.body2d import KP
from garmentkit.frontend.colour import Gaussian, fit
from garmentkit.frontend.parts import hand_centre, point

#: Generic skin in 8-bit Lab (light to dark skin tones; lightness varies most), worth 20 seed pixels.
PRIOR = Gaussian(mean=np.array([160.0, 145.0, 154.0]), cov=np.diag([45.0**2, 7.0**2, 8.0**2]), count=20)
SEEN = 0.5
#: Seed pixels must look like skin at all: within this squared distance of the prior and not too dark.
SEED_GATE = 11.3
MIN_SEED_LIGHTNESS = 40


def seed_mask(keypoints: np.ndarray, visibility: np.ndarray, person: np.ndarray) -> np.ndarray:
    """Pixels of the face (around the nose) and of seen hands, inside the person mask."""
    seeds = np.zeros(person.shape, np.uint8)
    eyes = np.linalg.norm(point(keypoints, "left_eye") - point(keypoints, "right_eye"))
    ears = np.linalg.norm(point(keypoints, "left_ear") - point(keypoints, "right_ear"))
    face_radius = max(0.7 * eyes, 0.35 * ears, 2.0)
    if visibility[KP["nose"]] >= SEEN:
        nose = point(keypoints, "nose")
        cv2.circle(seeds, tuple(int(round(v)) for v in nose), int(round(face_radius)), 1, -1)
    for side in ("left", "right"):
        if min(visibility[KP[f"{side}_wrist"]], visibility[KP[f"{side}_elbow"]]) < SEEN:
            continue
        forearm = np.linalg.norm(point(keypoints, f"{side}_wrist") - point(keypoints, f"{side}_elbow"))
        centre = hand_centre(keypoints, side)
        cv2.circle(seeds, tuple(int(round(v)) for v in centre), int(round(max(0.12 * forearm, 1.0))), 1, -1)
    return (seeds > 0) & person


def skin_model(lab: np.ndarray, seeds: np.ndarray) -> Gaussian:
    """The skin Gaussian of this photo: the seed pixels' colours blended with the generic prior."""
    samples = lab[seeds]
    samples = samples[(PRIOR.distance2(samples) < SEED_GATE) & (samples[:, 0] >= MIN_SEED_LIGHTNESS)]
    model = fit(samples, prior=PRIOR)
    model.cov[0, 0] *= 2.0  # shading changes lightness far more than chroma
    return model
