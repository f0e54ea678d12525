"""The FEM solver against manufactured solutions (``viscogrow.fem.manufactured``).

Every term of the model acts: advection v.grad S (rotating flow with inflow
through x = -1), the upper-convected terms K S + S K^T and a non-uniform,
time-dependent growth rate g(x, y, t) = div v. The exact velocity is prescribed
on the whole boundary and the exact stress enters where v.n < 0.

- fields inside the discrete spaces (v in P2, p in P1, S in DG1) with S linear
  in t are reproduced to solver precision, for Maxwell, viscous and elastic
  modes with a solvent at once (an exact check of the weak form against the
  sympy derivation of the forcing);
- smooth fields: spatial rates on four meshes, for Oldroyd-B and for UCM;
- polynomial-in-space fields with S ~ sin 2t: temporal orders of Euler and BDF2
  (the spatial error is zero there, so the whole error is the time error).

Meshes are Gmsh's unstructured triangulations of [-1, 1] x [0, 1]; rates use
the mean element size sqrt(area / cells) (``mesh_spacing``).
"""
from __future__ import annotations

import math

import numpy as np
import pytest

from viscogrow.fem import solve_fem
from viscogrow.fem.manufactured import (ManufacturedSolution, mesh_spacing, polynomial_fields,
                                        trigonometric_fields)
from viscogrow.geometry import channel_mesh
from viscogrow.material import Material, MaxwellMode

NORMS = ("velocity_l2", "velocity_h1", "pressure_l2", "stress_l2")
MAXWELL = MaxwellMode.from_parameters(mu=1.0, tau=1.0)   # g tau in [0.25, 1]


def mesh(size: float):
    return channel_mesh(half_width=1.0, length=1.0, mesh_size=size)


def final_errors(solution: ManufacturedSolution, domain, end_time: float, dt: float,
                 **options) -> dict[str, float]:
    return solution.errors(solve_fem(solution.problem(*domain, end_time=end_time, dt=dt,
                                                      **options)))


@pytest.mark.parametrize("scheme", ["euler", "bdf2"])
def test_fields_in_the_discrete_spaces_are_exact(scheme):
    """Maxwell + viscous (tau = 0) + elastic (tau = inf) modes and a solvent, polynomial
    fields, S linear in t: every difference quotient is exact for S and the fields lie
    in P2 x P1 x DG1^3, so the discrete solution is the exact one. What remains is the
    Newton tolerance (update below 1e-9 of the solution, quadratic convergence leaves
    ~1e-14); relative errors must stay below 1e-9."""
    material = Material((MAXWELL, MaxwellMode.from_parameters(tau=0.0, eta=0.5),
                         MaxwellMode.from_parameters(mu=0.5, tau=math.inf)),
                        solvent_viscosity=0.2)
    solution = ManufacturedSolution(polynomial_fields(3, stress_history="t"), material)
    errors = final_errors(solution, mesh(0.5), end_time=0.3, dt=0.1, scheme=scheme)
    assert max(errors.values()) < 1e-9, errors


def spatial_rates(material: Material) -> np.ndarray:
    """Observed rates (rows: successive mesh pairs, columns: NORMS) at t = 0.2.

    With S = S^0(x) + t S^1(x) the BDF2 (and its Richardson-Euler start)
    quotients are exact for S, so the time step only enters through the
    time variation of the spatial error: at h = 1/8, dt = 0.2, 0.1 and 0.05
    change the Oldroyd-B errors by under 2% (measured); for UCM the v errors
    by up to 26% (its v carries the discrete stress transport, see below).
    dt = 0.1 on every mesh."""
    solution = ManufacturedSolution(trigonometric_fields(), material)
    spacings, errors = [], []
    for size in (0.5, 0.25, 0.125, 0.0625):
        domain = mesh(size)
        spacings.append(mesh_spacing(domain[0]))
        result = final_errors(solution, domain, end_time=0.2, dt=0.1)
        errors.append([result[norm] for norm in NORMS])
    spacings, errors = np.array(spacings), np.array(errors)
    return np.log(errors[:-1] / errors[1:]) / np.log(spacings[:-1] / spacings[1:])[:, None]


def test_spatial_rates_oldroyd_b():
    """Maxwell mode plus solvent eta_s = eta (solvent ratio 1/2).

    Optimal rates of P2/P1 with DG1 stresses: 2 for v in H1, p in L2 and S in L2
    (measured 2.03-2.05, 1.96-2.50, 1.98-2.09). v in L2 starts at Taylor-Hood's 3
    but, unlike the viscous limit, is bounded by the h^2 stress error that the
    momentum balance passes on: measured 3.13, 2.96, 2.72 (and 2.36 on a fifth mesh,
    h = 1/32), so 2 is its asymptotic rate. Bounds: each rate >= 2 - 0.25 (the
    scatter of unstructured meshes, cf. test_fem_limits), v in L2 >= 2.25 on the
    first two pairs where its own interpolation error still dominates."""
    rates = spatial_rates(Material((MAXWELL,), solvent_viscosity=1.0))
    assert np.all(rates >= 1.75), rates
    assert np.all(rates[:2, 0] >= 2.25), rates


def test_spatial_rates_upper_convected_maxwell():
    """No solvent: v enters only through the stress equation, E(v_h) = (a D_h S_h + b S_h
    - Q)/c projected on DG1, so the velocity gradient carries the error of the discrete
    stress transport D_h S_h, one order below the h^2 of S. Expected rates: 1 for v in
    H1, 2 for v in L2, p and S. Measured: 1.44, 1.17, 1.18 (v H1), 2.41, 2.09, 2.09
    (v L2), 1.92-2.37 (p), 2.02-2.18 (S); bounds expected - 0.25."""
    rates = spatial_rates(Material((MAXWELL,)))
    assert np.all(rates[:, 1] >= 0.75), rates
    assert np.all(rates[:, [0, 2, 3]] >= 1.75), rates


@pytest.mark.parametrize("scheme, order", [("euler", 1), ("bdf2", 2)])
def test_temporal_order(scheme, order):
    """Polynomial fields with S ~ sin 2t, t in [0, 1], dt = 1/20, 1/40, 1/80 on one coarse
    mesh: the spatial error is zero (first test), so every norm decays like dt^order.
    Observed orders differ from the asymptotic ones by O(dt) (measured: Euler 0.98-0.99,
    BDF2 1.96-2.05); tolerance 0.1."""
    solution = ManufacturedSolution(polynomial_fields(1, stress_history="sin(2*t)"),
                                    Material((MAXWELL,)))
    domain = mesh(0.5)
    errors = np.array([[errors[norm] for norm in NORMS] for errors in
                       (final_errors(solution, domain, end_time=1.0, dt=dt, scheme=scheme)
                        for dt in (0.05, 0.025, 0.0125))])
    observed = np.log2(errors[:-1] / errors[1:])
    assert np.all(np.abs(observed - order) < 0.1), observed
