"""Range checks shared by the typed config sections (``config_schema`` and the stages' own)."""

from dataclasses import field
from typing import Any, TypeVar

from omegaconf import OmegaConf

from garmentkit.errors import ConfigError


T = TypeVar("T")


def typed_section(section: Any, cls: type[T]) -> T:
    """A config section (``cfg.loss``, ``cfg.benchmark``...) as its dataclass ``cls`` (nested sections
    as their dataclasses too), whose checks run."""
    return OmegaConf.to_object(OmegaConf.merge(OmegaConf.structured(cls), section))


def require(condition: bool, key: str, message: str) -> None:
    """Raise a ``ConfigError`` for ``key`` unless ``condition`` holds."""
    if not condition:
        raise ConfigError(f"bad value for config key '{key}': {message}")


def values_field(*values: float):
    """A dataclass field defaulting to the list ``values`` (a range or a distribution)."""
    return field(default_factory=lambda: list(values))


def require_spec(values: list[float], key: str, triangular: bool = False) -> None:
    """Check a ``[min, max]`` range, or a ``[min, mode, max]`` triangular distribution."""
    size, what = (3, "[min, mode, max]") if triangular else (2, "[min, max]")
    require(len(values) == size and list(values) == sorted(values), key, f"must be {what} in increasing order")
