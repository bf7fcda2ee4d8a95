"""``garmentkit.adam.Adam`` (per-photo fitting's optimizer) updates exactly as ``torch.optim.Adam``."""

import torch

from garmentkit.adam import Adam


def _tensors(seed: int) -> list[torch.Tensor]:
    generator = torch.Generator().manual_seed(seed)
    return [torch.randn(shape, generator=generator).requires_grad_() for shape in ((7, 3), (5,), (2, 4, 3))]


def _steps(optimizer, tensors: list[torch.Tensor], steps: int, **step_kwargs) -> None:
    for step in range(steps):
        optimizer.zero_grad()
        sum(((t * (step + 1)).sin() * t).sum() for t in tensors[:2]).backward()  # the third gets no gradient
        optimizer.step(**step_kwargs)


def test_it_updates_every_group_as_torch_adam_does_and_skips_tensors_without_a_gradient():
    ours, theirs = _tensors(0), _tensors(0)
    _steps(Adam([(ours[:1], 1e-2), (ours[1:], 3e-3)]), ours, 6)
    _steps(torch.optim.Adam([{"params": theirs[:1], "lr": 1e-2}, {"params": theirs[1:], "lr": 3e-3}]), theirs, 6)
    for a, b in zip(ours, theirs):
        torch.testing.assert_close(a, b, rtol=1e-6, atol=1e-7)
    assert torch.equal(ours[2], _tensors(0)[2])  # no gradient, no step


def test_the_step_scale_multiplies_every_lr():
    halved, full = _tensors(1), _tensors(1)
    _steps(Adam([(halved, 2e-2)]), halved, 4, scale=0.5)
    _steps(Adam([(full, 1e-2)]), full, 4)
    for a, b in zip(halved, full):
        torch.testing.assert_close(a, b)
    assert not torch.equal(full[0], _tensors(1)[0])
