"""Weak form of the growing-Maxwell model at the new time level t_{n+1}.

Unknowns w = (v, p, S_1..S_m), tests (w_v, q, T_1..T_m), L = grad v and the
growth-corrected rate of strain  E(v) = L + L^T - 2g/D I.

Mode i (paper eq. ``const-viscoel-grow``; (a, b, c) from the material) with
the upper-convected derivative corrected for growth, K = L - g/D I, and its law's
relaxation N_i (N_i(S) = S for Oldroyd-B; :mod:`viscogrow.fem.laws`):

    R_i = a (dS_i/dt + v.grad S_i - K S_i - S_i K^T) + b N_i(S_i) - c E(v) - Q_i
    F_i = sum_K int_K R_i : T_i dx
          + a int_{interior facets} ( -(v.n) [S_i] : {T_i} + |v.n|/2 [S_i] : [T_i] ) dS
          - a int_{boundary} min(v.n, 0) (S_i - S_in) : T_i ds

The facet terms are the upwind discretisation of v.grad S for discontinuous
S ([.] the jump, {.} the average, n = n^+): on each element boundary only the
inflow side (v.n < 0) sees the upstream value; dropping the |v.n|/2 penalty
(``stabilisation="none"``) gives central fluxes. For continuous stresses the
facet terms vanish and SUPG adds  int delta R_i : (v.grad T_i) dx  with
delta = (4|v|^2/h^2 + 4/dt^2)^(-1/2). Every term of the transport carries the
factor a, so the viscous mode (a = 0) is the algebraic S_i = eta E(v) + Q_i.

The unknowns of a mode are its stress components or, with
``stress_formulation="log_conformation"``, those of the log-conformation
Psi = log(I + S_i/mu_i) (modes with tau > 0), and S_i = mu_i (exp(Psi) - I) enters
every term above
(:func:`mode_stress`, :mod:`viscogrow.fem.conformation`): the same residual,
tested with the same T_i, in a different unknown.

Time derivative (variable-step BDF, :mod:`viscogrow.fem.time_schemes`):

    dS/dt ~ (alpha_0 S^{n+1} + alpha_1 S^n + alpha_2 S^{n-1} + ...) / dt

with (alpha) = (1, -1) for Euler and, for BDF2 with step ratio
omega = dt_{n+1}/dt_n, ((1 + 2 omega)/(1 + omega), -(1 + omega), omega^2/(1 + omega)).

Momentum and growth, with sigma = sum_i T_i(S_i) + eta_s E(v) - p I (T_i the law's
polymer stress, S_i itself but for FENE-P):

    F_v = int sigma : grad w_v + Gamma (v - v_s).w_v - f.w_v dx + boundary terms
    F_p = -int (div v - g) q dx

DEVSS-G (``problem.devss``; Liu, Bornside, Armstrong & Brown 1998, with DG stresses
Fan, Tanner & Phan-Thien 1999): a continuous projection G of grad v is a further
unknown (``spaces.py``), the constitutive equations see G in place of L (in K and in
E), and the momentum equation gains an elliptic term that vanishes with the
projection error,

    F_G = int (G - grad v) : H dx
    F_v += int alpha (E(v) - E_G) : grad w_v dx,   E_G = G + G^T - 2g/D I,

with alpha the polymers' effective viscosity sum_i c_i/(a_i alpha_0/dt + b_i) (eta_p for a
steady state): in the viscous limit S = eta_p E_G and the momentum equation is the
Stokes problem in v again, whatever the stress space. The terms are consistent (G = grad v
on the exact solution) and the Cauchy stress sigma keeps E(v).

Grad-div (``problem.grad_div`` = gamma > 0; Olshanskii & Reusken 2004, John et al.,
SIAM Rev. 59 (2017) 492) penalises the divergence error of the Taylor-Hood velocity,
which satisfies div v = g only weakly (against P_{k-1}):

    F_v += int gamma eta_eff (div v - g) div w_v dx,

eta_eff = eta_s + sum_i eta_i,eff (:func:`effective_viscosity`); consistent, as the exact
solution has div v = g. At a no-slip wall grad v = (d_n v) n^T, whose eigenvalue
n.d_n v is the pointwise div v (g exactly; several g on the grain cells' walls,
docs/findings/grains-high-gtau.md): the upper-convected terms see it where no transport carries the
stress away, and the local operator S/tau - K S - S K^T becomes singular once
tau (div v - g/2) reaches 1/2. The penalty pulls div v towards g there.

The boundary terms (a Navier slip's int xi v.w_v ds, prescribed tractions' -int h.w_v ds)
and the entering stress S_in belong to the boundary conditions (``boundary.py``), which
also give their strong parts. Every parameter is a ``fem.Constant`` so one compiled
form serves all parameter values and times.

On a mesh whose nodes move with velocity w (``mesh_motion.py``) the dofs' time
derivative is taken along the nodes' paths (ALE), so v in the transport v.grad S, in
the fluxes (v.n) and in SUPG becomes v - w; the upper-convected terms K S keep v. A face
whose condition is a material surface (``BoundaryCondition.material_surface``) moves with
the material there: (v - w).n is only the velocity's deviation from the nodes' P1
motion, changing sign along the face, and no material crosses it, so it takes no inflow
term (which would switch on and off between Newton iterates, costing Newton its
quadratic convergence).

Quadrature (:func:`quadrature_degree`): with stress unknowns every integrand is a
polynomial: with velocity degree k and stress degree l the largest are the upwind
facet terms (v.n)[S]:[T], of degree k + 2l (4 for P2/DG1), the volume terms being at
most k + 2l - 1. FFCx's estimate is safe but higher (6: it gives every sub-function of
the mixed space the mixed element's degree k); these forms keep it, as forcing k + 2l
gains little (docs/findings/quadrature.md). With
log-conformation S(Psi) = mu (exp(Psi) - I) is not a polynomial and FFCx adds two
degrees per exp, cosh, sinh, sqrt and division of its closed form: 400 and 784
points per triangle, where degree 4 needs 6. Those forms are integrated with the
degree k + 2l of the stress formulation instead, i.e. as if S(Psi) were of the
degree l of Psi: the quadrature error is then of the order of the interpolation
error of S(Psi) in P_l, which the discretisation commits anyway
(tests/test_conformation.py checks that the two formulations still agree).
SUPG's delta = (4 |v|^2 / h^2 + 4 / dt^2)^(-1/2) is not a polynomial either: with FFCx's
estimate the CG forms had 150 and 361 points per triangle (residual, Jacobian), and since
a form's cell terms share one integral, every cell term was integrated so. The SUPG term
is integrated at the degree it has with delta taken as constant,
2 (k + l - 1) (:func:`supg_quadrature_degree`), and the other terms at their own: R
vanishes at every point on the exact solution, so any rule keeps the term consistent,
and delta only scales a term that is itself a stabilisation.
"""

