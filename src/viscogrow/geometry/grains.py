"""A channel with circular grains (issue 6, "Pores with grains"), meshed with Gmsh.

The cell is [-W, W] x [0, l] minus the disks (x_k, y_k, r_k). Boundaries:
``walls`` (x = +-W, both normal to x, so v.n = 0 can be imposed strongly),
``inlet`` (y = 0), ``outlet`` (y = l) and ``grain_<k>`` for each disk k.
The element size is ``grain_mesh_size`` on the grains and grows linearly to
``mesh_size`` over ``grading_distance`` (a Gmsh distance/threshold field).

Porosity is the fluid fraction of the cell, phi = 1 - sum_k pi r_k^2 / (2 W l).
:func:`random_grains` places N equal disks by random sequential addition (seeded):
N = round((1 - phi) 2 W l / (pi r^2)) at the requested radius, then the radius is
rescaled to r = sqrt((1 - phi) 2 W l / (N pi)), so that the geometric porosity is
the target exactly; the mesh's polygonal circles differ from it by O(h^2).

:func:`grain_forces` integrates the Cauchy traction over each grain:
F_k = -int_{grain_k} sigma n ds with n the outward normal of the fluid (it points
into the grain), sigma = sum_i S_i - p I; drag is F_y (along the mean flow +y),
lift F_x.
"""
from __future__ import annotations

import math

import numpy as np
import ufl
from dolfinx import fem
from mpi4py import MPI

from viscogrow.fem.spaces import as_symmetric_tensor
from viscogrow.geometry.gmsh_io import MESHING_RANK, gmsh_session, model_to_mesh


def porosity(half_width: float, length: float, grains) -> float:
    """Fluid fraction 1 - sum pi r^2 / (2 W l) of the cell."""
    return 1.0 - sum(math.pi * r**2 for _, _, r in grains) / (2 * half_width * length)


def random_grains(half_width: float, length: float, target_porosity: float, radius: float,
                  seed: int = 0, gap: float | None = None, margin: float | None = None,
                  attempts: int = 100000) -> list[tuple[float, float, float]]:
    """Equal non-overlapping disks at the target porosity (module docstring).

    Grains keep ``gap`` (default r/2) from each other and from the walls and stay
    ``margin`` (default 2r) away from the inlet and the outlet, where the flow
    enters and leaves undisturbed."""
    if not 0 < target_porosity < 1:
        raise ValueError(f"target_porosity: expected a number in (0, 1), got {target_porosity}")
    area = 2 * half_width * length
    count = max(1, round((1 - target_porosity) * area / (math.pi * radius**2)))
    radius = math.sqrt((1 - target_porosity) * area / (count * math.pi))
    gap = 0.5 * radius if gap is None else gap
    margin = 2 * radius if margin is None else margin
    low = np.array([-half_width + radius + gap, margin + radius])
    high = np.array([half_width - radius - gap, length - margin - radius])
    if np.any(high <= low):
        raise ValueError(f"grains of radius {radius:.3g} do not fit in the cell")
    rng = np.random.default_rng(seed)
    centres = []
    for _ in range(attempts):
        centre = rng.uniform(low, high)
        if all(np.hypot(*(centre - other)) >= 2 * radius + gap for other in centres):
            centres.append(centre)
            if len(centres) == count:
                return [(float(x), float(y), radius) for x, y in centres]
    raise ValueError(f"placed only {len(centres)} of {count} grains in {attempts} attempts: "
                     "lower the solid fraction or the gap")


def grains_mesh(half_width: float, length: float, grains, mesh_size: float,
                grain_mesh_size: float | None = None, grading_distance: float | None = None,
                order: int = 1, comm: MPI.Comm = MPI.COMM_WORLD, msh_path: str | None = None):
    """(mesh, facet_tags, names) of the cell with the grains [(x, y, r), ...]."""
    with gmsh_session(comm) as gmsh:
        if comm.rank == MESHING_RANK:
            _cell(gmsh, half_width, length, list(grains), mesh_size,
                  grain_mesh_size or mesh_size / 4, grading_distance, order)
            if msh_path is not None:
                gmsh.write(str(msh_path))
        return model_to_mesh(gmsh, comm, gdim=2)


