"""`blender --command rank1 ...`: the same CLI as `python -m rank1_lattice`."""
import bpy

_handle = None


def execute(argv):
    import signal

    from .. import cli
    # Blender catches SIGINT itself (a first Ctrl-C only sets its break flag,
    # a second kills it with status 2), so the command would never see it.
    # Python's handler gives it KeyboardInterrupt, hence exit status 130, as
    # under `python -m rank1_lattice`.  Blender's handler, not Python's, cannot
    # be put back; it need not be: Blender exits when the command returns.
    previous = signal.signal(signal.SIGINT, signal.default_int_handler)
    try:
        return cli.main(argv)
    finally:
        if previous is not None:
            signal.signal(signal.SIGINT, previous)


def register():
    global _handle
    _handle = bpy.utils.register_cli_command("rank1", execute)


def unregister():
    global _handle
    if _handle is not None:
        bpy.utils.unregister_cli_command(_handle)
        _handle = None


classes = ()
