"""One PETSc SNES Newton solve per time step, and the linear solvers inside it.

``mumps``: each Newton step is a MUMPS LU solve of the monolithic Jacobian.

``fieldsplit`` (Newton-Krylov for large meshes): FGMRES on the Jacobian,
preconditioned by a field split of the separately assembled block-diagonal
matrix of ``forms.block_preconditioner``: the exact stress block, and for
(v, p) the Stokes Schur-complement pair, a viscous operator with the
effective viscosity of the eliminated stresses and the pressure mass matrix
scaled by its inverse. Without solvent viscosity the velocity block of the
Jacobian itself is empty (v acts only through S), which is why the flow
blocks come from the eliminated-stress Schur complement rather than from the
Jacobian. The split is multiplicative over (stress, velocity, pressure)
and takes its off-diagonal couplings from the Jacobian (block Gauss-Seidel).
Blocks: block-Jacobi ILU (stress), conjugate gradients to 1e-2 with
algebraic multigrid (velocity; a single multigrid cycle lets the outer
iteration count grow with 1/h), Jacobi (pressure mass matrix).

``commutator``: the same multiplicative split (FGMRES, rtol 1e-8), with the velocity
block the transport-commutator approximation of the eliminated-stress Schur complement,
M^{-1} F K_S^{-1} (``forms.velocity_transport_forms``), with DG stresses plus the
grid-scale term K_S^{-1} J K_S^{-1} of their upwind fluxes (``forms.velocity_flux_jumps``;
a petsc4py PC of solves and products, :class:`CommutatorPC`), K_S the eta_eff viscous
operator plus the present stresses' upper-convected and transport terms
(``forms.elastic_stiffness``), and the pressure block the pressure-space transport
-F_p/eta_eff (``forms.pressure_transport``).
Where the flow is uniform the approximation is exact and the outer iteration ends in
three steps, so the block solves must be exact to well below the outer rtol, or Newton
takes an extra iteration: the stiffness K_S (not symmetric) and the mass M factored by
MUMPS, the stress and pressure blocks by GMRES with block-Jacobi ILU to 1e-13 (on the
stress block, MUMPS made two ranks slower than one, on the pressure block it cost a
tenth of the 2-rank speed-up; conjugate gradients on M, even to 1e-13, doubled the outer
count on the finest channel mesh). Where no boundary fixes the pressure level the
constant pressure is the Jacobian's null space (``boundary.py``; a pinned dof made the
count grow with 1/h even for a nearly viscous pore). Its Krylov count stays bounded as h
halves at fixed dt where the flow is uniform along the transport (the channel) or the
stresses' transport is small beside eta_eff (the manufactured solution with eta_s = eta);
where the transport dominates over a cell of a non-uniform flow (the manufactured
solution without solvent, the viscoelastic pore, with or without slip) it converges, but
its count grows with 1/h, and the pore with a traction-free outlet does not converge
(the measurements: benchmarks/bench_fem_solver.py, docs/findings/fem-solver.md).
``mumps`` stays the default of :class:`~viscogrow.fem.problem.FEMProblem`.

``petsc_options`` go verbatim into the solver's options prefix and override
these defaults (e.g. ``{"snes_monitor": None, "ksp_type": "gmres"}``).
"""

from __future__ import annotations

import itertools
from dataclasses import dataclass

import numpy as np
from dolfinx import fem
from dolfinx.fem import petsc as fem_petsc
from petsc4py import PETSc

from viscogrow import compat
from viscogrow.fem.spaces import PRESSURE, VELOCITY

_prefixes = itertools.count()

MUMPS = {"ksp_type": "preonly", "pc_type": "lu", "pc_factor_mat_solver_type": "mumps"}
FIELDSPLIT = {
    "ksp_type": "fgmres",
    "ksp_rtol": 1e-8,
    "ksp_atol": 1e-14,
    "ksp_max_it": 1000,
    # unrestarted (PETSc allocates the directions as they are used): restarting at 200
    # took the pore on h = 0.05 from 401 to 516 iterations per Newton step, and longer;
    # a basis that long loses orthogonality under classical Gram-Schmidt (PETSc 3.18
    # stalled on the tau = 1e-4 pore, test_fem_limits), so refine when needed
    "ksp_gmres_restart": 1000,
    "ksp_gmres_cgs_refinement_type": "refine_ifneeded",
    "pc_type": "fieldsplit",
    "pc_fieldsplit_type": "multiplicative",
    "pc_fieldsplit_off_diag_use_amat": True,
    "fieldsplit_stress_ksp_type": "preonly",
    "fieldsplit_stress_pc_type": "bjacobi",
    "fieldsplit_stress_sub_pc_type": "ilu",
    "fieldsplit_velocity_ksp_type": "cg",
    "fieldsplit_velocity_ksp_rtol": 1e-2,
    "fieldsplit_velocity_pc_type": "gamg",
    "fieldsplit_pressure_ksp_type": "preonly",
    "fieldsplit_pressure_pc_type": "jacobi",
}