from __future__ import annotations

from dataclasses import dataclass

import ufl
from dolfinx import fem

from viscogrow.fem.boundary import Boundary, BoundaryState
from viscogrow.fem.coefficients import Coefficients, ModeCoefficients, constant, is_field
from viscogrow.fem.conformation import stress_of_log_conformation
from viscogrow.fem.kinematics import (
    growth_corrected_rate,
    growth_corrected_strain_rate,
    upper_convected_transport,
)
from viscogrow.fem.laws import mode_law
from viscogrow.fem.problem import FEMProblem
from viscogrow.fem.spaces import (
    PRESSURE,
    VELOCITY,
    as_full_tensor,
    as_symmetric_tensor,
    stress_index,
    velocity_gradient_index,
)
from viscogrow.fem.time_schemes import bdf_weights


@dataclass
class TimeLevel:
    """Constants of the step t_n -> t_{n+1} = t: the time, the step and the BDF weights
    alpha_0 .. alpha_k of :mod:`viscogrow.fem.time_schemes` (k >= 2 of them after alpha_0,
    zero beyond the order of the step)."""

    t: fem.Constant
    dt: fem.Constant
    alpha: tuple[fem.Constant, ...]

    @classmethod
    def create(cls, mesh, levels: int = 2) -> TimeLevel:
        """For schemes of up to ``levels`` past levels (implicit Euler's weights set)."""
        weights = [1.0, -1.0] + [0.0] * (levels - 1)
        return cls(
            constant(mesh, 0.0), constant(mesh, 1.0), tuple(constant(mesh, w) for w in weights)
        )

    def set(self, t_new: float, dt: float, previous_steps: list[float]) -> None:
        """The BDF of order 1 + len(``previous_steps``) (the earlier steps, the last first)."""
        self.t.value = t_new
        self.dt.value = dt
        weights = bdf_weights([dt, *previous_steps])
        weights += [0.0] * (len(self.alpha) - len(weights))
        for weight, value in zip(self.alpha, weights, strict=True):
            weight.value = value


