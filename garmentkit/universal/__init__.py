"""The garment-agnostic ("universal") model: the body and camera read once from a person's 2D input,
for every garment, so a garment added a minute ago can be retargeted without training.

``samples`` (body-only synthetic samples: no garment solve), ``model`` (the network, safetensors
checkpoints), ``train`` (resumable, torchrun-ready training), ``run`` (``garmentkit train-universal``),
``bodyfit`` (the body fit that refines the prediction, also the benchmark's body-fit baseline),
``inputs`` (one encoding of the 2D input for samples and photos), ``config``. Retargeting with it:
``retargeting.predictors.UniversalPredictor``.
"""
