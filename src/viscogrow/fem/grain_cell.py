"""The grain cell: a channel with circular grains, a porous medium resolved by the FEM.

Geometry (:func:`viscogrow.geometry.grains.grains_mesh`): the cell [-W, W] x [0, l]
minus the disks (x_k, y_k, r_k), given or packed at random to a target porosity
(:func:`viscogrow.geometry.grains.random_grains`). One Maxwell mode (eta, tau),
uniform growth g. Boundaries:

- grains: no-slip;
- walls x = +-W: no-slip or Navier slip t.sigma.n = -xi v.t;
- inlet y = 0: the developed non-growing profile of mean v0,

      v_y(x) = v0 (W^2 - x^2 + 2 W eta/xi) / (2 W^2/3 + 2 W eta/xi),   v_x = 0,

  entering with the developed stress of that (upper-convected Maxwell) Poiseuille
  flow, gamma = dv_y/dx:  S_xx = 0, S_xy = eta gamma, S_yy = 2 tau eta gamma^2;
- outlet y = l: traction-free.

Steady state as in :mod:`viscogrow.fem.pore`: one implicit-Euler step of 1e8 time
units (1/g, else tau, else 1), solved by Newton's method. Newton from a cold start
converges only at small tau, so the run is continued in tau from the growing Stokes
fluid (tau = 0, one linear solve) in increments of ``continuation_step`` in g tau
(in tau when g = 0), each step started from the previous solution; a failed step is
halved (:func:`viscogrow.continuation.continue_branch`); after ``continuation_retries``
halvings in a row the branch ends at the last converged tau and
:class:`GrainCellDivergence` carries it.

Where it ends, measured (no-slip, W = 1, v0 = 1, g = 1, h = 0.25 inside, 0.05 on the
grains, the bundled studies): the single grain r = 0.3 at mid-length of l = 4 up to
g tau = 0.10 (0.116 with 0.025 on the grain); the packing of porosity 0.92 (5 grains
of r = 0.25, seed 1, l = 6) up to 0.038 (0.050). Both end where tau gamma_max reaches
6-8, gamma_max the largest shear rate at the grains (58 and 190 in the Stokes flow, the
packing's in its narrow gaps): the thin stress boundary layers on the grains, the
high-Weissenberg limit of the DG1 stresses, end the branch, not g tau itself: the end
moves with the grain mesh. With ``stress_formulation="log_conformation"``
(:mod:`viscogrow.fem.conformation`) the branches reach 0.213 (0.225) and 0.063
(0.075) (benchmarks/bench_pore_limit.py). (The empty cell follows the reduced model
at g tau = 0.1, tests/test_grain_cell.py.)

Effective permeability. Darcy's law for the cell relates the superficial mean
velocity <v_y> = Q(y)/(2W) to the gradient of the mean pressure over cross-sections
y = const. Between two grain-free bands, lower B1 = (a1, b1) and upper B2 = (a2, b2)
(default: the lower and upper halves of the grain-free margins nearest the grains),
with the weight

    w(y) = 0 (y < a1),  r((y - a1)/(b1 - a1)) in B1,  1 (b1 < y < a2),
           1 - r((y - a2)/(b2 - a2)) in B2,  0 (y > b2),
    r(s) = s^4 (35 - 84 s + 70 s^2 - 20 s^3),   r'(s) = 140 s^3 (1 - s)^3   (C^3 ramps),

    k_cell = int v_y w dA / int p w' dA   (over the fluid),

where int p w' dA = 2W (<p>_B1 - <p>_B2): the drop between the w'-weighted band
means of the pressure (w' integrates to +1 over B1 and -1 over B2 and vanishes
elsewhere, in particular on every cross-section through a grain). So k_cell is
unchanged by p -> p + c, and for the empty channel, <v_y> = v0 + g y and
-d<p>/dy = <v_y>/k0, it is k0 = L/xi + L^2/(3 eta) for any bands (tau = 0, any g).
As in the pore (:mod:`viscogrow.fem.pore`, "Two permeabilities" in README.md), p is
the multiplier of div v = g (the paper's Darcy law); the drop of the mean axial
Cauchy stress sigma_yy = S_yy - p gives the measurement's

    k_cell_stress = int v_y w dA / (-int sigma_yy w' dA),

which differs from k_cell by the difference of the band means of S_yy (none in the
empty channel at tau = 0 or g = 0, where S_yy does not vary along y).
:func:`viscogrow.fem.pore.measure_permeability` (weight (y - y1)^4 (y2 - y)^4)
would not do here: its w' is nonzero on cross-sections through grains, where
int w' dA != 0, so it would depend on the pressure level. The window-mean
gradient int dp/dy dA would not either: it misses the pressure (form) drag of the
grains, int_grains p n ds. k_cell is reported with k0 of the empty channel.

Forces: F_k = -int_{grain k} sigma n ds (:func:`grain_forces`),
drag F_y along the flow, lift F_x, per unit length out of the plane. For creeping
Newtonian flow past a cylinder of radius R on the axis of a channel of half-width
2R (no-slip), drag/(eta v0) = 132.358 (Hulsen, Fattal & Kupferman 2005);
tests/test_grain_cell.py checks it.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, replace

import numpy as np
import ufl
from mpi4py import MPI

from viscogrow.continuation import StepFailed, continue_branch
from viscogrow.expressions import Expression
from viscogrow.fem.conformation import continuation_start
from viscogrow.fem.pore import WINDOW_QUADRATURE_DEGREE
from viscogrow.fem.boundary import Inflow, NoSlip, Traction, wall
from viscogrow.fem.problem import FEMProblem
from viscogrow.fem.stepping import FEMDivergence, solve_fem
from viscogrow.fem.measure import boundary_force, integrate
from viscogrow.fem.spaces import as_symmetric_tensor
from viscogrow.geometry.grains import grains_mesh
from viscogrow.geometry.packing import porosity, random_grains
from viscogrow.material import Material, MaxwellMode, growth_time_scale
from viscogrow.reference import darcy_permeability


@dataclass(frozen=True)
class Packing:
    """A seeded random packing of equal grains at a target porosity
    (:func:`viscogrow.geometry.grains.random_grains`; ``margin``: grain-free length
    kept at the inlet and the outlet, default 2r)."""

    porosity: float
    radius: float
    seed: int = 0
    margin: float | None = None


@dataclass(frozen=True)
class GrainCellParameters:
    """The cell [-W, W] x [0, l] with ``grains`` ((x, y, r), ...) or a :class:`Packing`;
    element sizes ``mesh_size`` inside and ``grain_mesh_size`` on the grains, graded
    over ``grading_distance``; ``bands`` ((a1, b1), (a2, b2)) of the permeability
    (module docstring)."""

    half_width: float = 1.0
    length: float = 8.0
    grains: tuple[tuple[float, float, float], ...] | Packing = ()
    viscosity: float = 1.0
    relaxation_time: float = 0.0
    slip: float = math.inf            # Navier xi; inf: no-slip
    growth_rate: float = 0.0
    mean_inflow: float = 1.0          # v0
    mesh_size: float = 0.25
    grain_mesh_size: float | None = None
    grading_distance: float | None = None
    bands: tuple[tuple[float, float], tuple[float, float]] | None = None
    continuation_step: float = 0.02   # of g tau (of tau when g = 0)
    continuation_retries: int = 3
    steady_time: float = 1e8          # in units of 1/g, else tau, else 1
    stress_formulation: str = "stress"  # | "log_conformation" (viscogrow.fem.conformation)

    def __post_init__(self):
        if not self.slip > 0:
            raise ValueError(f"slip: expected a number > 0 or inf, got {self.slip}")
        (a1, b1), (a2, b2) = self.measuring_bands
        if not 0 <= a1 < b1 <= a2 < b2 <= self.length:
            raise ValueError(f"bands: expected 0 <= a1 < b1 <= a2 < b2 <= {self.length}, "
                             f"got {self.measuring_bands}")
        for k, (_, y, r) in enumerate(self.disks):
            if y + r > a1 and y - r < b1 or y + r > a2 and y - r < b2:
                raise ValueError(f"grain {k} reaches into a band of {self.measuring_bands}: "
                                 "the bands must be grain-free")

    @property
    def disks(self) -> list[tuple[float, float, float]]:
        """The grains (x, y, r); a packing is placed here (seeded: always the same)."""
        if isinstance(self.grains, Packing):
            packing = self.grains
            return random_grains(self.half_width, self.length, packing.porosity,
                                 packing.radius, seed=packing.seed, margin=packing.margin)
        return [tuple(map(float, grain)) for grain in self.grains]

    @property
    def measuring_bands(self) -> tuple[tuple[float, float], tuple[float, float]]:
        if self.bands is not None:
            return self.bands
        disks = self.disks
        low = min((y - r for _, y, r in disks), default=self.length / 2)
        high = max((y + r for _, y, r in disks), default=self.length / 2)
        half = min(low, self.length - high) / 2
        return (low - half, low), (high, high + half)

    @property
    def time_scale(self) -> float:
        return growth_time_scale(self.growth_rate, self.relaxation_time)


class GrainCellDivergence(RuntimeError):
    """The continuation in tau ended before the requested tau. ``branch`` holds
    ``relaxation_time`` and ``k_cell`` of the converged steps; the message says where
    and the last Newton failure."""

    def __init__(self, message: str, branch: dict[str, np.ndarray]):
        super().__init__(message)
        self.branch = branch


def inflow_state(params: GrainCellParameters, x):
    """(v, S) of the developed non-growing Maxwell Poiseuille flow
    of mean v0 (module docstring), as UFL of the spatial coordinate x."""
    W, eta, tau, v0 = params.half_width, params.viscosity, params.relaxation_time, \
        params.mean_inflow
    slip_length = 0.0 if math.isinf(params.slip) else 2 * W * eta / params.slip
    scale = v0 / (2 * W**2 / 3 + slip_length)
    v_y = scale * (W**2 - x[0]**2 + slip_length)
    shear_rate = -2 * scale * x[0]
    velocity = ufl.as_vector([0.0, v_y])
    S_xy, S_yy = eta * shear_rate, 2 * tau * eta * shear_rate**2
    stress = ufl.as_matrix([[0.0, S_xy], [S_xy, S_yy]])
    return velocity, stress


def grain_cell_problem(params: GrainCellParameters, mesh, facet_tags, names,
                       start=None) -> FEMProblem:
    """The steady FEMProblem of the cell on its mesh; ``start`` = (velocity, stress)
    Functions on that mesh are Newton's first guess (default: zero)."""
    inlet = Inflow(velocity=lambda x, t: inflow_state(params, x)[0],
                   stress=lambda x, t, i: inflow_state(params, x)[1])
    conditions = {"walls": wall(params.slip), "inlet": inlet, "outlet": Traction()}
    conditions.update({name: NoSlip() for name in names if name.startswith("grain_")})
    mode = MaxwellMode.from_parameters(tau=params.relaxation_time, eta=params.viscosity)
    steady = params.steady_time * params.time_scale
    velocity, stress = start if start is not None else (None, None)
    return FEMProblem(
        mesh, facet_tags, names, Material((mode,)), Expression.parse(params.growth_rate),
        conditions, end_time=steady, dt=steady, scheme="euler", max_step_cuts=0,
        stress_formulation=params.stress_formulation,
        initial_velocity=None if velocity is None else (lambda x: velocity),
        initial_stress=None if stress is None else (lambda x, i: stress))