def quadrature_degree(problem: FEMProblem) -> int | None:
    """The quadrature degree of every form of ``problem`` (module docstring): k + 2l
    for log-conformation and the laws whose N or T is not a polynomial of S (PTT's
    exponential form, FENE-P), None (FFCx's exact estimate) for the polynomial forms."""
    polynomial = all(mode.law.polynomial for mode in problem.material.modes)
    if problem.stress_formulation != "log_conformation" and polynomial:
        return None
    return problem.velocity_degree + 2 * problem.stress_degree


def supg_quadrature_degree(problem: FEMProblem) -> int:
    """2 (k + l - 1): the SUPG term's degree with delta taken as constant (R and
    v.grad T are each of degree k + l - 1; module docstring)."""
    return 2 * (problem.velocity_degree + problem.stress_degree - 1)


def with_quadrature_degree(form: ufl.Form, degree: int | None) -> ufl.Form:
    """``form`` with every integral at quadrature degree ``degree`` (None: unchanged)."""
    if degree is None:
        return form
    return ufl.Form(
        [
            integral.reconstruct(metadata={**integral.metadata(), "quadrature_degree": degree})
            for integral in form.integrals()
        ]
    )


def with_estimated_degrees(form: ufl.Form) -> ufl.Form:
    """``form`` with every integral that has no quadrature degree pinned at the degree UFL
    estimates for it. For a mesh moving inside Newton (``mesh_motion.MeshInNewton``): the
    shape derivative of the residual is a form of its own, and left to the estimate, the
    derivative of a term that is no polynomial (the upwind flux's |v.n|) is integrated by
    another rule than the term itself; Newton then loses its quadratic rate (the layer: an
    operator wrong by 1e-3 in the stress rows, a contraction ~0.005 per iteration). The
    moving cells are straight-sided, so the estimate before the forms' lowering is the
    one FFCx makes after it (the residual is integrated by the same rule as before)."""
    from ufl.algorithms import estimate_total_polynomial_degree

    return ufl.Form(
        [
            integral
            if "quadrature_degree" in integral.metadata()
            else integral.reconstruct(
                metadata={
                    **integral.metadata(),
                    "quadrature_degree": estimate_total_polynomial_degree(integral.integrand()),
                }
            )
            for integral in form.integrals()
        ]
    )


def mode_stress(problem: FEMProblem, mode, constants: ModeCoefficients, unknowns):
    """A mode's stress tensor from its unknowns: the components (S_xx, S_xy, S_yy), or
    with ``stress_formulation="log_conformation"`` (modes with tau > 0; a viscous mode
    has no conformation) those of Psi = log(I + S/mu), S = mu (exp(Psi) - I), mu = c/a
    (:mod:`viscogrow.fem.conformation`)."""
    if problem.stress_formulation == "log_conformation" and not mode.is_viscous:
        return stress_of_log_conformation(as_symmetric_tensor(unknowns), constants.c / constants.a)
    return as_symmetric_tensor(unknowns)


