"""Rendering and ray casting (open3d, headless)."""
