"""Reading a finished synthetic data set for training: ``ShardSet`` (read-only shards) and
``SyntheticDataset`` (a torch Dataset of encoded inputs and loss targets, optionally from a
``precompute`` cache)."""

from garmentkit.data.shards import ShardSet
from garmentkit.data.torch_dataset import SyntheticDataset, cache_file, encode_sample, precompute

__all__ = ["ShardSet", "SyntheticDataset", "cache_file", "encode_sample", "precompute"]
