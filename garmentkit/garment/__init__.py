"""Garment bundles: templates on the canonical body, their binding, import and generation.

``garmentkit.components.load_garment(name)`` loads a registered garment by name.
"""

from garmentkit.garment.bundle import GarmentBundle, load_bundle

__all__ = ["GarmentBundle", "load_bundle"]
