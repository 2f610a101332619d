"""The GUI of real Blender under Xvfb (software OpenGL), driven by
gui_driver.py with timers and real key events; one test per behaviour.
Screenshots: $RANK1_GUI_OUT (make test-realblender-gui: build/realblender/)."""
import os
import subprocess
import time

import pytest

from check_results import assert_check_passed, assert_console_clean, assert_done, results
from conftest import REPO, needs_real_blender

pytestmark = needs_real_blender

HERE = os.path.dirname(os.path.abspath(__file__))
RUN = os.path.join(REPO, "tools", "realblender", "run")
IMAGE = os.path.join(REPO, "sample_scenes", "images", "grace_hopper.jpg")
BEHAVIOURS = [
    "opengl_is_mesa_llvmpipe", "settings_show_no_keyframe_dots",
    "search_modal_finishes", "search_runs_modal", "search_progress_moves", "search_progress_bar_in_the_sidebar",
    "search_button_greyed_while_running", "search_escape_cancels", "search_cancel_keeps_last_result",
    "search_button_live_after_cancel", "search_progress_says_the_time_left",
    "search_progress_text_fits_its_panel", "search_progress_text_fits_the_status_bar",
    "scatter_disabled_reason_no_active_object", "scatter_disabled_reason_camera_active", "node_points_redo_header_fits",
    "point_set_added", "point_set_is_the_last_operator", "point_set_redo_replaces_the_object",
    "point_set_redo_sequence_does_not_keep_the_lattice_generator", "point_set_redo_makes_the_sequence",
    "scatter_added_one_object", "scatter_is_the_last_operator", "scatter_redo_replaces_the_object",
    "scatter_redo_changes_the_result", "scatter_redo_leaves_the_source_untouched", "scatter_ctrl_z_restores",
    "scatter_ctrl_shift_z_brings_back_the_redone_result",
    "scatter_even_runs_modal", "scatter_even_progress_moves", "scatter_progress_text_fits_its_panel",
    "scatter_progress_text_fits_the_status_bar", "scatter_button_greyed_while_running", "scatter_escape_cancels",
    "scatter_cancel_adds_nothing", "scatter_even_in_background_adds_the_points", "scatter_even_ctrl_z_restores",
    "bake_runs_modal", "bake_result_shown_in_image_editor", "bake_again_bakes_the_source_not_the_result",
    "bake_exists_error_names_the_ui_field", "bake_reads_the_image_open_in_its_editor",
    "bake_progress_text_fits_its_panel", "bake_progress_text_fits_the_status_bar",
    "rebake_adds_no_datablocks", "rebake_images_have_relative_paths",
    "no_checker_plane_error_is_short", "no_checker_plane_error_fits_the_window",
    "comparison_samplers_progress_text_fits_its_panel", "comparison_samplers_progress_text_fits_the_status_bar",
    "comparison_sheet_opens_fitted",
    "comparison_exists_error_names_the_ui_field", "comparison_refused_before_saving_a_temporary_blend",
    "comparison_progress_text", "comparison_progress_bar_in_its_panel",
    "comparison_progress_moves_while_the_reference_renders",
    "comparison_escape_in_reference", "comparison_cancelled_in_reference_writes_no_summary",
    "comparison_escape_in_samplers", "comparison_cancelled_in_samplers_writes_no_summary",
    "comparison_escape_in_cycles", "comparison_cancelled_in_cycles_writes_no_summary",
    "comparison_button_live_after_run", "comparison_pictures_loaded_with_users",
    "comparison_sheet_opens_in_an_image_editor", "comparison_plot_has_text",
    "search_escape_cancels_again", "reopened_file_shows_the_search_button", "run_state_is_not_scene_data",
    "opening_a_file_stops_the_running_search",
]


@pytest.fixture(scope="module")
def display():
    """An Xvfb display inside the chroot (the binary and its GL stack live there)."""
    number = 90 + os.getpid() % 100
    server = subprocess.Popen([RUN, "Xvfb", f":{number}", "-screen", "0", "1600x1000x24", "-nolisten", "tcp"],
                              stdout=subprocess.DEVNULL, stderr=subprocess.PIPE)
    time.sleep(2)
    assert server.poll() is None, server.stderr.read().decode()
    yield f":{number}"
    server.terminate()
    server.wait(10)


@pytest.fixture(scope="module")
def gui(user_blender, display, tmp_path_factory):
    out = os.environ.get("RANK1_GUI_OUT") or str(tmp_path_factory.mktemp("gui"))
    scene = tmp_path_factory.mktemp("scene") / "checkerboard.blend"
    built = user_blender.run("-b", "--factory-startup", "--python-exit-code", "1", "--python",
                             os.path.join(REPO, "sample_scenes", "build_checkerboard_scene.py"), "--", str(scene))
    assert built.returncode == 0, built.output
    run = user_blender.run("--python", os.path.join(HERE, "gui_driver.py"), "--", out, str(scene), IMAGE,
                           env={"DISPLAY": display, "LIBGL_ALWAYS_SOFTWARE": "1"}, timeout=600)
    with open(os.path.join(out, "console.txt"), "w") as log:
        log.write(run.output)
    return run


@pytest.mark.parametrize("name", BEHAVIOURS)
def test_behaviour(gui, name):
    assert_check_passed(gui.output, name)


def test_driver_ran_every_scenario(gui):
    assert_done(gui.output)
    crashed = [name for name, (passed, _) in results(gui.output).items() if name.endswith("_ran_to_the_end")]
    assert not crashed, crashed


def test_console_has_no_tracebacks_nor_image_or_font_warnings(gui):
    assert_console_clean(gui.output, done=False)      # the end is test_driver_ran_every_scenario's
