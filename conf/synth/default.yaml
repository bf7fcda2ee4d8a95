# Synthetic training data, CPU-sized: the defaults of garmentkit/config_schema.py (SynthConfig) as
# they are. The paper-scale set is `synth=paper` (conf/synth/paper.yaml).