# FIELDSPLIT with the velocity block's Schur complement by the transport commutator;
# blocks solved exactly (newton.py docstring)
_LU = {"ksp_type": "preonly", "pc_type": "lu", "pc_factor_mat_solver_type": "mumps"}
_ILU = {
    "ksp_type": "gmres",
    "pc_type": "bjacobi",
    "sub_pc_type": "ilu",
    "ksp_rtol": 1e-13,
    "ksp_max_it": 1000,
}
COMMUTATOR = {
    **{key: value for key, value in FIELDSPLIT.items() if not key.startswith("fieldsplit_")},
    **{
        f"fieldsplit_{block}_{key}": value
        for block, options in (
            ("stress", _ILU),
            ("velocity_stiffness", _LU),
            ("velocity_mass", _LU),
        )
        for key, value in options.items()
    },
    "fieldsplit_velocity_ksp_type": "preonly",
    "fieldsplit_velocity_pc_type": "none",
    **{f"fieldsplit_pressure_{key}": value for key, value in _ILU.items()},
}
SOLVER_OPTIONS = {"mumps": MUMPS, "fieldsplit": FIELDSPLIT, "commutator": COMMUTATOR}


DIVERGENCE = 1e4  # |F| above this multiple of its start: diverged (PETSc's default divtol)
STALL_REDUCTION = 1e-5  # |F| fell to this fraction of its start (near a solution) ...
STALL_PROGRESS = 0.1  # ... and the later half stayed within a factor 1/this of it


def stalled(norms) -> bool:
    """Whether a failed Newton history of |F| (``norms``, one per iterate) stalled near a
    solution: |F| fell to STALL_REDUCTION of its start within the first half of the
    iterations, and the second half neither lowered it nor raised it by more than a
    factor 1/STALL_PROGRESS (a history that runs away from there, DIVERGED_DTOL, left
    the solution rather than stalled at it). With a regular Jacobian Newton converges
    quadratically from there; with exact (LU) solves a stall means a nearly singular
    Jacobian: a fold of the branch or a singularity of the discretisation (docs/findings/
    grains-high-gtau.md: the grain cells' ends, |F| 2.4e1, 8.8e-6, then 24 iterations at 1e-6); with
    Krylov solves it may be their tolerance."""
    norms = np.asarray(norms, dtype=float)
    if len(norms) < 4 or not np.isfinite(norms).all():
        return False
    half = len(norms) // 2
    early = norms[: half + 1].min()
    late = norms[half:]
    return bool(
        early <= STALL_REDUCTION * norms[0]
        and late.min() > STALL_PROGRESS * early
        and late.max() < early / STALL_PROGRESS
    )


def _owned_global_dofs(W, sub: int) -> np.ndarray:
    """Global indices of the owned dofs of sub-space ``sub`` of W."""
    _, local = W.sub(sub).collapse()
    local = np.asarray(local, dtype=np.int64)
    index_map = W.dofmap.index_map
    local = local[local < index_map.size_local * W.dofmap.index_map_bs]
    return local + index_map.local_range[0] * W.dofmap.index_map_bs


def _pressure_null_space(A, W) -> PETSc.NullSpace:
    """The constant pressure as the null space of A, on both sides (the continuity rows
    sum to zero for balanced data, ``boundary.MassBalance``), set on A."""
    constant = A.createVecRight()
    constant.set(0.0)
    dofs = _owned_global_dofs(W, PRESSURE).astype(PETSc.IntType)
    constant.setValues(dofs, np.ones(len(dofs)))
    constant.assemble()
    constant.normalize()
    null_space = PETSc.NullSpace().create(vectors=[constant], comm=W.mesh.comm)
    A.setNullSpace(null_space)
    A.setTransposeNullSpace(null_space)
    return null_space


