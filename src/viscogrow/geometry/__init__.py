"""Gmsh geometries. Each builder returns ``(mesh, facet_tags, names)`` with
``names`` mapping every boundary's physical-group name to its facet tag."""
from viscogrow.geometry.gmsh_io import read_msh
from viscogrow.geometry.rectangles import channel_mesh, layer_mesh

__all__ = ["channel_mesh", "layer_mesh", "read_msh"]
