"""Placeholder: filled in by the checkerboard engineer."""
classes = ()
