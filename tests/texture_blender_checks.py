"""Blender checks for rank1.bake_lattice_texture (run in a subprocess by test_texture_blender.py).

    python tests/texture_blender_checks.py WORKDIR
"""
import os
import sys
import time
import types

import bpy
import numpy as np

import rank1_lattice
from rank1_lattice.blender import texture_ops
from rank1_lattice.blender.modal_worker import ModalWorker

ARGS = sys.argv[sys.argv.index("--") + 1:] if "--" in sys.argv else sys.argv[1:]   # blender --python script -- args
WORK = ARGS[0]


def stripes(width, height):
    cols = np.arange(width)[None, :] + 0.5
    rows = np.arange(height)[:, None] + 0.5
    value = 0.5 + 0.4 * np.sin((0.5 * cols + 0.866 * rows) * 2 * np.pi / 7.0)
    rgba = np.ones((height, width, 4), np.float32)
    rgba[..., 0], rgba[..., 1], rgba[..., 2] = value, 0.8 * value, 0.5 * value
    return rgba


def state():
    return (sorted(i.name for i in bpy.data.images), sorted(m.name for m in bpy.data.materials),
            sorted(os.listdir(WORK)))


rank1_lattice.register()
settings = bpy.context.scene.rank1_texture
source = bpy.data.images.new("stripes", 64, 48, alpha=True, float_buffer=True)
source.pixels.foreach_set(stripes(64, 48).ravel())
settings.image = source
settings.n, settings.mode, settings.make_material = 1024, 'tensor', True
settings.out = os.path.join(WORK, "stripes.exr")

# A bake from a datablock: file, image, material and numbers.
assert bpy.ops.rank1.bake_lattice_texture() == {'FINISHED'}
texture = rank1_lattice.texture.lattice_texture.load(settings.out)
assert texture.geometry.n == 1024 and texture.channels == ("R", "G", "B", "A")
made = bpy.data.images[settings.result_image]
assert tuple(made.size) == (64, 48) and made.is_float
pixels = np.empty(64 * 48 * 4, np.float32)
made.pixels.foreach_get(pixels)
error = np.mean((pixels.reshape(48, 64, 4) - stripes(64, 48)) ** 2)
assert abs(error - settings.result_mse_anisotropic) < 1e-6 * max(1.0, error), (error, settings.result_mse_anisotropic)
assert settings.result_mse_regular > 0 and settings.result_mse_mmd > 0
material = bpy.data.materials[made.name]
assert any(node.type == 'TEX_IMAGE' and node.image == made for node in material.node_tree.nodes)
print("CHECK datablock bake: file, image, material, MSE")

# Bad input changes nothing: existing output, n above the pixel count, a missing file.
before = state()
with open(settings.out, "rb") as handle:
    kept = handle.read()
for change in ({}, {"out": os.path.join(WORK, "big.exr"), "n": 64 * 48 + 1},
               {"source": 'FILE', "filepath": os.path.join(WORK, "missing.png")}):
    for key, value in change.items():
        setattr(settings, key, value)
    try:
        bpy.ops.rank1.bake_lattice_texture()
        raise AssertionError(f"no error for {change}")
    except RuntimeError as error:
        assert "Error" in str(error), error
    assert state() == before
settings.source, settings.n, settings.out = 'IMAGE', 1024, os.path.join(WORK, "stripes.exr")
with open(settings.out, "rb") as handle:
    assert handle.read() == kept
print("CHECK bad input: error reported, nothing changed")

# From a file, with overwrite.
settings.source = 'FILE'
settings.filepath = os.path.join(os.path.dirname(os.path.dirname(os.path.abspath(__file__))),
                                 "sample_scenes", "wood", "wood.png")
settings.overwrite, settings.make_material, settings.mode = True, False, 'fit'
assert bpy.ops.rank1.bake_lattice_texture() == {'FINISHED'}
assert rank1_lattice.texture.lattice_texture.load(settings.out).source == "wood.png"
print("CHECK file bake with overwrite")


# Modal: progress, Esc cancels with nothing changed, a finished bake is stored.
class WindowManager:
    windows = ()

    def event_timer_add(self, step, window=None):
        return timer

    def event_timer_remove(self, handle):
        removed.append(handle)

    def modal_handler_add(self, op):
        pass


