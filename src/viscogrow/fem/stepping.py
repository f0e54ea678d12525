"""Time stepping of the growing-Maxwell model: :func:`solve_fem`.

Each step t_n -> t_{n+1} solves the fully implicit system of ``forms.py`` for
(v, p, S_i)^{n+1} with one SNES Newton solve, starting from the previous
state. The flow is quasi-static (no inertia), so only the stresses carry
history. BDF2 needs two past levels: its first step is implicit Euler made
second order by Richardson extrapolation, w^1 = 2 w_{two steps dt/2} - w_{one step dt}
(three solves), which keeps the time grid t_n = n dt and the BDF2 error constant.

Adaptive steps control the local error of the stresses with the estimate

    err = max |S^{n+1} - S_pred| / (tol max(max |S^{n+1}|, max |S|_history))

where S_pred = S^n + (dt_{n+1}/dt_n)(S^n - S^{n-1}) is the linear
extrapolation: S^{n+1} - S_pred = O(dt^2) measures the curvature of S(t).
A step with err > 1 is repeated with a smaller dt; the next dt is
dt min(2, max(0.2, 0.9 err^(-1/2))).

A step whose Newton solve fails (PETSc reports divergence) or leaves NaN/Inf
is repeated from the previous state with dt halved, up to
``problem.max_step_cuts`` times; then :class:`FEMDivergence` is raised with
the result up to the last good step.

With ``checkpoint_path`` and ``checkpoint_every = n`` the whole state is saved
every n steps (:mod:`viscogrow.fem.checkpoint`; the mesh coordinates too, so a
moving mesh restarts where it was); ``restart_from`` continues from such a
checkpoint and ends at the numbers of an uninterrupted run.

The loop (:meth:`TimeStepper.run`) has three seams::

    while not finished:
        before_step(t, dt)     # caller's hook: move the mesh, set an ALE velocity
        step()                 # the solve, its retries (step cuts, adaptivity)
        after_step()           # diagnostics, checkpoint, fields, progress

A rejected or failed attempt restores the unknowns and the mesh coordinates, and
``before_step`` is called again with the new dt.

With ``problem.mesh_motion = "lagrangian"`` the nodes move with the material, with
``"graph"`` along y only, the faces as material surfaces
(:mod:`viscogrow.fem.mesh_motion`): every solve of a step is then a fixed point of
the node positions and the velocity, or with ``problem.mesh_in_newton`` one Newton solve
whose residual is assembled on the mesh its iterate places (``MeshInNewton``), the
Richardson start extrapolates the positions with the unknowns, and each step records the
cells' ``mesh_quality``.

If no boundary prescribes the normal traction (no :class:`~viscogrow.fem.boundary.Traction`
boundary), p is fixed only up to a constant: the velocity data are balanced with the
growth, one pressure dof is pinned (MUMPS) or the constant is the Jacobian's null space
(the iterative solvers; ``boundary.py``), and after each solve p is shifted to zero mean.
"""

from __future__ import annotations

import math
from collections.abc import Callable

import numpy as np
import ufl
from dolfinx import fem
from mpi4py import MPI

from viscogrow import compat
from viscogrow.fem.boundary import dirichlet_conditions
from viscogrow.fem.checkpoint import read_checkpoint, remove_checkpoint, write_checkpoint
from viscogrow.fem.coefficients import Coefficients
from viscogrow.fem.conformation import collective_log_conformation_values, stress_values
from viscogrow.fem.diagnostics import Diagnostics
from viscogrow.fem.fields import FieldWriter
from viscogrow.fem.forms import TimeLevel, growing_maxwell_forms
from viscogrow.fem.measure import integrate
from viscogrow.fem.mesh_motion import MeshInNewton, moving_mesh
from viscogrow.fem.newton import NewtonSolver, VelocityCommutator
from viscogrow.fem.problem import FEMProblem, FEMResult
from viscogrow.fem.solver_choice import resolve_linear_solver
from viscogrow.fem.spaces import (
    PRESSURE,
    VELOCITY,
    mixed_space,
    stress_index,
    velocity_gradient_index,
)
from viscogrow.fem.time_schemes import TIME_SCHEMES


