"""One PETSc SNES Newton solve per time step, and the linear solvers inside it.

``mumps``: each Newton step is a MUMPS LU solve of the monolithic Jacobian.

``fieldsplit`` (Newton-Krylov for large meshes): FGMRES on the Jacobian
preconditioned by a multiplicative field split into the flow block (v, p) and
the stress block (S_1..S_m). The flow block is a Schur-complement split
(``selfp`` approximation of the pressure Schur complement, algebraic multigrid
on the velocity block); the stress block, a discontinuous mass plus upwind
transport matrix, is solved with block-Jacobi ILU.

``petsc_options`` go verbatim into the solver's options prefix and override
these defaults (e.g. ``{"snes_monitor": None, "ksp_type": "gmres"}``).
"""
from __future__ import annotations

import itertools

import numpy as np
from dolfinx import fem
from dolfinx.fem import petsc as fem_petsc
from petsc4py import PETSc

from viscogrow import compat
from viscogrow.fem.spaces import PRESSURE, VELOCITY

_prefixes = itertools.count()

MUMPS = {"ksp_type": "preonly", "pc_type": "lu", "pc_factor_mat_solver_type": "mumps"}
FIELDSPLIT = {
    "ksp_type": "fgmres", "ksp_rtol": 1e-10, "ksp_atol": 1e-14, "ksp_max_it": 500,
    "ksp_gmres_restart": 200,
    "pc_type": "fieldsplit", "pc_fieldsplit_type": "multiplicative",
    "fieldsplit_flow_ksp_type": "preonly",
    "fieldsplit_flow_pc_type": "fieldsplit",
    "fieldsplit_flow_pc_fieldsplit_type": "schur",
    "fieldsplit_flow_pc_fieldsplit_schur_fact_type": "full",
    "fieldsplit_flow_pc_fieldsplit_schur_precondition": "selfp",
    "fieldsplit_flow_fieldsplit_velocity_ksp_type": "preonly",
    "fieldsplit_flow_fieldsplit_velocity_pc_type": "gamg",
    "fieldsplit_flow_fieldsplit_pressure_ksp_type": "preonly",
    "fieldsplit_flow_fieldsplit_pressure_pc_type": "jacobi",
    "fieldsplit_stress_ksp_type": "preonly",
    "fieldsplit_stress_pc_type": "bjacobi",
    "fieldsplit_stress_sub_pc_type": "ilu",
}


def _owned_global_dofs(W, sub: int) -> np.ndarray:
    """Global indices of the owned dofs of sub-space ``sub`` of W."""
    _, local = W.sub(sub).collapse()
    local = np.asarray(local, dtype=np.int64)
    index_map = W.dofmap.index_map
    local = local[local < index_map.size_local * W.dofmap.index_map_bs]
    return local + index_map.local_range[0] * W.dofmap.index_map_bs


class NewtonSolver:
    """SNES on F(w) = 0 with Jacobian J, Dirichlet conditions by lifting."""

    def __init__(self, residual: fem.Form, jacobian: fem.Form, w: fem.Function, bcs: list,
                 linear_solver: str, petsc_options: dict, rtol: float, atol: float,
                 stol: float, max_iterations: int, number_of_modes: int):
        self.residual, self.jacobian, self.w, self.bcs = residual, jacobian, w, bcs
        comm = w.function_space.mesh.comm
        self.b = fem_petsc.create_vector(residual)
        self.A = fem_petsc.create_matrix(jacobian)
        self.x = compat.petsc_vector(w)
        W = w.function_space

        options = dict(MUMPS if linear_solver == "mumps" else FIELDSPLIT)
        options.update({"snes_type": "newtonls", "snes_linesearch_type": "basic",
                        "snes_rtol": rtol, "snes_atol": atol, "snes_stol": stol,
                        "snes_max_it": max_iterations, "snes_error_if_not_converged": True})
        options.update(petsc_options)
        prefix = f"viscogrow_{next(_prefixes)}_"
        database = PETSc.Options()
        for key, value in options.items():
            database.setValue(prefix + key, "" if value is None else value)

        self.snes = PETSc.SNES().create(comm)
        self.snes.setOptionsPrefix(prefix)
        self.snes.setFunction(self._assemble_residual, self.b)
        self.snes.setJacobian(self._assemble_jacobian, self.A)
        self.snes.setFromOptions()
        if linear_solver == "fieldsplit":
            self._set_fields(W, number_of_modes)
        for key in options:
            database.delValue(prefix + key)

    def _set_fields(self, W, number_of_modes: int) -> None:
        """Index sets of the flow and stress blocks, and of v and p inside the flow block."""
        velocity = _owned_global_dofs(W, VELOCITY)
        pressure = _owned_global_dofs(W, PRESSURE)
        stress = np.concatenate([_owned_global_dofs(W, 2 + i) for i in range(number_of_modes)])
        flow = np.sort(np.concatenate([velocity, pressure]))
        comm = W.mesh.comm
        make = lambda indices: PETSc.IS().createGeneral(np.sort(indices).astype(PETSc.IntType),
                                                         comm=comm)
        pc = self.snes.getKSP().getPC()
        pc.setFieldSplitIS(("flow", make(flow)), ("stress", make(stress)))
        # inside the flow block, rows are the flow dofs in ascending global order
        offset = comm.exscan(len(flow)) or 0
        position = np.searchsorted(flow, velocity)
        self._flow_fields = (make(position + offset),
                             make(np.searchsorted(flow, pressure) + offset))
        self.snes.getKSP().setOperators(self.A)
        self._flow_pc_ready = False

    def _configure_flow_split(self) -> None:
        pc = self.snes.getKSP().getPC()
        pc.setUp()
        flow_pc = pc.getFieldSplitSubKSP()[0].getPC()
        flow_pc.setFieldSplitIS(("velocity", self._flow_fields[0]),
                                ("pressure", self._flow_fields[1]))
        flow_pc.setFromOptions()
        self._flow_pc_ready = True

    def _assemble_residual(self, snes, x, b) -> None:
        x.ghostUpdate(addv=PETSc.InsertMode.INSERT, mode=PETSc.ScatterMode.FORWARD)
        if x.handle != self.x.handle:
            x.copy(self.x)
            self.x.ghostUpdate(addv=PETSc.InsertMode.INSERT, mode=PETSc.ScatterMode.FORWARD)
        with b.localForm() as local:
            local.set(0.0)
        fem_petsc.assemble_vector(b, self.residual)
        compat.apply_lifting(b, [self.jacobian], [self.bcs], [x], -1.0)
        b.ghostUpdate(addv=PETSc.InsertMode.ADD, mode=PETSc.ScatterMode.REVERSE)
        compat.set_bc(b, self.bcs, x, -1.0)

    def _assemble_jacobian(self, snes, x, A, P) -> None:
        A.zeroEntries()
        fem_petsc.assemble_matrix(A, self.jacobian, self.bcs)
        A.assemble()

    def solve(self) -> tuple[int, int]:
        """Solve in place for ``w``; returns (Newton iterations, KSP iterations)."""
        if hasattr(self, "_flow_fields") and not self._flow_pc_ready:
            self._assemble_jacobian(self.snes, self.x, self.A, self.A)
            self._configure_flow_split()
        self.snes.solve(None, self.x)
        self.x.ghostUpdate(addv=PETSc.InsertMode.INSERT, mode=PETSc.ScatterMode.FORWARD)
        return self.snes.getIterationNumber(), self.snes.getLinearSolveIterations()

    def destroy(self) -> None:
        self.snes.destroy()
        self.A.destroy()
        self.b.destroy()
