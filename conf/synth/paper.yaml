# Paper-scale synthetic data (Sec. 3.5: 100,000 samples; 256 x 256 input): `garmentkit synthesize synth=paper`.
# Spread the shards over machines with synth.shards=START-END (see garmentkit/synth/__init__.py).
defaults:
  - default
  - _self_

num_samples: 100000
samples_per_shard: 500
resolution: 256
