"""Run work(control) in a worker thread under a modal operator.

The C core and numpy release the GIL, so a window-manager timer keeps the
UI alive while the worker runs: each tick shows progress, Esc cancels
through the Control, and the result or error is handed to the operator in
the main thread.  The worker never touches bpy.
"""
import threading

from ..control import Control


class ModalWorker:
    """Mixin for a bpy Operator (list it first among the bases).

    The operator calls start() from invoke() and defines
    on_progress(context) -> status text, called on every tick while the
    work runs, and on_finish(context, result, error) -> {'FINISHED'} or
    {'CANCELLED'}, called once with the work's result or the exception it
    raised (Cancelled after Esc).
    """
    timer_step = 0.1

    def start(self, context, work, control=None):
        self._control = control or Control()
        self._outcome = {}
        self._thread = threading.Thread(target=self._run, args=(work,), daemon=True)
        self._thread.start()
        window_manager = context.window_manager
        self._timer = window_manager.event_timer_add(self.timer_step, window=context.window)
        window_manager.modal_handler_add(self)
        return {'RUNNING_MODAL'}

    def _run(self, work):
        try:
            self._outcome["result"] = work(self._control)
        except BaseException as error:   # handed to the main thread in modal()
            self._outcome["error"] = error

    def modal(self, context, event):
        if event.type == 'ESC' and event.value == 'PRESS':
            self._control.cancel()
            return {'RUNNING_MODAL'}
        if event.type != 'TIMER':       # Events carry no timer id: any tick polls the worker
            return {'PASS_THROUGH'}
        if self._thread.is_alive():
            text = self.on_progress(context)
            if context.workspace is not None:
                context.workspace.status_text_set(f"{text}   Esc: cancel")
            return {'RUNNING_MODAL'}
        context.window_manager.event_timer_remove(self._timer)
        if context.workspace is not None:
            context.workspace.status_text_set(None)
        return self.on_finish(context, self._outcome.get("result"), self._outcome.get("error"))


def redraw(context, area_type):
    """Tag every area of one type for redraw (progress shown in a panel)."""
    for window in context.window_manager.windows:
        for area in window.screen.areas:
            if area.type == area_type:
                area.tag_redraw()
