"""OpenImageIO, found the way each Blender ships it, imported only when used.

Blender executables put their bundled OpenImageIO on sys.path already.  The
bpy module (pip install bpy) keeps it in a folder of its own that
bpy.utils.expose_bundled_modules() adds (Blender 4.5 and later); bpy 4.2 ships
none at all.  Features that read or write images call load_oiio(); the rest
of the extension never imports OpenImageIO, so it registers everywhere.
"""
import sys

from .errors import MissingFeature


def load_oiio(feature="this feature"):
    """The OpenImageIO module, or MissingFeature naming `feature`."""
    bpy = sys.modules.get("bpy")
    expose = getattr(getattr(bpy, "utils", None), "expose_bundled_modules", None)
    if expose is not None:
        expose()
    try:
        import OpenImageIO
    except ImportError:
        where = f"Blender {bpy.app.version_string}" if bpy is not None else "this Python"
        raise MissingFeature(f"{feature} needs OpenImageIO, which {where} does not provide "
                             "(the bpy module ships it from 4.5 on; Debian: apt install python3-openimageio; "
                             "plain Python: pip install openimageio)") from None
    return OpenImageIO


class _LazyModule:
    """Stands for the OpenImageIO module; the first attribute read imports it."""

    def __getattr__(self, name):
        return getattr(load_oiio("reading or writing images"), name)


# `from ..oiio import lazy as oiio` keeps `oiio.ImageBuf(...)` call sites as they are.
lazy = _LazyModule()
