"""Import open3d headless: it needs libusb, which the PyPI package ``libusb-package`` provides."""

import ctypes
import functools
from types import ModuleType


@functools.cache
def open3d() -> ModuleType:
    """The ``open3d`` module, with libusb loaded first so it imports on a bare machine."""
    try:
        ctypes.CDLL("libusb-1.0.so.0", mode=ctypes.RTLD_GLOBAL)
    except OSError:
        import libusb_package

        ctypes.CDLL(str(libusb_package.get_library_path()), mode=ctypes.RTLD_GLOBAL)
    import open3d as o3d

    return o3d
