"""rank1.bake_lattice_texture and its panel in the Image Editor sidebar.

The source is an image datablock (by default the Image Editor's) or a file.
The bake runs in a worker thread (numpy and the C core; it never touches
bpy), the modal timer shows its progress and Esc cancels it.  Only a
finished bake changes anything: it writes the lattice texture file (never
over an existing one unless Overwrite is on), adds the reconstruction as a
new float image and, if asked, a new material that uses it, and a material
that looks the lattice texture file up in the shader (lookup_group).  Scripts and
background runs get execute(), which blocks.
"""
import os

import bpy
import numpy as np

from ..errors import BudgetError, Cancelled, ParameterError
from ..fileio import check_output_path
from ..limits import check_allocation
from ..texture import image_io, lattice_texture, pipeline
from .modal_worker import ModalWorker

_active = None        # (Control, thread) of the running bake, so unregister can stop it

MODE_ITEMS = (
    ('tensor', "Tensor", "Direction and width from the mean structure tensor (fast)"),
    ('fit', "Fit", "Measure candidate lattices and keep the one with the smallest error"),
    ('paper', "Paper", "The paper's rule: mean eigenvector, w = 1 - mean(λ1/λ2)/A_max"),
)
METHOD_ITEMS = (
    ('nearest', "Nearest", "Voronoi cells: the lattice pixel look"),
    ('linear', "Linear", "Interpolate over the lattice's triangles"),
)


class RANK1_PG_texture(bpy.types.PropertyGroup):
    source: bpy.props.EnumProperty(
        name="Source", items=(('IMAGE', "Image", "An image datablock (empty: the Image Editor's image)"),
                              ('FILE', "File", "An image file on disk")), default='IMAGE')
    image: bpy.props.PointerProperty(name="Image", type=bpy.types.Image,
                                     description="Image to bake; empty uses the Image Editor's image")
    filepath: bpy.props.StringProperty(name="File", subtype='FILE_PATH', description="Image file to bake")
    n: bpy.props.IntProperty(name="Points", default=16384, min=pipeline.MIN_N, max=(1 << 31) - 1,
                             description="Lattice points, at most the source's pixel count")
    mode: bpy.props.EnumProperty(name="Mode", items=MODE_ITEMS, default='tensor')
    method: bpy.props.EnumProperty(name="Reconstruction", items=METHOD_ITEMS, default='nearest')
    out: bpy.props.StringProperty(name="Output", subtype='FILE_PATH', default="//lattice_texture.exr",
                                  description="The lattice texture, an OpenEXR file")
    overwrite: bpy.props.BoolProperty(name="Overwrite", default=False,
                                      description="Replace an existing output file")
    make_material: bpy.props.BoolProperty(name="Material", default=False,
                                          description="Also add a material that uses the reconstruction")
    lookup_material: bpy.props.BoolProperty(
        name="Lattice Material", default=False,
        description="Also add a material that looks the lattice texture file up from UV in the shader "
                    "(no reconstructed image; exact while the lattice's integers stay below 2^24)")
    running: bpy.props.BoolProperty(default=False)
    progress: bpy.props.FloatProperty(default=0.0, min=0.0, max=1.0, subtype='FACTOR')
    status: bpy.props.StringProperty(default="")
    result_g: bpy.props.StringProperty(default="")
    result_w: bpy.props.FloatProperty(default=0.0)
    result_mse_regular: bpy.props.FloatProperty(default=0.0)
    result_mse_mmd: bpy.props.FloatProperty(default=0.0)
    result_mse_anisotropic: bpy.props.FloatProperty(default=0.0)
    result_seconds: bpy.props.FloatProperty(default=0.0)
    result_image: bpy.props.StringProperty(default="")
    result_file: bpy.props.StringProperty(default="")


