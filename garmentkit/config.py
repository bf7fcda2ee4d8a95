"""Compose the Hydra config from ``conf/`` plus command-line overrides, and validate it once into
the typed ``GarmentkitConfig`` (every section a dataclass) that is passed down to every stage."""

from collections.abc import Sequence

from hydra import compose, initialize_config_dir
from hydra.core.config_store import ConfigStore
from hydra.core.global_hydra import GlobalHydra
from omegaconf import OmegaConf
from omegaconf.errors import ConfigAttributeError

from garmentkit.config_schema import GarmentkitConfig, with_stage_sections
from garmentkit.errors import ConfigError
from garmentkit.model.config import PRESETS
from garmentkit.train.config import TRAIN_PRESETS
from garmentkit.paths import CONF_DIR
from garmentkit.plugins.registry import component_entries

_STORE = ConfigStore.instance()
# Presets of the model and train sections, chosen like config groups (``model=paper``,
# ``train=full``): their values live once, beside their dataclasses.
for _name, _fields in PRESETS.items():
    _STORE.store(group="model", name=_name, node=_fields)
for _name, _fields in TRAIN_PRESETS.items():
    _STORE.store(group="train", name=_name, node=_fields)


def _describe(exc: BaseException, override_keys: Sequence[str]) -> str:
    """One line naming the bad key and why, from Hydra's/OmegaConf's exception chain."""
    chain = []
    while exc is not None:
        chain.append(exc)
        exc = exc.__cause__ or exc.__context__
    for item in chain:  # OmegaConf errors carry the full key of the offending value
        full_key = getattr(item, "full_key", None)
        if not full_key:
            continue
        reason = str(item).split("\n")[0].strip()
        if isinstance(item, ConfigAttributeError) or " not in '" in reason:
            named = [k for k in override_keys if k == full_key or k.startswith(full_key + ".")]
            return f"unknown config key '{named[0] if named else full_key}' (see conf/config.yaml for the keys)"
        return f"bad value for config key '{full_key}': {reason}"
    first = str(chain[0]).split("\n")[0].strip() if chain else "invalid configuration"
    return f"bad config override ({', '.join(override_keys)}): {first}"


def stage_sections() -> tuple[tuple[str, type], ...]:
    """``(stage name, config dataclass)`` of each registered stage that declares its own section."""
    return tuple(sorted((name, entry.spec.config) for name, entry in component_entries("stage").items() if entry.spec.config))


def load_config(overrides: Sequence[str] = ()) -> GarmentkitConfig:
    """Compose ``conf/config.yaml`` with ``overrides`` (``key=value``) and the registered stages'
    sections; the validated, typed config, or a ``ConfigError`` naming the bad key."""
    for item in overrides:
        if "=" not in item:
            raise ConfigError(f"unexpected argument '{item}': config overrides look like key=value")
        if item.startswith(("+", "~")):
            raise ConfigError(f"override '{item}': adding or deleting config keys is not supported")
    _STORE.store(name="garmentkit_schema", node=with_stage_sections(stage_sections()))
    GlobalHydra.instance().clear()
    try:
        with initialize_config_dir(config_dir=str(CONF_DIR), version_base=None):
            cfg = compose(config_name="config", overrides=list(overrides))
        typed = OmegaConf.to_object(cfg)  # runs the sections' range checks (__post_init__)
    except ConfigError:
        raise
    except Exception as exc:  # Hydra and OmegaConf raise many types; all mean a bad override
        raise ConfigError(_describe(exc, [o.split('=', 1)[0] for o in overrides])) from exc
    finally:
        GlobalHydra.instance().clear()
    return typed
