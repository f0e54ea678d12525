"""What a growing-Maxwell finite-element run needs, and what it returns.

The model (paper eqs. ``const-viscoel-grow``, ``lodge-modes``, docs: Model)
for modes i = 1..m with coefficients (a_i, b_i, c_i) of
:meth:`viscogrow.material.MaxwellMode.constitutive_coefficients`:

    a_i (dS_i/dt + v.grad S_i - (L - g/D I) S_i - S_i (L - g/D I)^T) + b_i S_i
        = c_i (L + L^T - 2g/D I) + Q_i                               (constitutive)
    div v = g                                                          (growth)
    div(sum_i S_i + eta_s (L + L^T - 2g/D I) - p I) + f - Gamma (v - v_s) = 0

with L = grad v, the solvent viscosity eta_s (Oldroyd-B), substrate drag Gamma,
body force f and stress source Q_i (both zero unless a manufactured solution
asks for them). The Cauchy stress is sigma = sum_i S_i + eta_s (...) - p I.

Callables describing fields take the UFL spatial coordinate ``x`` and the
time ``t`` (a ``dolfinx.fem.Constant``) and return UFL expressions, so that
every form is compiled once and reused at all times. Boundary conditions are the
objects of :mod:`viscogrow.fem.boundary`, by boundary name.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field, fields
from typing import Any

import numpy as np

from viscogrow.expressions import Expression
from viscogrow.fem.boundary import BoundaryCondition
from viscogrow.fem.time_schemes import TIME_SCHEMES
from viscogrow.material import Material

# the discretisation's choices, for FEMProblem and for the YAML (scenes/fem_study.py)
CHOICES = {
    "scheme": tuple(TIME_SCHEMES),
    "linear_solver": ("mumps", "fieldsplit", "commutator", "auto"),
    "stress_family": ("DG", "CG"),
    "stress_formulation": ("stress", "log_conformation"),
    "mesh_motion": ("fixed", "lagrangian", "graph"),
}
STABILISATIONS = {"DG": ("upwind", "none"), "CG": ("supg", "none")}


def choice_error(values: dict) -> str | None:
    """The first value of ``values`` (keys as FEMProblem's fields) outside CHOICES or
    the stabilisations of its stress family, as "key: expected one of ...", or a
    DEVSS-G with a field-split solver."""
    for key, allowed in CHOICES.items():
        if key in values and values[key] not in allowed:
            return f"{key}: expected one of {', '.join(allowed)}, got {values[key]!r}"
    allowed = STABILISATIONS.get(values.get("stress_family"), ())
    if values.get("stabilisation") is not None and values["stabilisation"] not in allowed:
        return (
            f"stabilisation: expected one of {', '.join(allowed)} for "
            f"{values['stress_family']} stresses, got {values['stabilisation']!r}"
        )
    if values.get("devss") and values.get("linear_solver", "mumps") not in ("mumps", "auto"):
        return (
            "devss: needs linear_solver mumps (the field splits have no block for the "
            "projected velocity gradient)"
        )
    return None


class ProbesOutsideTheMesh(ValueError):
    """Probe points (``FEMProblem.probes``) that no cell of the mesh contains."""


@dataclass(frozen=True)
class Region:
    """The cells tagged ``tag`` (a physical surface of the mesh), with their own material
    and growth rate (:mod:`viscogrow.fem.coefficients`): a growing film on a passive
    substrate, a colony inside a gel. Every region has as many modes as the problem's
    ``material``, which holds on the cells of no region."""

    tag: int
    material: Material
    growth_rate: Expression


@dataclass(frozen=True)
class Discretisation:
    """The elements, stabilisations and Newton-Krylov solver of a run: the
    :class:`FEMProblem` fields of the same names, kept together so that a scene carries one
    object (``FEMProblem(..., **discretisation.keywords())``) instead of threading each
    choice. ``stabilisation`` None is the family's own: upwind fluxes for DG stresses, SUPG
    for CG ones; ``petsc_options`` (key, value) pairs passed to PETSc verbatim."""

    velocity_degree: int = 2
    stress_degree: int = 1
    stress_family: str = "DG"
    stabilisation: str | None = None
    stress_formulation: str = "stress"
    devss: bool = False
    grad_div: float = 0.0
    linear_solver: str = "mumps"
    petsc_options: tuple[tuple[str, Any], ...] = ()
    max_newton_iterations: int = 25
    newton_tolerance: float = 0.0

    def __post_init__(self):
        error = choice_error(self.keywords())
        if error:
            raise ValueError(error)

    def keywords(self) -> dict[str, Any]:
        """The FEMProblem keywords."""
        values = {f.name: getattr(self, f.name) for f in fields(self)}
        if values["stabilisation"] is None:
            values["stabilisation"] = "upwind" if self.stress_family == "DG" else "supg"
        values["petsc_options"] = dict(self.petsc_options)
        return values


@dataclass
class FEMProblem:
    """Parameters of one run. Discretisation: Taylor-Hood (P2/P1) for (v, p) and,
    by default, discontinuous P1 stresses with upwind fluxes (see ``forms``)."""

    mesh: Any
    facet_tags: Any
    boundary_names: dict[str, int]
    material: Material
    growth_rate: Expression
    boundary_conditions: dict[str, BoundaryCondition]
    end_time: float
    dt: float
    cell_tags: Any = None  # the mesh's cell tags (physical surfaces), for regions
    regions: dict[str, Region] = field(default_factory=dict)  # name -> Region
    cell_groups: dict[str, int] = field(default_factory=dict)  # name -> tag: measured apart
    scheme: str = "bdf2"  # "euler" | "bdf2"
    adaptive: bool = False  # adapt dt to a local-error estimate of the stress
    time_tolerance: float = 1e-4  # relative local error per step when adaptive
    min_dt: float = 0.0
    max_dt: float = np.inf
    velocity_degree: int = 2  # pressure degree is velocity_degree - 1
    stress_degree: int = 1
    stress_family: str = "DG"  # "DG" (upwind fluxes) | "CG" (SUPG)
    stabilisation: str = "upwind"  # DG: "upwind" | "none";  CG: "supg" | "none"
    stress_formulation: str = "stress"  # "stress" | "log_conformation" (fem.conformation)
    devss: bool = False  # DEVSS-G: a projected velocity gradient (forms.py)
    grad_div: float = 0.0  # grad-div penalty gamma (forms.py); 0: none
    mesh_motion: str = "fixed"  # "fixed" | "lagrangian" | "graph" (mesh_motion.py)
    graph_faces: tuple[str, ...] = ()  # "graph": nodes keep x between these (lower, upper) faces
    # a moving mesh inside Newton, its share in the Jacobian (mesh_motion.MeshInNewton),
    # instead of the fixed point of node velocities around each solve
    mesh_in_newton: bool = False
    extrapolate_start: bool = False  # Newton from the extrapolation of the last two levels
    drag: float = 0.0  # substrate drag coefficient Gamma
    substrate_velocity: Callable[[Any, Any], Any] | None = None
    body_force: Callable[[Any, Any], Any] | None = None  # f(x, t)
    stress_source: Callable[[Any, Any, int], Any] | None = None  # Q_i(x, t, i)
    initial_stress: Callable[[Any, int], Any] | None = None  # S_i(x, 0); default 0
    initial_velocity: Callable[[Any], Any] | None = None  # Newton's first guess
    # the mixed unknowns' values on this rank (ghosts included), e.g. a continuation's
    # predicted start: instead of initial_velocity and initial_stress
    initial_state: np.ndarray | None = None
    # "mumps" | "fieldsplit" | "commutator" (newton.py) | "auto" (solver_choice.py)
    linear_solver: str = "mumps"
    petsc_options: dict[str, Any] = field(default_factory=dict)  # passed verbatim
    newton_rtol: float = 1e-10  # residual reduction per step ...
    newton_atol: float = 1e-12  # ... or absolute residual ...
    newton_stol: float = 1e-9  # ... or Newton update / solution (round-off floor) ...
    newton_tolerance: float = 0.0  # ... or Newton's error estimate / solution; 0: off
    max_newton_iterations: int = 25
    max_step_cuts: int = 4  # halvings of dt when a step's Newton solve fails
    checkpoint_path: str | None = None  # save the state every checkpoint_every steps ...
    checkpoint_every: int = 0
    restart_from: str | None = None  # ... and continue from such a checkpoint
    probes: list[tuple[float, float]] = field(default_factory=list)
    # name -> f(fields) returning a scalar UFL form, evaluated after every step (diagnostics.py)
    functionals: dict[str, Callable[[Any], Any]] = field(default_factory=dict)
    # f() -> {name: value} of the state after every step, recorded (and checkpointed) with
    # the diagnostics, e.g. quantities measured from the mesh's nodes
    step_values: Callable[[], dict] | None = None
    xdmf_path: str | None = None
    xdmf_times: list[float] | None = None  # write at these times (nearest step) ...
    xdmf_every: int = 0  # ... or every n steps (0: first and last only)

    def __post_init__(self):
        error = choice_error(vars(self))
        if error:
            raise ValueError(error)
        if self.stress_family == "CG" and self.material.solvent_viscosity <= 0:
            raise ValueError(
                "continuous (CG) stresses need a solvent viscosity: without it the "
                "three-field (S, v, p) problem is not inf-sup stable (use DG)"
            )
        if self.stress_formulation == "log_conformation" and self.stress_family != "DG":
            raise ValueError("log_conformation needs DG stresses (nodal values)")
        if self.mesh_motion == "graph" and (
            len(self.graph_faces) != 2 or not set(self.graph_faces) <= set(self.boundary_names)
        ):
            raise ValueError(
                f"mesh_motion graph needs graph_faces: the names of the lower "
                f"and upper faces among {sorted(self.boundary_names)}"
            )
        if self.mesh_motion != "fixed" and TIME_SCHEMES[self.scheme].order > 2:
            raise ValueError(
                f"scheme {self.scheme}: a moving mesh keeps two past node positions (euler, bdf2)"
            )
        if self.mesh_motion != "fixed" and self.linear_solver == "commutator":
            raise ValueError(
                "linear_solver commutator is for fixed meshes (its transport "
                "operator has no mesh velocity)"
            )
        if (self.regions or self.cell_groups) and self.cell_tags is None:
            raise ValueError("regions and cell groups need the mesh's cell_tags")
        for name, region in self.regions.items():
            if len(region.material.modes) != len(self.material.modes):
                raise ValueError(
                    f"region {name!r} has {len(region.material.modes)} modes, the material "
                    f"{len(self.material.modes)}: every region needs as many"
                )
        if self.regions and self.stress_formulation == "log_conformation":
            for i, mode in enumerate(self.material.modes):
                moduli = {
                    r.material.modes[i].constitutive_coefficients() for r in self.regions.values()
                }
                if mode.is_viscous or len(moduli | {mode.constitutive_coefficients()}) > 1:
                    raise ValueError(
                        f"log_conformation with regions needs mode {i} to be the same "
                        "Maxwell mode (tau > 0) in every region"
                    )
        unknown = set(self.boundary_conditions) - set(self.boundary_names)
        if unknown:
            raise ValueError(
                f"boundary conditions on unknown boundaries {sorted(unknown)} "
                f"(the mesh has {sorted(self.boundary_names)})"
            )
        if not self.grad_div >= 0:
            raise ValueError(f"grad_div: expected a number >= 0, got {self.grad_div}")
        if not self.dt > 0 or not self.end_time > 0:
            raise ValueError("dt and end_time must be positive")


@dataclass
class FEMResult:
    """Time series (one entry per accepted step, at t_1 .. t_N = end_time; the
    initial state is not an entry) and the final state.

    ``diagnostics`` maps names to 1-D arrays of len(t): ``mean_<q>`` domain
    averages, ``sigma_nn_<boundary>`` / ``sigma_nt_<boundary>`` boundary means of
    the normal / tangential Cauchy traction, ``flux_<boundary>`` the outward
    volume flux, ``probe<k>_<q>`` values at the probe points, and per step
    ``newton_iterations``, ``ksp_iterations`` (summed over the three solves of the
    Richardson start of BDF2), ``dt``, ``mesh_quality`` (moving meshes: the smallest
    cell shape measure, ``mesh_motion.py``) and the problem's ``functionals``. Quantities ``q``:
    ``S_xx``,
    ``S_xy``, ``S_yy`` (total excess stress), ``S<i>_xx``... (mode i, 0-based, only
    with several modes), ``p``, ``sigma_xx``, ``sigma_xy``, ``sigma_yy`` (at probes
    sigma = S - p I without the solvent part).

    ``stresses[i]`` stores the components (S_xx, S_xy, S_yy) of mode i; UFL's
    tensor is ``viscogrow.fem.spaces.as_symmetric_tensor(stresses[i])``.
    """

    t: np.ndarray
    diagnostics: dict[str, np.ndarray]
    dofs: int
    velocity: Any  # final dolfinx Functions (collapsed)
    pressure: Any
    stresses: list  # one per mode
    solution: Any = None  # the mixed Function (v, p, S_1..S_m; Psi_i for log-conformation)
    restarted_at: float | None = None  # the checkpoint's time when restarted from one
