name: croptop
kind: top
output_size: 4121
segmentation_classes:
- upper_clothes
description: 'cropped T-shirt: short sleeves, hem above the navel'
body_model: anny
units: m
template: template.obj
derived: derived.npz
uv: uv.npz
texture: texture.png
preview: preview.png
source:
  generator: garmentkit.garment.builtin_templates.make_template
  helper_mesh: helper-tights
  recipe:
    sleeve_end: 0.4
    hem: 0.35
    neck:
    - 0.075
    - 0.1
    - 0.07
    ease_chest_m: 0.016
    ease_hem_m: 0.03
    ease_cuff_m: 0.025
    subdivisions: 1
  ease_m: 0.006
  contact_threshold_m: 0.012
checkpoint: null
torso_reach: 0.65
format_version: 1
