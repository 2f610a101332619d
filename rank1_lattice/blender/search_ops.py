"""rank1.search: run the scene's search in a worker thread (ModalWorker).

The sidebar and the status bar show progress from the Control, Esc
cancels.  Scripts and background runs (no window) get execute(), which
blocks.  The scene's last result is written only when a search succeeds.
"""
import math
import traceback

import bpy

from .. import core
from ..control import Control
from ..errors import Cancelled, ParameterError
from . import aspect, preferences
from .modal_worker import ModalWorker, redraw

_active = None   # the Control of the running search, so unregister can stop it


def search_job(settings, context):
    """Read the settings now (main thread); return work(control) -> result."""
    kind = settings.search_kind
    if kind == 'SEQUENCE':
        base, m_min, m_max, k = settings.base, settings.m_min, settings.m_max, settings.k
        method = settings.sequence_method
        initial = tuple(settings.initial) if method == 'initial' else None
        return lambda control: core.sequence_search(
            base, m_max, m_min=m_min, method=method, initial=initial, k=k, control=control)
    domain = aspect.from_settings(settings, context)
    n = settings.n
    if kind == 'ANISOTROPIC':
        angle, width, method = math.degrees(settings.angle), settings.width, settings.anisotropic_method
        return lambda control: core.anisotropic_search(
            n, width, angle=angle, aspect=domain, method=method, control=control)
    method, k = settings.method, settings.k
    if method == 'PREFERENCES':
        method, k = preferences.defaults(context)
    return lambda control: core.search(n, method, k, domain, control=control)


def store_result(settings, result):
    """Write a core result into scene.rank1 (exact integers as text)."""
    if isinstance(result, core.SequenceResult):
        n = result.base ** result.m_max
        min_dist_sq = result.d[-1]
        settings.result_kind = 'SEQUENCE'
        settings.result_base = result.base
        settings.result_aspect = (1, 1)
        settings.result_bound_ratio = math.sqrt(min_dist_sq * math.sqrt(3.0) / (2.0 * n))
        settings.result_min_dist = math.sqrt(min_dist_sq) / n
        settings.result_detail = (
            f"λ1² for m = {result.m_min}..{result.m_max}: {', '.join(map(str, result.d))}; "
            f"Σ λ1²/b^m = {result.objective:.6g}")
    else:
        n, min_dist_sq = result.n, result.min_dist_sq
        anisotropic = isinstance(result, core.AnisotropicResult)
        settings.result_kind = 'ANISOTROPIC' if anisotropic else 'LATTICE'
        settings.result_aspect = result.aspect
        settings.result_bound_ratio = result.bound_ratio
        settings.result_min_dist = result.min_dist
        settings.result_detail = (
            f"w_L = {result.w_L:.4f}, ω = ({result.omega[0]}, {result.omega[1]}), "
            f"similarity {result.similarity:.4f}" if anisotropic else "")
    settings.result_n = str(n)
    settings.result_g = f"{result.g[0]}, {result.g[1]}"
    settings.result_min_dist_sq = str(min_dist_sq)
    settings.result_seconds = result.seconds
    settings.result_method = result.method if result.method != "ring" else f"ring, k = {result.k}"


def summary(result):
    return f"g = ({result.g[0]}, {result.g[1]}) in {result.seconds:.3g} s"


class RANK1_OT_search(ModalWorker, bpy.types.Operator):
    bl_idname = "rank1.search"
    bl_label = "Search Rank-1 Lattice"
    bl_description = ("Search the generator vector for the Rank-1 settings of the scene "
                      "and show it in the sidebar; Esc cancels a long search")
    bl_options = {'REGISTER', 'UNDO'}

    @classmethod
    def poll(cls, context):
        return context.scene is not None and _active is None

    def execute(self, context):
        """Blocking search, for scripts and background mode."""
        settings = context.scene.rank1
        try:
            result = search_job(settings, context)(None)
        except (ParameterError, OverflowError) as error:
            self.report({'ERROR'}, str(error))
            return {'CANCELLED'}
        store_result(settings, result)
        self.report({'INFO'}, f"Rank-1 search: {summary(result)}")
        return {'FINISHED'}

    def invoke(self, context, event):
        global _active
        if context.window is None:
            return self.execute(context)
        settings = context.scene.rank1
        try:
            work = search_job(settings, context)
        except (ParameterError, OverflowError) as error:
            self.report({'ERROR'}, str(error))
            return {'CANCELLED'}
        self._scene = context.scene
        _active = Control()
        settings.searching, settings.progress = True, 0.0
        return self.start(context, work, _active)

    def _settings(self):
        """scene.rank1 of the scene the search started in, or None if it is gone."""
        try:
            return self._scene.rank1
        except ReferenceError:             # the file was reloaded
            self._control.cancel()
            return None

    def on_progress(self, context):
        settings = self._settings()
        if settings is not None:
            settings.progress = self._control.progress
        redraw(context, 'VIEW_3D')
        return f"Rank-1 search: {100 * self._control.progress:.0f}%"

    def on_finish(self, context, result, error):
        global _active
        _active = None
        settings = self._settings()
        if settings is not None:
            settings.searching, settings.progress = False, 0.0
        redraw(context, 'VIEW_3D')
        if isinstance(error, Cancelled):
            self.report({'WARNING'}, "Rank-1 search cancelled; the last result is kept")
            return {'CANCELLED'}
        if isinstance(error, (ParameterError, OverflowError)):
            self.report({'ERROR'}, str(error))
            return {'CANCELLED'}
        if error is not None:
            traceback.print_exception(error)
            self.report({'ERROR'}, f"Rank-1 search failed: {type(error).__name__}: {error}")
            return {'CANCELLED'}
        if settings is None:
            return {'CANCELLED'}
        store_result(settings, result)
        self.report({'INFO'}, f"Rank-1 search: {summary(result)}")
        return {'FINISHED'}


def unregister():
    global _active
    if _active is not None:
        _active.cancel()
        _active = None


classes = (RANK1_OT_search,)