def _log_conformation_moduli(problem: FEMProblem) -> list[float | None] | None:
    """mu = c/a of each mode whose unknowns are its log-conformation (None: its stress)."""
    if problem.stress_formulation != "log_conformation":
        return None
    moduli = []
    for mode in problem.material.modes:
        a, _, c = mode.constitutive_coefficients()
        moduli.append(None if mode.is_viscous else c / a)
    return moduli


def _assign_initial_state(problem: FEMProblem, W, w: fem.Function) -> None:
    """``w`` = the problem's initial velocity (and G = grad v) and stresses (their
    log-conformation where those are the unknowns; :class:`NotAConformation` on every
    rank if a stress has none)."""
    if problem.initial_state is not None:
        w.x.array[:] = problem.initial_state
        w.x.scatter_forward()
        return
    x = ufl.SpatialCoordinate(problem.mesh)
    moduli = _log_conformation_moduli(problem)
    pieces = []
    if problem.initial_velocity is not None:
        velocity = problem.initial_velocity(x)
        pieces.append((VELOCITY, velocity, None))
        if problem.devss:  # G = grad v: Newton starts on the projection
            gradient = ufl.grad(velocity)
            dim = problem.mesh.geometry.dim
            pieces.append(
                (
                    velocity_gradient_index(len(problem.material.modes)),
                    ufl.as_vector([gradient[i, j] for i in range(dim) for j in range(dim)]),
                    None,
                )
            )
    if problem.initial_stress is not None:
        pieces += [
            (stress_index(i), problem.initial_stress(x, i), moduli and moduli[i])
            for i in range(len(problem.material.modes))
        ]
    for sub, value, modulus in pieces:
        space, dofs = W.sub(sub).collapse()
        function = fem.Function(space)
        function.interpolate(compat.expression(value, space))
        # DG dofs are nodal values: the log is taken node by node
        w.x.array[dofs] = (
            function.x.array
            if modulus is None
            else collective_log_conformation_values(function.x.array, modulus, problem.mesh.comm)
        )
    w.x.scatter_forward()


def solution_space(problem: FEMProblem):
    """The mixed space of ``problem``'s unknowns, as the solver builds it."""
    return mixed_space(
        problem.mesh,
        problem.velocity_degree,
        problem.stress_family,
        problem.stress_degree,
        len(problem.material.modes),
        problem.devss,
    )


def field_spaces(problem: FEMProblem) -> list:
    """The collapsed spaces of v, p and S_1..S_m of ``problem`` (those of FEMResult)."""
    return _Fields(solution_space(problem), len(problem.material.modes)).spaces


class _Fields:
    """Collapsed copies of v, p and S_i (sub-spaces and dof maps built once); log-
    conformation unknowns (``moduli`` given) are returned as the stresses S_i."""

    def __init__(self, W, number_of_modes: int, moduli: list[float] | None = None):
        subs = [VELOCITY, PRESSURE] + [stress_index(i) for i in range(number_of_modes)]
        collapsed = [W.sub(sub).collapse() for sub in subs]
        self.spaces = [space for space, _ in collapsed]
        self.dofs = [np.asarray(dofs) for _, dofs in collapsed]
        self.moduli = [None, None] + (moduli or [None] * number_of_modes)

    def extract(self, w: fem.Function) -> list[fem.Function]:
        """New Functions (v, p, S_1..S_m) holding the values of ``w``, ghosts included."""
        functions = []
        for space, dofs, modulus in zip(self.spaces, self.dofs, self.moduli, strict=False):
            function = fem.Function(space)
            function.x.array[:] = (
                w.x.array[dofs] if modulus is None else stress_values(w.x.array[dofs], modulus)
            )
            functions.append(function)
        return functions


