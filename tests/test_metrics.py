"""The benchmark's accuracy measures on cases with known answers."""

import torch

from garmentkit.metrics import aligned_vertex_error_mm, error_2d_percent, silhouette_iou, vertex_error_mm


def test_aligned_vertex_error_ignores_shift_and_size_but_not_shape():
    true = torch.randn(2, 50, 3, generator=torch.Generator().manual_seed(0)) * 0.2
    moved = 1.7 * true + torch.tensor([0.3, -0.1, 2.0])
    assert torch.allclose(aligned_vertex_error_mm(moved, true), torch.zeros(2), atol=1e-3)
    assert (vertex_error_mm(moved, true) > 100).all()
    bent = true.clone()
    bent[:, :, 2] += 0.01 * torch.sign(true[:, :, 0])  # a 10 mm shape change survives the alignment
    assert (aligned_vertex_error_mm(bent, true) > 5).all() and (aligned_vertex_error_mm(bent, true) < 10.5).all()


def test_silhouette_iou_of_overlapping_squares():
    a = torch.zeros(1, 10, 10, dtype=torch.bool)
    b = torch.zeros(1, 10, 10, dtype=torch.bool)
    a[0, :4, :4] = True  # 16 pixels
    b[0, 2:6, 2:6] = True  # 16 pixels, 4 shared
    assert torch.allclose(silhouette_iou(a, b), torch.tensor([4 / 28]))
    assert torch.allclose(silhouette_iou(torch.zeros(1, 3, 3), torch.zeros(1, 3, 3)), torch.ones(1))


def test_error_2d_counts_visible_vertices_as_percent_of_the_crop():
    true = torch.zeros(1, 3, 2)
    predicted = torch.tensor([[[0.2, 0.0], [0.0, 0.0], [5.0, 5.0]]])  # 0.2 units = 10 % of the 2-unit side
    visible = torch.tensor([[True, True, False]])
    assert torch.allclose(error_2d_percent(predicted, true, visible), torch.tensor([5.0]))
