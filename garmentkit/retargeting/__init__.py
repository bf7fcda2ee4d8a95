"""Retargeting one photo or clip: detect, CRNet, per-image refinement, export."""
