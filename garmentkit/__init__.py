"""garmentkit: put a 3D garment onto the person in a single photo (CRNet clothes retargeting).

``garmentkit.retarget``, ``garmentkit.detect`` and ``garmentkit.load_garment`` (``garmentkit.api``)
are imported on first use, so ``import garmentkit`` stays light.
"""

__version__ = "0.1.0"
__all__ = ["detect", "load_garment", "retarget"]


def __getattr__(name: str):
    if name in __all__:
        from garmentkit import api

        return getattr(api, name)
    raise AttributeError(f"module 'garmentkit' has no attribute {name!r}")