# ----------------------------------------------------------------- reading the source (main thread)
def image_from_datablock(image):
    """An image_io.Image (linear, row 0 at the top) from a bpy image's pixels."""
    width, height = image.size
    channels = image.channels
    if width * height == 0 or channels == 0:
        raise ParameterError(f"image {image.name!r} has no pixels (is its file missing?)")
    check_allocation(image_io.working_set_bytes(width, height, channels), f"baking {width}x{height}x{channels}")
    flat = np.empty(width * height * channels, dtype=np.float32)
    image.pixels.foreach_get(flat)
    pixels = np.ascontiguousarray(flat.reshape(height, width, channels)[::-1])     # Blender rows run up
    alpha = 3 if channels == 4 else -1
    transfer = "linear"
    if not image.is_float and image.colorspace_settings.name.lower().startswith("srgb"):
        transfer = "srgb"
        colour = [c for c in range(channels) if c != alpha]
        pixels[..., colour] = image_io.srgb_to_linear(pixels[..., colour])
    names = {1: ("Y",), 2: ("Y", "A"), 3: ("R", "G", "B"), 4: ("R", "G", "B", "A")}.get(
        channels, tuple(f"C{c}" for c in range(channels)))
    return image_io.Image(pixels, names, image.name, transfer, alpha)


def source_of(settings, context):
    """(image_io.Image or a file path to read in the worker, its name)."""
    if settings.source == 'FILE':
        path = bpy.path.abspath(settings.filepath)
        if not settings.filepath or not os.path.isfile(path):
            raise ParameterError(f"File: {settings.filepath!r} is not a readable file")
        return path, os.path.basename(path)
    image = settings.image
    space = getattr(context, "space_data", None)
    if image is None and space is not None and getattr(space, "type", "") == 'IMAGE_EDITOR':
        image = space.image
    if image is None:
        raise ParameterError("Image: pick an image (or open one in the Image Editor)")
    return image_from_datablock(image), image.name


def bake_job(settings, context):
    """Read everything from bpy now; return work(control, report) -> BakeResult."""
    source, name = source_of(settings, context)
    out = bpy.path.abspath(settings.out)
    if not out.lower().endswith(".exr"):
        raise ParameterError(f"Output must name an .exr file, got {settings.out!r}")
    if os.path.exists(out) and not settings.overwrite and not os.path.isdir(out):
        raise ParameterError(f"Output: {out} exists; turn on Overwrite to replace it")
    check_output_path(out, settings.overwrite, "Output")
    n, mode, method, overwrite = settings.n, settings.mode, settings.method, settings.overwrite

    def work(control, report):
        image = image_io.read_image(source, "File") if isinstance(source, str) else source
        result = pipeline.bake_image(image, n, mode, method, control=control, report=report)
        if control is not None and control.cancelled:
            raise Cancelled("cancelled")
        lattice_texture.save(result.texture, out, overwrite, "Output")
        return result

    return work, name, out


# ----------------------------------------------------------------- results (main thread)
def display_rgba(pixels):
    """(H, W, C) linear pixels as Blender's bottom-up RGBA."""
    height, width, channels = pixels.shape
    rgba = np.ones((height, width, 4), dtype=np.float32)
    if channels in (1, 2):
        rgba[..., :3] = pixels[..., :1]
        if channels == 2:
            rgba[..., 3] = pixels[..., 1]
    else:
        rgba[..., :min(channels, 4)] = pixels[..., :4]
    return rgba[::-1]


def add_results(settings, result, name, out):
    """The new image datablock (and material); the scene settings get the numbers."""
    recon = result.reconstruction
    height, width, _ = recon.shape
    n = result.texture.geometry.n
    image = bpy.data.images.new(f"{name} lattice {result.choice.mode} {n}", width, height,
                                alpha=True, float_buffer=True)
    image.pixels.foreach_set(np.ascontiguousarray(display_rgba(recon)).ravel())
    image.update()
    image.use_fake_user = True        # a generated image with no user would vanish on save
    if settings.make_material:
        material = bpy.data.materials.new(image.name)
        if material.node_tree is None:
            material.use_nodes = True
        nodes = material.node_tree.nodes
        texture = nodes.new("ShaderNodeTexImage")
        texture.image = image
        texture.location = (-400, 200)
        shader = next((node for node in nodes if node.type == 'BSDF_PRINCIPLED'), None)
        if shader is not None:
            material.node_tree.links.new(texture.outputs["Color"], shader.inputs["Base Color"])
        material.use_fake_user = True
    warning = None
    if settings.lookup_material:
        try:
            lookup_material(out, result.texture.geometry, f"{name} lattice lookup {n}")
        except ParameterError as error:
            warning = f"no lattice material: {error}"
    geometry = result.texture.geometry
    settings.result_g = f"{geometry.g[0]}, {geometry.g[1]}"
    settings.result_w = result.choice.width
    settings.result_mse_regular = result.mse["regular"]
    settings.result_mse_mmd = result.mse["mmd"]
    settings.result_mse_anisotropic = result.mse["anisotropic"]
    settings.result_seconds = result.seconds["total"]
    settings.result_image = image.name
    settings.result_file = out
    return warning


