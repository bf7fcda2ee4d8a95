"""The image front end: a photo to the shared 2D body input, the person mask and the clothing mask.

``detect.detect_image`` runs it all and returns one ``DetectionResult``; the detector and the
clothing segmenter are plugins (kinds ``detector`` and ``clothing_segmenter``).
"""
