"""The two rectangular geometries of the paper, meshed with Gmsh.

Channel (paper Fig. ``fig:channel``, SI "Viscoelastic Growing Matter in a
Channel"): walls at x = -W and x = +W, growth along y in 0 <= y <= H.

Layer (SI wrinkling): a strip of thickness h between two walls at x = 0 and
x = length, free faces at y = Y(x) - h/2 and y = Y(x) + h/2 about a midline Y.

Both have the boundaries ``wall_left``, ``wall_right``, ``bottom``, ``top``.
Channel meshes are graded towards the walls with a Gmsh distance/threshold field: the
element size is ``wall_mesh_size`` on the walls and grows linearly to
``mesh_size`` over ``grading_distance``. The layer's mesh is structured (Gmsh
transfinite, alternating diagonals): a layer that thickens e^{g t} at fixed length
stretches its cells across, so they start flat (``cells_along`` x ``cells_across``)
and may end tall without any cell degenerating (``fem/mesh_motion.py``).
"""
from __future__ import annotations

from typing import Callable

from mpi4py import MPI

from viscogrow.geometry.gmsh_io import MESHING_RANK, gmsh_session, model_to_mesh

BOUNDARIES = ("bottom", "wall_right", "top", "wall_left")  # counter-clockwise from y = min


def _rectangle(gmsh, x0: float, y0: float, width: float, height: float,
               mesh_size: float, wall_mesh_size: float | None,
               grading_distance: float | None, order: int,
               cells: tuple[int, int] | None = None) -> None:
    """Mesh [x0, x0 + width] x [y0, y0 + height] with named edges in the current model;
    ``cells`` = (along x, along y) makes it structured instead."""
    gmsh.model.add("rectangle")
    surface = gmsh.model.occ.addRectangle(x0, y0, 0.0, width, height)
    gmsh.model.occ.synchronize()
    gmsh.model.addPhysicalGroup(2, [surface], 1)
    gmsh.model.setPhysicalName(2, 1, "domain")
    edges = {}
    for dim, curve in gmsh.model.getBoundary([(2, surface)], oriented=False):
        cx, cy, _ = gmsh.model.occ.getCenterOfMass(dim, curve)
        if abs(cy - y0) < 1e-12 * height:
            edges["bottom"] = curve
        elif abs(cy - y0 - height) < 1e-12 * height:
            edges["top"] = curve
        elif abs(cx - x0) < 1e-12 * width:
            edges["wall_left"] = curve
        else:
            edges["wall_right"] = curve
    for tag, name in enumerate(BOUNDARIES, start=1):
        gmsh.model.addPhysicalGroup(1, [edges[name]], tag)
        gmsh.model.setPhysicalName(1, tag, name)

    if cells is not None:
        for name, count in (("bottom", cells[0]), ("top", cells[0]),
                            ("wall_left", cells[1]), ("wall_right", cells[1])):
            gmsh.model.mesh.setTransfiniteCurve(edges[name], count + 1)
        gmsh.model.mesh.setTransfiniteSurface(surface, "Alternate")
        gmsh.model.mesh.generate(2)
        gmsh.model.mesh.setOrder(order)
        return
    gmsh.model.mesh.setSize(gmsh.model.getEntities(0), mesh_size)
    gmsh.option.setNumber("Mesh.MeshSizeMax", mesh_size)
    if wall_mesh_size is not None and wall_mesh_size < mesh_size:
        distance = gmsh.model.mesh.field.add("Distance")
        gmsh.model.mesh.field.setNumbers(distance, "CurvesList",
                                         [edges["wall_left"], edges["wall_right"]])
        threshold = gmsh.model.mesh.field.add("Threshold")
        gmsh.model.mesh.field.setNumber(threshold, "InField", distance)
        gmsh.model.mesh.field.setNumber(threshold, "SizeMin", wall_mesh_size)
        gmsh.model.mesh.field.setNumber(threshold, "SizeMax", mesh_size)
        gmsh.model.mesh.field.setNumber(threshold, "DistMin", 0.0)
        gmsh.model.mesh.field.setNumber(threshold, "DistMax",
                                        grading_distance or 0.5 * width)
        gmsh.model.mesh.field.setAsBackgroundMesh(threshold)
        gmsh.option.setNumber("Mesh.MeshSizeExtendFromBoundary", 0)
        gmsh.option.setNumber("Mesh.MeshSizeFromPoints", 0)
    gmsh.model.mesh.generate(2)
    gmsh.model.mesh.setOrder(order)


def _mesh_rectangle(comm, msh_path, *rectangle):
    with gmsh_session(comm) as gmsh:
        if comm.rank == MESHING_RANK:
            _rectangle(gmsh, *rectangle)
            if msh_path is not None:
                gmsh.write(str(msh_path))
        return model_to_mesh(gmsh, comm, gdim=2)


def channel_mesh(half_width: float, length: float, mesh_size: float,
                 wall_mesh_size: float | None = None, grading_distance: float | None = None,
                 order: int = 1, comm: MPI.Comm = MPI.COMM_WORLD, msh_path: str | None = None):
    """(mesh, facet_tags, names) of the channel [-W, W] x [0, H]; ``msh_path`` also saves
    the Gmsh mesh (for :func:`read_msh` or inspection)."""
    return _mesh_rectangle(comm, msh_path, -half_width, 0.0, 2.0 * half_width, length,
                           mesh_size, wall_mesh_size, grading_distance, order)


def layer_mesh(length: float, thickness: float, cells_along: int, cells_across: int,
               midline: Callable | None = None, comm: MPI.Comm = MPI.COMM_WORLD,
               msh_path: str | None = None):
    """(mesh, facet_tags, names) of the layer 0 <= x <= length, |y - Y(x)| <= h/2 between
    walls, structured with ``cells_along`` x ``cells_across`` squares of two triangles:
    the rectangle's nodes shifted by the midline Y = ``midline(x)`` (NumPy; default 0),
    exact at the nodes of the straight-sided cells."""
    mesh, facet_tags, names = _mesh_rectangle(
        comm, msh_path, 0.0, -0.5 * thickness, length, thickness, max(length, thickness),
        None, None, 1, (cells_along, cells_across))
    if midline is not None:
        mesh.geometry.x[:, 1] += midline(mesh.geometry.x[:, 0])
    return mesh, facet_tags, names
