"""The ``garmentkit`` command line (Typer)."""

#: Help text of the config-overrides argument every command takes.
OVERRIDES_HELP = "Config overrides, key=value (see `garmentkit show-config`)."