@dataclass
class Forms:
    residual: ufl.Form
    jacobian: ufl.Form
    preconditioner: ufl.Form  # for linear_solver="fieldsplit" and "commutator"
    velocity_transport: ufl.Form  # F, M and J of linear_solver="commutator"
    velocity_mass: ufl.Form
    velocity_jumps: ufl.Form | None
    modes: list[ModeCoefficients]
    growth_rate: object  # UFL expression of g
    cauchy_stress: object  # UFL expression of sigma
    mode_stresses: list  # UFL tensors S_i


def upwind_flux(S, T, a, vn, upwind: bool):
    """The interior-facet transport terms of a DG stress S tested with T (module docstring),
    vn = v.n^+. Summed over both sides of a facet, each side K contributes
    -a_K min(v.n_K, 0) (S_K - S_other) : T_K (its inflow part sees the upstream value),

        -[S] : (a^+ min(vn, 0) T^+ - a^- min(-vn, 0) T^-)
            = -a vn [S] : {T} + a |vn|/2 [S] : [T]        (a the same on both sides);

    without ``upwind``, the central flux -vn [S] : {a T}. A coefficient a that jumps
    across an interface (regions) takes each side's own value."""
    if is_field(a):
        if not upwind:
            return -ufl.inner(ufl.jump(S), vn * ufl.avg(a * T)) * ufl.dS
        inflow_plus, inflow_minus = (vn - abs(vn)) / 2, (-vn - abs(vn)) / 2  # min(+-vn, 0)
        return (
            -ufl.inner(ufl.jump(S), a("+") * inflow_plus * T("+") - a("-") * inflow_minus * T("-"))
            * ufl.dS
        )
    flux = -a * vn * ufl.inner(ufl.jump(S), ufl.avg(T)) * ufl.dS
    if upwind:
        flux += a * abs(vn) / 2 * ufl.inner(ufl.jump(S), ufl.jump(T)) * ufl.dS
    return flux


