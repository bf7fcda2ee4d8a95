"""The composition root: the configured components, built by the names the config gives.

The one place that turns names (``garment=``, ``body.model=``, ``detect.detector=``, a stage's
name) into objects through the plugin registry. Only the edge (CLI, Python API, pipeline, scripts
and tests) imports it; the packages below receive what they need (a ``StageContext``, a body
model, a front end) and never look anything up themselves (``tests/test_architecture.py``).
"""

import dataclasses
import functools
from pathlib import Path

from garmentkit.body.model import BodyModel
from garmentkit.config_schema import GarmentkitConfig
from garmentkit.frontend.config import DetectConfig
from garmentkit.frontend.detect import Frontend
from garmentkit.garment.bundle import GarmentBundle, load_bundle
from garmentkit.plugins.registry import component, garment_path
from garmentkit.retargeting.retargeter import Retargeter
from garmentkit.stages import Stage, StageContext
from garmentkit.synth.sample import SampleGenerator
from garmentkit.train.checkpoint import find_checkpoint


def load_garment(name: str) -> GarmentBundle:
    """Load the registered garment ``name`` (built-in, added, or from a plugin)."""
    return load_bundle(garment_path(name))


@functools.cache
def load_body_model(name: str = "anny") -> BodyModel:
    """The body model registered under ``name``, built once per process."""
    return component("body_model", name).factory()


def frontend_for(detect: DetectConfig) -> Frontend:
    """The image front end with the detector and clothing segmenter the ``detect`` section names."""
    detector = component("detector", detect.detector).factory()
    segmenter = component("clothing_segmenter", detect.clothing).factory()
    return Frontend(detector, segmenter, detect, detect.clothing)


def build_frontend(cfg: GarmentkitConfig) -> Frontend:
    """The configured image front end (``cfg.detect``)."""
    return frontend_for(cfg.detect)


def stage_context(cfg: GarmentkitConfig, progress: bool = True) -> StageContext:
    """What the stages of one run share: ``cfg``, its body model and front end (each built once)."""
    return StageContext(cfg, functools.partial(load_body_model, cfg.body.model),
                        functools.cache(functools.partial(frontend_for, cfg.detect)), progress, checkpoint_of=garment_checkpoint)


def garment_checkpoint(name: str) -> Path | None:
    """The checkpoint of garment ``name`` (registered, else shipped), or None."""
    return find_checkpoint(load_garment(name))


def load_stage(name: str, context: StageContext) -> Stage:
    """The stage registered under ``name`` (e.g. ``synthesize``), built with ``context``."""
    return component("stage", name).factory(dataclasses.replace(context, section_name=name))


def sample_generator(cfg: GarmentkitConfig) -> SampleGenerator:
    """The synthesize stage's sample generator for ``cfg.garment`` on ``cfg.body.model``."""
    return SampleGenerator(load_garment(cfg.garment), load_body_model(cfg.body.model), cfg)


def retargeter(cfg: GarmentkitConfig, checkpoint: Path | None = None) -> Retargeter:
    """The retargeter of ``cfg.garment`` with its checkpoint (``checkpoint``, or the registered or
    shipped one; ``universal.use`` says when the universal model serves instead) and the configured
    front end."""
    return Retargeter(cfg, load_garment(cfg.garment), build_frontend(cfg), checkpoint,
                      functools.partial(load_body_model, cfg.body.model))
