"""The universal model's input, one function per side and one encoding for both: a person's
``Body2D`` as its seen keypoints (normalised crop coordinates [-1, 1], zero where not seen, and
the seen flags: ``body2d.seen``, the rule CRNet's input uses) and its person mask averaged down to
``mask_size`` pixels (area averaging on both sides: ``cv2.INTER_AREA`` for photos, average pooling
for the rendered samples)."""

import cv2
import numpy as np
import torch
import torch.nn.functional as F

from garmentkit import body2d


def keypoint_vector(uv: torch.Tensor, seen: torch.Tensor) -> torch.Tensor:
    """(B, 3K): the (B, K, 2) keypoints where seen (zero elsewhere), then the (B, K) seen flags."""
    seen = seen.to(uv)
    return torch.cat([(uv * seen[..., None]).flatten(1), seen], dim=1)


def pooled_mask(mask: torch.Tensor, mask_size: int) -> torch.Tensor:
    """(B, 1, m, m) share of each cell covered by the (B, R, R) mask (R a multiple of m)."""
    return F.avg_pool2d(mask.to(torch.float32)[:, None], mask.shape[-1] // mask_size)


def of_body(body: body2d.Body2D, mask_size: int) -> tuple[torch.Tensor, torch.Tensor]:
    """A photo's ``Body2D`` as the model's two inputs: (1, 3K) keypoint vector, (1, 1, m, m) mask."""
    uv = torch.from_numpy(body.keypoints * (2.0 / body.size) - 1.0).float()[None]
    seen = torch.from_numpy(body2d.seen(body))[None]
    if body.person_mask is None:
        mask = np.zeros((mask_size, mask_size), np.float32)
    else:
        mask = cv2.resize(body.person_mask.astype(np.float32), (mask_size, mask_size), interpolation=cv2.INTER_AREA)
    return keypoint_vector(uv, seen), torch.from_numpy(mask)[None, None]
