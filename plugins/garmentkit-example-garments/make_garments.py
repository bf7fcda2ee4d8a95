"""Regenerate this plugin's garment bundle with garmentkit's own generator (deterministic).

    .venv/bin/python plugins/garmentkit-example-garments/make_garments.py   # from the garmentkit checkout

The crop top is the built-in T-shirt recipe with shorter sleeves and the hem above the navel; see
``garmentkit.garment.builtin_templates.GarmentRecipe`` for what each parameter means.
"""

from pathlib import Path

from garmentkit.components import load_body_model
from garmentkit.config import load_config
from garmentkit.garment.builtin_templates import GarmentRecipe, write_generated_bundle

GARMENTS_DIR = Path(__file__).resolve().parent / "garmentkit_example_garments" / "garments"
CROPTOP = GarmentRecipe("croptop", "cropped T-shirt: short sleeves, hem above the navel", sleeve_end=0.4, hem=0.35,
                        ease_hem_m=0.03)


def main() -> None:
    cfg = load_config()
    target = write_generated_bundle(CROPTOP, GARMENTS_DIR / CROPTOP.name, load_body_model(cfg.body.model), cfg)
    print(f"wrote {target}")


if __name__ == "__main__":
    main()