def growing_maxwell_forms(
    problem: FEMProblem,
    coefficients: Coefficients,
    w: fem.Function,
    levels: list[fem.Function],
    time: TimeLevel,
    mesh_velocity=None,
) -> Forms:
    """Residual F(w) = F_v + F_p + sum_i F_i and its Jacobian (module docstring) with the
    problem's ``coefficients``, the past ``levels`` w^n, w^{n-1}, ... of the BDF
    (``time.alpha``); ``mesh_velocity`` the nodes' velocity w of a moving mesh."""
    mesh = problem.mesh
    dim = mesh.geometry.dim
    x = ufl.SpatialCoordinate(mesh)
    n = ufl.FacetNormal(mesh)
    h = ufl.CellDiameter(mesh)
    t = time.t
    boundaries = [
        (Boundary(problem, name, w.function_space, t), condition)
        for name, condition in problem.boundary_conditions.items()
    ]

    fields = ufl.split(w)
    tests = ufl.TestFunctions(w.function_space)
    v, p = fields[VELOCITY], fields[PRESSURE]
    w_v, q = tests[VELOCITY], tests[PRESSURE]
    g = coefficients.growth_rate
    strain_rate = growth_corrected_strain_rate(v, g, dim)
    number_of_modes = len(problem.material.modes)
    if problem.devss:  # the constitutive equations see G instead of grad v
        G = as_full_tensor(fields[velocity_gradient_index(number_of_modes)])
        H = as_full_tensor(tests[velocity_gradient_index(number_of_modes)])
        constitutive_gradient = G
    else:
        constitutive_gradient = ufl.grad(v)
    constitutive_strain_rate = growth_corrected_rate(constitutive_gradient, g, dim)
    advecting = v if mesh_velocity is None else v - mesh_velocity
    vn = ufl.dot(advecting, n)
    vn_facet = ufl.dot(advecting("+"), n("+"))
    inflow = (vn - abs(vn)) / 2  # min(v.n, 0)

    modes, mode_stresses = [], []
    total_stress = 0
    F = 0
    for i, mode in enumerate(problem.material.modes):
        constants = coefficients.modes[i]
        modes.append(constants)
        a, b, c = constants.a, constants.b, constants.c
        law = mode_law(mesh, mode.law, a, c)  # N(S), T(S): viscogrow.fem.laws
        k = stress_index(i)
        S, T = mode_stress(problem, mode, constants, fields[k]), as_symmetric_tensor(tests[k])
        past = [mode_stress(problem, mode, constants, ufl.split(level)[k]) for level in levels]
        history = sum(weight * S_j for weight, S_j in zip(time.alpha[1:], past, strict=True))
        dS_dt = (time.alpha[0] * S + history) / time.dt
        R = (
            a * (dS_dt + upper_convected_transport(S, constitutive_gradient, g, dim, advecting))
            + b * law.relaxation(S)
            - c * constitutive_strain_rate
        )
        if problem.stress_source is not None:
            R = R - problem.stress_source(x, t, i)
        F += ufl.inner(R, T) * ufl.dx
        if problem.stress_family == "DG":
            F += upwind_flux(S, T, a, vn_facet, problem.stabilisation == "upwind")
        elif problem.stabilisation == "supg":
            delta = 1 / ufl.sqrt(4 * ufl.dot(advecting, advecting) / h**2 + 4 / time.dt**2)
            F += (
                delta
                * ufl.inner(R, ufl.dot(ufl.grad(T), advecting))
                * ufl.dx(metadata={"quadrature_degree": supg_quadrature_degree(problem)})
            )
        for boundary, condition in boundaries:
            if mesh_velocity is not None and condition.material_surface:
                continue  # a face the mesh moves with the material: nothing enters
            S_in = condition.entering_stress(x, t, i)
            F += -a * inflow * ufl.inner(S if S_in is None else S - S_in, T) * boundary.ds
        total_stress = total_stress + law.polymer_stress(S)
        mode_stresses.append(law.polymer_stress(S))
    stress_residual = F

    eta_s = coefficients.solvent_viscosity
    sigma = total_stress + eta_s * strain_rate - p * ufl.Identity(dim)
    F += ufl.inner(sigma, ufl.grad(w_v)) * ufl.dx
    F += -(ufl.div(v) - g) * q * ufl.dx
    if problem.drag:
        substrate = (
            problem.substrate_velocity(x, t)
            if problem.substrate_velocity
            else ufl.as_vector([0.0] * dim)
        )
        F += constant(mesh, problem.drag) * ufl.dot(v - substrate, w_v) * ufl.dx
    if problem.body_force is not None:
        F += -ufl.dot(problem.body_force(x, t), w_v) * ufl.dx
    state = BoundaryState(v, sigma, effective_viscosity(eta_s, modes, time))
    for boundary, condition in boundaries:
        F += condition.momentum_terms(state, w_v, boundary)
    if problem.devss:
        alpha = effective_viscosity(0, modes, time)
        F += alpha * ufl.inner(strain_rate - constitutive_strain_rate, ufl.grad(w_v)) * ufl.dx
        F += ufl.inner(G - ufl.grad(v), H) * ufl.dx
    if problem.grad_div:
        F += grad_div_penalty(problem, ufl.div(v) - g, w_v, effective_viscosity(eta_s, modes, time))

    degree = quadrature_degree(problem)
    F = with_quadrature_degree(F, degree)
    if mesh_velocity is not None:
        F = with_estimated_degrees(F)  # its shape derivative on the same rules
    J = ufl.derivative(F, w, ufl.TrialFunction(w.function_space))  # inherits the degree
    P = with_quadrature_degree(
        block_preconditioner(
            problem, w, stress_residual, modes, mode_stresses, eta_s, time, boundaries
        ),
        degree,
    )
    F_transport, mass = velocity_transport_forms(w, eta_s, modes, time)
    upwind = problem.stress_family == "DG" and problem.stabilisation == "upwind"
    jumps = (
        with_quadrature_degree(velocity_flux_jumps(w, eta_s, modes, time), degree)
        if upwind
        else None
    )
    return Forms(
        F,
        J,
        P,
        with_quadrature_degree(F_transport, degree),
        with_quadrature_degree(mass, degree),
        jumps,
        modes,
        g,
        sigma,
        mode_stresses,
    )


