"""A small free deformation, a refinement parameter: per-vertex offsets on top of CRNet's ΔM, kept
smooth (each offset near its neighbours' mean) so that they bend the garment towards the photo's
silhouette (a side narrowed onto an arm held at the body, a skirt's flare) without the noise that
free vertices would fit to a mask's ragged edge. The basis alone moves only within the synthetic
data's deformations."""

import numpy as np
import torch
from torch import nn

from garmentkit.retargeting.edges import EdgeEnds


class FreeOffsets(nn.Module):
    """(M, 3) offsets, zero at the start; ``forward`` adds them to a (B, M, 3) ΔM. ``roughness``:
    the mean squared difference of the offsets across an edge, in units of the mean edge length
    ``edge_length`` (metres) of the template; ``size``: their mean squared length in those units."""

    def __init__(self, vertex_count: int, edges: np.ndarray, edge_length: float) -> None:
        super().__init__()
        self.offsets = nn.Parameter(torch.zeros(vertex_count, 3))
        self.edges = EdgeEnds(edges)
        self.edge_length = float(edge_length)

    def forward(self, delta: torch.Tensor) -> torch.Tensor:
        return delta + self.offsets

    def roughness(self) -> torch.Tensor:
        return self.edges.differences(self.offsets).square().sum(dim=-1).mean() / self.edge_length**2

    def size(self) -> torch.Tensor:
        return self.offsets.square().sum(dim=-1).mean() / self.edge_length**2
