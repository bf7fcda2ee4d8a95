# garmentkit configuration. Every default value is in garmentkit/config_schema.py (one source);
# this file only composes the sections and presets. Override any key on the command line:
# `garmentkit <cmd> key=value`; `garmentkit show-config [overrides]` prints the composed config.
defaults:
  - garmentkit_schema
  - synth: default   # conf/synth/default.yaml (CPU-sized); synth=paper for the paper's scale
  - _self_
