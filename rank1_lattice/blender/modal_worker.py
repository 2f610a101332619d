"""Long operators: work(control) runs in a worker thread under a modal timer.

The C core and numpy release the GIL, so a window-manager timer keeps the
UI alive while the worker runs.  On each tick the operator's progress goes
to its progress bars (in its panel, in the status bar, and the window
manager's on the cursor) and a redraw; Esc cancels through the Control; when the worker ends, the
result or the exception it raised is handed to the operator in the main
thread.  The worker never touches bpy.

Run state lives here only, in one registry of running jobs (one per
operator), never in Scene data: poll() greys a button while its job runs,
panels draw the job's progress, a file saved mid-run reopens with the
normal button, and unregister() or loading a file stops every job.
"""
import threading
import time

from ..control import Control
from .operator_errors import guarded, report_error

_jobs = {}      # operator bl_idname -> the Job it runs


class Job:
    """What a panel shows of a running operator.  The main thread writes
    fraction (0..1) and text; the worker only writes the Control."""

    def __init__(self, idname, scene, control, thread):
        self.idname, self.scene, self.control, self.thread = idname, scene, control, thread
        self.fraction = 0.0
        self.text = "Starting"          # short: the bar is as wide as a sidebar at the default layout
        self.started = time.monotonic()


def running(idname):
    """The running Job of the operator `idname` ("rank1.search"), or None."""
    return _jobs.get(idname)


def time_left(job, now=None):
    """"~3 min left" from the time so far and the fraction done, once both say something."""
    elapsed = (time.monotonic() if now is None else now) - job.started
    if elapsed < 3.0 or not 0.02 <= job.fraction < 1.0:
        return ""
    left = elapsed * (1.0 - job.fraction) / job.fraction
    if left < 60:
        return f"~{max(5, 5 * round(left / 5))} s left"
    if left < 3600:
        return f"~{round(left / 60)} min left"
    return f"~{left / 3600:.1f} h left"


def progress_text(job):
    """What the progress bar says: "Searching 12%, ~3 min left"."""
    left = time_left(job)
    return f"{job.text} {100 * job.fraction:.0f}%" + (f", {left}" if left else "")


def draw_progress(layout, idname, cancel_text=""):
    """In place of the operator's button: one row with its progress bar and the Esc key
    (with cancel_text beside it).  Returns False (drawing nothing) when the operator is not running."""
    job = _jobs.get(idname)
    if job is None:
        return False
    row = layout.row(align=True)
    if hasattr(row, "progress"):            # Blender 4.0+
        row.progress(factor=job.fraction, type='BAR', text=progress_text(job))
    else:
        row.label(text=progress_text(job), icon='TIME')
    row.label(text=cancel_text, icon='EVENT_ESC')
    return True


STATUS_BAR_UNITS = 16       # the status bar's progress row, in UI units (20 px at scale 1)


def status_bar(idname):
    """A status bar draw function (WorkSpace.status_text_set takes one): the job's progress bar."""
    def draw(header, context):
        row = header.layout.row()
        row.ui_units_x = STATUS_BAR_UNITS
        draw_progress(row, idname, "Cancel")
    return draw


def redraw(context, area_types=None):
    """Tag areas (of the given types, or all) for redraw: panels show progress,
    and a button greyed while running is live again without a mouse-over."""
    window_manager = getattr(context, "window_manager", None)
    for window in getattr(window_manager, "windows", ()):
        for area in window.screen.areas:
            if area_types is None or area.type in area_types:
                area.tag_redraw()


def stop_all(timeout=10.0):
    """Cancel every job and wait for its worker (unregister, file load)."""
    jobs = list(_jobs.values())
    _jobs.clear()
    for job in jobs:
        job.control.cancel()
    for job in jobs:
        job.thread.join(timeout)


def _run(work, control, outcome):
    try:
        outcome["result"] = work(control)
    except BaseException as error:   # handed to the main thread in modal()
        outcome["error"] = error


