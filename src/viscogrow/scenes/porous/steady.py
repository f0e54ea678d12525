"""Steady states of one Maxwell mode by the FEM, and Darcy permeabilities from
weighted integrals: what the pore (:mod:`.pore_fem`) and the grain cell
(:mod:`.grain_cell`) share.

Steady state: the growing-Maxwell equations without dS/dt, solved by Newton's
method as ``steps`` implicit-Euler steps over ``steady_time`` (1e8 time units of
the problem: the term a (S - S_old)/dt is 1e-8 of the others), started from the
caller's fields.

Permeability: with a weight w(y) that vanishes outside a window of cross-sections
(and its derivative w'),

    k_multiplier = int v_y w dA / int p w' dA          = <v_y> / (-d<p>/dy)
    k_stress     = -int v_y w dA / int sigma_yy w' dA  = <v_y> / (d<sigma_yy>/dy)

with <.> the mean over a cross-section and sigma_yy = S_yy - p the axial Cauchy
stress: integration by parts, int f' w dy = -int f w' dy, turns the gradients
into domain integrals of the fields themselves (no derivative of the
discontinuous stress). ``k_multiplier`` is the paper's (Darcy's law for the
multiplier p of div v = g, SI eq. ``darcy-visc``), ``k_stress`` what a
measurement of the driving stress sees. The window cuts cells, so the integrals
take a high fixed quadrature degree (the weights are C^3 at the window's ends).
"""
from __future__ import annotations

import ufl

from viscogrow.expressions import Expression
from viscogrow.fem.measure import integrate
from viscogrow.fem.problem import FEMProblem
from viscogrow.material import Material, MaxwellMode

WINDOW_QUADRATURE_DEGREE = 16


def steady_problem(mesh, facet_tags, names, conditions: dict, *, viscosity: float,
                   relaxation_time: float, growth_rate: float, steady_time: float,
                   steps: int = 1, initial_velocity=None, initial_stress=None,
                   **options) -> FEMProblem:
    """The FEMProblem of the steady state of one mode (eta, tau) under uniform growth g
    (module docstring); ``options`` go to :class:`FEMProblem` (stress formulation, step
    cuts)."""
    mode = MaxwellMode.from_parameters(tau=relaxation_time, eta=viscosity)
    return FEMProblem(
        mesh, facet_tags, names, Material((mode,)), Expression.parse(growth_rate), conditions,
        end_time=steady_time, dt=steady_time / steps, scheme="euler",
        initial_velocity=initial_velocity, initial_stress=initial_stress, **options)


def weighted_permeability(mesh, velocity, pressure, stress, weight, slope) -> tuple[float, float]:
    """(k_multiplier, k_stress) of the module docstring for the UFL weight w(y) and its
    slope w'(y); ``stress`` holds the total excess stress (S_xx, S_xy, S_yy)."""
    dx = ufl.dx(domain=mesh, metadata={"quadrature_degree": WINDOW_QUADRATURE_DEGREE})
    flux = integrate(mesh, velocity[1] * weight * dx)
    return (flux / integrate(mesh, pressure * slope * dx),
            -flux / integrate(mesh, (stress[2] - pressure) * slope * dx))