@dataclass
class VelocityCommutator:
    """The compiled F and M of ``forms.velocity_transport_forms``, J of
    ``forms.velocity_flux_jumps`` (None without upwind fluxes) and the velocity's
    Dirichlet conditions (their rows become identity rows in F and M, as in the
    Jacobian, and zero rows in J)."""

    transport: fem.Form
    mass: fem.Form
    jumps: fem.Form | None
    bcs: list

    def _matrices(self):
        yield self.F, self.transport, 1.0
        yield self.M, self.mass, 1.0
        if self.jumps is not None:
            yield self.J, self.jumps, 0.0

    def create(self):
        self.F = fem_petsc.create_matrix(self.transport)
        self.M = fem_petsc.create_matrix(self.mass)
        self.J = None if self.jumps is None else fem_petsc.create_matrix(self.jumps)

    def assemble(self) -> None:
        for matrix, form, diagonal in self._matrices():
            matrix.zeroEntries()
            fem_petsc.assemble_matrix(matrix, form, self.bcs, diagonal=diagonal)
            matrix.assemble()

    def destroy(self) -> None:
        for matrix, _, _ in self._matrices():
            matrix.destroy()


class CommutatorPC:
    """petsc4py PC of the velocity block: y = M^{-1} F z + K^{-1} J z, z = K^{-1} x
    (``forms.velocity_transport_forms``, ``forms.velocity_flux_jumps``), K the block's
    preconditioning matrix (eta_eff times the viscous operator plus the elastic
    stiffness). The solves are PETSc KSPs (options ``fieldsplit_velocity_stiffness_`` and
    ``_mass_``); the second solve with K reuses its factors."""

    def __init__(self, commutator: VelocityCommutator, velocity: PETSc.IS, prefix: str):
        self.commutator, self.velocity, self.prefix = commutator, velocity, prefix
        self.F = self.M = self.J = None
        self.stiffness = self.mass = None
        self.work = ()

    def setUp(self, pc) -> None:
        _, K = pc.getOperators()
        commutator = self.commutator
        self.F = commutator.F.createSubMatrix(self.velocity, self.velocity, self.F)
        self.M = commutator.M.createSubMatrix(self.velocity, self.velocity, self.M)
        if commutator.J is not None:
            self.J = commutator.J.createSubMatrix(self.velocity, self.velocity, self.J)
        if self.stiffness is None:
            self.stiffness, self.mass = (PETSc.KSP().create(pc.comm) for _ in range(2))
            for ksp, name in ((self.stiffness, "stiffness"), (self.mass, "mass")):
                ksp.setOptionsPrefix(f"{self.prefix}{name}_")
        self.stiffness.setOperators(K)
        self.mass.setOperators(self.M)
        for ksp in (self.stiffness, self.mass):
            ksp.setFromOptions()
            ksp.setUp()
        if not self.work:
            self.work = (*K.createVecs(), K.createVecRight())

    def apply(self, pc, x, y) -> None:
        first, second, third = self.work
        self.stiffness.solve(x, first)
        self.F.mult(first, second)
        self.mass.solve(second, y)
        if self.J is not None:
            self.J.mult(first, second)
            self.stiffness.solve(second, third)
            y.axpy(1.0, third)

    def destroy(self, pc) -> None:
        for item in (self.F, self.M, self.J, self.stiffness, self.mass, *self.work):
            if item is not None:
                item.destroy()