def _cell(gmsh, half_width, length, grains, mesh_size, grain_mesh_size, grading_distance,
          order) -> None:
    gmsh.model.add("grains")
    occ = gmsh.model.occ
    box = occ.addRectangle(-half_width, 0.0, 0.0, 2 * half_width, length)
    disks = [occ.addDisk(x, y, 0.0, r, r) for x, y, r in grains]
    if disks:
        (surface,), _ = occ.cut([(2, box)], [(2, disk) for disk in disks])
    else:
        surface = (2, box)
    occ.synchronize()
    gmsh.model.addPhysicalGroup(2, [surface[1]], 1)
    gmsh.model.setPhysicalName(2, 1, "domain")

    groups = {"walls": [], "inlet": [], "outlet": []}
    groups.update({f"grain_{k}": [] for k in range(len(grains))})
    scale = max(half_width, length)
    for _, curve in gmsh.model.getBoundary([surface], oriented=False):
        cx, cy, _ = occ.getCenterOfMass(1, curve)
        if abs(cy) < 1e-9 * scale:
            groups["inlet"].append(curve)
        elif abs(cy - length) < 1e-9 * scale:
            groups["outlet"].append(curve)
        elif abs(abs(cx) - half_width) < 1e-9 * scale:
            groups["walls"].append(curve)
        else:  # a full circle's centre of mass is the grain's centre
            k = int(np.argmin([math.hypot(cx - x, cy - y) for x, y, _ in grains]))
            groups[f"grain_{k}"].append(curve)
    for tag, (name, curves) in enumerate(groups.items(), start=1):
        if not curves:
            raise ValueError(f"boundary {name!r} is missing: grains must lie inside the cell")
        gmsh.model.addPhysicalGroup(1, curves, tag)
        gmsh.model.setPhysicalName(1, tag, name)

    gmsh.option.setNumber("Mesh.MeshSizeMax", mesh_size)
    if grains:
        distance = gmsh.model.mesh.field.add("Distance")
        gmsh.model.mesh.field.setNumbers(
            distance, "CurvesList", [c for name, cs in groups.items()
                                     if name.startswith("grain_") for c in cs])
        gmsh.model.mesh.field.setNumber(distance, "NumPointsPerCurve", 200)
        threshold = gmsh.model.mesh.field.add("Threshold")
        gmsh.model.mesh.field.setNumber(threshold, "InField", distance)
        gmsh.model.mesh.field.setNumber(threshold, "SizeMin", grain_mesh_size)
        gmsh.model.mesh.field.setNumber(threshold, "SizeMax", mesh_size)
        gmsh.model.mesh.field.setNumber(threshold, "DistMin", 0.0)
        gmsh.model.mesh.field.setNumber(
            threshold, "DistMax", grading_distance or min(r for _, _, r in grains))
        gmsh.model.mesh.field.setAsBackgroundMesh(threshold)
        gmsh.option.setNumber("Mesh.MeshSizeExtendFromBoundary", 0)
        gmsh.option.setNumber("Mesh.MeshSizeFromPoints", 0)
        gmsh.option.setNumber("Mesh.MeshSizeFromCurvature", 0)
    gmsh.model.mesh.generate(2)
    gmsh.model.mesh.setOrder(order)


def grain_forces(mesh, facet_tags, names: dict[str, int], pressure, stresses) -> dict:
    """{grain name: (drag F_y, lift F_x)} of F = -int sigma n ds, sigma = sum_i S_i - p I
    (``stresses``: the modes' 3-component Functions (S_xx, S_xy, S_yy))."""
    n = ufl.FacetNormal(mesh)
    ds = ufl.Measure("ds", domain=mesh, subdomain_data=facet_tags)
    sigma = sum(as_symmetric_tensor(S) for S in stresses) - pressure * ufl.Identity(2)
    traction = -ufl.dot(sigma, n)
    forces = {}
    for name, tag in names.items():
        if name.startswith("grain_"):
            lift, drag = (mesh.comm.allreduce(
                fem.assemble_scalar(fem.form(traction[i] * ds(tag))), op=MPI.SUM)
                for i in range(2))
            forces[name] = (drag, lift)
    return forces
