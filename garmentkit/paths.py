"""Where garmentkit keeps things: the repository's built-in garments, user data and caches.

Environment overrides: ``GARMENTKIT_HOME`` (user data, default ``~/.local/share/garmentkit``) and
``GARMENTKIT_CACHE`` (caches, default ``$XDG_CACHE_HOME/garmentkit`` or ``~/.cache/garmentkit``).
"""

import os
from pathlib import Path

PACKAGE_DIR = Path(__file__).resolve().parent
REPO_DIR = PACKAGE_DIR.parent
CONF_DIR = REPO_DIR / "conf"
BUILTIN_GARMENTS_DIR = REPO_DIR / "garments"


def user_home() -> Path:
    """User data folder (garments added with ``add-garment`` live in its ``garments/``)."""
    return Path(os.environ.get("GARMENTKIT_HOME", Path.home() / ".local" / "share" / "garmentkit"))


def user_garments_dir() -> Path:
    """Folder that ``add-garment`` writes bundles into."""
    return user_home() / "garments"


def cache_dir() -> Path:
    """Cache folder (body model data, kernels); safe to delete, rebuilt on demand."""
    default = Path(os.environ.get("XDG_CACHE_HOME", Path.home() / ".cache")) / "garmentkit"
    return Path(os.environ.get("GARMENTKIT_CACHE", default))
