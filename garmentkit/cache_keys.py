"""Keys of on-disk caches that depend on code: a module's source hash."""

import functools
import hashlib
from pathlib import Path
from types import ModuleType


@functools.cache
def source_version(module: ModuleType) -> str:
    """A short hash of ``module``'s source file: caches of what it computes are keyed by it."""
    return hashlib.sha256(Path(module.__file__).read_bytes()).hexdigest()[:10]