def grad_div_penalty(problem: FEMProblem, divergence_error, w_v, eta_eff):
    """int gamma eta_eff (div v - g) div w_v dx (module docstring), ``divergence_error``
    = div v - g in the residual, div u in the preconditioner."""
    gamma = constant(problem.mesh, problem.grad_div)
    return gamma * eta_eff * divergence_error * ufl.div(w_v) * ufl.dx


def effective_viscosity(eta_s, modes, time):
    """eta_eff = eta_s + sum_i eta_i,eff, eta_i,eff = c_i/(a_i alpha_0/dt + b_i): the
    viscosity of the flow once the (mass-dominated) stresses are eliminated."""
    eta_eff = eta_s
    for mode in modes:
        eta_eff = eta_eff + mode.c / (mode.a * time.alpha[0] / time.dt + mode.b)
    return eta_eff


def velocity_transport_forms(w, eta_s, modes, time):
    """The transport F and the mass M on the velocity of ``linear_solver="commutator"``.

    Eliminating S_i from (a_i alpha_0/dt + b_i + a_i v.grad) S_i = c_i E(u) + ... gives
    the velocity block of the Schur complement  S_v = sum_i c_i E^T (a_i alpha_0/dt +
    b_i + a_i v.grad)^{-1} E  (+ eta_s E^T E). With transport (Courant number
    |v| dt/h not small) the eta_eff viscous operator of :func:`block_preconditioner`
    misses the (a_i v.grad)^{-1} part. If transport commutes with E (exact for a
    uniform v), S_v ~ eta_eff K F^{-1} M with K = int 2 sym grad u : sym grad w_v dx
    and, in the velocity space,

        F = int (u + tau_eff v.grad u) . w_v dx,   M = int u . w_v dx,
        tau_eff = sum_i (eta_i,eff/eta_eff) a_i/(a_i alpha_0/dt + b_i)

    (tau_eff exact for one mode and eta_s = 0; the eta_eff-weighted mean otherwise),
    so S_v^{-1} ~ M^{-1} F (eta_eff K)^{-1}: a solve with the block preconditioner's
    viscous operator (with the commutator, eta_eff K plus :func:`elastic_stiffness`), a
    product with F, a mass solve. Commuting with E^T instead (S_v ~ M F^{-1} eta_eff K,
    applied as (eta_eff K)^{-1} F M^{-1}) is as exact for a uniform v; measured, it took
    fewer Krylov iterations on the pore but grew with 1/h on the channel (docs/findings/
    fem-solver.md). For
    mass-dominated stresses (tau_eff |v|/h small) F = M and this is the viscous block
    of ``fieldsplit``. The commutator is the idea of the pressure convection-diffusion
    preconditioner of the Oseen problem (Elman, Silvester & Wathen 2014, ch. 9),
    applied to the eliminated stress instead of the eliminated velocity."""
    W = w.function_space
    u = ufl.split(ufl.TrialFunction(W))[VELOCITY]
    w_v = ufl.TestFunctions(W)[VELOCITY]
    v = ufl.split(w)[VELOCITY]
    tau_eff = effective_relaxation_time(eta_s, modes, time)
    transport = ufl.dot(u + tau_eff * ufl.dot(ufl.grad(u), v), w_v) * ufl.dx
    return transport, ufl.dot(u, w_v) * ufl.dx


