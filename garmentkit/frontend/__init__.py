"""The image front end: a photo to the shared 2D body input, the person mask and the clothing mask.

``detect.Frontend.from_config(cfg).run(rgb, classes)`` runs it all and returns one
``DetectionResult`` (``result.body2d`` feeds ``body2d.encode``). The detector and the clothing
segmenter are plugins (kinds ``detector`` and ``clothing_segmenter``); ``bridge`` measures the
front end on rendered synthetic samples with exact ground truth.
"""