# ----------------------------------------------------------------- shader lookup (going further)
FLOAT32_EXACT = 1 << 24


def lookup_constants(geometry):
    """Everything the shader needs, checked so that its float32 integer arithmetic is exact.

    The shader computes the basis coordinates s, t of UV (wrapped to the unit
    square), the cell corner floor(s), floor(t), the nearest corner k and the
    index ((floor s + k1) i1 + (floor t + k2) i2) mod n.  Every integer it forms
    stays below 2^24 in magnitude when (|b2x| + |b2y| + 1) |i1| + (|b1x| + |b1y| + 1) |i2| < 2^24
    (i1, i2 taken in (-n/2, n/2]); otherwise the lookup is refused.
    """
    (b1x, b1y), (b2x, b2y) = geometry.acute_basis
    n = geometry.n
    i1, i2 = geometry.index_of((b1x, b1y)), geometry.index_of((b2x, b2y))
    i1, i2 = (i - n if i > n // 2 else i for i in (i1, i2))
    bound = (abs(b2x) + abs(b2y) + 1) * abs(i1) + (abs(b1x) + abs(b1y) + 1) * abs(i2) + n
    if bound >= FLOAT32_EXACT or n >= FLOAT32_EXACT:
        raise ParameterError(f"the shader lookup needs integers below 2^24 in float32; this lattice "
                             f"(n={n}, g={geometry.g}) reaches {bound}: use the reconstructed image")
    sign = 1 if b1x * b2y - b1y * b2x > 0 else -1
    g11, g12, g22 = (float(geometry.dot(a, b)) for a, b in (((b1x, b1y), (b1x, b1y)), ((b1x, b1y), (b2x, b2y)),
                                                            ((b2x, b2y), (b2x, b2y))))
    scale = g11                     # costs are compared, so any positive scale keeps them exact enough
    rows, width = lattice_texture.sample_layout(n)
    return {"s": (sign * b2y, -sign * b2x), "t": (-sign * b1y, sign * b1x), "i1": i1, "i2": i2, "n": n,
            "g11": g11 / scale, "g12": g12 / scale, "g22": g22 / scale, "width": width, "rows": rows}


def lookup_group(constants, name):
    """A shader node group: UV in, the nearest lattice sample's texture coordinate out."""
    group = bpy.data.node_groups.new(name, 'ShaderNodeTree')
    group.interface.new_socket("UV", in_out='INPUT', socket_type='NodeSocketVector')
    group.interface.new_socket("Vector", in_out='OUTPUT', socket_type='NodeSocketVector')
    group.interface.new_socket("Index", in_out='OUTPUT', socket_type='NodeSocketFloat')
    nodes, links = group.nodes, group.links
    inputs, outputs = nodes.new('NodeGroupInput'), nodes.new('NodeGroupOutput')
    outputs.location = (1600, 0)
    column = [0]

    def math(operation, *operands):
        node = nodes.new('ShaderNodeMath')
        node.operation = operation
        node.location = (200 + 60 * column[0], -40 * (column[0] % 12))
        column[0] += 1
        for socket, value in zip(node.inputs, operands):
            if isinstance(value, (int, float)):
                socket.default_value = float(value)
            else:
                links.new(value, socket)
        return node.outputs[0]

    split = nodes.new('ShaderNodeSeparateXYZ')
    links.new(inputs.outputs["UV"], split.inputs[0])
    u, v = math('FRACT', split.outputs[0]), math('FRACT', split.outputs[1])
    c = constants
    s = math('MULTIPLY_ADD', u, c["s"][0], math('MULTIPLY', v, c["s"][1]))
    t = math('MULTIPLY_ADD', u, c["t"][0], math('MULTIPLY', v, c["t"][1]))
    fs, ft = math('FLOOR', s), math('FLOOR', t)
    rs, rt = math('SUBTRACT', s, fs), math('SUBTRACT', t, ft)
    # nearest corner k1 b1 + k2 b2 (geometry.CellCoordinates.nearest)
    a = math('MULTIPLY_ADD', rs, c["g11"], math('MULTIPLY', rt, c["g12"]))
    b = math('MULTIPLY_ADD', rs, c["g12"], math('MULTIPLY', rt, c["g22"]))
    cost_u = math('MULTIPLY_ADD', b, -2.0, c["g22"])
    cost_1 = math('MULTIPLY_ADD', a, -2.0, c["g11"])
    cost_v = math('ADD', cost_u, 2.0 * c["g12"])
    k1 = math('LESS_THAN', math('ADD', cost_1, math('MINIMUM', cost_v, 0.0)), math('MINIMUM', cost_u, 0.0))
    k2_if_1, k2_if_0 = math('LESS_THAN', cost_v, 0.0), math('LESS_THAN', cost_u, 0.0)
    k2 = math('ADD', math('MULTIPLY', k1, k2_if_1), math('MULTIPLY', math('SUBTRACT', 1.0, k1), k2_if_0))
    raw = math('MULTIPLY_ADD', math('ADD', fs, k1), c["i1"], math('MULTIPLY', math('ADD', ft, k2), c["i2"]))
    index = math('FLOORED_MODULO', raw, c["n"])
    row = math('FLOOR', math('DIVIDE', math('ADD', index, 0.5), c["width"]))
    col = math('MULTIPLY_ADD', row, -c["width"], index)
    x = math('DIVIDE', math('ADD', col, 0.5), c["width"])
    y = math('SUBTRACT', 1.0, math('DIVIDE', math('ADD', row, 0.5), c["rows"]))   # file row 0 is the top
    join = nodes.new('ShaderNodeCombineXYZ')
    links.new(x, join.inputs[0])
    links.new(y, join.inputs[1])
    links.new(join.outputs[0], outputs.inputs["Vector"])
    links.new(index, outputs.inputs["Index"])
    return group


def lookup_material(texture_path, geometry, name):
    """A material showing the lattice texture file itself, looked up per shading point from UV."""
    constants = lookup_constants(geometry)
    image = bpy.data.images.load(texture_path, check_existing=False)
    image.colorspace_settings.name = 'Non-Color'          # the samples are linear values: no transform
    material = bpy.data.materials.new(name)
    if material.node_tree is None:
        material.use_nodes = True
    nodes, links = material.node_tree.nodes, material.node_tree.links
    uv = nodes.new('ShaderNodeTexCoord')
    lookup = nodes.new('ShaderNodeGroup')
    lookup.node_tree = lookup_group(constants, f"{name} lookup")
    texel = nodes.new('ShaderNodeTexImage')
    texel.image, texel.interpolation, texel.extension = image, 'Closest', 'EXTEND'
    links.new(uv.outputs["UV"], lookup.inputs["UV"])
    links.new(lookup.outputs["Vector"], texel.inputs["Vector"])
    shader = next((node for node in nodes if node.type == 'BSDF_PRINCIPLED'), None)
    if shader is not None:
        links.new(texel.outputs["Color"], shader.inputs["Base Color"])
    uv.location, lookup.location, texel.location = (-900, 200), (-700, 200), (-450, 200)
    material.use_fake_user = True
    return material


def summary(result):
    mse = result.mse
    return (f"lattice texture g = {result.texture.geometry.g}, w = {result.choice.width:.3f}: MSE "
            f"anisotropic {mse['anisotropic']:.3e}, regular {mse['regular']:.3e}, MMD {mse['mmd']:.3e} "
            f"in {result.seconds['total']:.2f} s")


USER_ERRORS = (ParameterError, BudgetError, OverflowError, OSError)


class RANK1_OT_bake_lattice_texture(ModalWorker, bpy.types.Operator):
    bl_idname = "rank1.bake_lattice_texture"
    bl_label = "Bake Lattice Texture"
    bl_description = ("Represent the image on an anisotropic rank-1 lattice with n points, write the "
                      "lattice texture file, add the reconstruction as an image and report the MSE "
                      "against the regular grid and the MMD lattice; Esc cancels")
    bl_options = {'REGISTER'}

    @classmethod
    def poll(cls, context):
        return context.scene is not None and _active is None

    def execute(self, context):
        """Blocking bake, for scripts and background mode."""
        settings = context.scene.rank1_texture
        try:
            work, name, out = bake_job(settings, context)
            result = work(None, None)
        except USER_ERRORS as error:
            self.report({'ERROR'}, str(error))
            return {'CANCELLED'}
        self._report_results(settings, result, name, out)
        return {'FINISHED'}

    def _report_results(self, settings, result, name, out):
        warning = add_results(settings, result, name, out)
        if warning:
            self.report({'WARNING'}, warning)
        self.report({'INFO'}, summary(result))

    def invoke(self, context, event):
        global _active
        if context.window is None:
            return self.execute(context)
        settings = context.scene.rank1_texture
        try:
            work, self._name, self._out = bake_job(settings, context)
        except USER_ERRORS as error:
            self.report({'ERROR'}, str(error))
            return {'CANCELLED'}
        self._scene = context.scene
        self._progress = {"text": "starting", "fraction": 0.0}

        def report(text, fraction):
            self._progress["text"], self._progress["fraction"] = text, fraction
        status = self.start(context, lambda control: work(control, report))
        _active = (self._control, self._thread)
        settings.running, settings.progress, settings.status = True, 0.0, "starting"
        return status

    def _settings(self):
        try:
            return self._scene.rank1_texture
        except ReferenceError:             # the scene went away (file reloaded)
            self._control.cancel()
            return None

    def on_progress(self, context):
        settings = self._settings()
        if settings is not None:
            settings.progress = self._progress["fraction"]
            settings.status = self._progress["text"]
        _redraw(context)
        return f"Lattice texture: {self._progress['text']} ({100 * self._progress['fraction']:.0f}%)"

    def on_finish(self, context, result, error):
        global _active
        _active = None
        settings = self._settings()
        if settings is not None:
            settings.running, settings.progress, settings.status = False, 0.0, ""
        _redraw(context)
        if isinstance(error, Cancelled) or (settings is None and error is None):
            self.report({'WARNING'}, "Lattice texture bake cancelled; nothing was changed")
            return {'CANCELLED'}
        if error is not None:
            message = str(error) if isinstance(error, USER_ERRORS) else f"{type(error).__name__}: {error}"
            self.report({'ERROR'}, message)
            return {'CANCELLED'}
        self._report_results(settings, result, self._name, self._out)
        return {'FINISHED'}


def _redraw(context):
    for window in getattr(context.window_manager, "windows", ()):
        for area in window.screen.areas:
            if area.type == 'IMAGE_EDITOR':
                area.tag_redraw()


class RANK1_PT_lattice_texture(bpy.types.Panel):
    bl_idname = "RANK1_PT_lattice_texture"
    bl_label = "Lattice Texture"
    bl_space_type = 'IMAGE_EDITOR'
    bl_region_type = 'UI'
    bl_category = "Rank-1"

    def draw(self, context):
        settings = context.scene.rank1_texture
        layout = self.layout
        layout.use_property_split = True
        layout.prop(settings, "source")
        if settings.source == 'FILE':
            layout.prop(settings, "filepath")
        else:
            layout.prop(settings, "image")
        layout.prop(settings, "n")
        layout.prop(settings, "mode")
        layout.prop(settings, "method")
        layout.prop(settings, "out")
        row = layout.row()
        row.prop(settings, "overwrite")
        row.prop(settings, "make_material")
        layout.prop(settings, "lookup_material")
        if settings.running:
            layout.progress(factor=settings.progress, text=f"{settings.status}  (Esc: cancel)")
        else:
            layout.operator(RANK1_OT_bake_lattice_texture.bl_idname, icon='IMAGE_DATA')
        if settings.result_image:
            box = layout.box()
            box.label(text=f"g = ({settings.result_g}), w = {settings.result_w:.3f}, "
                           f"{settings.result_seconds:.2f} s")
            box.label(text=f"MSE anisotropic {settings.result_mse_anisotropic:.3e}")
            box.label(text=f"MSE regular grid {settings.result_mse_regular:.3e}")
            box.label(text=f"MSE MMD lattice {settings.result_mse_mmd:.3e}")
            box.label(text=f"Image: {settings.result_image}")


classes = (RANK1_PG_texture, RANK1_OT_bake_lattice_texture, RANK1_PT_lattice_texture)


def register():
    bpy.types.Scene.rank1_texture = bpy.props.PointerProperty(type=RANK1_PG_texture)


def unregister():
    global _active
    if _active is not None:           # a bake still running: stop it before its classes go
        control, thread = _active
        control.cancel()
        thread.join(timeout=10.0)
        _active = None
    del bpy.types.Scene.rank1_texture