def velocity_flux_jumps(w, eta_s, modes, time):
    """The grid-scale part of the commutator's velocity block (``linear_solver="commutator"``
    with DG stresses).

    :func:`velocity_transport_forms` commutes E with the transport as in the continuum.
    Discretely the stresses are transported with upwind fluxes, whose symmetric part
    a_i int_{interior facets} |v.n|/2 [S_i] : [T_i] dS (module docstring) acts on the
    jumps of E(u) across facets, which F does not see; where tau_eff |v|/h is not small
    it damps the grid-scale part of the eliminated stress. Taking it into the transport
    seen through E, K^{-1} E^T T_S E ~ M^{-1} F + tau_eff K^{-1} J_E, gives

        S_v^{-1} ~ M^{-1} F (eta_eff K)^{-1} + (eta_eff K)^{-1} J (eta_eff K)^{-1},
        J = eta_eff tau_eff int_{interior facets} |v.n|/2 [E(u)] : [E(w_v)] dS

    (K as there, eta_eff K plus :func:`elastic_stiffness` in the solver). The skew part
    of the fluxes and the inflow faces, taken in the same way, raised the count (docs/findings/
    fem-solver.md)."""
    W = w.function_space
    u = ufl.split(ufl.TrialFunction(W))[VELOCITY]
    w_v = ufl.TestFunctions(W)[VELOCITY]
    v = ufl.split(w)[VELOCITY]
    normal_speed = abs(ufl.dot(v("+"), ufl.FacetNormal(W.mesh)("+")))
    weight = effective_viscosity(eta_s, modes, time) * effective_relaxation_time(eta_s, modes, time)
    return (
        weight
        * normal_speed
        / 2
        * ufl.inner(ufl.jump(ufl.sym(ufl.grad(u))), ufl.jump(ufl.sym(ufl.grad(w_v))))
        * ufl.dS
    )


def effective_relaxation_time(eta_s, modes, time):
    """tau_eff = sum_i (eta_i,eff/eta_eff) a_i/(a_i alpha_0/dt + b_i)
    (:func:`velocity_transport_forms`)."""
    eta_eff = effective_viscosity(eta_s, modes, time)
    tau_eff = 0
    for mode in modes:
        rate = mode.a * time.alpha[0] / time.dt + mode.b
        tau_eff = tau_eff + (mode.c / rate / eta_eff) * mode.a / rate
    return tau_eff


def pressure_transport(p, q, v, eta_s, modes, time):
    """The pressure block of ``linear_solver="commutator"``: the Schur complement of
    (stress, velocity), S_p = -B S_v^{-1} B^T with S_v^{-1} ~ M^{-1} F (eta_eff K)^{-1}
    (:func:`velocity_transport_forms`). Commuting the divergence with the transport as
    well, B M^{-1} F ~ F_p M_p^{-1} B, and B K^{-1} B^T ~ M_p give

        S_p ~ -F_p / eta_eff,   F_p = int (p + tau_eff v.grad p) q dx,

    the pressure-space transport (in the pressure convection-diffusion preconditioner of
    the Oseen problem, Elman, Silvester & Wathen 2014, ch. 9, F_p carries the viscous
    term instead). For tau_eff |v|/h small it is the scaled mass matrix of ``fieldsplit``,
    which misses the transport where it is not (not symmetric; solved by GMRES,
    ``newton.py``)."""
    tau_eff = effective_relaxation_time(eta_s, modes, time)
    eta_eff = effective_viscosity(eta_s, modes, time)
    return -(p + tau_eff * ufl.dot(v, ufl.grad(p))) * q / eta_eff * ufl.dx


