"""The benchmark (paper Sec. 4, Table 1): a physics-simulated test set, metrics and baselines."""