class ModalWorker:
    """Mixin for a bpy Operator (list it first among the bases).

    The operator calls start(context, work) from invoke() and defines
    on_progress(context) -> status text, called on every tick while the
    work runs (it may set self.job.fraction; by default the Control's
    progress), and on_finish(context, result, error) -> {'FINISHED'} or
    {'CANCELLED'}, called once with the work's result or the exception it
    raised (Cancelled after Esc).  failed() turns the work's error into a
    report (operator_errors' policy, as for an error of on_progress or
    on_finish).  poll() should check `cls.idle()`.
    """
    timer_step = 0.1
    redraw_areas = None          # the area types that show this operator's progress (None: all)

    @classmethod
    def is_running(cls):
        return cls.bl_idname in _jobs

    @classmethod
    def idle(cls):
        """For poll(): not running; else False, and the greyed button's tooltip says why."""
        if cls.bl_idname not in _jobs:
            return True
        cls.poll_message_set("Already running: its progress bar shows how far, Esc cancels it")
        return False

    def start(self, context, work, control=None):
        # An instance's bl_idname is the class name ("RANK1_OT_search"); the
        # registry is keyed like poll() and the panels look it up: "rank1.search".
        idname = type(self).bl_idname
        self._control = control or Control()
        # The thread writes into this dict, never into the operator: Blender may
        # free the operator (a file is loaded) while the worker still runs.
        self._outcome = outcome = {}
        self._thread = threading.Thread(target=_run, args=(work, self._control, outcome), daemon=True)
        self.job = Job(idname, context.scene, self._control, self._thread)
        self._status_bar = status_bar(idname)
        _jobs[idname] = self.job
        self._thread.start()
        window_manager = context.window_manager
        self._timer = window_manager.event_timer_add(self.timer_step, window=context.window)
        window_manager.modal_handler_add(self)
        window_manager.progress_begin(0.0, 1.0)
        redraw(context, self.redraw_areas)
        return {'RUNNING_MODAL'}

    def job_scene(self):
        """The scene the job started in, or None (and cancel) if it went away."""
        try:
            self.job.scene.name
        except ReferenceError:           # the file was reloaded or the scene deleted
            self._control.cancel()
            return None
        return self.job.scene

    def modal(self, context, event):
        if event.type == 'ESC' and event.value == 'PRESS':
            self._control.cancel()
            self.job.text = "Cancelling"
            return {'RUNNING_MODAL'}
        # Any event polls the worker, not only our timer's ticks: in the GUI test, after a
        # file was saved mid-run, a cancelled job once waited 30 s for a tick that never came.
        if not self._thread.is_alive():
            ended = self._finish(context)
            return ended if event.type == 'TIMER' else set(ended) | {'PASS_THROUGH'}
        if event.type != 'TIMER':       # Events carry no timer id: any tick shows progress
            return {'PASS_THROUGH'}
        try:
            self._show_progress(context)
        except Exception as error:       # a bug in on_progress: stop the job, as the policy says
            self._control.cancel()
            self._end(context)
            return report_error(self, error)
        return {'RUNNING_MODAL'}

    def _show_progress(self, context):
        self.job_scene()
        shown = self.job.fraction
        self.job.fraction = self._control.progress
        text = self.on_progress(context)
        self.job.fraction = max(shown, self.job.fraction)      # a progress bar never goes back
        if not self._control.cancelled:
            self.job.text = text
        context.window_manager.progress_update(self.job.fraction)
        if context.workspace is not None:
            context.workspace.status_text_set(self._status_bar)      # also redraws the status bar
        redraw(context, self.redraw_areas)

    @guarded         # only here is anything created (the worker never touches bpy)
    def _finish(self, context):
        self._end(context)
        return self.on_finish(context, self._outcome.get("result"), self._outcome.get("error"))

    def cancel(self, context):
        """Blender ends the modal operator (a file is loaded, the window closes)."""
        self._control.cancel()
        self._end(context)

    def _end(self, context):
        if _jobs.get(self.job.idname) is self.job:
            del _jobs[self.job.idname]
        window_manager = context.window_manager
        window_manager.event_timer_remove(self._timer)
        window_manager.progress_end()
        if context.workspace is not None:
            context.workspace.status_text_set(None)
        redraw(context)

    def failed(self, error, cancelled_note):
        """Report an error of the work; returns {'CANCELLED'}, or None when there was none."""
        return None if error is None else report_error(self, error, cancelled_note)


def register():
    import bpy
    bpy.app.handlers.load_pre.append(bpy.app.handlers.persistent(_stop_on_load))


def unregister():
    import bpy
    if _stop_on_load in bpy.app.handlers.load_pre:
        bpy.app.handlers.load_pre.remove(_stop_on_load)
    stop_all()


def _stop_on_load(*_args):
    stop_all(timeout=0.0)   # the scene is about to go; the workers see the cancel and end


classes = ()
