"""The Blender layer: registers every module in MODULES, in order.

Each module exposes `classes` (registered in order) and optionally
register()/unregister() for extra work (Scene properties, menu entries,
the CLI command).  bpy is imported only here and in those modules, only
when registering, so `import rank1_lattice` never needs Blender.
"""
import importlib

# Properties first: panels and operators refer to scene.rank1.
MODULES = (
    "properties",
    "preferences",
    "search_ops",
    "pointset_ops",
    "scatter_ops",
    "panels",
    "menus",
    "cli_command",
    "texture_ops",
    "checkerboard_engine",
    "checkerboard_ops",
    "modal_worker",      # last, so that unregister stops running jobs before their classes go
)

# What register() did, undone in reverse by unregister().
_undo = []


def register():
    import bpy
    if _undo:
        unregister()
    try:
        for name in MODULES:
            module = importlib.import_module("." + name, __package__)
            for cls in module.classes:
                bpy.utils.register_class(cls)
                _undo.append(lambda cls=cls: bpy.utils.unregister_class(cls))
            if hasattr(module, "register"):
                module.register()
            if hasattr(module, "unregister"):
                _undo.append(module.unregister)
    except Exception:
        # A half-registered add-on would leave classes behind: take it all back.
        unregister()
        raise


def unregister():
    while _undo:
        _undo.pop()()
