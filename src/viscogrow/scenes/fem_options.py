"""The ``fem:`` section every finite-element scene shares: elements, stabilisations,
solver, time stepping and field output.

One section class serves every FEM scene (the channel, the general domain, the layer,
the pore and grain cells, the cylinder); a scene whose defaults differ subclasses it
and only overrides defaults (the cylinder: DEVSS-G on, no fields). A steady scene
solves no time steps, so the time-stepping keys (:data:`TIME_STEPPING_KEYS`) would be
ignored there: :func:`steady_unused_keys` lists them for the scene's ``check``, and a
study that sets one is refused (a key a run would ignore is an error, never dropped).

:meth:`FEMOptions.discretisation` is the :class:`viscogrow.fem.problem.Discretisation`
the scenes hand to the solver; :func:`time_stepping` the time-stepped run's remaining
:class:`~viscogrow.fem.problem.FEMProblem` keywords (scheme, step control, checkpoint
and XDMF paths). No finite-element imports: validating a study stays fast.
"""

from __future__ import annotations

from typing import Literal

from pydantic import Field, model_validator

from ..fem.problem import CHOICES, STABILISATIONS, Discretisation, choice_error
from ..runs import RunContext
from ..schema import NonNegativeNumber, PositiveNumber, Section

Scheme = Literal[CHOICES["scheme"]]
LinearSolver = Literal[CHOICES["linear_solver"]]
StressFamily = Literal[CHOICES["stress_family"]]
StressFormulation = Literal[CHOICES["stress_formulation"]]
Stabilisation = Literal[
    tuple(dict.fromkeys(s for family in STABILISATIONS.values() for s in family))
]

# keys that only a time-stepped run reads
TIME_STEPPING_KEYS = (
    "scheme",
    "adaptive",
    "time_tolerance",
    "max_step_cuts",
    "checkpoint_every",
    "probes",
    "xdmf_every",
)


class FEMOptions(Section):
    """``fem:`` the discretisation (:mod:`viscogrow.fem.forms`, :mod:`viscogrow.fem.spaces`),
    the Newton-Krylov solver (:mod:`viscogrow.fem.newton`) and, in time-stepped scenes, the
    time scheme (:mod:`viscogrow.fem.stepping`)."""

    scheme: Scheme = Field(
        "bdf2", description="time scheme: euler, bdf2 or bdf3 (BDF of order 1, 2, 3)"
    )
    adaptive: bool = Field(False, description="adapt dt to a local-error estimate of the stress")
    time_tolerance: PositiveNumber = Field(
        1e-4, description="relative local error per step when adaptive"
    )
    velocity_degree: int = Field(
        2, description="degree k of the P_k velocity; the pressure is P_{k-1} (Taylor-Hood)"
    )
    stress_degree: int = Field(1, description="degree of the stress space")
    stress_family: StressFamily = Field(
        "DG", description="DG: discontinuous stresses with upwind fluxes; CG: continuous, SUPG"
    )
    stabilisation: Stabilisation | None = Field(
        None,
        description="upwind or none (DG), supg or none (CG); unset: the family's own",
    )
    stress_formulation: StressFormulation = Field(
        "stress",
        description="the unknowns: the stress components, or the log-conformation "
        "Psi = log(I + S/mu) (high Weissenberg numbers)",
    )
    devss: bool = Field(
        False, description="DEVSS-G: a projected velocity gradient in the constitutive equation"
    )
    grad_div: NonNegativeNumber = Field(
        0.0, description="grad-div penalty gamma on the velocity's divergence error (0: none)"
    )
    drag: NonNegativeNumber = Field(
        0.0, description="substrate drag coefficient Gamma: a body force -Gamma v"
    )
    linear_solver: LinearSolver = Field(
        "mumps",
        description="mumps (sparse LU), fieldsplit or commutator (FGMRES with a block "
        "preconditioner)",
    )
    petsc_options: dict[str, str | float | int | bool] = Field(
        default_factory=dict, description="PETSc options passed verbatim (key: value)"
    )
    max_newton_iterations: int = Field(25, description="Newton iterations per solve")
    newton_tolerance: NonNegativeNumber = Field(
        0.0,
        description="stop Newton once its error estimate (the last update times the "
        "residual's contraction) is below this fraction of the solution's norm; "
        "0: converge to round-off",
    )
    max_step_cuts: int = Field(
        4, description="halvings of dt when a step's Newton solve fails, before giving up"
    )
    checkpoint_every: int = Field(
        0, description="write a checkpoint every n steps for --resume (0: none)"
    )
    probes: list[list[float]] = Field(
        default_factory=list, description="points [x, y] where fields are sampled every step"
    )
    xdmf: bool = Field(True, description="write XDMF fields for ParaView")
    xdmf_every: int = Field(0, description="XDMF output every n steps (0: first and last)")

    @model_validator(mode="after")
    def _check(self) -> FEMOptions:
        error = choice_error(self.model_dump())
        if error:
            raise ValueError(error)
        if self.velocity_degree < 2:
            raise ValueError("velocity_degree: expected >= 2 (Taylor-Hood)")
        if self.stress_degree < (0 if self.stress_family == "DG" else 1):
            raise ValueError(f"stress_degree: too low for {self.stress_family}")
        if any(len(point) != 2 for point in self.probes):
            raise ValueError("probes: expected a list of [x, y] points")
        return self

    def discretisation(self) -> Discretisation:
        """The elements, stabilisations and solver of this section."""
        return Discretisation(
            velocity_degree=self.velocity_degree,
            stress_degree=self.stress_degree,
            stress_family=self.stress_family,
            stabilisation=self.stabilisation,
            stress_formulation=self.stress_formulation,
            devss=self.devss,
            grad_div=self.grad_div,
            linear_solver=self.linear_solver,
            petsc_options=tuple(self.petsc_options.items()),
            max_newton_iterations=self.max_newton_iterations,
            newton_tolerance=self.newton_tolerance,
        )