class _StressLevels:
    """Owned stress dofs, for the error estimate of adaptive steps."""

    def __init__(self, W, number_of_modes: int):
        owned = W.dofmap.index_map.size_local * W.dofmap.index_map_bs
        dofs = np.concatenate(
            [W.sub(stress_index(i)).collapse()[1] for i in range(number_of_modes)]
        )
        self.dofs = dofs[dofs < owned]
        self.comm = W.mesh.comm
        self.history = 0.0

    def max_abs(self, array: np.ndarray) -> float:
        local = np.max(np.abs(array[self.dofs]), initial=0.0)
        return self.comm.allreduce(local, op=MPI.MAX)

    def error(self, new, old, older, ratio: float, tolerance: float) -> float:
        predicted = old[self.dofs] + ratio * (old[self.dofs] - older[self.dofs])
        difference = self.comm.allreduce(
            np.max(np.abs(new[self.dofs] - predicted), initial=0.0), op=MPI.MAX
        )
        scale = max(self.max_abs(new), self.history)
        return 0.0 if scale == 0.0 else difference / (tolerance * scale)


class FEMDivergence(RuntimeError):
    """A step whose Newton solve failed (or gave NaN/Inf) even after
    ``problem.max_step_cuts`` halvings of dt. ``partial`` is the FEMResult up to
    the last converged step; the message lists every failed attempt."""

    def __init__(self, message: str, partial: FEMResult):
        super().__init__(message)
        self.partial = partial


