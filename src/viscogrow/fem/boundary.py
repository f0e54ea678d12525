"""Strong (Dirichlet) parts of the boundary conditions, by boundary name.

``no_slip``: v = 0. ``inflow``: v = velocity(x, t), re-interpolated at every
step. ``frictionless``, ``symmetry`` and ``navier_slip``: v.n = 0 as a
Dirichlet condition on the normal velocity component, which needs the
boundary to be a straight line normal to a coordinate axis; their traction
parts are natural (``forms.py``). ``traction_free`` has no strong part.

Without a ``traction_free`` boundary the pressure is fixed only up to a
constant; then one pressure dof (the first one owned by rank 0) is pinned to
zero, which keeps the Jacobian regular for LU and for the field split alike.
"""
from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
import ufl
from dolfinx import fem
from mpi4py import MPI
from petsc4py import PETSc

from viscogrow import compat
from viscogrow.fem.problem import FEMProblem
from viscogrow.fem.spaces import PRESSURE, VELOCITY

NORMAL_VELOCITY_KINDS = ("frictionless", "symmetry", "navier_slip")


def normal_axis(problem: FEMProblem, name: str) -> int:
    """The coordinate axis normal to the straight boundary ``name``.

    int |n_j| ds equals the boundary length for the normal axis j and
    vanishes for the others."""
    mesh = problem.mesh
    n = ufl.FacetNormal(mesh)
    ds = ufl.Measure("ds", domain=mesh, subdomain_data=problem.facet_tags)
    tag = problem.boundary_names[name]
    length = mesh.comm.allreduce(fem.assemble_scalar(fem.form(1.0 * ds(tag))), op=MPI.SUM)
    for axis in range(mesh.geometry.dim):
        projection = mesh.comm.allreduce(
            fem.assemble_scalar(fem.form(abs(n[axis]) * ds(tag))), op=MPI.SUM)
        if abs(projection - length) <= 1e-10 * length:
            return axis
    raise ValueError(f"v.n = 0 on boundary {name!r} needs a straight boundary normal "
                     "to a coordinate axis")


@dataclass
class DirichletConditions:
    """The Dirichlet conditions and the step-dependent data behind them."""

    bcs: list = field(default_factory=list)
    prescribed: list = field(default_factory=list)  # (Function, Expression) re-interpolated in time
    fixes_pressure: bool = False                     # some boundary prescribes the normal traction

    def update(self) -> None:
        """Re-interpolate prescribed velocities at the current time constant."""
        for function, expression in self.prescribed:
            function.interpolate(expression)


def dirichlet_conditions(problem: FEMProblem, W, t: fem.Constant) -> DirichletConditions:
    missing = set(problem.boundary_names) - set(problem.boundary_conditions)
    if missing:
        raise ValueError(f"no boundary condition for {sorted(missing)}")
    mesh = problem.mesh
    fdim = mesh.topology.dim - 1
    mesh.topology.create_connectivity(fdim, mesh.topology.dim)
    x = ufl.SpatialCoordinate(mesh)
    conditions = DirichletConditions()
    velocity_space, _ = W.sub(VELOCITY).collapse()
    for name, condition in problem.boundary_conditions.items():
        tag = problem.boundary_names[name]
        facets = problem.facet_tags.indices[problem.facet_tags.values == tag]
        if condition.kind == "traction_free":
            conditions.fixes_pressure = True
        elif condition.kind in NORMAL_VELOCITY_KINDS:
            component = W.sub(VELOCITY).sub(normal_axis(problem, name))
            dofs = fem.locate_dofs_topological(component, fdim, facets)
            conditions.bcs.append(fem.dirichletbc(PETSc.ScalarType(0), dofs, component))
        else:  # no_slip, inflow
            dofs = fem.locate_dofs_topological((W.sub(VELOCITY), velocity_space), fdim, facets)
            value = fem.Function(velocity_space)
            if condition.kind == "inflow":
                expression = compat.expression(condition.velocity(x, t), velocity_space)
                conditions.prescribed.append((value, expression))
            conditions.bcs.append(fem.dirichletbc(value, dofs, W.sub(VELOCITY)))
    if not conditions.fixes_pressure:
        conditions.bcs.append(_pressure_pin(W))
    conditions.update()
    return conditions


def _pressure_pin(W):
    _, dofs = W.sub(PRESSURE).collapse()
    owned = W.dofmap.index_map.size_local * W.dofmap.index_map_bs
    dofs = np.asarray(dofs, dtype=np.int32)
    pinned = dofs[dofs < owned][:1] if W.mesh.comm.rank == 0 else dofs[:0]
    return fem.dirichletbc(PETSc.ScalarType(0), pinned, W.sub(PRESSURE))
