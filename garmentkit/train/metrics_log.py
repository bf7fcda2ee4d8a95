"""A training run's ``metrics.jsonl``: one JSON record per line, each with its ``step``."""

import json
from pathlib import Path

from garmentkit.atomic import write_text_atomic


def append_record(path: Path, record: dict) -> None:
    """Add ``record`` as the log's last line."""
    Path(path).parent.mkdir(parents=True, exist_ok=True)
    with open(path, "a") as handle:
        handle.write(json.dumps(record) + "\n")


def trim_log(path: Path, step: int) -> None:
    """Drop the lines after ``step`` (written after the last checkpoint of a killed run)."""
    if not Path(path).is_file():
        return
    kept = [line for line in Path(path).read_text().splitlines() if line.strip() and json.loads(line)["step"] <= step]
    write_text_atomic(path, "".join(line + "\n" for line in kept))
