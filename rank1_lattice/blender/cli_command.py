"""`blender --command rank1 ...`: the same CLI as `python -m rank1_lattice`."""
import bpy

_handle = None


def execute(argv):
    from .. import cli
    return cli.main(argv)


def register():
    global _handle
    _handle = bpy.utils.register_cli_command("rank1", execute)


def unregister():
    global _handle
    if _handle is not None:
        bpy.utils.unregister_cli_command(_handle)
        _handle = None


classes = ()