def elastic_stiffness(u, w_v, modes, mode_stresses, time):
    """The velocity stiffness's part from the stresses already present (``commutator``).

    Linearised in v, mode i's equation is driven by
    Q_i(u) = c_i E(u) + a_i (grad u S_i + S_i grad u^T - u.grad S_i): besides the viscous
    c_i E(u), the upper-convected terms and the transport of the present stress S_i, which
    dominate where S_i is large or steep (stress boundary layers, tau gamma_dot ~ 1).
    Eliminating S_i as in :func:`velocity_transport_forms` gives the stiffness
    int Q_i(u)/(a_i alpha_0/dt + b_i) : grad w_v dx; its c_i E(u) part is the eta_eff
    viscous operator, and this is the rest:

        int sum_i a_i/(a_i alpha_0/dt + b_i) (grad u S_i + S_i grad u^T - u.grad S_i)
            : grad w_v dx

    (not symmetric: the commutator factors its velocity block)."""
    L = ufl.grad(u)
    form = 0
    for mode, S in zip(modes, mode_stresses, strict=False):
        weight = mode.a / (mode.a * time.alpha[0] / time.dt + mode.b)
        form += weight * ufl.inner(L * S + S * L.T - ufl.dot(ufl.grad(S), u), ufl.grad(w_v))
    return form * ufl.dx


def block_preconditioner(
    problem: FEMProblem, w, stress_residual, modes, mode_stresses, eta_s, time, boundaries
):
    """Block-diagonal preconditioner form for the Newton-Krylov solver (``newton.py``).

    Eliminating S_i from its (mass-dominated) equation, S_i ~ c_i/(a_i alpha_0/dt + b_i) E(v),
    turns the flow into a Stokes problem with the effective viscosity
    eta_eff = eta_s + sum_i c_i/(a_i alpha_0/dt + b_i). The blocks are the
    optimal ones for that Stokes problem and the exact stress block:

        P = dF_S/dS (stress rows and columns only)
            + int 2 eta_eff sym(grad u) : sym(grad w_v) dx + slip and drag terms
            - int p q / eta_eff dx

    The pressure block carries the sign of the true Schur complement
    -B (2 eta_eff K)^{-1} B^T, so that with the Jacobian's off-diagonal blocks
    (block Gauss-Seidel) the preconditioned spectrum clusters near 1. With the
    commutator the velocity block gains :func:`elastic_stiffness` and the pressure
    block the transport, -F_p/eta_eff (:func:`pressure_transport`).
    """
    W = w.function_space
    trial = ufl.TrialFunction(W)
    u, p = ufl.split(trial)[VELOCITY], ufl.split(trial)[PRESSURE]
    tests = ufl.TestFunctions(W)
    w_v, q = tests[VELOCITY], tests[PRESSURE]
    # the Jacobian's stress-stress block: differentiate in the stress directions only
    size = len(trial)
    first_stress = problem.mesh.geometry.dim + 1
    stress_direction = ufl.as_vector([trial[k] if k >= first_stress else 0 for k in range(size)])
    P = ufl.derivative(stress_residual, w, stress_direction)
    eta_eff = effective_viscosity(eta_s, modes, time)
    P += 2 * eta_eff * ufl.inner(ufl.sym(ufl.grad(u)), ufl.sym(ufl.grad(w_v))) * ufl.dx
    if problem.linear_solver == "commutator":
        P += elastic_stiffness(u, w_v, modes, mode_stresses, time)
        P += pressure_transport(p, q, ufl.split(w)[VELOCITY], eta_s, modes, time)
    else:
        P += -p * q / eta_eff * ufl.dx
    if problem.grad_div:
        P += grad_div_penalty(problem, ufl.div(u), w_v, eta_eff)
    if problem.drag:
        P += constant(problem.mesh, problem.drag) * ufl.dot(u, w_v) * ufl.dx
    for boundary, condition in boundaries:
        P += condition.preconditioner_terms(u, w_v, eta_eff, boundary)
    return P