class NewtonSolver:
    """SNES on F(w) = 0 with Jacobian J, Dirichlet conditions by lifting."""

    def __init__(
        self,
        residual: fem.Form,
        jacobian: fem.Form,
        preconditioner: fem.Form | None,
        w: fem.Function,
        bcs: list,
        linear_solver: str,
        petsc_options: dict,
        rtol: float,
        atol: float,
        stol: float,
        max_iterations: int,
        number_of_modes: int,
        commutator: VelocityCommutator | None = None,
        pressure_null_space: bool = False,
        mesh_coupling=None,
        error_tolerance: float = 0.0,
    ):
        self.residual, self.jacobian, self.w, self.bcs = residual, jacobian, w, bcs
        comm = w.function_space.mesh.comm
        self.b = fem_petsc.create_vector(residual)
        self.A = fem_petsc.create_matrix(jacobian)
        # a mesh moving inside Newton (mesh_motion.MeshInNewton): the residual on the
        # iterate's mesh, and the operator the Jacobian plus the mesh's share
        self.mesh_coupling = mesh_coupling
        self.operator = mesh_coupling.create_matrix(self.A) if mesh_coupling else self.A
        self.preconditioner = preconditioner
        self.P = fem_petsc.create_matrix(preconditioner) if preconditioner else self.operator
        # SNES iterates in x; the forms read w, which every evaluation sets from its point.
        # x must not be w's own vector: a line search other than "basic" evaluates F at
        # trial points X + lam Y and would overwrite X with each of them
        self.w_vector = compat.petsc_vector(w)
        self.x = self.w_vector.duplicate()
        W = w.function_space
        self.null_space = _pressure_null_space(self.operator, W) if pressure_null_space else None

        options = dict(SOLVER_OPTIONS[linear_solver])
        options.update(
            {
                "snes_type": "newtonls",
                # a mesh moving inside Newton: a full step far into the nonlinear end can
                # throw the mesh where Newton diverges (the layer at g t 2.3); backtracking
                # costs nothing while full steps are accepted
                "snes_linesearch_type": "bt" if mesh_coupling else "basic",
                "snes_rtol": rtol,
                "snes_atol": atol,
                "snes_stol": stol,
                "snes_max_it": max_iterations,
                "snes_error_if_not_converged": True,
            }
        )
        options.update(petsc_options)
        # the options stay in the database until destroy(): sub-solvers read them at setup
        self.prefix = f"viscogrow_{next(_prefixes)}_"
        self.options = options
        database = PETSc.Options()
        for key, value in options.items():
            database.setValue(self.prefix + key, "" if value is None else value)

        self.snes = PETSc.SNES().create(comm)
        self.snes.setOptionsPrefix(self.prefix)
        self.snes.setFunction(self._assemble_residual, self.b)
        self.snes.setJacobian(self._assemble_jacobian, self.operator, self.P)
        self.snes.setFromOptions()
        self.error_tolerance = error_tolerance
        if error_tolerance > 0:
            self.snes.setConvergenceTest(self._converged)
        # |F| per iteration of the last solve, for failure() (reset: not the earlier solves')
        self.snes.setConvergenceHistory(length=max_iterations + 1, reset=True)
        self.commutator = commutator
        self.velocity_pc_ready = commutator is None
        if commutator is not None:
            commutator.create()
        if linear_solver != "mumps":
            self._set_fields(W, number_of_modes)

    def _set_fields(self, W, number_of_modes: int) -> None:
        """Index sets of the stress (S_1..S_m), velocity and pressure blocks, in this order."""
        stress = np.concatenate([_owned_global_dofs(W, 2 + i) for i in range(number_of_modes)])
        comm = W.mesh.comm
        self.fields = [
            (name, PETSc.IS().createGeneral(np.sort(dofs).astype(PETSc.IntType), comm=comm))
            for name, dofs in (
                ("stress", stress),
                ("velocity", _owned_global_dofs(W, VELOCITY)),
                ("pressure", _owned_global_dofs(W, PRESSURE)),
            )
        ]
        self.snes.getKSP().getPC().setFieldSplitIS(*self.fields)

    def _set_velocity_pc(self) -> None:
        """The commutator PC goes into the velocity split, which exists once the outer
        PC is set up: set up at the first guess."""
        ksp = self.snes.getKSP()
        self._assemble_jacobian(self.snes, self.x, self.operator, self.P)
        ksp.setOperators(self.operator, self.P)
        ksp.setUp()
        velocity_pc = ksp.getPC().getFieldSplitSubKSP()[1].getPC()
        velocity_pc.setType(PETSc.PC.Type.PYTHON)
        velocity_pc.setPythonContext(
            CommutatorPC(self.commutator, self.fields[1][1], self.prefix + "fieldsplit_velocity_")
        )
        self.velocity_pc_ready = True

    def _set_w(self, x) -> None:
        """w = x, ghosts included: the point at which the forms are evaluated (and, for a
        mesh moving inside Newton, the mesh that point's velocity places)."""
        x.copy(self.w_vector)
        self.w_vector.ghostUpdate(addv=PETSc.InsertMode.INSERT, mode=PETSc.ScatterMode.FORWARD)
        if self.mesh_coupling is not None:
            self.mesh_coupling.place(self.w)

    def _assemble_residual(self, snes, x, b) -> None:
        self._set_w(x)
        with b.localForm() as local:
            local.set(0.0)
        fem_petsc.assemble_vector(b, self.residual)
        compat.apply_lifting(b, [self.jacobian], [self.bcs], [self.w_vector], -1.0)
        b.ghostUpdate(addv=PETSc.InsertMode.ADD, mode=PETSc.ScatterMode.REVERSE)
        compat.set_bc(b, self.bcs, self.w_vector, -1.0)

    def _assemble_jacobian(self, snes, x, A, P) -> None:
        self._set_w(x)  # a line search may have evaluated F last at another point
        self.A.zeroEntries()
        fem_petsc.assemble_matrix(self.A, self.jacobian, self.bcs)
        self.A.assemble()
        if self.mesh_coupling is not None:  # A is the operator: the Jacobian plus the mesh's
            self.mesh_coupling.combine(self.A, A)
        if P.handle != A.handle:
            P.zeroEntries()
            fem_petsc.assemble_matrix(P, self.preconditioner, self.bcs)
            P.assemble()
        if self.commutator is not None:
            self.commutator.assemble()

    def _converged(self, snes, iteration: int, norms) -> int:
        """PETSc's default test (|F| below atol or rtol |F_0|, the update below stol |x|)
        and Newton's error estimate: the error left in x_k is about the update y_k times
        the contraction rho_k = |F_k| / |F_{k-1}| (for Newton's quadratic convergence
        |x_k - x*| ~ |x_{k-1} - x*|^2, and |x_{k-1} - x*| ~ |y_k|); the solve stops once
        rho_k |y_k| < error_tolerance |x_k| while rho_k < 1/2 (a contraction rate,
        not a stall). It is the nonlinear test of the stiff ODE codes (CVODE: Hindmarsh et
        al., ACM TOMS 31, 2005, section 2.1), which keep the Newton error a small fraction
        of the time error instead of converging to round-off: from an extrapolated start
        one iteration (rho ~ 1e-4) usually suffices."""
        xnorm, ynorm, fnorm = norms
        reason = PETSc.SNES.ConvergedReason
        rtol, atol, stol, _ = snes.getTolerances()  # petsc_options may have set them
        if not np.isfinite(fnorm):
            return reason.DIVERGED_FNORM_NAN
        if iteration == 0:
            self._first_norm = self._last_norm = fnorm
            return reason.CONVERGED_FNORM_ABS if fnorm < atol else reason.ITERATING
        rate, self._last_norm = fnorm / self._last_norm, fnorm
        if fnorm < atol:
            return reason.CONVERGED_FNORM_ABS
        if fnorm < rtol * self._first_norm:
            return reason.CONVERGED_FNORM_RELATIVE
        if ynorm < stol * xnorm or (rate < 0.5 and rate * ynorm < self.error_tolerance * xnorm):
            return reason.CONVERGED_SNORM_RELATIVE
        if fnorm > DIVERGENCE * self._first_norm:
            return reason.DIVERGED_DTOL
        return reason.ITERATING

    def solve(self) -> tuple[int, int]:
        """Solve in place for ``w``; returns (Newton iterations, KSP iterations)."""
        self.w_vector.copy(self.x)  # Newton starts from w
        if not self.velocity_pc_ready:
            self._set_velocity_pc()
        try:
            self.snes.solve(None, self.x)
        finally:  # w = the last iterate, converged or not
            self._set_w(self.x)
        return self.snes.getIterationNumber(), self.snes.getLinearSolveIterations()

    def failure(self, error: Exception) -> str:
        """What went wrong in the last solve, in a few words (SNES reason, |F|, the
        history of |F| over the iterations: its first three and last three values, and
        whether it :func:`stalled` at a nearly singular Jacobian)."""
        if isinstance(error, PETSc.Error):
            reasons = {
                value: name
                for name, value in vars(PETSc.SNES.ConvergedReason).items()
                if isinstance(value, int)
            }
            reason = self.snes.getConvergedReason()
            if reason == 0:  # stopped before a reason was set, e.g. a NaN residual
                return f"Newton stopped by PETSc error {getattr(error, 'ierr', '?')} (NaN or Inf?)"
            norms = self.snes.getConvergenceHistory()[0]
            exact = self.snes.getKSP().getType() == PETSc.KSP.Type.PREONLY
            cause = (
                "the Jacobian is nearly singular (a fold of the branch, or a singularity "
                "of the discretisation)"
                if exact
                else "inexact linear solves or a nearly singular Jacobian"
            )
            singular = f"; stalled near a solution: {cause}" if stalled(norms) else ""
            return (
                f"Newton {reasons.get(reason, reason)} after {self.snes.getIterationNumber()} "
                f"iterations, |F| = {self.snes.getFunctionNorm():.3e}{self._history(norms)}"
                f"{singular}"
            )
        return str(error).splitlines()[0]

    @staticmethod
    def _history(history) -> str:
        norms = [f"{value:.1e}" for value in history]
        if len(norms) > 6:
            norms = norms[:3] + ["..."] + norms[-3:]
        return f" (|F| history {' '.join(norms)})" if norms else ""

    def destroy(self) -> None:
        database = PETSc.Options()
        for key in self.options:
            database.delValue(self.prefix + key)
        self.snes.destroy()
        if self.commutator is not None:
            self.commutator.destroy()
        if self.null_space is not None:
            self.null_space.destroy()
        if self.mesh_coupling is not None:
            self.mesh_coupling.destroy()  # the operator with it
        if self.P.handle != self.operator.handle:
            self.P.destroy()
        self.A.destroy()
        self.b.destroy()