class FakeOperator(ModalWorker):   # the real operator's methods, without bpy's Operator base
    invoke = texture_ops.RANK1_OT_bake_lattice_texture.invoke
    on_progress = texture_ops.RANK1_OT_bake_lattice_texture.on_progress
    on_finish = texture_ops.RANK1_OT_bake_lattice_texture.on_finish
    _settings = texture_ops.RANK1_OT_bake_lattice_texture._settings
    execute = texture_ops.RANK1_OT_bake_lattice_texture.execute
    _report_results = texture_ops.RANK1_OT_bake_lattice_texture._report_results

    def __init__(self):
        self.reports = []

    def report(self, level, message):
        self.reports.append((set(level), message))


def run_modal(op, cancel_after=None):
    seen = []
    assert op.invoke(context, None) == {'RUNNING_MODAL'} and settings.running
    for step in range(3000):
        if cancel_after is not None and step == cancel_after:
            assert op.modal(context, types.SimpleNamespace(type='ESC', value='PRESS', timer=None)) == {'RUNNING_MODAL'}
        status = op.modal(context, tick)
        seen.append(settings.status)
        if status != {'RUNNING_MODAL'}:
            return status, seen
        time.sleep(0.005)
    raise AssertionError("bake did not end")


timer, removed = object(), []
context = types.SimpleNamespace(scene=bpy.context.scene, window=object(), window_manager=WindowManager(),
                                workspace=None, space_data=None)
tick = types.SimpleNamespace(type='TIMER', value='NOTHING', timer=timer)
settings.out = os.path.join(WORK, "modal.exr")
settings.overwrite = False
before = state()
status, seen = run_modal(FakeOperator(), cancel_after=1)
assert status == {'CANCELLED'} and state() == before and not settings.running and removed == [timer]
print("CHECK modal cancel: nothing changed")
op = FakeOperator()
status, seen = run_modal(op)
assert status == {'FINISHED'} and os.path.isfile(settings.out), (status, op.reports)
assert any(text for text in seen), "no progress text shown"
print("CHECK modal bake finished")


# The lattice material: the shader looks the file up from UV; Cycles bakes its colour, which must
# be the nearest (Voronoi) reconstruction at the bake's pixel centres.
settings.source, settings.image, settings.mode, settings.n = 'IMAGE', source, 'tensor', 1024
settings.out, settings.lookup_material, settings.make_material = os.path.join(WORK, "lookup.exr"), True, False
assert bpy.ops.rank1.bake_lattice_texture() == {'FINISHED'}
lookup = next(m for m in bpy.data.materials if "lattice lookup" in m.name)
scene = bpy.context.scene
scene.render.engine, scene.cycles.samples, scene.cycles.device = 'CYCLES', 1, 'CPU'
scene.cycles.use_denoising = False
bpy.ops.mesh.primitive_plane_add(size=2.0)
plane = bpy.context.active_object
plane.data.materials.append(lookup)
size = 96
target = bpy.data.images.new("lookup bake", size, size, float_buffer=True)
tree = lookup.node_tree
texel = next(n for n in tree.nodes if n.type == 'TEX_IMAGE')
emission = tree.nodes.new("ShaderNodeEmission")        # bake the looked-up colour as it is
tree.links.new(texel.outputs["Color"], emission.inputs["Color"])
output = next(n for n in tree.nodes if n.type == 'OUTPUT_MATERIAL')
tree.links.new(emission.outputs[0], output.inputs["Surface"])
node = tree.nodes.new("ShaderNodeTexImage")
node.image = target
tree.nodes.active = node
bpy.ops.object.bake(type='EMIT', margin=0)
baked = np.empty(size * size * 4, np.float32)
target.pixels.foreach_get(baked)
baked = baked.reshape(size, size, 4)[::-1]                 # top row first, like reconstruct()
texture = rank1_lattice.texture.lattice_texture.load(settings.out)
expected = rank1_lattice.texture.reconstruct.reconstruct(texture.geometry, texture.samples, size, size)
same = np.all(np.abs(baked[..., :3] - expected[..., :3]) < 1e-5, axis=2)
assert same.mean() > 0.98, same.mean()
print(f"CHECK lattice material: shader lookup equals the nearest reconstruction on {100 * same.mean():.1f}% of pixels")

rank1_lattice.unregister()
assert not hasattr(bpy.types.Scene, "rank1_texture")
print("ALL TEXTURE CHECKS PASSED")
