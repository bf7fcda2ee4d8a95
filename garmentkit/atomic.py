"""Atomic file writes: a reader sees the old file or the complete new one, never a partial one."""

import os
import shutil
import tempfile
from collections.abc import Callable, Iterator
from contextlib import contextmanager
from pathlib import Path


@contextmanager
def atomic_path(target: Path) -> Iterator[Path]:
    """Yield a temporary path beside ``target``; on success it replaces ``target`` atomically."""
    target = Path(target)
    target.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(prefix=f".{target.name}.", suffix=target.suffix or ".tmp", dir=target.parent)
    os.close(fd)
    tmp_path = Path(tmp)
    try:
        yield tmp_path
        os.chmod(tmp_path, 0o644)  # readable by all, like any file (mkstemp makes it private)
        _fsync(tmp_path)  # the data is on disk before the name points at it
        os.replace(tmp_path, target)
    finally:
        tmp_path.unlink(missing_ok=True)


def _fsync(path: Path) -> None:
    with open(path, "rb") as handle:
        os.fsync(handle.fileno())


def write_atomic(target: Path, writer: Callable[[Path], None]) -> None:
    """Call ``writer(tmp_path)`` and move the result onto ``target`` atomically."""
    with atomic_path(target) as tmp:
        writer(tmp)


def write_text_atomic(target: Path, text: str) -> None:
    """Write ``text`` to ``target`` atomically."""
    write_atomic(target, lambda p: p.write_text(text))


def write_png(target: Path, image) -> Path:
    """Write a BGR ``uint8`` image (numpy) as a PNG atomically."""
    import cv2

    ok, data = cv2.imencode(".png", image)
    if not ok:
        raise OSError(f"could not encode a PNG for {target}")
    write_atomic(Path(target), lambda tmp: tmp.write_bytes(data.tobytes()))
    return Path(target)


def write_folder_atomic(target: Path, build: Callable[[Path], None]) -> Path:
    """Call ``build(staging)`` to fill a temporary folder beside ``target``, then put it in
    ``target``'s place: a reader sees the old folder or the complete new one, never half of one."""
    target = Path(target)
    target.parent.mkdir(parents=True, exist_ok=True)
    staging = Path(tempfile.mkdtemp(prefix=f".{target.name}.", dir=target.parent))
    try:
        build(staging)
        staging.chmod(0o755)  # readable by all, like any folder (mkdtemp makes it private)
        for path in staging.rglob("*"):
            if path.is_file():
                path.chmod(0o644)
                _fsync(path)
        if target.exists():
            old = target.with_name(f".{target.name}.old")
            shutil.rmtree(old, ignore_errors=True)
            target.rename(old)
            staging.rename(target)
            shutil.rmtree(old, ignore_errors=True)
        else:
            staging.rename(target)
    finally:
        shutil.rmtree(staging, ignore_errors=True)
    return target
