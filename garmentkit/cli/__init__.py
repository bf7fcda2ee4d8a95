"""The ``garmentkit`` command line (Typer)."""
