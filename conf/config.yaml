# garmentkit configuration. Override any key on the command line: `garmentkit <cmd> key=value`.
# The typed schema (types, ranges, docs) is garmentkit/config_schema.py.
defaults:
  - garmentkit_schema
  - synth: default   # conf/synth/default.yaml (CPU-sized); synth=paper for the paper's scale
  - _self_

# Which garment bundle the stages run on (see `garmentkit list-garments`). A plain name rather than
# a config group: garments come from the repo, from `add-garment` and from plugins.
garment: tshirt
seed: 0
output_dir: outputs

body:
  model: anny

garment_build:
  contact_threshold_m: 0.012   # garment vertices closer than this to the canonical body are contacts
  ease_m: 0.006                # minimum gap between garment and canonical body
  skin_weights_per_vertex: 8

add_garment:
  max_faces: 200000            # larger meshes are refused (decimate them first)
  target_faces: 12000          # meshes above this are decimated to it
  max_vertices: 8000           # output size limit of a garment (network output = vertex count)
  fit_iterations: 30
  max_fit_residual_m: 0.08     # refuse a garment whose fitted surface stays this far from the body

detect:
  detector: mediapipe          # registered detector plugin (2D keypoints + person mask)
  clothing: skin               # registered clothing_segmenter plugin (detect --mask overrides it)
  resolution: 256              # network input crop, pixels (the paper's 256)
  work_resolution: 512         # crop size the detector and the segmenter run on
  crop_padding: 1.15           # network crop side = person box's longer side x this
  pass_padding: 1.4            # framing of the second detection pass (DESIGN.md section 3)
  second_pass: true            # detect again on a padded crop around the person; keep the more confident
