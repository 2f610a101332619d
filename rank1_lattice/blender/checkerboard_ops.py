"""rank1.checkerboard_comparison: the whole Section 5.1 comparison from Blender.

The scene is read into the plain description in the main thread (and, for
the Cycles peer, saved as a copy to a temporary .blend that a background
Blender renders); the comparison then runs in a worker thread that never
touches bpy.  The modal timer shows progress, Esc cancels.  When it is
done the sheet and the plots open as images.  The scene is not changed:
only image datablocks are added for the sheet and plots.
"""
import os
import shutil
import tempfile

import bpy

from ..checkerboard import compare
from ..checkerboard.from_blender import read_scene
from ..control import Control
from ..errors import BudgetError, Cancelled, ParameterError
from .modal_worker import ModalWorker

_active = None


def _spp_list(text):
    values = []
    for part in text.replace(" ", "").split(","):
        if not part:
            continue
        try:
            values.append(int(part))
        except ValueError:
            raise ParameterError(f"Sample Counts must be comma-separated integers, got {part!r}") from None
    return compare.check_spp_list(values, "Sample Counts")


def comparison_job(context):
    """Everything read from bpy now; returns (work(control, report), temporary folder or None)."""
    scene = context.scene
    settings = scene.rank1_checkerboard
    description = read_scene(scene, context.evaluated_depsgraph_get())
    spp_list = _spp_list(settings.comparison_samples)
    out_dir = bpy.path.abspath(settings.output)
    if not os.path.isabs(out_dir):
        raise ParameterError("Output Folder is relative to an unsaved file: save the file or choose an absolute folder")
    temporary = blend = None
    if settings.use_cycles:
        temporary = tempfile.mkdtemp(prefix="rank1-checkerboard-")
        blend = os.path.join(temporary, "scene.blend")
        bpy.ops.wm.save_as_mainfile(filepath=blend, copy=True, check_existing=False)
    args = dict(scene=description, out_dir=out_dir, spp_list=spp_list, threshold=settings.threshold,
                reference_spp=settings.reference_samples or None, blend_path=blend, seed=settings.seed,
                overwrite=settings.overwrite, centre=settings.centre, width=settings.width)

    def work(control, report):
        return compare.comparison(**args, control=control, report=report)
    return work, temporary, len(spp_list) * (len(compare.samplers.SAMPLERS) + (1 if blend else 0)) + 1


def open_images(summary, context):
    images = [bpy.data.images.load(summary[key], check_existing=True)
              for key in ("sheet", "error_vs_spp", "error_vs_time")]
    for window in context.window_manager.windows if context.window_manager else ():
        for area in window.screen.areas:
            if area.type == 'IMAGE_EDITOR':
                area.spaces.active.image = images[0]
                return images
    return images


def _message(summary):
    best = {name: min(rs, key=lambda r: r["error"]) for name, rs in summary["results"].items()}
    parts = ", ".join(f"{name} {r['error']:.4g}@{r['spp']}" for name, r in best.items())
    return f"Checkerboard comparison written to {summary['json']} (lowest errors: {parts})"


class RANK1_OT_checkerboard_comparison(ModalWorker, bpy.types.Operator):
    bl_idname = "rank1.checkerboard_comparison"
    bl_label = "Render Checkerboard Comparison"
    bl_description = ("Render the scene with every pixel sampler and sample count, compare with a converged "
                      "reference and with Cycles, and open the sheet and error plots; Esc cancels")
    bl_options = {'REGISTER'}

    @classmethod
    def poll(cls, context):
        return context.scene is not None and _active is None

    def _prepare(self, context):
        try:
            return comparison_job(context)
        except (ParameterError, BudgetError) as error:
            self.report({'ERROR'}, str(error))
            return None

    def execute(self, context):
        """Blocking, for scripts and background mode."""
        job = self._prepare(context)
        if job is None:
            return {'CANCELLED'}
        work, temporary, _ = job
        try:
            summary = work(None, lambda record: None)
        except (ParameterError, BudgetError) as error:
            self.report({'ERROR'}, str(error))
            return {'CANCELLED'}
        finally:
            if temporary:
                shutil.rmtree(temporary, ignore_errors=True)
        open_images(summary, context)
        self.report({'INFO'}, _message(summary))
        return {'FINISHED'}

    def invoke(self, context, event):
        global _active
        if context.window is None:
            return self.execute(context)
        job = self._prepare(context)
        if job is None:
            return {'CANCELLED'}
        work, self._temporary, self._total = job
        self._done = 0

        def report(record):
            self._done += 1
        _active = Control()
        context.window_manager.progress_begin(0, self._total)
        return self.start(context, lambda control: work(control, report), _active)

    def on_progress(self, context):
        context.window_manager.progress_update(self._done)
        return f"Checkerboard comparison: {self._done}/{self._total} images"

    def on_finish(self, context, summary, error):
        global _active
        _active = None
        context.window_manager.progress_end()
        if self._temporary:
            shutil.rmtree(self._temporary, ignore_errors=True)
        if isinstance(error, Cancelled):
            self.report({'WARNING'}, "Checkerboard comparison cancelled; files already written are kept")
            return {'CANCELLED'}
        if isinstance(error, (ParameterError, BudgetError, OSError)):
            self.report({'ERROR'}, str(error))
            return {'CANCELLED'}
        if error is not None:
            self.report({'ERROR'}, f"Checkerboard comparison failed: {error!r}")
            return {'CANCELLED'}
        open_images(summary, context)
        self.report({'INFO'}, _message(summary))
        return {'FINISHED'}


classes = (RANK1_OT_checkerboard_comparison,)


def unregister():
    if _active is not None:
        _active.cancel()
