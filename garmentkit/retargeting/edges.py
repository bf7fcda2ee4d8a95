"""Differences across a mesh's edges, which refinement's rigidity and smoothness terms take every step."""

import numpy as np
import torch


class EdgeEnds:
    """The two end vertices of each of a mesh's E edges (E, 2). ``differences`` gathers with
    ``index_select`` on rows: forward and backward (``index_add`` on rows) 1.4x faster on CPU than
    advanced indexing (0.40 against 0.55 ms for the dress's 21,060 edges)."""

    def __init__(self, edges: np.ndarray | torch.Tensor) -> None:
        edges = torch.as_tensor(np.asarray(edges), dtype=torch.long)
        self.first, self.second = edges[:, 0].contiguous(), edges[:, 1].contiguous()

    def __len__(self) -> int:
        return len(self.first)

    def differences(self, values: torch.Tensor) -> torch.Tensor:
        """(..., E, C) the second end's value minus the first's, of per-vertex values (M, C) or (B, M, C)."""
        count, channels = values.shape[-2:]
        rows = values.reshape(-1, channels)
        shift = torch.arange(0, rows.shape[0], count)[:, None]  # each batch row's first vertex
        first, second = (shift + self.first).reshape(-1), (shift + self.second).reshape(-1)
        return (rows.index_select(0, second) - rows.index_select(0, first)).reshape(*values.shape[:-2], len(self), channels)
