"""Hydra config composition, overrides and validation."""

import pytest

from garmentkit.config import load_config
from garmentkit.errors import ConfigError


def test_defaults_and_overrides_compose():
    cfg = load_config([])
    assert cfg.garment == "tshirt"
    cfg = load_config(["garment=dress", "garment_build.contact_threshold_m=0.02"])
    assert cfg.garment == "dress"
    assert cfg.garment_build.contact_threshold_m == pytest.approx(0.02)


@pytest.mark.parametrize(
    ("override", "expected"),
    [
        ("nosuchkey=1", "unknown config key 'nosuchkey'"),
        ("garment_build.nokey=1", "unknown config key 'garment_build.nokey'"),
        ("garment_build.ease_m=abc", "bad value for config key 'garment_build.ease_m'"),
        ("garment_build.ease_m=-1", "bad value for config key 'garment_build.ease_m'"),
        ("add_garment.max_faces=-5", "bad value for config key 'add_garment.max_faces'"),
        ("+extra=1", "adding or deleting config keys is not supported"),
        ("seed", "config overrides look like key=value"),
        ("seed=[1", "bad config override"),
    ],
)
def test_bad_overrides_are_one_line_config_errors(override, expected):
    with pytest.raises(ConfigError) as info:
        load_config([override])
    message = str(info.value)
    assert expected in message
    assert "\n" not in message
    assert info.value.exit_code == 2
