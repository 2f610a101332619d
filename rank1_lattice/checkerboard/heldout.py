"""Generated checkerboard scenes that no sampler setting was tuned on.

Each scene is one infinite checker ground plane (z = 0) seen by a camera
whose height, pitch (down from the horizontal), roll, heading, lens,
orthographic or perspective type, checker scale and colours and the world
colour are drawn from a seeded generator, so the set is the same on every
machine.  The scenes are plain descriptions (scene.scene_from_dict reads
them), so rendering them needs no .blend and no Blender.
"""
import math

import numpy as np

from .scene import scene_from_dict

HELDOUT_SEED = 20260515
HELDOUT_COUNT = 8
ORTHOGRAPHIC_EVERY = 4          # scenes 3 and 7 of 8 are orthographic


def camera_matrix(position, pitch, roll=0.0, heading=0.0):
    """Blender camera-to-world (rows): looking along +y turned by `heading` about z,
    tilted `pitch` degrees down, then rolled `roll` degrees about its view axis."""
    def rotation(axis, degrees):
        c, s = math.cos(math.radians(degrees)), math.sin(math.radians(degrees))
        i, j = [(1, 2), (2, 0), (0, 1)][axis]
        m = np.eye(3)
        m[i, i], m[i, j], m[j, i], m[j, j] = c, -s, s, c
        return m
    m = np.eye(4)
    m[:3, :3] = rotation(2, heading) @ rotation(0, 90.0 - pitch) @ rotation(2, roll)
    m[:3, 3] = position
    return m.tolist()


def _colour(rng, low, high):
    return [float(v) for v in rng.uniform(low, high, 3)]


def heldout_description(index, seed=HELDOUT_SEED, resolution=(128, 64)):
    """The description (a dict for scene_from_dict) of held-out scene `index`."""
    rng = np.random.default_rng((seed, index))
    orthographic = index % ORTHOGRAPHIC_EVERY == ORTHOGRAPHIC_EVERY - 1
    height = float(rng.uniform(0.3, 4.0))
    pitch = float(rng.uniform(20.0, 70.0) if orthographic else rng.uniform(2.0, 35.0))
    roll = float(rng.uniform(-35.0, 35.0))
    heading = float(rng.uniform(0.0, 360.0))
    lens = float(np.exp(rng.uniform(math.log(18.0), math.log(135.0))))
    camera = {"matrix_world": camera_matrix((0.0, 0.0, height), pitch, roll, heading),
              "type": "ORTHO" if orthographic else "PERSP", "lens": lens,
              "ortho_scale": float(rng.uniform(2.0, 12.0) * height), "clip_start": 0.01, "clip_end": 1e7,
              "name": f"heldout-{index}"}
    # The checker scale puts 3 to 30 checks across the image where its centre ray meets the plane,
    # so every scene shows a checker (and not one check, or noise).
    centre_distance = height / math.sin(math.radians(pitch))
    across = camera["ortho_scale"] if orthographic else centre_distance * 36.0 / lens
    checks = float(np.exp(rng.uniform(math.log(3.0), math.log(30.0))))
    plane = {"matrix_world": np.eye(4).tolist(), "texture_matrix": np.eye(4).tolist(), "coordinate": "OBJECT",
             "scale": checks / across,
             "color1": _colour(rng, 0.5, 1.0), "color2": _colour(rng, 0.0, 0.25), "strength": 1.0,
             "name": "ground"}
    summary = (f"{'ortho' if orthographic else 'persp'} h={height:.2f} pitch={pitch:.1f} roll={roll:.1f} "
               f"{'' if orthographic else f'lens={lens:.0f}mm '}scale={plane['scale']:.2f}")
    return {"camera": camera, "planes": [plane], "world": _colour(rng, 0.1, 0.8),
            "resolution": list(resolution), "unsupported": [], "summary": summary}


def heldout_scenes(count=HELDOUT_COUNT, seed=HELDOUT_SEED, resolution=(128, 64)):
    """[(name, summary, Scene)] of the held-out set."""
    scenes = []
    for index in range(count):
        description = heldout_description(index, seed, resolution)
        scenes.append((f"heldout-{index}", description.pop("summary"), scene_from_dict(description)))
    return scenes
