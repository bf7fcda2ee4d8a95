"""Training throughput, latency and size of CRNet presets on this CPU (synthetic random inputs).

Usage: ``.venv/bin/python scripts/benchmark_crnet.py [--presets default paper literal128] [--threads 2]
[--repeats 8] [--seconds 2]``

Per preset (``garmentkit.model.config.PRESETS``, built for the 5,038-vertex T-shirt with a random
64-component basis where the head needs one) it reports: training samples/s (batch 32, forward +
L_s + backward + Adam step; the best of ``--repeats`` timed runs of about ``--seconds`` each, after
two warm-up steps, since the machine may be shared), forward latency of one image (eval mode, no
grad, the fastest call over about ``--seconds``, for the same reason), parameter count, and the
size of the state dict (buffers included) saved with safetensors in fp32 and fp16. Prints a
Markdown table and the load average.
"""

import argparse
import os
import tempfile
import time
from pathlib import Path

import numpy as np
import torch
from safetensors.torch import save_file

from garmentkit import body2d
from garmentkit.model.basis import DeformationBasis
from garmentkit.model.config import PRESETS, LossConfig, preset
from garmentkit.model.crnet import CRNet
from garmentkit.model.losses import supervised_loss

VERTICES = 5038
BATCH = 32


def build(name: str) -> CRNet:
    cfg = preset(name)
    basis = None
    if cfg.head == "basis":
        rng = np.random.default_rng(0)
        components = np.linalg.qr(rng.normal(size=(VERTICES * 3, cfg.basis_size)))[0].T * 0.05
        basis = DeformationBasis(np.zeros(VERTICES * 3, np.float32), components.astype(np.float32), np.zeros(cfg.basis_size))
    return CRNet(cfg, VERTICES, basis)


def train_rate(net: CRNet, repeats: int, seconds: float) -> float:
    """Best samples/s over ``repeats`` timed runs of whole training steps."""
    size = net.input_shape[-1]
    s = torch.rand(BATCH, body2d.CHANNELS, size, size)
    delta = torch.randn(BATCH, VERTICES, 3) * 0.05
    camera = torch.cat([torch.rand(BATCH, 1) * 6 - 3, torch.randn(BATCH, 4) * 0.1, torch.ones(BATCH, 1)], dim=1)
    cfg = LossConfig()
    optimizer = torch.optim.Adam(net.parameters(), lr=1e-4)
    net.train()

    def step() -> None:
        pred = net(s)
        coefficients = net.deformation_head.coefficients_of(delta) if pred.coefficients is not None else None
        loss = supervised_loss(pred, delta, camera, cfg, coefficients)["total"]
        optimizer.zero_grad(set_to_none=True)
        loss.backward()
        optimizer.step()

    step(), step()
    rates = []
    for _ in range(repeats):
        steps, start = 0, time.perf_counter()
        while steps == 0 or time.perf_counter() - start < seconds:
            step()
            steps += 1
        rates.append(steps * BATCH / (time.perf_counter() - start))
    return max(rates)


def forward_ms(net: CRNet, seconds: float) -> float:
    """Fastest single-image forward pass (ms) over ``seconds`` of calls (at least 10)."""
    size = net.input_shape[-1]
    s = torch.rand(1, body2d.CHANNELS, size, size)
    net.eval()
    times = []
    with torch.no_grad():
        net(s), net(s)
        begin = time.perf_counter()
        while len(times) < 10 or time.perf_counter() - begin < seconds:
            start = time.perf_counter()
            net(s)
            times.append(time.perf_counter() - start)
    return 1000 * min(times)


def checkpoint_mb(net: CRNet, dtype: torch.dtype) -> float:
    with tempfile.TemporaryDirectory() as folder:
        path = Path(folder) / "model.safetensors"
        tensors = {k: (v.to(dtype) if v.is_floating_point() else v).contiguous() for k, v in net.state_dict().items()}
        save_file(tensors, str(path))
        return path.stat().st_size / 1e6


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--presets", nargs="+", default=list(PRESETS), choices=list(PRESETS))
    parser.add_argument("--threads", type=int, default=2)
    parser.add_argument("--repeats", type=int, default=8)
    parser.add_argument("--seconds", type=float, default=2.0)
    args = parser.parse_args()
    torch.set_num_threads(args.threads)
    torch.manual_seed(0)
    rows = []
    load_before = os.getloadavg()[0]
    for name in args.presets:
        net = build(name)
        cfg = preset(name)
        params = sum(p.numel() for p in net.parameters())
        rows.append((name, cfg.resolution, train_rate(net, args.repeats, args.seconds), forward_ms(net, args.seconds), params,
                     checkpoint_mb(net, torch.float32), checkpoint_mb(net, torch.float16)))
    print(f"torch {torch.__version__}, {args.threads} threads, batch {BATCH}, M = {VERTICES}, "
          f"load average {load_before:.2f} before, {os.getloadavg()[0]:.2f} after\n")
    print("| preset | input px | train samples/s | forward ms (1 image) | parameters | fp32 MB | fp16 MB |")
    print("|---|---|---|---|---|---|---|")
    for name, size, rate, ms, params, mb32, mb16 in rows:
        print(f"| {name} | {size} | {rate:.1f} | {ms:.1f} | {params / 1e6:.2f} M | {mb32:.1f} | {mb16:.1f} |")


if __name__ == "__main__":
    main()
