name: dress
kind: dress
output_size: 7106
segmentation_classes:
- upper_clothes
- dress
description: sleeveless dress from the shoulders to just above the knees, one-tube
  skirt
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
    sleeve_end: null
    hem: -0.93
    neck:
    - 0.09
    - 0.12
    - 0.075
    ease_chest_m: 0.016
    ease_hem_m: 0.05
    ease_cuff_m: 0.025
    subdivisions: 1
  ease_m: 0.006
  contact_threshold_m: 0.012
checkpoint: checkpoint
torso_reach: 1.742
format_version: 1
