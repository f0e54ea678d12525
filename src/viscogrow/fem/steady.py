"""Steady states of one Maxwell mode (and a solvent) by the FEM, continued in tau.

Steady state: the growing-Maxwell equations without dS/dt, solved by Newton's
method as ``steps`` implicit-Euler steps over ``steady_time`` (1e8 time units of
the problem: the term a (S - S_old)/dt is 1e-8 of the others), started from the
caller's fields.

Newton from a cold start converges only at small tau, so a steady state at large tau
is reached by natural continuation in tau at fixed polymer viscosity eta
(:func:`continue_in_relaxation_time`): from the viscous state tau = 0 (one linear
solve), each tau started from the converged state at the one before
(:func:`viscogrow.fem.conformation.continuation_start` for the stress), a failed
step halved (:func:`viscogrow.continuation.continue_branch`). A long continuation
can be resumed: :func:`state_arrays` of a converged state go into a checkpoint,
:func:`restored_state` makes them fields again, and ``start`` continues from there.
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import Any, Callable

import numpy as np
from dolfinx import fem

from viscogrow.continuation import Branch, BranchPoint, StepFailed, continue_branch
from viscogrow.expressions import Expression
from viscogrow.fem.conformation import continuation_start
from viscogrow.fem.problem import FEMProblem, FEMResult
from viscogrow.fem.spaces import PRESSURE, VELOCITY, mixed_space, stress_index
from viscogrow.fem.stepping import FEMDivergence, solve_fem
from viscogrow.material import Material, MaxwellMode


@dataclass
class SteadyState:
    """The fields of a converged state restored from a checkpoint (as in FEMResult)."""

    velocity: Any
    pressure: Any
    stresses: list


def state_arrays(result: FEMResult | SteadyState) -> list[np.ndarray]:
    """This rank's values (ghosts included) of v, p and S_1..S_m, for a checkpoint."""
    return [f.x.array.copy() for f in (result.velocity, result.pressure, *result.stresses)]


def restored_state(problem: FEMProblem, arrays: list[np.ndarray]) -> SteadyState:
    """The :func:`state_arrays` of a state of ``problem``'s mesh and spaces as fields again
    (the same mesh and ranks: the spaces are built as the solver builds them)."""
    modes = len(problem.material.modes)
    W = mixed_space(problem.mesh, problem.velocity_degree, problem.stress_family,
                    problem.stress_degree, modes, problem.devss)
    functions = []
    for sub, values in zip([VELOCITY, PRESSURE] + [stress_index(i) for i in range(modes)],
                           arrays):
        function = fem.Function(W.sub(sub).collapse()[0])
        function.x.array[:] = values
        functions.append(function)
    return SteadyState(functions[0], functions[1], functions[2:])


def steady_problem(mesh, facet_tags, names, conditions: dict, *, viscosity: float,
                   relaxation_time: float, growth_rate: float, steady_time: float,
                   solvent_viscosity: float = 0.0, steps: int = 1, initial_velocity=None,
                   initial_stress=None, **options) -> FEMProblem:
    """The FEMProblem of the steady state of one mode (eta, tau) and a solvent eta_s
    under uniform growth g (module docstring); ``options`` go to :class:`FEMProblem`
    (stress formulation, step cuts)."""
    mode = MaxwellMode.from_parameters(tau=relaxation_time, eta=viscosity)
    return FEMProblem(
        mesh, facet_tags, names, Material((mode,), solvent_viscosity),
        Expression.parse(growth_rate), conditions,
        end_time=steady_time, dt=steady_time / steps, scheme="euler",
        initial_velocity=initial_velocity, initial_stress=initial_stress, **options)


def continue_in_relaxation_time(problem_at: Callable[[float, tuple | None], FEMProblem],
                                relaxation_times: list[float], stress_formulation: str,
                                max_halvings: int, min_step: float = 0.0,
                                on_point: Callable[[Branch], None] | None = None,
                                start: tuple[float, SteadyState] | None = None) -> Branch:
    """The steady branch through the increasing ``relaxation_times`` (module docstring).

    ``problem_at(tau, start)`` is the steady problem at tau, Newton started from
    ``start`` = (velocity, stress) of the previous converged state (None: from rest).
    A failed step is halved at most ``max_halvings`` times in a row, and not below
    ``min_step`` in tau, and ``on_point(branch)`` is called after each converged tau
    (:func:`viscogrow.continuation.continue_branch`). ``start`` = (tau, state) of a
    converged state (:func:`restored_state`) continues from there.
    The branch's solutions are the :class:`FEMResult` of each converged tau; where it
    ends, ``failure`` says why (:class:`viscogrow.continuation.Branch`)."""

    def solve(tau: float, previous) -> FEMResult:
        start = None
        if previous is not None:
            last = previous.solution
            start = (last.velocity, continuation_start(last.stresses[0], previous.parameter,
                                                        tau, stress_formulation))
        try:
            return solve_fem(problem_at(tau, start))
        except FEMDivergence as error:
            raise StepFailed(str(error)) from None

    return continue_branch(solve, relaxation_times, max_halvings=max_halvings,
                           min_step=min_step, on_point=on_point,
                           start=None if start is None else BranchPoint(*start))
