"""Rank-1 lattice textures (paper Section 5.2): numpy and OpenImageIO only, no bpy.

image_io (files), structure_tensor, choose (the lattice for an image), pipeline (one bake),
geometry (pixels and lattice cells), lattice_texture (bake, EXR),
reconstruct, baselines, compare (Figures 13/14), cli (`bake`).
"""