def default(key: str, value):
    """The field ``key`` of :class:`FEMOptions` with another default, its description kept:
    a scene's subclass overrides defaults with it (``devss: bool = default("devss", True)``)."""
    return Field(value, description=FEMOptions.model_fields[key].description)


def material_rule(options: FEMOptions, material, prefix: str) -> tuple[str, str] | None:
    """(key, message) where the discretisation cannot take the ``material``
    (:class:`viscogrow.material.Material`), for a scene's ``check``: continuous stresses
    need a solvent viscosity (without it the three-field problem is not inf-sup stable)
    and the stress unknowns (log-conformation needs nodal, DG, values)."""
    if options.stress_family == "CG" and not material.solvent_viscosity > 0:
        return "material.solvent_viscosity", (
            "expected > 0 with CG stresses (the three-field problem is not "
            "inf-sup stable without it; use DG stresses)"
        )
    if options.stress_family == "CG" and options.stress_formulation != "stress":
        return f"{prefix}.stress_formulation", (
            "expected stress with CG stresses (log_conformation needs DG)"
        )
    return None


def steady_unused_keys(prefix: str, also: tuple[str, ...] = ()) -> dict[str, str]:
    """``{prefix.key: why}`` for the time-stepping keys (and ``also``) of a steady scene's
    ``fem:`` section at ``prefix`` (e.g. ``cylinder.fem``), for ``schema.unused_key``."""
    return {
        f"{prefix}.{key}": "the scene solves for steady states (no time steps)"
        for key in TIME_STEPPING_KEYS + also
    }


def time_stepping(options: FEMOptions, context: RunContext, comm) -> dict:
    """The FEMProblem keywords of a time-stepped run besides its discretisation: scheme,
    step control, drag, probes, and the run's checkpoint (resumed from when ``--resume``
    finds one) and XDMF paths."""
    from ..fem import has_checkpoint

    xdmf = str(context.folder / f"{context.name}_fields.xdmf") if options.xdmf else None
    checkpoint = str(context.folder / f"{context.name}_checkpoint")
    restart = checkpoint if context.resume and has_checkpoint(checkpoint, comm) else None
    return dict(
        scheme=options.scheme,
        adaptive=options.adaptive,
        time_tolerance=options.time_tolerance,
        drag=options.drag,
        max_step_cuts=options.max_step_cuts,
        checkpoint_path=checkpoint if options.checkpoint_every else None,
        checkpoint_every=options.checkpoint_every,
        restart_from=restart,
        probes=[tuple(p) for p in options.probes],
        xdmf_path=xdmf,
        xdmf_every=options.xdmf_every,
    )


def problem_keywords(options: FEMOptions, context: RunContext, comm) -> dict:
    """Every FEMProblem keyword of a time-stepped run's ``fem:`` section."""
    return {**options.discretisation().keywords(), **time_stepping(options, context, comm)}