class TimeStepper:
    """The run of one :class:`FEMProblem` from its initial state (or a checkpoint) to
    ``problem.end_time`` (module docstring). ``before_step(t, dt)``, if given, is called
    before each attempt of the step t -> t + dt; ``on_step(step, t, values)`` after each
    accepted step with its diagnostics; ``progress(t)`` likewise."""

    def __init__(
        self, problem: FEMProblem, before_step: Callable[[float, float], None] | None = None
    ):
        self.before_step = before_step
        mesh = self.mesh = problem.mesh
        self.number_of_modes = len(problem.material.modes)
        W = self.W = solution_space(problem)
        problem = self.problem = resolve_linear_solver(problem, W)  # "auto"
        self.order = TIME_SCHEMES[problem.scheme].order
        # the past levels w^n, w^{n-1}, ... of the BDF (two at least: the adaptive step's
        # error estimate and a moving mesh's start extrapolate from them)
        self.w = fem.Function(W)
        self.levels = [fem.Function(W) for _ in range(max(2, self.order))]
        # first: a start that has no log-conformation fails before the solver holds
        # PETSc objects and options that only run() frees
        _assign_initial_state(problem, W, self.w)
        self.time = TimeLevel.create(mesh, len(self.levels))
        self.motion = moving_mesh(problem, W)
        self.coefficients = Coefficients(problem, self.time.t)
        forms = growing_maxwell_forms(
            problem,
            self.coefficients,
            self.w,
            self.levels,
            self.time,
            self.motion and self.motion.velocity,
        )
        self.dirichlet = dirichlet_conditions(
            problem, W, self.time.t, self.coefficients.growth_rate
        )
        residual, jacobian = fem.form(forms.residual), fem.form(forms.jacobian)
        self.mesh_coupling = (
            MeshInNewton(self.motion, forms.residual, self.w, self.time, self.dirichlet.bcs)
            if self.motion is not None and problem.mesh_in_newton
            else None
        )
        iterative = problem.linear_solver != "mumps"
        preconditioner = fem.form(forms.preconditioner) if iterative else None
        commutator = (
            VelocityCommutator(
                fem.form(forms.velocity_transport),
                fem.form(forms.velocity_mass),
                None if forms.velocity_jumps is None else fem.form(forms.velocity_jumps),
                self.dirichlet.velocity_bcs,
            )
            if problem.linear_solver == "commutator"
            else None
        )
        self.solver = NewtonSolver(
            residual,
            jacobian,
            preconditioner,
            self.w,
            self.dirichlet.bcs,
            problem.linear_solver,
            problem.petsc_options,
            problem.newton_rtol,
            problem.newton_atol,
            problem.newton_stol,
            problem.max_newton_iterations,
            self.number_of_modes,
            commutator,
            self.dirichlet.pressure_null_space,
            self.mesh_coupling,
            problem.newton_tolerance,
        )
        self.diagnostics = Diagnostics(
            problem, self.w, forms.cauchy_stress, forms.mode_stresses, forms.growth_rate
        )
        self.fields = _Fields(W, self.number_of_modes, _log_conformation_moduli(problem))
        if not self.dirichlet.fixes_pressure:
            self.pressure_integral = fem.form(ufl.split(self.w)[PRESSURE] * ufl.dx)
            self.area_integral = fem.form(fem.Constant(mesh, 1.0) * ufl.dx(domain=mesh))
        self.w_old.x.array[:] = self.w.x.array
        self.stress_levels = _StressLevels(W, self.number_of_modes)
        self.writer = (
            FieldWriter(
                problem.xdmf_path,
                mesh,
                self.number_of_modes,
                problem.cell_tags if problem.regions else None,
            )
            if problem.xdmf_path
            else None
        )
        self.pending_xdmf = sorted(problem.xdmf_times or [])
        self.times, self.records, self.failures = [], [], []
        self.t, self.dt, self.step_count = 0.0, problem.dt, 0
        self.previous_steps: list[float] = []  # the accepted steps, the last first
        self.restarted_at = None
        self.iterations = (0, 0)

    # --- the state -----------------------------------------------------------
    def state(self) -> dict:
        """This rank's whole state after a step (for a checkpoint)."""
        return {
            "arrays": [f.x.array.copy() for f in (self.w, *self.levels)],
            "geometry": self.mesh.geometry.x.copy(),
            "motion": self.motion and self.motion.state(),
            "stress_history": self.stress_levels.history,
            "times": self.times,
            "records": self.records,
            "t": self.t,
            "dt": self.dt,
            "previous_steps": self.previous_steps,
            "step": self.step_count,
        }

    def restore(self, state: dict) -> None:
        for function, values in zip((self.w, *self.levels), state["arrays"], strict=True):
            function.x.array[:] = values
        self.mesh.geometry.x[:] = state["geometry"]
        if self.motion is not None:
            self.motion.restore(state["motion"])
        self.stress_levels.history = state["stress_history"]
        self.times, self.records = state["times"], state["records"]
        self.t, self.dt, self.previous_steps = state["t"], state["dt"], state["previous_steps"]
        self.step_count = state["step"]
        self.restarted_at = self.t

    @property
    def w_old(self) -> fem.Function:
        return self.levels[0]

    @property
    def w_older(self) -> fem.Function:
        return self.levels[1]

    @property
    def previous_dt(self) -> float | None:
        """The last accepted step (None before the first)."""
        return self.previous_steps[0] if self.previous_steps else None

    @property
    def finished(self) -> bool:
        return self.t >= self.problem.end_time * (1 - 1e-12)

    # --- one step ------------------------------------------------------------
    def _advance(self, t_new: float, dt: float, previous_steps: list[float]) -> tuple[int, int]:
        """Solve for w at t_new by the BDF of order 1 + len(``previous_steps``) (the past
        levels' steps, the last first); with ``problem.extrapolate_start`` Newton starts
        from the linear extrapolation w_old + (dt/previous_dt)(w_old - w_older) of the last
        two levels."""
        self.time.set(t_new, dt, previous_steps)
        if self.problem.extrapolate_start and previous_steps:
            ratio = dt / previous_steps[0]
            self.w.x.array[:] = (1 + ratio) * self.w_old.x.array - ratio * self.w_older.x.array
            self.w.x.scatter_forward()
        if self.motion is None or self.mesh_coupling is not None:
            self.dirichlet.update()
            iterations = self.solver.solve()  # a coupled mesh moves within it
        else:

            def solve():  # on the nodes' new positions
                self.dirichlet.update()
                return self.solver.solve()

            predicted = self.motion.target(self.w_old.x.array)
            if previous_steps:
                predicted = predicted + (dt / previous_steps[0]) * (
                    predicted - self.motion.target(self.w_older.x.array)
                )
            iterations = self.motion.follow(solve, self.w, predicted, dt, self.time.alpha)
        if not self.dirichlet.fixes_pressure:
            mean = integrate(self.mesh, self.pressure_integral) / integrate(
                self.mesh, self.area_integral
            )
            self.w.x.array[self.fields.dofs[PRESSURE]] -= mean
        return iterations

    def _richardson_euler(self, t_new: float, dt: float) -> tuple[int, int]:
        """Second-order start: w = 2 w_{dt/2, dt/2} - w_dt from implicit Euler steps (and
        so the node positions of a moving mesh)."""
        w, w_old, motion = self.w, self.w_old, self.motion
        start = w_old.x.array.copy()
        first = self._advance(t_new - dt / 2, dt / 2, [])
        w_old.x.array[:] = w.x.array
        if motion is not None:
            start_positions = motion.old.copy()
            motion.old[:] = motion.positions
        second = self._advance(t_new, dt / 2, [])
        two_halves = w.x.array.copy()
        if motion is not None:
            two_halves_positions = motion.positions.copy()
            motion.old[:] = start_positions
        w_old.x.array[:] = start
        w.x.array[:] = two_halves
        third = self._advance(t_new, dt, [])
        w.x.array[:] = 2 * two_halves - w.x.array
        w.x.scatter_forward()
        if motion is not None:
            motion.positions[:] = 2 * two_halves_positions - motion.positions
        return tuple(a + b + c for a, b, c in zip(first, second, third, strict=False))

    def _solve(self, dt: float) -> tuple[int, int]:
        t_new = self.t + dt
        steps = self.previous_steps[: self.order - 1]  # a start-up step: BDF of a lower order
        if self.order > 1 and not steps:
            iterations = self._richardson_euler(t_new, dt)
        else:
            iterations = self._advance(t_new, dt, steps)
        if not self.mesh.comm.allreduce(bool(np.all(np.isfinite(self.w.x.array))), op=MPI.LAND):
            raise FloatingPointError("NaN or Inf in the solution")
        return iterations

    def step(self) -> bool:
        """One attempt of t -> t + dt: ``before_step``, the solve, and the decision. True
        when the step is accepted (``self.dt`` is then the accepted step and
        ``self.next_dt`` the next one); False when it is to be repeated with the new
        ``self.dt`` (a failed solve halves it, an adaptive rejection shrinks it), after
        the unknowns and the mesh have been restored; after a halved step a run of fixed
        steps doubles back to ``problem.dt``. Raises :class:`FEMDivergence` when the
        step cuts are used up."""
        problem, end = self.problem, self.problem.end_time
        dt = min(self.dt, end - self.t)
        if end - self.t - dt < 1e-9 * dt:
            dt = end - self.t
        self.dt = dt
        before, geometry = self.w_old.x.array.copy(), self.mesh.geometry.x.copy()
        self.motion_before = self.motion and self.motion.state()
        if self.before_step is not None:
            self.before_step(self.t, dt)
        try:
            self.iterations = self._solve(dt)
        except (RuntimeError, FloatingPointError) as error:  # PETSc.Error is a RuntimeError
            self._undo(before, geometry)
            self.failures.append(
                f"t = {self.t + dt:.6g}, dt = {dt:.3g}: {self.solver.failure(error)}"
            )
            if len(self.failures) > problem.max_step_cuts or dt / 2 < problem.min_dt:
                raise FEMDivergence(
                    f"no converged step from t = {self.t:.6g} after {len(self.failures) - 1} "
                    f"step cuts ({'; '.join(self.failures)})",
                    self.result(),
                ) from None
            self.dt = dt / 2
            return False
        self.failures.clear()
        self.next_dt = dt if problem.adaptive else min(2 * dt, problem.dt)  # back after cuts
        if problem.adaptive and self.previous_dt is not None:
            error = self.stress_levels.error(
                self.w.x.array,
                self.w_old.x.array,
                self.w_older.x.array,
                dt / self.previous_dt,
                problem.time_tolerance,
            )
            factor = min(2.0, max(0.2, 0.9 / math.sqrt(error))) if error > 0 else 2.0
            if error > 1.0 and dt * factor >= problem.min_dt:
                self._undo(self.w_old.x.array, geometry)
                self.dt = dt * factor
                return False
            self.next_dt = min(max(dt * factor, problem.min_dt), problem.max_dt)
        return True

    def _undo(self, old: np.ndarray, geometry: np.ndarray) -> None:
        self.w_old.x.array[:] = old
        self.w.x.array[:] = old
        self.mesh.geometry.x[:] = geometry
        if self.motion is not None:
            self.motion.restore(self.motion_before)

    # --- after an accepted step ----------------------------------------------
    def after_step(self) -> dict:
        """Shift the time levels, record the diagnostics, checkpoint, write fields;
        returns the step's diagnostics."""
        problem = self.problem
        self.step_count += 1
        self.t += self.dt
        self.stress_levels.history = max(
            self.stress_levels.history, self.stress_levels.max_abs(self.w.x.array)
        )
        for newer, older in zip(self.levels[-2::-1], self.levels[:0:-1], strict=True):
            older.x.array[:] = newer.x.array
        self.w_old.x.array[:] = self.w.x.array
        self.previous_steps = [self.dt, *self.previous_steps][: len(self.levels)]
        self.dt = self.next_dt
        if self.motion is not None:
            self.motion.shift()

        values = self.diagnostics.integrals()
        if self.motion is not None:
            values["mesh_quality"] = self.motion.quality()
        if problem.step_values is not None:
            values.update(problem.step_values())
        if problem.probes:
            _, pressure, *stresses = self.fields.extract(self.w)
            values.update(self.diagnostics.probes(pressure, stresses))
        newton_iterations, ksp_iterations = self.iterations
        values.update(
            newton_iterations=newton_iterations, ksp_iterations=ksp_iterations, dt=self.previous_dt
        )
        self.times.append(self.t)
        self.records.append(values)
        if (
            problem.checkpoint_path
            and problem.checkpoint_every
            and self.step_count % problem.checkpoint_every == 0
        ):
            write_checkpoint(problem.checkpoint_path, self.mesh.comm, self.state())
        if self.writer is not None and self._fields_due():
            self.writer.write(
                self.t,
                *self.fields.extract(self.w),
                displacement=self.motion and self.motion.current_displacement(),
            )
        return values

    def _fields_due(self) -> bool:
        """XDMF at the requested times (nearest step after), or every xdmf_every steps,
        or (neither given) at the first and the last step."""
        problem = self.problem
        if problem.xdmf_every or self.pending_xdmf:
            due = bool(problem.xdmf_every) and self.step_count % problem.xdmf_every == 0
        else:
            due = self.step_count == 1 or self.finished
        while self.pending_xdmf and self.pending_xdmf[0] <= self.t * (1 + 1e-12):
            self.pending_xdmf.pop(0)
            due = True
        return due

    # --- the loop --------------------------------------------------------------
    def run(
        self,
        progress: Callable[[float], None] | None = None,
        on_step: Callable[[int, float, dict], None] | None = None,
    ) -> FEMResult:
        problem = self.problem
        # a diverged run must still free its solver: its PETSc options would otherwise
        # stay in the global database (512 entries at most), which a long continuation fills
        try:
            if problem.restart_from is not None:
                self.restore(read_checkpoint(problem.restart_from, self.mesh.comm))
            while not self.finished:
                if not self.step():
                    continue
                values = self.after_step()
                if progress is not None:
                    progress(self.t)
                if on_step is not None:
                    on_step(self.step_count, self.t, values)
        finally:
            if self.writer is not None:
                self.writer.close()
            self.solver.destroy()
        if problem.checkpoint_path and problem.checkpoint_every:  # finished: nothing to resume
            remove_checkpoint(problem.checkpoint_path, self.mesh.comm)
        return self.result()

    def result(self) -> FEMResult:
        """The run so far (:class:`FEMResult`)."""
        records = self.records
        diagnostics = {
            key: np.array([record[key] for record in records])
            for key in (records[0] if records else {})
        }
        velocity, pressure, *stresses = self.fields.extract(self.w)
        return FEMResult(
            t=np.array(self.times),
            diagnostics=diagnostics,
            dofs=self.W.dofmap.index_map.size_global * self.W.dofmap.index_map_bs,
            velocity=velocity,
            pressure=pressure,
            stresses=stresses,
            solution=self.w,
            restarted_at=self.restarted_at,
        )


def solve_fem(
    problem: FEMProblem,
    progress: Callable[[float], None] | None = None,
    on_step: Callable[[int, float, dict], None] | None = None,
    before_step: Callable[[float, float], None] | None = None,
) -> FEMResult:
    """Integrate from the initial state to ``problem.end_time`` (:class:`TimeStepper`).

    ``progress(t)`` is called after each accepted step; ``on_step(step, t, values)``
    receives that step's diagnostics (see :class:`FEMResult`)."""
    return TimeStepper(problem, before_step).run(progress, on_step)
