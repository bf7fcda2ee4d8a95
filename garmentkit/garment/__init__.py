"""Garment bundles: a template mesh on the canonical body plus the data derived from it."""

from garmentkit.garment.bundle import GarmentBundle, load_bundle, load_garment

__all__ = ["GarmentBundle", "load_bundle", "load_garment"]
