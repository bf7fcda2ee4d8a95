"""The single ``garmentkit`` command. Every subcommand takes Hydra overrides after its arguments:
``garmentkit <command> [ARGS] key=value ...`` (see ``conf/config.yaml``)."""

import os
import sys

import typer

from garmentkit.errors import GarmentkitError

app = typer.Typer(
    name="garmentkit",
    help="Put a 3D garment onto the person in a single photo (CRNet clothes retargeting).\n\n"
    "Every command accepts config overrides after its arguments, e.g. `garmentkit show-garment dress "
    "garment_build.contact_threshold_m=0.015`; `garmentkit show-config` prints the keys.",
    no_args_is_help=True,
    add_completion=False,
    pretty_exceptions_enable=False,
    context_settings={"help_option_names": ["-h", "--help"]},
)

_registered: list[bool] = []


def _register_commands() -> None:
    """Add the built-in commands, then each plugin's (one plugin at a time: a broken one is skipped
    with a warning line); a second call adds nothing."""
    from garmentkit.cli import add_garment, benchmark, builtin_garments, detect, garments, pipeline, retarget, setup, stages, synthesize, train, universal, view
    from garmentkit.plugins.manager import call_plugin, implementers, plugin_manager

    if _registered:
        return
    _registered.append(True)
    for module in (add_garment, benchmark, builtin_garments, detect, garments, pipeline, retarget, setup, stages, synthesize, train, universal,
                   view):
        module.register(app)
    pm = plugin_manager()
    for plugin in implementers(pm, "register_commands"):
        call_plugin(pm, plugin, "register_commands", cli=app)


def main() -> None:
    """Entry point: run the CLI; user errors become one line on stderr and an exit code."""
    debug = bool(os.environ.get("GARMENTKIT_DEBUG"))
    try:
        _register_commands()
        app()  # standalone: usage errors print Typer's usage message and exit with code 2
    except GarmentkitError as exc:
        if debug:
            raise
        print(f"error: {exc}", file=sys.stderr)
        sys.exit(exc.exit_code)
    except KeyboardInterrupt:
        print("error: interrupted", file=sys.stderr)
        sys.exit(130)
    except OSError as exc:
        if debug:
            raise
        print(f"error: {exc.strerror or exc}{': ' + str(exc.filename) if exc.filename else ''}", file=sys.stderr)
        sys.exit(1)
    except Exception as exc:  # last resort: still one line, with a way to see the traceback
        if debug:
            raise
        print(f"error: internal error ({type(exc).__name__}: {' '.join(str(exc).split())[:200]}); "
              "set GARMENTKIT_DEBUG=1 for the traceback and please report it", file=sys.stderr)
        sys.exit(1)
