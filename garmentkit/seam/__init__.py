"""Synthetic photos rendered and run through the real front end: the seam where synthetic and real data meet.

``photos`` draws a synthesize-stage sample as a photo with exact ground truth (``render_photo``,
``Look``); ``detections`` runs such photos through the front end (``DetectedRenders``, the one
render -> detect -> skip loop); ``measure`` compares the front end's keypoints and clothing mask
with the truth, ``inputs`` the encoded network input of a photo with the sample's own, and
``calibration`` fits the keypoint calibration on them (``scripts/calibrate_keypoints.py``).
``options`` holds the command-line options of the scripts that measure the seam.
"""
