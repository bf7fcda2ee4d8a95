"""The loss-curve picture of a training run, from its ``metrics.jsonl``."""

import json
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

from garmentkit.atomic import atomic_path  # noqa: E402


def write_loss_curve(log: Path, target: Path, title: str) -> Path:
    """Plot training losses and validation errors against steps into ``target`` (PNG, atomic)."""
    records = [json.loads(line) for line in Path(log).read_text().splitlines() if line.strip()] if Path(log).is_file() else []
    figure, (left, right) = plt.subplots(1, 2, figsize=(11, 4))
    millimetres = right.twinx()
    for key, axis, colour in (("Ls_total", left, "C0"), ("Lc", left, "C2"), ("Ld", left, "C3"), ("val_Ls", left, "C1"),
                              ("val_error_2d_pct", right, "C0"), ("val_vertex_error_mm", millimetres, "C1")):
        points = [(r["step"], r[key]) for r in records if key in r]
        if points:
            steps, values = zip(*points)
            # the 3D line dashed: on its own axis it often lies right on the 2D one
            axis.plot(steps, values, label=key, color=colour, marker="o" if key.startswith("val") else None, markersize=3,
                      linestyle="--" if axis is millimetres else "-")
    left.set(title=f"{title}: losses", xlabel="step", yscale="log")
    right.set(title="validation (held-out shards)", xlabel="step", ylabel="2D error, % of the crop side")
    millimetres.set_ylabel("3D vertex error, mm")
    for axis in (left, right, millimetres):
        axis.grid(alpha=0.3)
        if axis.lines:
            axis.legend(fontsize=8, loc="upper right" if axis is not millimetres else "center right")
    figure.tight_layout()
    with atomic_path(Path(target)) as tmp:
        figure.savefig(tmp, format="png", dpi=90)
    plt.close(figure)
    return Path(target)
