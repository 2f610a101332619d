"""Rank-1 lattice textures (paper Section 5.2): numpy and OpenImageIO only, no bpy.

pipeline (one bake, as the CLI and the operator run it), choose (the lattice
for an image, by measured error in fit mode), geometry (pixels and lattice
cells, exact), kernels (nearest and linear taps), fit (least-squares samples
by conjugate gradients), domain (the margin that keeps the torus seam off the
image), lattice_texture (samples, the EXR file), reconstruct, baselines (the
plain texture, the regular grid, the MMD lattice), shader_lookup (the
Lattice Material's float32 constants and limit), structure_tensor, image_io
(files), compare (Figures 13/14), cli (`bake`).
"""
