"""Composition: the configured components, built by the names the config gives.

The one place that turns names (``garment=``, ``body.model=``, ``detect.detector=``, a stage's
name) into objects through the plugin registry, so the packages below it (body, garment, frontend,
synth) never look anything up themselves.
"""

import functools
from typing import Any

from garmentkit.body.model import BodyModel
from garmentkit.frontend.detect import Frontend
from garmentkit.garment.bundle import GarmentBundle, load_bundle
from garmentkit.plugins.registry import component, garment_path
from garmentkit.stages import Stage
from garmentkit.synth.sample import SampleGenerator


def load_garment(name: str) -> GarmentBundle:
    """Load the registered garment ``name`` (built-in, added, or from a plugin)."""
    return load_bundle(garment_path(name))


@functools.cache
def load_body_model(name: str = "anny") -> BodyModel:
    """The body model registered under ``name``, built once per process."""
    return component("body_model", name).factory()


def build_frontend(cfg: Any) -> Frontend:
    """The image front end with the detector and clothing segmenter ``cfg.detect`` names."""
    detector = component("detector", cfg.detect.detector).factory()
    segmenter = component("clothing_segmenter", cfg.detect.clothing).factory()
    return Frontend(detector, segmenter, cfg.detect, cfg.detect.clothing)


def load_stage(name: str) -> Stage:
    """The stage registered under ``name`` (e.g. ``synthesize``)."""
    return component("stage", name).factory()


def sample_generator(cfg: Any) -> SampleGenerator:
    """The synthesize stage's sample generator for ``cfg.garment`` on ``cfg.body.model``."""
    return SampleGenerator(load_garment(cfg.garment), load_body_model(cfg.body.model), cfg)
