"""Where garmentkit keeps things: its config tree, built-in garments and assets, user data and caches.

``conf/`` (the Hydra config tree) and ``garments/`` (the built-in garment bundles) are top-level folders
of the repository. A wheel ships them inside the package as ``garmentkit/conf`` and
``garmentkit/builtin_garments`` (see ``pyproject.toml``), so ``CONF_DIR`` and ``BUILTIN_GARMENTS_DIR``
are those folders in an installed wheel and the repository's folders in a checkout or an editable
install. ``ASSETS_DIR`` (``garmentkit/assets``: the default photo and its licence) is inside the
package in both. All three are real directories on disk.

Environment overrides: ``GARMENTKIT_HOME`` (user data, default ``~/.local/share/garmentkit``) and
``GARMENTKIT_CACHE`` (caches, default ``$XDG_CACHE_HOME/garmentkit`` or ``~/.cache/garmentkit``).
"""

import os
from pathlib import Path

PACKAGE_DIR = Path(__file__).resolve().parent
REPO_DIR = PACKAGE_DIR.parent  # the repository root in a checkout (site-packages in an installed wheel)


def _shipped_dir(packaged: str, top_level: str) -> Path:
    """``garmentkit/<packaged>`` where a wheel installed it, else the repository's ``<top_level>/``."""
    inside = PACKAGE_DIR / packaged
    return inside if inside.is_dir() else REPO_DIR / top_level


CONF_DIR = _shipped_dir("conf", "conf")
BUILTIN_GARMENTS_DIR = _shipped_dir("builtin_garments", "garments")
ASSETS_DIR = PACKAGE_DIR / "assets"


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