def _ramp_weight(y, band, rising: bool):
    """(w, w') on one band of the module docstring's weight."""
    a, b = band
    s = (y - a) / (b - a)
    ramp = s**4 * (35 - 84 * s + 70 * s**2 - 20 * s**3)
    slope = 140 * s**3 * (1 - s)**3 / (b - a)
    return (ramp, slope) if rising else (1 - ramp, -slope)


def cell_permeability(mesh, velocity, pressure, stress, bands) -> dict[str, float]:
    """k_cell (the multiplier p) and k_cell_stress (the axial Cauchy stress
    sigma_yy = S_yy - p; ``stress`` holds (S_xx, S_xy, S_yy)) over the fluid
    (module docstring)."""
    y = ufl.SpatialCoordinate(mesh)[1]
    (a1, b1), (a2, b2) = bands
    rising, falling = _ramp_weight(y, (a1, b1), True), _ramp_weight(y, (a2, b2), False)
    in_first, in_second = ufl.And(y > a1, y < b1), ufl.And(y > a2, y < b2)
    weight = ufl.conditional(in_first, rising[0], ufl.conditional(
        in_second, falling[0], ufl.conditional(ufl.And(y >= b1, y <= a2), 1.0, 0.0)))
    slope = ufl.conditional(in_first, rising[1], ufl.conditional(in_second, falling[1], 0.0))
    dx = ufl.dx(domain=mesh, metadata={"quadrature_degree": WINDOW_QUADRATURE_DEGREE})
    flux = integrate(mesh, velocity[1] * weight * dx)
    return {"k_cell": flux / integrate(mesh, pressure * slope * dx),
            "k_cell_stress": -flux / integrate(mesh, (stress[2] - pressure) * slope * dx)}


