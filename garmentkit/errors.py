"""Errors that reach the user as one clear line and an exit code, never a traceback."""


class GarmentkitError(Exception):
    """A problem the user can act on; its message is printed as one line."""

    exit_code = 1


class ConfigError(GarmentkitError):
    """An unknown config key or a bad config value (exit code 2, like a usage error)."""

    exit_code = 2


class InputError(GarmentkitError):
    """An input file or value that cannot be used (missing, unreadable, malformed)."""


class BundleError(GarmentkitError):
    """A garment bundle that is missing, incomplete or inconsistent."""
