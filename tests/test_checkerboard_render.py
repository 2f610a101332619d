"""The renderer: exact cases, nearest plane, determinism, progress and cancel."""
import dataclasses

import numpy as np
import pytest

from rank1_lattice import Cancelled, Control
from rank1_lattice.checkerboard import samplers
from rank1_lattice.checkerboard.reference import reference, rmse
from rank1_lattice.checkerboard.render import Prepared, render
from rank1_lattice.checkerboard.scene import CheckerPlane
from checkerboard_helpers import IDENTITY, ground_scene, plane_matrix


def test_camera_looking_up_sees_only_the_world():
    scene = ground_scene((16, 8), pitch=-40.0)
    image = render(Prepared(scene), samplers.Jittered(4))
    assert image.shape == (8, 16, 3)
    np.testing.assert_array_equal(image, np.broadcast_to(np.float32(scene.world), image.shape))


def test_plane_of_one_colour_times_strength_fills_the_image():
    plane = CheckerPlane(IDENTITY, color1=(0.5, 0.25, 0.125), color2=(0.5, 0.25, 0.125), strength=2.0)
    scene = ground_scene((16, 8), pitch=90.0, plane=plane)
    image = render(Prepared(scene), samplers.Uniform(5))
    np.testing.assert_allclose(image, np.broadcast_to([1.0, 0.5, 0.25], image.shape), rtol=1e-6)


def test_orthographic_pixels_over_four_quarter_cells_average_exactly():
    """Straight-down orthographic camera, one pixel = one checker cell, shifted by half a
    cell: every pixel covers four quarter cells, two of each colour, and a 2 x 2 jittered
    grid puts one sample in each quarter: the mean is exactly (c1 + c2) / 2."""
    from rank1_lattice.checkerboard.scene import Camera
    from checkerboard_helpers import camera_matrix
    c1, c2 = (1.0, 0.0, 0.0), (0.0, 0.0, 1.0)
    plane = CheckerPlane(IDENTITY, scale=1.0, color1=c1, color2=c2)
    camera = Camera(camera_matrix((0.5, 0.5, 5.0), pitch=90.0), type="ORTHO", ortho_scale=8.0, clip_end=100.0)
    scene = dataclasses.replace(ground_scene((8, 8), plane=plane), camera=camera)
    image = render(Prepared(scene), samplers.Jittered(4, seed=7))
    np.testing.assert_allclose(image, np.broadcast_to([0.5, 0.0, 0.5], image.shape), atol=1e-6)
    # Without the shift each pixel is one cell, alternating colours like the texture.
    camera = dataclasses.replace(camera, matrix_world=camera_matrix((0.0, 0.0, 5.0), pitch=90.0))
    image = render(Prepared(dataclasses.replace(scene, camera=camera)), samplers.Jittered(4, seed=7))
    red = image[..., 0] == 1.0
    assert np.all(red ^ (image[..., 2] == 1.0))
    assert np.all(red[:, 1:] != red[:, :-1]) and np.all(red[1:] != red[:-1])


def test_nearest_plane_wins_and_a_hidden_plane_changes_nothing():
    scene = ground_scene((32, 16), pitch=15.0, yaw=10.0)
    below = CheckerPlane(plane_matrix((0, 0, -0.5)), color1=(0, 1, 0), color2=(1, 0, 1))
    both = dataclasses.replace(scene, planes=(below, scene.planes[0]))
    pattern = samplers.make("mmd", 16)
    np.testing.assert_array_equal(render(Prepared(both), pattern), render(Prepared(scene), pattern))


def test_clip_end_shows_the_world_beyond_it():
    scene = ground_scene((32, 16), pitch=5.0)
    near = dataclasses.replace(scene, camera=dataclasses.replace(scene.camera, clip_end=3.0))
    image = render(Prepared(near), samplers.make("mmd", 4))
    full = render(Prepared(scene), samplers.make("mmd", 4))
    world = np.all(image == np.float32(scene.world), axis=-1)
    assert world.sum() > np.all(full == np.float32(scene.world), axis=-1).sum()
    assert world[0].all()                                    # the top rows are far: world


def test_results_do_not_depend_on_threads_or_lattice_block_size():
    prepared = Prepared(ground_scene((40, 20), pitch=8.0, yaw=30.0))
    pattern = samplers.make("anisotropic", 16, 0, prepared.centre, 2.0)
    one = render(prepared, pattern, threads=1, block_samples=1 << 10)
    two = render(prepared, pattern, threads=2, block_samples=1 << 14)
    np.testing.assert_array_equal(one, two)
    jittered = samplers.Jittered(16, seed=3)
    np.testing.assert_array_equal(render(prepared, jittered, threads=1), render(prepared, jittered, threads=2))


def test_progress_reaches_the_end_and_cancel_stops():
    prepared = Prepared(ground_scene((32, 16)))
    control = Control()
    fractions = []
    render(prepared, samplers.Jittered(16), control, block_samples=1 << 10, on_progress=fractions.append)
    assert control.progress == 1.0 and fractions[-1] == 1.0 and len(fractions) > 1
    assert fractions == sorted(fractions)
    control = Control()
    with pytest.raises(Cancelled):
        render(prepared, samplers.Jittered(16), control, block_samples=1 << 10,
               on_progress=lambda fraction: control.cancel())


def test_error_falls_with_more_samples_and_the_reference_estimates_its_own_error(tmp_path):
    prepared = Prepared(ground_scene((48, 24), pitch=8.0, yaw=30.0))
    ref, info = reference(prepared, 4096, cache_dir=str(tmp_path))
    errors = [rmse(render(prepared, samplers.Jittered(n)), ref) for n in (4, 64)]
    assert errors[1] < errors[0] / 2
    # An independent second reference: their difference is about sqrt(2) x the estimate.
    other, _ = reference(prepared, 4096, seed=1, cache_dir=str(tmp_path))
    assert 0.5 < rmse(ref, other) / (np.sqrt(2) * info["estimated_error"]) < 2.0
    again, cached = reference(prepared, 4096, cache_dir=str(tmp_path))
    assert cached["cached"] and not info["cached"]
    np.testing.assert_array_equal(again, ref)


def test_heldout_scenes_are_fixed_valid_and_show_a_checker():
    from rank1_lattice.checkerboard.heldout import HELDOUT_COUNT, heldout_description, heldout_scenes
    from rank1_lattice.checkerboard.scene import validate
    scenes = heldout_scenes(resolution=(32, 16))
    assert len(scenes) == HELDOUT_COUNT and [s.camera.type for _, _, s in scenes].count("ORTHO") == 2
    assert heldout_description(3, resolution=(32, 16)) == heldout_description(3, resolution=(32, 16))
    for name, summary, scene in scenes:
        validate(scene)
        image = render(Prepared(scene), samplers.make("jittered", 4, 0))
        plane = scene.planes[0]
        colours = [np.multiply(plane.color1, plane.strength), np.multiply(plane.color2, plane.strength)]
        near = [np.abs(image - c).max(axis=-1) < 0.02 for c in colours]   # pixels inside one check
        assert near[0].any() and near[1].any(), (name, summary)           # both checks are seen
