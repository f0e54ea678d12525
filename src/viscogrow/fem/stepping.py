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

With ``checkpoint_path`` and ``checkpoint_every = n`` the state is saved every
n steps (:func:`write_checkpoint`); ``restart_from`` continues from such a
checkpoint and ends at the numbers of an uninterrupted run.

If no boundary prescribes the normal traction (no ``traction_free``
boundary), p is fixed only up to a constant: one pressure dof is pinned
(``boundary.py``) and after each solve p is shifted to zero mean.
"""
from __future__ import annotations

import math
import os
import pickle
from pathlib import Path
from typing import Callable

import numpy as np
import ufl
from dolfinx import fem
from mpi4py import MPI

from viscogrow import compat
from viscogrow.fem.boundary import dirichlet_conditions
from viscogrow.fem.diagnostics import Diagnostics
from viscogrow.fem.fields import FieldWriter
from viscogrow.fem.forms import TimeLevel, growing_maxwell_forms
from viscogrow.fem.conformation import log_conformation_values, stress_values
from viscogrow.fem.newton import NewtonSolver
from viscogrow.fem.problem import FEMProblem, FEMResult
from viscogrow.fem.spaces import PRESSURE, VELOCITY, mixed_space, stress_index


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
    x = ufl.SpatialCoordinate(problem.mesh)
    moduli = _log_conformation_moduli(problem)
    pieces = []
    if problem.initial_velocity is not None:
        pieces.append((VELOCITY, problem.initial_velocity(x), None))
    if problem.initial_stress is not None:
        pieces += [(stress_index(i), problem.initial_stress(x, i), moduli and moduli[i])
                   for i in range(len(problem.material.modes))]
    for sub, value, modulus in pieces:
        space, dofs = W.sub(sub).collapse()
        function = fem.Function(space)
        function.interpolate(compat.expression(value, space))
        # DG dofs are nodal values: the log is taken node by node
        w.x.array[dofs] = (function.x.array if modulus is None
                           else log_conformation_values(function.x.array, modulus))
    w.x.scatter_forward()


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
        for space, dofs, modulus in zip(self.spaces, self.dofs, self.moduli):
            function = fem.Function(space)
            function.x.array[:] = (w.x.array[dofs] if modulus is None
                                   else stress_values(w.x.array[dofs], modulus))
            functions.append(function)
        return functions


class _StressLevels:
    """Owned stress dofs, for the error estimate of adaptive steps."""

    def __init__(self, W, number_of_modes: int):
        owned = W.dofmap.index_map.size_local * W.dofmap.index_map_bs
        dofs = np.concatenate([W.sub(stress_index(i)).collapse()[1]
                               for i in range(number_of_modes)])
        self.dofs = dofs[dofs < owned]
        self.comm = W.mesh.comm
        self.history = 0.0

    def max_abs(self, array: np.ndarray) -> float:
        local = np.max(np.abs(array[self.dofs]), initial=0.0)
        return self.comm.allreduce(local, op=MPI.MAX)

    def error(self, new, old, older, ratio: float, tolerance: float) -> float:
        predicted = old[self.dofs] + ratio * (old[self.dofs] - older[self.dofs])
        difference = self.comm.allreduce(
            np.max(np.abs(new[self.dofs] - predicted), initial=0.0), op=MPI.MAX)
        scale = max(self.max_abs(new), self.history)
        return 0.0 if scale == 0.0 else difference / (tolerance * scale)


def _checkpoint_file(path: str, comm) -> Path:
    return Path(f"{path}.rank{comm.rank}-of-{comm.size}.pkl")


def write_checkpoint(path: str, comm, state: dict) -> None:
    """Each rank's part of the state after a step (its local arrays of w and the two
    previous levels, the time-step history and the diagnostics so far), written to a
    temporary file and renamed over the last one, so a kill never leaves it torn.
    A restart needs the same mesh and number of ranks (the same partition)."""
    target = _checkpoint_file(path, comm)
    temporary = target.with_suffix(".tmp")
    with open(temporary, "wb") as handle:
        pickle.dump(state, handle)
    os.replace(temporary, target)


def read_checkpoint(path: str, comm) -> dict:
    with open(_checkpoint_file(path, comm), "rb") as handle:
        return pickle.load(handle)


def has_checkpoint(path: str, comm) -> bool:
    """Whether every rank finds its part of a checkpoint at ``path``."""
    return comm.allreduce(_checkpoint_file(path, comm).exists(), op=MPI.LAND)


class FEMDivergence(RuntimeError):
    """A step whose Newton solve failed (or gave NaN/Inf) even after
    ``problem.max_step_cuts`` halvings of dt. ``partial`` is the FEMResult up to
    the last converged step; the message lists every failed attempt."""

    def __init__(self, message: str, partial: FEMResult):
        super().__init__(message)
        self.partial = partial


def solve_fem(problem: FEMProblem, progress: Callable[[float], None] | None = None,
              on_step: Callable[[int, float, dict], None] | None = None) -> FEMResult:
    """Integrate from the initial state to ``problem.end_time``.

    ``progress(t)`` is called after each accepted step; ``on_step(step, t, values)``
    receives that step's diagnostics (see :class:`FEMResult`)."""
    mesh = problem.mesh
    number_of_modes = len(problem.material.modes)
    W = mixed_space(mesh, problem.velocity_degree, problem.stress_family,
                    problem.stress_degree, number_of_modes)
    w, w_old, w_older = fem.Function(W), fem.Function(W), fem.Function(W)
    time = TimeLevel.create(mesh)
    forms = growing_maxwell_forms(problem, w, w_old, w_older, time)
    dirichlet = dirichlet_conditions(problem, W, time.t)
    residual, jacobian = fem.form(forms.residual), fem.form(forms.jacobian)
    preconditioner = (fem.form(forms.preconditioner) if problem.linear_solver == "fieldsplit"
                      else None)
    solver = NewtonSolver(residual, jacobian, preconditioner, w, dirichlet.bcs,
                          problem.linear_solver,
                          problem.petsc_options, problem.newton_rtol, problem.newton_atol,
                          problem.newton_stol, problem.max_newton_iterations, number_of_modes)
    diagnostics = Diagnostics(problem, w, forms.cauchy_stress, forms.mode_stresses)
    fields = _Fields(W, number_of_modes, _log_conformation_moduli(problem))
    if not dirichlet.fixes_pressure:
        pressure_integral = fem.form(ufl.split(w)[PRESSURE] * ufl.dx)
        area = mesh.comm.allreduce(
            fem.assemble_scalar(fem.form(fem.Constant(mesh, 1.0) * ufl.dx(domain=mesh))),
            op=MPI.SUM)

    _assign_initial_state(problem, W, w)
    w_old.x.array[:] = w.x.array
    stress_levels = _StressLevels(W, number_of_modes)
    writer = (FieldWriter(problem.xdmf_path, mesh, number_of_modes)
              if problem.xdmf_path else None)
    pending_xdmf = sorted(problem.xdmf_times or [])

    def advance(t_new: float, dt: float, previous_dt: float | None) -> tuple[int, int]:
        """Solve for w at t_new from w_old (and w_older if previous_dt is given)."""
        time.set(t_new, dt, previous_dt)
        dirichlet.update()
        iterations = solver.solve()
        if not dirichlet.fixes_pressure:
            mean = mesh.comm.allreduce(fem.assemble_scalar(pressure_integral), op=MPI.SUM) / area
            w.x.array[fields.dofs[PRESSURE]] -= mean
        return iterations

    def richardson_euler(t_new: float, dt: float) -> tuple[int, int]:
        """Second-order start: w = 2 w_{dt/2, dt/2} - w_dt from implicit Euler steps."""
        start = w_old.x.array.copy()
        first = advance(t_new - dt / 2, dt / 2, None)
        w_old.x.array[:] = w.x.array
        second = advance(t_new, dt / 2, None)
        two_halves = w.x.array.copy()
        w_old.x.array[:] = start
        w.x.array[:] = two_halves
        third = advance(t_new, dt, None)
        w.x.array[:] = 2 * two_halves - w.x.array
        w.x.scatter_forward()
        return tuple(a + b + c for a, b, c in zip(first, second, third))

    def result(times, records) -> FEMResult:
        diagnostics_arrays = {key: np.array([record[key] for record in records])
                              for key in (records[0] if records else {})}
        velocity, pressure, *stresses = fields.extract(w)
        return FEMResult(
            t=np.array(times), diagnostics=diagnostics_arrays,
            dofs=W.dofmap.index_map.size_global * W.dofmap.index_map_bs,
            velocity=velocity, pressure=pressure, stresses=stresses, solution=w,
            restarted_at=restarted_at)

    # a diverged run must still free its solver: its PETSc options would otherwise stay in
    # the global database (512 entries at most), which a long continuation fills
    try:
        times, records, failures = [], [], []
        restarted_at = None
        t, dt, previous_dt, step = 0.0, problem.dt, None, 0
        if problem.restart_from is not None:
            state = read_checkpoint(problem.restart_from, mesh.comm)
            for function, values in zip((w, w_old, w_older), state["arrays"]):
                function.x.array[:] = values
            stress_levels.history = state["stress_history"]
            times, records = state["times"], state["records"]
            t, dt, previous_dt, step = state["t"], state["dt"], state["previous_dt"], state["step"]
            restarted_at = t
        end = problem.end_time
        while t < end * (1 - 1e-12):
            dt = min(dt, end - t)
            if end - t - dt < 1e-9 * dt:
                dt = end - t
            before = w_old.x.array.copy()
            try:
                if problem.scheme == "euler":
                    newton_iterations, ksp_iterations = advance(t + dt, dt, None)
                elif previous_dt is None:
                    newton_iterations, ksp_iterations = richardson_euler(t + dt, dt)
                else:
                    newton_iterations, ksp_iterations = advance(t + dt, dt, previous_dt)
                if not mesh.comm.allreduce(bool(np.all(np.isfinite(w.x.array))), op=MPI.LAND):
                    raise FloatingPointError("NaN or Inf in the solution")
            except (RuntimeError, FloatingPointError) as error:  # PETSc.Error is a RuntimeError
                w_old.x.array[:] = before
                w.x.array[:] = before
                failures.append(f"t = {t + dt:.6g}, dt = {dt:.3g}: {solver.failure(error)}")
                if len(failures) > problem.max_step_cuts or dt / 2 < problem.min_dt:
                    raise FEMDivergence(
                        f"no converged step from t = {t:.6g} after {len(failures) - 1} step cuts "
                        f"({'; '.join(failures)})", result(times, records)) from None
                dt /= 2
                continue
            failures.clear()

            next_dt = dt
            if problem.adaptive and previous_dt is not None:
                error = stress_levels.error(w.x.array, w_old.x.array, w_older.x.array,
                                            dt / previous_dt, problem.time_tolerance)
                factor = min(2.0, max(0.2, 0.9 / math.sqrt(error))) if error > 0 else 2.0
                if error > 1.0 and dt * factor >= problem.min_dt:
                    w.x.array[:] = w_old.x.array
                    dt *= factor
                    continue
                next_dt = min(max(dt * factor, problem.min_dt), problem.max_dt)

            step += 1
            t += dt
            stress_levels.history = max(stress_levels.history, stress_levels.max_abs(w.x.array))
            w_older.x.array[:] = w_old.x.array
            w_old.x.array[:] = w.x.array
            previous_dt, dt = dt, next_dt

            values = diagnostics.integrals()
            if problem.probes:
                _, pressure, *stresses = fields.extract(w)
                values.update(diagnostics.probes(pressure, stresses))
            values.update(newton_iterations=newton_iterations, ksp_iterations=ksp_iterations,
                          dt=previous_dt)
            times.append(t)
            records.append(values)
            if problem.checkpoint_path and problem.checkpoint_every \
                    and step % problem.checkpoint_every == 0:
                write_checkpoint(problem.checkpoint_path, mesh.comm, {
                    "arrays": [f.x.array.copy() for f in (w, w_old, w_older)],
                    "stress_history": stress_levels.history, "times": times, "records": records,
                    "t": t, "dt": dt, "previous_dt": previous_dt, "step": step})

            finished = t >= end * (1 - 1e-12)
            if writer is not None:
                due = (step == 1 or finished if not (problem.xdmf_every or pending_xdmf)
                       else bool(problem.xdmf_every) and step % problem.xdmf_every == 0)
                while pending_xdmf and pending_xdmf[0] <= t * (1 + 1e-12):
                    pending_xdmf.pop(0)
                    due = True
                if due:
                    writer.write(t, *fields.extract(w))
            if progress is not None:
                progress(t)
            if on_step is not None:
                on_step(step, t, values)

    finally:
        if writer is not None:
            writer.close()
        solver.destroy()
    if problem.checkpoint_path and problem.checkpoint_every:  # finished: nothing to resume
        _checkpoint_file(problem.checkpoint_path, mesh.comm).unlink(missing_ok=True)
    return result(times, records)
