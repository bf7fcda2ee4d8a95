"""``EdgeEnds``: the differences across a mesh's edges equal advanced indexing's, values and gradients,
for one set of per-vertex values and for a batch."""

import torch

from garmentkit.retargeting.edges import EdgeEnds


def test_edge_differences_equal_indexing_with_their_gradients():
    generator = torch.Generator().manual_seed(0)
    edges = torch.randint(0, 50, (120, 2), generator=generator)
    ends = EdgeEnds(edges.numpy())
    for shape in ((50, 3), (4, 50, 3)):
        values = torch.randn(*shape, generator=generator, requires_grad=True)
        weights = torch.randn(*shape[:-2], 120, 3, generator=generator)
        ours = ends.differences(values)
        reference = values[..., edges[:, 1], :] - values[..., edges[:, 0], :]
        assert ours.shape == reference.shape and torch.allclose(ours, reference)
        (gradient,) = torch.autograd.grad((ours * weights).sum(), values)
        (expected,) = torch.autograd.grad((reference * weights).sum(), values)
        assert torch.allclose(gradient, expected, atol=1e-6)
