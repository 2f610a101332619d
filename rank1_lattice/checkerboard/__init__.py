"""Checkerboard anti-aliasing (paper Section 5.1): a numpy renderer for
infinite checker planes seen by a Blender camera, its pixel samplers, and
the comparison against a reference and against Cycles.

Nothing here imports bpy: the scene arrives as plain data (scene.py).
"""
