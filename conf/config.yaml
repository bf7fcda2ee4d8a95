# garmentkit configuration. Every default value is in garmentkit/config_schema.py and the config
# dataclasses it gathers (one source); this file only composes the sections and presets. Override
# any key on the command line: `garmentkit <cmd> key=value`; `garmentkit show-config` prints it all.
defaults:
  - garmentkit_schema
  - synth: default   # conf/synth/default.yaml (CPU-sized); synth=paper for the paper's scale
  - model: default   # model presets: default (CPU), paper (256 px, paper widths), literal128
  - train: synthetic # Table 1 ablations: synthetic (L_s), contact (+L_c), full (+L_c +L_d)
  - _self_
