"""Adam for the few small tensors that per-photo fitting optimises, without ``torch.optim``.

Every ``torch.optim`` optimizer imports ``torch._dynamo`` (and sympy with it) on first use: 1.9 s of
a fresh ``garmentkit retarget`` process's 9-11 s (``python -X importtime``), more than the photo's
whole fit. This calls the kernel ``torch.optim.Adam(fused=True)`` runs (``torch._fused_adam_``, one
pass over every tensor: twice as fast as the update written out in tensor operations on the
heads' 450k weights) without that import; ``tests/test_adam.py`` holds it equal to
``torch.optim.Adam``. Training keeps ``torch.optim``.
"""

from collections.abc import Iterable

import torch


class Adam:
    """Adam (no weight decay) over parameter groups, each ``(tensors, lr)``; ``step(scale)``
    multiplies every group's lr by ``scale`` (a schedule)."""

    def __init__(self, groups: Iterable[tuple[Iterable[torch.Tensor], float]], betas: tuple[float, float] = (0.9, 0.999),
                 eps: float = 1e-8) -> None:
        self.groups = [(list(tensors), float(lr)) for tensors, lr in groups]
        self.betas, self.eps = betas, eps
        self.moments: dict[torch.Tensor, tuple[torch.Tensor, torch.Tensor, torch.Tensor]] = {}

    def zero_grad(self) -> None:
        for tensors, _ in self.groups:
            for tensor in tensors:
                tensor.grad = None

    @torch.no_grad()
    def step(self, scale: float = 1.0) -> None:
        """One update of every tensor that has a gradient."""
        for tensors, lr in self.groups:
            tensors = [t for t in tensors if t.grad is not None]
            if not tensors:
                continue
            for t in tensors:
                if t not in self.moments:
                    self.moments[t] = (torch.zeros_like(t), torch.zeros_like(t), torch.zeros((), dtype=torch.float32))
            means, squares, steps = zip(*(self.moments[t] for t in tensors))
            torch._foreach_add_(steps, 1)
            torch._fused_adam_(tensors, [t.grad for t in tensors], means, squares, [], steps, lr=lr * scale,
                               beta1=self.betas[0], beta2=self.betas[1], weight_decay=0.0, eps=self.eps,
                               amsgrad=False, maximize=False)
