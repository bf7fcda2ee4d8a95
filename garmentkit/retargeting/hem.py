"""The garment's length below its waist, a refinement parameter: a top tucked into trousers or cut
short, a dress shorter than the template, seen in the photo as a hem well above the template's.

The CRNet basis holds the deformations of the synthetic data, where every garment keeps its
template's length, so no combination of it moves a hem up by a hand's width; and the rigidity term
would fight one that did. ``HemLength`` scales the height of the garment's body vertices (not the
sleeves) below a pivot towards it, by one factor that refinement fits to the silhouette.
"""

import numpy as np
import torch
from torch import nn

from garmentkit.garment.bundle import GarmentBundle

#: The pivot's height between the lowest and highest body vertex of the (deformed) garment.
PIVOT_HEIGHT = 0.5
#: Canonical body frame axis that points up.
UP = 2


class HemLength(nn.Module):
    """One factor, ``shortest``..``longest`` (1 at the start), on the height below the pivot of the
    garment's body (non-sleeve) vertices; ``forward`` maps a (B, M, 3) ΔM to the ΔM of the garment
    so shortened (or lengthened)."""

    def __init__(self, bundle: GarmentBundle, shortest: float, longest: float) -> None:
        super().__init__()
        self.shortest, self.longest = float(shortest), float(longest)
        body = ~bundle.binding.sleeve_vertices()  # the sleeves are never scaled
        self.register_buffer("body", torch.from_numpy(body))
        self.register_buffer("template", torch.from_numpy(bundle.vertices.astype(np.float32)))
        share = (1.0 - self.shortest) / (self.longest - self.shortest)
        self.logit = nn.Parameter(torch.tensor(float(np.log(share / (1.0 - share)))))

    @property
    def factor(self) -> torch.Tensor:
        return self.shortest + (self.longest - self.shortest) * torch.sigmoid(self.logit)

    def forward(self, delta: torch.Tensor) -> torch.Tensor:
        vertices = self.template + delta
        height = vertices[..., UP]
        body = height[:, self.body]
        low, high = body.min(dim=1, keepdim=True).values, body.max(dim=1, keepdim=True).values
        pivot = (low + PIVOT_HEIGHT * (high - low)).detach()
        below = self.body & (height < pivot)
        rise = torch.where(below, (self.factor - 1.0) * (height - pivot), torch.zeros_like(height))
        return torch.cat([delta[..., :UP], (delta[..., UP] + rise)[..., None], delta[..., UP + 1:]], dim=-1)
