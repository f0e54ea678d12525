"""Manufactured solutions of the growing-Maxwell model, for verifying the FEM solver.

Pick smooth exact fields and add the forcing that makes them solve the model of
``problem.py`` (paper eqs. ``const-viscoel-grow``, ``lodge-modes``, D = 2):

    v = curl psi + grad phi = (d psi/dy + d phi/dx, -d psi/dx + d phi/dy),
    g = div v = laplacian(phi)                                   (growth, exactly)

so a stream function psi (rotation, advection) and a potential phi (the
non-uniform, time-dependent growth g(x, y, t)) give every velocity with div v = g.
With a pressure p and mode stresses S_i chosen freely, L = grad v
(L_jk = d v_j / d x_k), K = L - g/2 I and E = L + L^T - g I, the stress source
and body force are

    Q_i = a_i (dS_i/dt + v.grad S_i - K S_i - S_i K^T) + b_i S_i - c_i E
    f   = -div(sum_i S_i + eta_s E - p I)

with (a_i, b_i, c_i) of :meth:`viscogrow.material.MaxwellMode.constitutive_coefficients`
and eta_s the solvent viscosity: the model with these Q_i and f is solved by
(v, p, S_i). Sympy derives Q_i, f and g; the text of each expression becomes
UFL through :class:`viscogrow.expressions.Expression` (g must be an Expression
for :class:`FEMProblem` anyway), so one compiled form serves all times.

Boundary data: the exact velocity on every boundary (``inflow`` conditions,
which also let the exact stress enter where v.n < 0). The pressure is then
fixed up to a constant, so errors compare p and p_h with their means removed.

Two families of fields:

- :func:`trigonometric_fields`: smooth, not in any finite-element space; the
  spatial errors decay at the elements' rates. With the default stress history
  S = S^0(x) + t S^1(x), the BDF2 and Euler quotients are exact for S
  (v and p enter only at the new time level), so the time error vanishes and
  any dt measures the spatial error alone.
- :func:`polynomial_fields`: v quadratic, p and S linear in x and y, i.e. inside
  Taylor-Hood P2/P1 with DG1 stresses; the discrete solution then differs from
  the exact one by the time-stepping error alone (and by nothing if S is linear in t).
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import sympy
import ufl
from dolfinx import fem
from mpi4py import MPI
from petsc4py import PETSc

from viscogrow.expressions import Expression
from viscogrow.fem.problem import BoundaryCondition, FEMProblem, FEMResult
from viscogrow.fem.spaces import as_symmetric_tensor
from viscogrow.material import Material

X, Y, T = sympy.symbols("x y t", real=True)


@dataclass(frozen=True)
class ManufacturedFields:
    """Exact fields as text in x, y, t (sympy syntax): psi, phi, p and, per mode,
    the stress components (S_xx, S_xy, S_yy)."""

    stream_function: str
    potential: str
    pressure: str
    stresses: tuple[tuple[str, str, str], ...]


def trigonometric_fields(number_of_modes: int = 1, stress_history: str = "t",
                         ) -> ManufacturedFields:
    """Smooth fields on [-1, 1] x [0, 1] with inflow through x = -1 and
    g = 1/2 + (1/4)(1 + sin 2t)/2 cos(pi x/2) cos(pi y/2) in [0.5, 0.75].

    The stress of mode i is (S^0 + s(t) S^1)/(1 + i) with s = ``stress_history``."""
    k = "(pi/2)"
    growth_amplitude = "(1 + sin(2*t))/8"
    base = (f"0.5*sin({k}*x)*cos(pi*y) + 0.2",
            f"0.3*cos({k}*x)*sin({k}*y)",
            "0.4*cos(pi*x*y) - 0.1")
    slope = (f"0.2*cos({k}*(x + y))", f"0.1*sin(pi*x)*cos({k}*y)", f"0.3*sin({k}*x - y)")
    return ManufacturedFields(
        stream_function="y/2 + (1 + sin(t)/2)*sin(pi*x)*sin(pi*y)/10",
        potential=f"(x**2 + y**2)/8 - {growth_amplitude}*cos({k}*x)*cos({k}*y)/(2*{k}**2)",
        pressure="(1 + cos(t)/2)*cos(pi*x/2)*sin(pi*y)",
        stresses=_mode_stresses(base, slope, stress_history, number_of_modes))


def polynomial_fields(number_of_modes: int = 1, stress_history: str = "sin(2*t)",
                      ) -> ManufacturedFields:
    """v quadratic, p and S linear in (x, y) on [-1, 1] x [0, 1]; inflow through
    x = -1 and g = 1/2 + (1 + sin t)(x + y)/8 in [0.25, 1].

    The stress of mode i is (S^0 + s(t) S^1)/(1 + i) with s = ``stress_history``."""
    base = ("0.3 + 0.2*x - 0.1*y", "0.1*x + 0.2*y", "-0.2 + 0.1*x + 0.3*y")
    slope = ("0.2*y - 0.1", "0.3*x + 0.1", "0.2*x - 0.2*y")
    return ManufacturedFields(
        stream_function="y/2 + (1 + sin(t)/2)*(x**2*y + x*y**2 - y**3/3)/10",
        potential="(x**2 + y**2)/8 + (1 + sin(t))*(x**3 + y**3)/48",
        pressure="(1 + cos(t)/2)*(x - 2*y)",
        stresses=_mode_stresses(base, slope, stress_history, number_of_modes))


def _mode_stresses(base, slope, history: str, number_of_modes: int):
    return tuple(tuple(f"(({s0}) + ({history})*({s1}))/{1 + i}" for s0, s1 in zip(base, slope))
                 for i in range(number_of_modes))


def _parse(text: str) -> sympy.Expr:
    return sympy.sympify(text, locals={"x": X, "y": Y, "t": T})


def _to_expression(expression: sympy.Expr) -> Expression:
    return Expression.parse(str(expression))


def _components(tensor: sympy.Matrix) -> list[Expression]:
    """The stored components (xx, xy, yy) of a symmetric 2x2 tensor."""
    return [_to_expression(tensor[j, k]) for j, k in ((0, 0), (0, 1), (1, 1))]


class ManufacturedSolution:
    """The exact fields of :class:`ManufacturedFields` and the forcing that makes them
    solve the model for ``material`` (module docstring). Callables take the UFL
    spatial coordinate ``x`` and time ``t`` as :class:`FEMProblem` passes them."""

    def __init__(self, fields: ManufacturedFields, material: Material):
        if len(fields.stresses) != len(material.modes):
            raise ValueError(f"{len(fields.stresses)} exact stresses for "
                             f"{len(material.modes)} modes")
        self.material = material
        psi, phi, p = (_parse(text) for text in
                       (fields.stream_function, fields.potential, fields.pressure))
        v = sympy.Matrix([psi.diff(Y) + phi.diff(X), -psi.diff(X) + phi.diff(Y)])
        g = phi.diff(X, 2) + phi.diff(Y, 2)
        L = v.jacobian([X, Y])
        identity = sympy.eye(2)
        K = L - g / 2 * identity
        E = L + L.T - g * identity

        stresses, sources = [], []
        for components, mode in zip(fields.stresses, material.modes):
            xx, xy, yy = (_parse(text) for text in components)
            S = sympy.Matrix([[xx, xy], [xy, yy]])
            a, b, c = mode.constitutive_coefficients()
            transport = S.diff(T) + S.diff(X) * v[0] + S.diff(Y) * v[1] - K * S - S * K.T
            stresses.append(S)
            sources.append(a * transport + b * S - c * E)
        sigma = sum(stresses, sympy.zeros(2)) \
            + material.solvent_viscosity * E - p * identity
        body_force = -sympy.Matrix([sigma[j, 0].diff(X) + sigma[j, 1].diff(Y) for j in range(2)])

        self.growth_rate = _to_expression(g)
        self._velocity = [_to_expression(component) for component in v]
        self._pressure = _to_expression(p)
        self._stresses = [_components(S) for S in stresses]
        self._sources = [_components(Q) for Q in sources]
        self._body_force = [_to_expression(component) for component in body_force]

    # exact fields
    def velocity(self, x, t):
        return ufl.as_vector([component.to_ufl(x, t) for component in self._velocity])

    def pressure(self, x, t):
        return self._pressure.to_ufl(x, t)

    def stress(self, x, t, mode_index: int):
        return as_symmetric_tensor([s.to_ufl(x, t) for s in self._stresses[mode_index]])

    # the callables of FEMProblem
    def body_force(self, x, t):
        return ufl.as_vector([component.to_ufl(x, t) for component in self._body_force])

    def stress_source(self, x, t, mode_index: int):
        return as_symmetric_tensor([q.to_ufl(x, t) for q in self._sources[mode_index]])

    def initial_stress(self, x, mode_index: int):
        """The stored components (S_xx, S_xy, S_yy) at t = 0: ``solve_fem`` interpolates
        this into the stress sub-space as it is (unlike the tensor-valued sources)."""
        return ufl.as_vector([s.to_ufl(x, 0.0) for s in self._stresses[mode_index]])

    def initial_velocity(self, x):
        return self.velocity(x, 0.0)

    def boundary_conditions(self, boundary_names) -> dict[str, BoundaryCondition]:
        """The exact velocity on every boundary; the exact stress enters where v.n < 0."""
        return {name: BoundaryCondition("inflow", velocity=self.velocity, stress=self.stress)
                for name in boundary_names}

    def problem(self, mesh, facet_tags, boundary_names, end_time: float, dt: float,
                **options) -> FEMProblem:
        """The :class:`FEMProblem` of this solution on ``mesh`` from t = 0 (exact
        initial stress); ``options`` are further FEMProblem fields (scheme, ...)."""
        return FEMProblem(mesh, facet_tags, boundary_names, self.material, self.growth_rate,
                          self.boundary_conditions(boundary_names), end_time=end_time, dt=dt,
                          body_force=self.body_force, stress_source=self.stress_source,
                          initial_stress=self.initial_stress,
                          initial_velocity=self.initial_velocity, **options)

    def errors(self, result: FEMResult) -> dict[str, float]:
        """Relative errors at the final time of ``result``:

        ``velocity_l2`` ||v_h - v|| / ||v||, ``velocity_h1`` |v_h - v|_1 / |v|_1,
        ``pressure_l2`` ||p_h - p|| / ||p|| (both with zero mean) and
        ``stress_l2`` ||S_h - S|| / ||S|| over all modes (Frobenius norm)."""
        mesh = result.velocity.function_space.mesh
        x = ufl.SpatialCoordinate(mesh)
        t = fem.Constant(mesh, PETSc.ScalarType(result.t[-1]))

        def integral(expression) -> float:
            return mesh.comm.allreduce(fem.assemble_scalar(fem.form(expression * ufl.dx)),
                                       op=MPI.SUM)

        def relative(error, exact) -> float:
            return math.sqrt(integral(ufl.inner(error, error)) / integral(ufl.inner(exact, exact)))

        area = integral(fem.Constant(mesh, PETSc.ScalarType(1.0)))
        v = self.velocity(x, t)
        p = self.pressure(x, t)
        p = p - integral(p) / area
        p_h = result.pressure - integral(result.pressure) / area
        S = ufl.as_tensor([self.stress(x, t, i) for i in range(len(self.material.modes))])
        S_h = ufl.as_tensor([as_symmetric_tensor(s) for s in result.stresses])
        return {"velocity_l2": relative(result.velocity - v, v),
                "velocity_h1": relative(ufl.grad(result.velocity - v), ufl.grad(v)),
                "pressure_l2": relative(p_h - p, p),
                "stress_l2": relative(S_h - S, S)}


def mesh_spacing(mesh) -> float:
    """sqrt(area / cells): the mean element size, for convergence rates on
    unstructured meshes (whose cells do not exactly halve with the nominal size)."""
    area = mesh.comm.allreduce(fem.assemble_scalar(fem.form(
        fem.Constant(mesh, PETSc.ScalarType(1.0)) * ufl.dx(domain=mesh))), op=MPI.SUM)
    return math.sqrt(area / mesh.topology.index_map(mesh.topology.dim).size_global)


__all__ = ["ManufacturedFields", "ManufacturedSolution", "mesh_spacing",
           "polynomial_fields", "trigonometric_fields"]
