"""Compare the L_s curves of two training runs (e.g. one process against torchrun): smoothed curves,
their correlation and mean ratio, and a PNG with both.

Usage: ``.venv/bin/python scripts/compare_loss_curves.py RUN_A RUN_B --png out.png`` (run folders with
``metrics.jsonl``).
"""

import argparse
import json
from pathlib import Path

import numpy as np


def curve(folder: Path) -> tuple[np.ndarray, np.ndarray]:
    records = [json.loads(line) for line in (folder / "metrics.jsonl").read_text().splitlines()]
    steps = np.array([r["step"] for r in records if "Ls_total" in r])
    return steps, np.array([r["Ls_total"] for r in records if "Ls_total" in r])


def smooth(values: np.ndarray, width: int = 10) -> np.ndarray:
    return np.convolve(values, np.ones(width) / width, mode="valid")


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("a", type=Path)
    parser.add_argument("b", type=Path)
    parser.add_argument("--png", type=Path)
    args = parser.parse_args()
    (sa, la), (sb, lb) = curve(args.a), curve(args.b)
    common = np.intersect1d(sa, sb)
    a, b = smooth(la[np.isin(sa, common)]), smooth(lb[np.isin(sb, common)])
    print(f"{len(common)} common logged steps; correlation of the smoothed log curves {np.corrcoef(np.log(a), np.log(b))[0, 1]:.3f}; "
          f"mean ratio b/a {np.mean(b / a):.3f}; first/last smoothed a {a[0]:.2f}/{a[-1]:.2f}, b {b[0]:.2f}/{b[-1]:.2f}")
    if args.png:
        import matplotlib

        matplotlib.use("Agg")
        import matplotlib.pyplot as plt

        plt.figure(figsize=(6, 3.5))
        plt.semilogy(sa, la, alpha=0.25, color="C0")
        plt.semilogy(sb, lb, alpha=0.25, color="C1")
        plt.semilogy(common[: len(a)], a, color="C0", label=args.a.name)
        plt.semilogy(common[: len(b)], b, color="C1", label=args.b.name)
        plt.xlabel("step")
        plt.ylabel("L_s")
        plt.legend()
        plt.tight_layout()
        plt.savefig(args.png, dpi=100)


if __name__ == "__main__":
    main()
