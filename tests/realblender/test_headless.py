"""The installed extension in a real Blender, headless (`blender -b`):
every operator, every `blender --command rank1 ...` command, every sample
scene opening, and a scene this Blender cannot read as one clear line."""
import json
import os

import pytest

from check_results import assert_check_passed, assert_console_clean
from conftest import REPO, needs_real_blender

pytestmark = needs_real_blender

IMAGE = os.path.join(REPO, "sample_scenes", "images", "grace_hopper.jpg")
OPERATOR_CHECKS = ["extension_enabled_from_user_repository", "search_exact_n56", "search_sequence_table1",
                   "search_anisotropic", "search_bad_input_is_one_line", "add_point_set_lattice",
                   "add_point_set_sequence_with_cells", "bake_lattice_texture", "checkerboard_scene_opens",
                   "checkerboard_comparison"]


@pytest.fixture(scope="module")
def scene(user_blender, tmp_path_factory):
    """The checkerboard sample scene, built by this Blender from its script."""
    path = tmp_path_factory.mktemp("scene") / "checkerboard.blend"
    built = user_blender.run("-b", "--factory-startup", "--python-exit-code", "1", "--python",
                             os.path.join(REPO, "sample_scenes", "build_checkerboard_scene.py"), "--", str(path))
    assert built.returncode == 0 and path.is_file(), built.output
    return str(path)


@pytest.fixture(scope="module")
def operators(user_blender, scene, tmp_path_factory):
    out = tmp_path_factory.mktemp("operators")
    run = user_blender.run("-b", "--python", os.path.join(REPO, "tests", "realblender", "headless_checks.py"),
                           "--", str(out), scene, IMAGE)
    return run


@pytest.mark.parametrize("name", OPERATOR_CHECKS)
def test_operator(operators, name):
    assert_check_passed(operators.output, name)


def test_operators_console_is_clean(operators):
    assert_console_clean(operators.output)


def rank1(user_blender, *args, cwd=None):
    return user_blender.run("-b", "--command", "rank1", *args, cwd=cwd)


def json_lines(run):
    return [json.loads(line) for line in run.stdout.splitlines() if line.startswith("{")]


def test_command_search(user_blender):
    run = rank1(user_blender, "search", "--n", "56", "--json")
    assert run.returncode == 0, run.output
    assert json_lines(run)[0]["g"] == [7, 4] and json_lines(run)[0]["min_dist_sq"] == 64


def test_command_mindist(user_blender):
    run = rank1(user_blender, "mindist", "--n", "56", "--g", "4,7", "--json")
    assert run.returncode == 0 and json_lines(run)[0]["min_dist_sq"] == 64, run.output


def test_command_sequence(user_blender):
    run = rank1(user_blender, "sequence", "--base", "3", "--m-max", "7", "--method", "restricted", "--json")
    assert run.returncode == 0 and json_lines(run)[0]["g"] == [47, 19], run.output


def test_command_anisotropic(user_blender):
    run = rank1(user_blender, "anisotropic", "--n", "56", "--angle", "303", "--width", "0.3", "--json")
    assert run.returncode == 0 and "similarity" in json_lines(run)[0], run.output


def test_command_points(user_blender, tmp_path):
    run = rank1(user_blender, "points", "--n", "1024", "--g", "31,15", "--out", str(tmp_path / "p.npy"))
    assert run.returncode == 0 and (tmp_path / "p.npy").stat().st_size >= 1024 * 16, run.output


def test_command_bake(user_blender, tmp_path):
    run = rank1(user_blender, "bake", IMAGE, "--n", "1024", "--mode", "tensor", "--out", str(tmp_path / "l.exr"), "--json")
    assert run.returncode == 0 and (tmp_path / "l.exr").is_file(), run.output


def test_command_checkerboard(user_blender, scene, tmp_path):
    run = rank1(user_blender, "checkerboard", scene, "--out", str(tmp_path / "cmp"), "--resolution", "64x32",
                "--spp", "4", "--reference-spp", "256", "--json")
    assert run.returncode == 0, run.output
    assert (tmp_path / "cmp" / "comparison.json").is_file() and (tmp_path / "cmp" / "error_vs_spp.png").is_file()
    assert_console_clean(run.output, done=False)


SCATTER_SCENE = ("import bpy, sys; bpy.data.batch_remove(bpy.data.objects); "
                 "bpy.ops.mesh.primitive_uv_sphere_add(); bpy.context.active_object.name = 'Rock'; "
                 "bpy.ops.wm.save_as_mainfile(filepath=sys.argv[-1])")
