"""Evaluation of a trained CRNet on held-out synthetic shards, next to baselines that need no network."""
