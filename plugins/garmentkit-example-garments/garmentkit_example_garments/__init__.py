"""Example garmentkit plugin: one garment bundle shipped as package data."""
