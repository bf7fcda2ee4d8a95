"""Training CRNet (paper Sec. 3.1-3.3): data, augmentation, the loop, checkpoints, the train stage."""
