"""garmentkit: put a 3D garment onto the person in a single photo (CRNet clothes retargeting).

``garmentkit.load``, ``garmentkit.retarget``, ``garmentkit.detect``, ``garmentkit.load_garment`` and
the ``Fitter`` / ``Fit`` classes (``garmentkit.api``, see ``docs/python.md``) are imported on first
use, so ``import garmentkit`` stays light. No subpackage shares one of these names (the
retargeting code is ``garmentkit.retargeting``), so importing one never hides them.
"""

__version__ = "0.1.0"
__all__ = ["Fit", "Fitter", "detect", "load", "load_garment", "retarget"]


def __getattr__(name: str):
    if name in __all__:
        from garmentkit import api

        return getattr(api, name)
    raise AttributeError(f"module 'garmentkit' has no attribute {name!r}")