def continuation_times(params: GrainCellParameters) -> list[float]:
    """tau = 0, then increments of continuation_step in g tau (in tau for g = 0) to tau."""
    step = params.continuation_step / (params.growth_rate if params.growth_rate > 0 else 1.0)
    count = math.ceil(params.relaxation_time / step - 1e-9)
    return [params.relaxation_time * k / count for k in range(count + 1)] if count else [0.0]


def grain_forces(mesh, facet_tags, names: dict[str, int], pressure, stresses) -> dict:
    """{grain name: (drag F_y, lift F_x)} of F = -int sigma n ds over each grain,
    sigma = sum_i S_i - p I (``stresses``: the modes' 3-component Functions), n the
    fluid's outward normal (:func:`viscogrow.fem.measure.boundary_force`)."""
    sigma = sum(as_symmetric_tensor(S) for S in stresses) - pressure * ufl.Identity(2)
    return {name: boundary_force(mesh, facet_tags, tag, sigma)[::-1]
            for name, tag in names.items() if name.startswith("grain_")}


def solve_grain_cell(params: GrainCellParameters, comm: MPI.Comm = MPI.COMM_WORLD) -> dict:
    """Steady cell at ``params.relaxation_time``, continued in tau (module docstring).

    Returns ``k_cell``, ``k_cell_stress``, ``k0`` (empty channel), ``k_ratio`` = k_cell/k0,
    ``porosity`` (geometric), ``grains`` (the disks), ``forces`` {grain_k: (drag, lift)},
    ``branch`` {``relaxation_time``, ``k_cell``} over the continuation, ``dofs``,
    ``newton_iterations`` (summed over the continuation) and the Functions
    ``velocity``, ``pressure``, ``stress`` for the caller's outputs. Raises
    :class:`GrainCellDivergence` where the continuation ends."""
    disks = params.disks
    mesh, facet_tags, names = grains_mesh(params.half_width, params.length, disks,
                                          params.mesh_size, params.grain_mesh_size,
                                          params.grading_distance, comm=comm)
    bands = params.measuring_bands

    def solve(tau, previous):
        start = None if previous is None else (previous.solution.velocity, continuation_start(
            previous.solution.stresses[0], previous.parameter, tau, params.stress_formulation))
        try:
            return solve_fem(grain_cell_problem(replace(params, relaxation_time=tau),
                                                mesh, facet_tags, names, start))
        except FEMDivergence as error:
            raise StepFailed(str(error)) from None

    continued = continue_branch(solve, continuation_times(params),
                                max_halvings=params.continuation_retries)
    taus = continued.parameters
    k_cells = [cell_permeability(mesh, result.velocity, result.pressure, result.stresses[0],
                                 bands)["k_cell"] for result in continued.solutions]
    if not continued.complete:
        done = taus[-1] if taus else 0.0
        raise GrainCellDivergence(
            f"the continuation in tau ends at tau = {done:.4g} (g tau = "
            f"{params.growth_rate * done:.4g}): Newton failed at tau = "
            f"{continued.failed_at:.4g} ({continued.failure})",
            {"relaxation_time": np.array(taus), "k_cell": np.array(k_cells)})
    result = continued.solutions[-1]
    permeabilities = cell_permeability(mesh, result.velocity, result.pressure,
                                       result.stresses[0], bands)
    iterations = sum(int(r.diagnostics["newton_iterations"].sum()) for r in continued.solutions)
    k0 = darcy_permeability(params.half_width, params.viscosity, params.slip)
    return {
        **permeabilities, "k0": k0, "k_ratio": k_cells[-1] / k0,
        "porosity": porosity(params.half_width, params.length, disks), "grains": disks,
        "forces": grain_forces(mesh, facet_tags, names, result.pressure, result.stresses),
        "branch": {"relaxation_time": np.array(taus), "k_cell": np.array(k_cells)},
        "dofs": result.dofs, "newton_iterations": iterations,
        "velocity": result.velocity, "pressure": result.pressure, "stress": result.stresses[0],
    }
