"""Image Editor operator and panel for lattice textures (filled in below)."""
classes = ()