SCATTER_READ = ("import bpy, sys; bpy.ops.wm.open_mainfile(filepath=sys.argv[-1]); o = bpy.data.objects[{name!r}]; "
                "print('SCATTERED', len(o.data.attributes['index'].data), o.data.attributes['index'].data_type, "
                "o.parent is None and tuple(o.matrix_world.translation) == tuple(bpy.data.objects['Rock'].matrix_world.translation))")


def test_command_scatter(user_blender, tmp_path):
    """`blender --command rank1 scatter` of the installed zip: the scene is written with the points."""
    scene, out = tmp_path / "rock.blend", tmp_path / "rock_points.blend"
    built = user_blender.run("-b", "--factory-startup", "--python-exit-code", "1", "--python-expr", SCATTER_SCENE,
                             "--", str(scene))
    assert built.returncode == 0 and scene.is_file(), built.output
    run = rank1(user_blender, "scatter", str(scene), "--object", "Rock", "--count", "3000", "--out", str(out), "--json")
    assert run.returncode == 0 and out.is_file(), run.output
    answer = json_lines(run)[-1]
    assert answer["lattice"]["count"] == 3000 and answer["lattice"]["searched"], answer
    assert 0 < answer["points"] <= 3000 and answer["points"] + answer["dropped"] == 3000, answer
    read = user_blender.run("-b", "--factory-startup", "--python-expr", SCATTER_READ.format(name=answer["object"]),
                            "--", str(out))
    line = next(line for line in read.stdout.splitlines() if line.startswith("SCATTERED"))
    assert line == f"SCATTERED {answer['points']} INT True", read.output
    again = rank1(user_blender, "scatter", str(scene), "--object", "Rock", "--count", "10", "--out", str(out))
    assert again.returncode == 2 and "exists; pass --overwrite" in again.stderr and "Traceback" not in again.output
    area = rank1(user_blender, "scatter", str(scene), "--object", "Rock", "--count", "500", "--area", "--sequence",
                 "--out", str(tmp_path / "seq.blend"), "--json")
    assert area.returncode == 0 and json_lines(area)[-1]["points"] == 500, area.output
    assert_console_clean(run.output + area.output, done=False)


def test_command_reproduce(user_blender, tmp_path):
    run = rank1(user_blender, "reproduce", "--out", str(tmp_path / "paper"))
    assert run.returncode == 0 and (tmp_path / "paper" / "reproduce.md").is_file(), run.output


def test_command_bad_argument_is_one_line(user_blender):
    run = rank1(user_blender, "search", "--n", "0")
    assert run.returncode == 2, run.output
    assert "Traceback" not in run.output and "--n" in run.stderr, run.output


def test_scene_from_a_newer_blender_is_one_clear_line(user_blender, tmp_path):
    """A .blend this Blender cannot read: one line naming the scene, no traceback."""
    newer = tmp_path / "newer.blend"
    newer.write_bytes(b"BLENDER17-01v0503" + b"\0" * 4096)      # a Blender 5.3 header, nothing readable
    run = rank1(user_blender, "checkerboard", str(newer), "--out", str(tmp_path / "cmp"))
    assert run.returncode == 2, run.output
    errors = [line for line in run.stderr.splitlines() if "SCENE" in line]
    assert len(errors) == 1 and "Traceback" not in run.output, run.output


def test_every_sample_scene_builds_and_opens(user_blender, scene, tmp_path):
    """The sample scripts, run by a user with the installed extension; each .blend opens again."""
    points = tmp_path / "point_sets.blend"
    built = user_blender.run("-b", "--python-exit-code", "1", "--python",
                             os.path.join(REPO, "sample_scenes", "build_point_sets.py"), "--", "--out", str(points))
    assert built.returncode == 0 and points.is_file(), built.output
    for path, expected in ((scene, "Checker Plane"), (str(points), None)):
        opened = user_blender.run("-b", path, "--python-exit-code", "1", "--python-expr",
                                  "import bpy; print('OBJECTS', sorted(o.name for o in bpy.data.objects))")
        assert opened.returncode == 0 and "OBJECTS" in opened.stdout, opened.output
        assert "newer version" not in opened.output and "Traceback" not in opened.output, opened.output
        if expected:
            assert expected in opened.stdout, opened.stdout
