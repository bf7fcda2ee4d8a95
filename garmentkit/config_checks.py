"""Helpers of the typed config sections: range checks, list defaults, and changed copies."""

import dataclasses
from collections.abc import Mapping
from dataclasses import field
from typing import Any, TypeVar

from garmentkit.errors import ConfigError

T = TypeVar("T")


def updated(section: T, changes: Mapping[str, Any]) -> T:
    """A copy of the config dataclass ``section`` with ``changes`` (nested dicts for nested sections);
    the copy's range checks run again."""
    values = {}
    for key, value in changes.items():
        current = getattr(section, key)
        values[key] = updated(current, value) if isinstance(value, Mapping) and dataclasses.is_dataclass(current) else value
    return dataclasses.replace(section, **values)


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
