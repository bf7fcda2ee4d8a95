"""The short text summary of a garment bundle that ``show-garment`` and ``add-garment`` print."""

import numpy as np

from garmentkit.garment.bundle import GarmentBundle


def summarize(bundle: GarmentBundle) -> str:
    """Multi-line human summary: size, classes, contacts per region, fit to the body."""
    spec, binding = bundle.spec, bundle.binding
    counts = {name: len(ids) for name, ids in binding.regions().items()}
    contacts = ", ".join(f"{name} {n}" for name, n in sorted(counts.items(), key=lambda kv: -kv[1]))
    distance = binding.body_distance
    lines = [
        f"garment     {spec.name} ({spec.kind}){' - ' + spec.description if spec.description else ''}",
        f"bundle      {bundle.path}",
        f"mesh        {len(bundle.vertices)} vertices (output size {spec.output_size}), {len(bundle.faces)} triangles",
        f"classes     {', '.join(spec.segmentation_classes)}",
        f"reaches     {'unknown' if spec.torso_reach is None else f'{spec.torso_reach:.2f}'} down the torso (0 shoulders, 1 hips)",
        f"contacts    {len(binding.contact_vertices)} in {len(counts)} regions: {contacts}",
        f"body gap    min {distance.min() * 1000:.1f} mm, median {np.median(distance) * 1000:.1f} mm, "
        f"max {distance.max() * 1000:.1f} mm",
    ]
    if "fit_residual_m" in spec.source:
        lines.append(f"fit         residual {spec.source['fit_residual_m'] * 1000:.1f} mm (median distance to the body surface after alignment)")
    if bundle.uv is not None:
        lines.append(f"uv          {len(bundle.uv.uv)} texture coordinates (per face corner), texture {spec.texture or 'none'}")
    lines.append(f"checkpoint  {spec.checkpoint or 'none'}")
    return "\n".join(lines)
