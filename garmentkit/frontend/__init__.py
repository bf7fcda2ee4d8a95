"""The image front end: a photo to the shared 2D body input, the person mask and the clothing mask.

``detect.Frontend.from_config(cfg).run(rgb, classes)`` runs it all and returns one
``DetectionResult`` (``result.body2d`` feeds ``body2d.encode``): ``people`` finds everybody in the
photo, ``passes`` runs the detector on a square crop (``crop``) and maps it back, ``clothing``,
``skin``, ``colour`` and ``parts`` make the clothing mask, ``image_io`` loads photos and
``diagnostic`` draws one detection. The detector and the clothing segmenter are plugins (kinds
``detector`` and ``clothing_segmenter``). Measuring the front end on rendered synthetic photos
with exact ground truth is ``garmentkit.seam``'s.
"""
