"""Growth in a porous medium: a pore of width 2L with Navier-slip walls (SI,
"Viscoelastic Growing Matter in a Channel"); Darcy's law <v> = -k grad p.

Models, one scene at every fidelity:

- ``viscous``: the growing Stokes fluid (tau -> 0) has exact profiles v_x(x),
  v_y(x, y), p(x, y) (:func:`viscogrow.reference.navier_slip_channel_flow`; the
  SI's printed ones hold only for xi -> inf). The permeability is measured
  from them, the cross-section mean of v_y over -dp/dy, for the non-growing
  and the growing fluid: both equal k0 = L/xi + L^2/(3 eta).
- ``reduced``: the SI's 1-D ansatz for the growing viscoelastic fluid, its six
  ODEs derived from the model (:mod:`viscogrow.reduced.pore`), solved by
  collocation and continued in g tau from 0 up to the run's g tau (or to where
  the steady state ceases to exist, which is reported). To first order
  k/k0 = 1 + c g tau with c = 3 s (2 - s), s = L xi / (L xi + 3 eta): c = 3 for
  no-slip, not the paper's 2.5 (the SI's printed system lacks two terms).

Beside both, the paper's first-order prediction k/k0(g tau), eq.
``darcy-visc`` in the ratio form of DESIGN.md, is drawn and labelled as such.
"""
from __future__ import annotations

import math
from typing import Annotated, Optional

import numpy as np
from pydantic import Field
from scipy.integrate import simpson

from ..schema import NonNegativeNumber, Number, PositiveNumber, Section as _Base
from ..figures import finish_legend, new_figure, save_figure
from ..runs import RunContext, RunResult

NAME = "porous"
DESCRIPTION = "Navier-slip pore: permeability rises only with growth AND viscoelasticity"
MODELS = {"viscous": "closed-form growing Stokes profiles: k = k0 with and without growth",
          "reduced": "the SI's 1-D ansatz (six ODEs, derived here), continued in g tau",
          "fem": "the 2-D pore on a Gmsh mesh (DOLFINx): through-flow or dead end, k two ways; "
                 "or a channel with grains (fem.geometry: grains)"}
DEFAULT_MODEL = "reduced"
MESH_MODELS = ("fem",)


class GrainsSection(_Base):
    """``porous.fem.grains:`` the grains of ``geometry: grains`` (:mod:`viscogrow.fem.grain_cell`:
    developed inflow at y = 0, traction-free outlet; drive and outlet are the pore's keys):
    either ``positions: [[x, y, r], ...]`` or a seeded random packing ``porosity``, ``radius``,
    ``seed`` keeping ``margin`` (default 2r) grain-free at the inlet and the outlet;
    ``mesh_size``: the element size on the grains (default a quarter of the cell's)."""

    positions: Optional[list[Annotated[list[Number], Field(min_length=3, max_length=3)]]] = None
    porosity: Optional[PositiveNumber] = None
    radius: Optional[PositiveNumber] = None
    seed: int = 0
    margin: Optional[PositiveNumber] = None
    mesh_size: Optional[PositiveNumber] = None


class PoreMeshSection(_Base):
    """``porous.fem:`` the 2-D pore |x| < L, 0 < y < length (:mod:`viscogrow.fem.pore`):
    drive through_flow (the reduced model's developed inflow at y = 0) or dead_end
    (v = 0 there, filled by growth alone); outlet developed or traction_free; element
    sizes inside and at the walls; the permeability is measured in the middle half.
    start: Newton's start, ``reduced`` (the reduced fields at the run's g tau) or
    ``continuation`` (the FEM's own continuation from g tau = 0 in steps of
    ``porous.continuation_step``, each started from the previous FEM state: reaches
    further towards the end of the steady branch, see the README). stress_formulation:
    the mode's unknowns, ``stress`` or ``log_conformation`` (:mod:`viscogrow.fem.conformation`;
    the grain cell converges about twice as far in g tau with it)."""

    geometry: str = "pore"            # pore | grains (a channel with grains, ``grains:``)
    grains: GrainsSection = Field(default_factory=GrainsSection)
    length: PositiveNumber = 4.0
    drive: str = "through_flow"
    outlet: str = "developed"
    mesh_size: PositiveNumber = 0.25
    wall_mesh_size: Optional[PositiveNumber] = None
    start: str = "reduced"
    stress_formulation: str = "stress"
    xdmf: bool = True


class Section(_Base):
    """``porous:`` section.

    half_width: L; slip: Navier coefficient xi (.inf = no-slip); mean_inflow: v0,
    the mean axial velocity at y = 0; points: samples across the pore (viscous)
    or collocation points (reduced; spectral, 32 reach rounding);
    weissenberg_max: right end of the paper's first-order curve (its denominator
    vanishes near g tau ~ 0.4); continuation_step: g tau step of the reduced
    model's continuation from 0.
    """

    half_width: PositiveNumber = 1.0
    slip: float = math.inf
    mean_inflow: NonNegativeNumber = 1.0
    points: int = 32
    weissenberg_max: PositiveNumber = 0.35
    continuation_step: PositiveNumber = 0.02
    fem: PoreMeshSection = Field(default_factory=PoreMeshSection)


def check(config) -> tuple[str, str] | None:
    section = config.porous
    if not section.slip > 0:
        return "porous.slip", f"expected a number > 0 or .inf (no-slip), got {section.slip!r}"
    if section.points < 8:
        return "porous.points", f"expected an integer >= 8, got {section.points}"
    if not config.growth.expression.is_constant or config.growth.expression.value() < 0:
        return "growth.rate", "the porous scene needs a uniform growth rate >= 0 (a number)"
    material = config.material.to_material()
    if len(material.modes) != 1:
        return "material.modes", "the porous scene models one Maxwell mode"
    if math.isinf(material.modes[0].viscosity):
        return "material.tau", "a pore needs a finite viscosity eta = mu tau (tau < .inf)"
    if (config.model or DEFAULT_MODEL) == "fem":
        from ..fem.pore import DRIVES, OUTLETS, STARTS
        from ..fem.problem import STRESS_FORMULATIONS

        for key, allowed in (("drive", DRIVES), ("outlet", OUTLETS), ("start", STARTS),
                             ("stress_formulation", STRESS_FORMULATIONS)):
            if getattr(section.fem, key) not in allowed:
                return f"porous.fem.{key}", (f"expected one of {', '.join(allowed)}, "
                                             f"got {getattr(section.fem, key)!r}")
        if section.fem.geometry not in GEOMETRIES:
            return "porous.fem.geometry", (f"expected one of {', '.join(GEOMETRIES)}, "
                                           f"got {section.fem.geometry!r}")
        if section.fem.geometry == "grains":
            return _check_grains(config)
    return None


GEOMETRIES = ("pore", "grains")


def _check_grains(config) -> tuple[str, str] | None:
    """The grains lie inside the cell, apart, and leave grain-free bands for k_cell."""
    W, length = config.porous.half_width, config.porous.fem.length
    grains = config.porous.fem.grains
    key = "porous.fem.grains"
    if (grains.positions is None) == (grains.porosity is None):
        return key, "give either positions: [[x, y, r], ...] or porosity (with radius)"
    if grains.porosity is not None:
        if grains.porosity >= 1:
            return f"{key}.porosity", f"expected a number in (0, 1), got {grains.porosity:g}"
        if grains.radius is None:
            return f"{key}.radius", "a random packing needs the grain radius"
    for k, (x, y, r) in enumerate(grains.positions or []):
        if not (r > 0 and abs(x) + r < W and r < y < length - r):
            return f"{key}.positions.{k}", (f"grain ({x:g}, {y:g}, {r:g}) is not inside the "
                                            f"cell |x| < {W:g}, 0 < y < {length:g}")
        for j, (x2, y2, r2) in enumerate(grains.positions[:k]):
            if math.hypot(x - x2, y - y2) <= r + r2:
                return f"{key}.positions.{k}", f"grain {k} overlaps grain {j}"
    try:
        _grain_cell_parameters(config)
    except ValueError as error:
        return key, str(error)
    return None


def _first_order_curves(section, eta: float) -> dict[str, np.ndarray]:
    """The paper's eq. darcy-visc and the derived first-order line 1 + c g tau."""
    from ..reduced.pore import first_order_coefficient
    from ..reference import darcy_first_order_ratio

    gtau = np.linspace(0.0, section.weissenberg_max, 200)
    slip_number = section.half_width * section.slip / eta
    coefficient = float(first_order_coefficient(None if math.isinf(slip_number) else slip_number))
    return {"weissenberg": gtau,
            "k_ratio_paper": darcy_first_order_ratio(gtau, section.half_width, eta, section.slip),
            "k_ratio_derived": 1.0 + coefficient * gtau, "coefficient_derived": coefficient}


def run(config, model: str, context: RunContext) -> RunResult:
    if model == "fem" and config.porous.fem.geometry == "grains":
        return _run_grains(config, context)
    return {"reduced": _run_reduced, "viscous": _run_viscous, "fem": _run_fem}[model](config, context)


def _permeability(flow, half_width: float, y: float) -> float:
    """k = <v_y>(y) / (-dp/dy)(y) from the profiles: Gauss mean, central difference."""
    nodes, weights = np.polynomial.legendre.leggauss(12)
    mean_v = 0.5 * float(np.sum(weights * flow(half_width * nodes, y)[1]))
    h = 1e-3 * max(half_width, 1.0)
    dpdy = (flow(np.array([0.0]), y + h)[2][0] - flow(np.array([0.0]), y - h)[2][0]) / (2 * h)
    return mean_v / -dpdy


def _run_viscous(config, context: RunContext) -> RunResult:
    from ..reference import darcy_permeability, navier_slip_channel_flow

    section = config.porous
    mode = config.material.to_material().modes[0]
    eta, L, slip, v0 = mode.viscosity, section.half_width, section.slip, section.mean_inflow
    g = config.growth.expression.value()
    x = np.linspace(-L, L, section.points)

    def flow(growth):
        return lambda xs, y: navier_slip_channel_flow(xs, y, L, eta, slip, growth, v0)

    k0 = darcy_permeability(L, eta, slip)
    k_viscous = _permeability(flow(0.0), L, 0.0)
    k_growing = _permeability(flow(g), L, 0.5 * L)
    vx, vy, p = navier_slip_channel_flow(x, 0.0, L, eta, slip, g, v0)
    curves = _first_order_curves(section, eta)
    summary = {"k0": k0, "k_viscous": k_viscous, "k_growing_viscous": k_growing,
               "permeability": k_growing, "k_ratio": k_growing / k0,
               "k_growing_viscous_relative_error": abs(k_growing / k0 - 1),
               "k_viscous_relative_error": abs(k_viscous / k0 - 1),
               "weissenberg": 0.0, "first_order_coefficient": curves.pop("coefficient_derived")}
    groups = {"profiles": {"x": x, "v_x": vx, "v_y": vy, "p": p,
                           "v_y_over_mean": vy / v0 if v0 else vy},
              "first_order": curves}
    return RunResult(summary=summary, groups=groups,
                     attrs={"profiles_note": "profiles at y = 0; v0 = mean axial velocity at y = 0"})


def _reduced_branch(config):
    """The reduced model continued in g tau from 0 to the run's g tau in steps of
    ``continuation_step``: (the converged solutions, the last at the run's g tau;
    summary; groups with the branch and the first-order curves). A branch that ends
    first raises SceneFailure keeping the branch (the message says where and why)."""
    from ..runs import SceneFailure
    from ..reduced.pore import PoreParameters, continue_in_gtau
    from ..reference import darcy_permeability

    section = config.porous
    mode = config.material.to_material().modes[0]
    g = config.growth.expression.value()
    parameters = PoreParameters(half_width=section.half_width, viscosity=mode.viscosity,
                                slip=section.slip, mean_inflow=section.mean_inflow,
                                relaxation_time=mode.relaxation_time, growth_rate=g,
                                points=section.points)
    target = parameters.gtau
    steps = np.arange(0.0, target, section.continuation_step).tolist() + [target]
    branch = continue_in_gtau(parameters, steps if g > 0 else [0.0])
    converged = [s for s in branch if s.converged]
    groups = {"branch": {"weissenberg": np.array([s.parameters.gtau for s in converged]),
                         "k_ratio": np.array([s.permeability_ratio for s in converged])},
              "first_order": _first_order_curves(section, mode.viscosity)}
    coefficient = groups["first_order"].pop("coefficient_derived")
    summary = {"k0": darcy_permeability(section.half_width, mode.viscosity, section.slip),
               "first_order_coefficient": coefficient, "weissenberg": target}
    if not branch[-1].converged:
        # end_of_branch: the last converged continuation point (the message has the
        # end located by bisection)
        summary["end_of_branch"] = float(groups["branch"]["weissenberg"][-1]) if converged else 0.0
        raise SceneFailure(f"g tau = {target:g}: {branch[-1].message}",
                           RunResult(summary=summary, groups=groups))
    return converged, summary, groups


def _run_fem(config, context: RunContext) -> RunResult:
    """The 2-D pore by the FEM, fed by the reduced model's developed state and started
    from it or from the FEM's own continuation in g tau (``porous.fem.start``)."""
    from mpi4py import MPI

    from ..fem import FEMDivergence
    from ..fem.fields import FieldWriter
    from ..fem.pore import PoreFEMParameters, continue_pore_fem, solve_pore_fem
    from ..runs import SceneFailure

    section, mesh_section = config.porous, config.porous.fem
    mode = config.material.to_material().modes[0]
    branch, summary, groups = _reduced_branch(config)
    parameters = PoreFEMParameters(
        half_width=section.half_width, length=mesh_section.length, viscosity=mode.viscosity,
        relaxation_time=mode.relaxation_time, slip=section.slip,
        growth_rate=config.growth.expression.value(), mean_inflow=section.mean_inflow,
        drive=mesh_section.drive, outlet=mesh_section.outlet, mesh_size=mesh_section.mesh_size,
        wall_mesh_size=mesh_section.wall_mesh_size, reduced_points=section.points,
        stress_formulation=mesh_section.stress_formulation)
    comm = context.comm or MPI.COMM_WORLD
    k0 = summary["k0"]
    if mesh_section.start == "continuation":
        results, failure = continue_pore_fem(parameters, branch, comm)
        reached = [result["weissenberg"] for result in results]
        groups["fem_branch"] = {"weissenberg": np.array(reached),
                                "k_ratio": np.array([r["k_multiplier"] / k0 for r in results]),
                                "k_ratio_stress": np.array([r["k_stress"] / k0 for r in results])}
        if failure is not None:
            # the last g tau the FEM reached: where the start, not the model, gave out
            summary["end_of_fem_branch"] = reached[-1] if reached else math.nan
            raise SceneFailure(failure, RunResult(summary=summary, groups=groups))
        result = results[-1]
    else:
        try:
            result = solve_pore_fem(parameters, branch[-1], comm)
        except FEMDivergence as error:  # stiff stress transport at high g tau
            raise SceneFailure(f"g tau = {summary['weissenberg']:g}: {error}",
                               RunResult(summary=summary, groups=groups)) from None
    summary.update({name: float(result[name]) for name in
                    ("k_multiplier", "k_stress", "reduced_k_multiplier", "reduced_k_stress")})
    summary.update({"permeability": summary["k_multiplier"], "k_ratio": summary["k_multiplier"] / k0,
                    "k_ratio_stress": summary["k_stress"] / k0,
                    "k_multiplier_vs_reduced": abs(summary["k_multiplier"] /
                                                   summary["reduced_k_multiplier"] - 1),
                    "k_stress_vs_reduced": abs(summary["k_stress"] / summary["reduced_k_stress"] - 1),
                    "jet_strength": result["jet_strength"], "jet_height": result["jet_height"],
                    "dofs": result["dofs"], "newton_iterations": result["newton_iterations"]})
    groups["profiles"] = {"x": result["profile_x"], "v_y_over_mean": result["profile"],
                          "reduced_x": result["reduced_profile_x"],
                          "reduced_v_y_over_mean": result["reduced_profile"]}
    groups["velocity_grid"] = result["grid"]
    if mesh_section.xdmf:
        writer = FieldWriter(str(context.folder / f"{context.name}_fields.xdmf"),
                             result["velocity"].function_space.mesh, 1)
        writer.write(0.0, result["velocity"], result["pressure"], result["stress"])
        writer.close()
    return RunResult(summary=summary, groups=groups,
                     attrs={"drive": mesh_section.drive, "outlet": mesh_section.outlet,
                            "start": mesh_section.start})


def _grain_cell_parameters(config):
    """The config's grain cell (:class:`viscogrow.fem.grain_cell.GrainCellParameters`)."""
    from ..fem.grain_cell import GrainCellParameters, Packing

    section, mesh_section = config.porous, config.porous.fem
    grains = mesh_section.grains
    mode = config.material.to_material().modes[0]
    return GrainCellParameters(
        half_width=section.half_width, length=mesh_section.length,
        grains=(tuple(map(tuple, grains.positions)) if grains.positions is not None else
                Packing(grains.porosity, grains.radius, grains.seed, grains.margin)),
        viscosity=mode.viscosity, relaxation_time=mode.relaxation_time, slip=section.slip,
        growth_rate=config.growth.expression.value(), mean_inflow=section.mean_inflow,
        mesh_size=mesh_section.mesh_size, grain_mesh_size=grains.mesh_size,
        continuation_step=section.continuation_step,
        stress_formulation=mesh_section.stress_formulation)


def _run_grains(config, context: RunContext) -> RunResult:
    """The grain cell by the FEM, continued in tau: k_cell and the force on each grain."""
    from mpi4py import MPI

    from ..fem.fields import FieldWriter
    from ..fem.grain_cell import GrainCellDivergence, solve_grain_cell
    from ..runs import SceneFailure
    from ..reference import darcy_permeability

    parameters = _grain_cell_parameters(config)
    g = parameters.growth_rate
    summary = {"k0": darcy_permeability(parameters.half_width, parameters.viscosity,
                                        parameters.slip),
               "weissenberg": g * parameters.relaxation_time}

    def branch_group(branch):
        return {"branch": {"weissenberg": g * branch["relaxation_time"],
                           "k_ratio": branch["k_cell"] / summary["k0"]}}

    try:
        result = solve_grain_cell(parameters, context.comm or MPI.COMM_WORLD)
    except GrainCellDivergence as error:  # stiff stress layers at the grains
        taus = error.branch["relaxation_time"]
        summary["end_of_branch"] = float(g * taus[-1]) if len(taus) else 0.0
        raise SceneFailure(f"g tau = {summary['weissenberg']:g}: {error}",
                           RunResult(summary=summary, groups=branch_group(error.branch))) from None
    x, y, r = np.array(result["grains"]).reshape(-1, 3).T
    drag, lift = np.array([result["forces"][f"grain_{k}"] for k in range(len(x))]).reshape(-1, 2).T
    summary.update({"k_cell": result["k_cell"], "permeability": result["k_cell"],
                    "k_ratio": result["k_ratio"], "k_cell_stress": result["k_cell_stress"],
                    "k_ratio_stress": result["k_cell_stress"] / summary["k0"],
                    "porosity": result["porosity"],
                    "dofs": result["dofs"], "newton_iterations": result["newton_iterations"]})
    for k in range(len(x)):
        summary.update({f"drag_grain_{k}": drag[k], f"lift_grain_{k}": lift[k]})
    groups = {"grains": {"x": x, "y": y, "r": r, "drag": drag, "lift": lift},
              **branch_group(result["branch"])}
    if config.porous.fem.xdmf:
        writer = FieldWriter(str(context.folder / f"{context.name}_fields.xdmf"),
                             result["velocity"].function_space.mesh, 1)
        writer.write(0.0, result["velocity"], result["pressure"], result["stress"])
        writer.close()
    return RunResult(summary=summary, groups=groups,
                     attrs={"geometry": "grains", "bands": str(parameters.measuring_bands)})


def _run_reduced(config, context: RunContext) -> RunResult:
    """The reduced branch to the run's g tau; profiles across the whole pore (A from its
    own row, :func:`viscogrow.reduced.pore.midline_strand`)."""
    from ..reduced.pore import midline_strand

    section = config.porous
    branch, summary, groups = _reduced_branch(config)
    solution, target = branch[-1], summary["weissenberg"]
    x = np.concatenate([-solution.x[::-1], solution.x[1:]])  # the whole pore, by symmetry

    def whole(values, odd=False):
        return np.concatenate([(-1 if odd else 1) * values[::-1], values[1:]])

    groups["profiles"] = {"x": x, "v_x": whole(solution.F, odd=True),
                          "v_y_over_mean": whole(solution.velocity_profile),
                          "A": whole(midline_strand(solution)(solution.x)),
                          "B": whole(solution.B, odd=True),
                          "C": whole(solution.C), "D": whole(solution.D)}
    summary.update({"permeability": solution.permeability,
               "k_ratio": solution.permeability_ratio,
               "k_ratio_first_order_paper": float(np.interp(
                   target, groups["first_order"]["weissenberg"], groups["first_order"]["k_ratio_paper"]))
               if target <= section.weissenberg_max else math.nan,
               "midline_stretching": solution.midline_stretching,
               "newton_iterations": solution.iterations})
    return RunResult(summary=summary, groups=groups)


def _grain_figures(runs, folder) -> None:
    """k_cell/k0 along each run's continuation and the drag on each grain vs g tau."""
    fig, (ratio, drag) = new_figure(2)
    for _, result in runs:
        branch = result.groups.get("branch")
        if branch is not None:
            ratio.plot(branch["weissenberg"], branch["k_ratio"], "C0-", lw=1)
        if "k_ratio" in result.summary:
            ratio.plot(result.summary["weissenberg"], result.summary["k_ratio"], "C0o")
            ratio.plot(result.summary["weissenberg"], result.summary["k_ratio_stress"], "C2^")
    finished = [result for _, result in runs if "grains" in result.groups]
    if finished:
        weissenberg = [result.summary["weissenberg"] for result in finished]
        forces = np.array([result.groups["grains"]["drag"] for result in finished])
        for k, column in enumerate(forces.T):
            drag.plot(weissenberg, column, "o-", ms=3, label=f"grain {k}")
    ratio.plot([], [], "C0-o", label="k_cell from the multiplier p (continued in gτ)")
    ratio.plot([], [], "C2^", label="k_cell_stress from the mean axial stress")
    ratio.set(xlabel="gτ", ylabel="k_cell / k0", title="permeability of the cell")
    drag.set(xlabel="gτ", ylabel="drag F_y", title="force along the flow on each grain")
    finish_legend(ratio)
    finish_legend(drag)
    save_figure(fig, folder / "permeability.png")


def figures(study, runs, folder) -> None:
    if study.model == "fem" and study.config.porous.fem.geometry == "grains":
        return _grain_figures(runs, folder)
    fig, (profiles, ratio) = new_figure(2)
    for run, (_, result) in zip(study.runs, runs):
        if "profiles" in result.groups:
            prof = result.groups["profiles"]
            label = (f"g = {run.config.growth.expression.value():g}" if study.model == "viscous"
                     else f"gτ = {result.summary['weissenberg']:g}")
            profiles.plot(prof["x"], prof["v_y_over_mean"], label=label)
        if "k_ratio_stress" in result.summary:  # the FEM: both definitions
            ratio.plot(result.summary["weissenberg"], result.summary["k_ratio"], "C3s")
            ratio.plot(result.summary["weissenberg"], result.summary["k_ratio_stress"], "C2^")
        if "fem_branch" in result.groups:  # the FEM's own continuation
            fem_branch = result.groups["fem_branch"]
            ratio.plot(fem_branch["weissenberg"], fem_branch["k_ratio"], "C3.", ms=3)
        if "branch" in result.groups:
            branch = result.groups["branch"]
            ratio.plot(branch["weissenberg"], branch["k_ratio"], "C0-", lw=1)
            if "k_ratio" in result.summary and study.model == "reduced":
                ratio.plot(result.summary["weissenberg"], result.summary["k_ratio"], "C0o")
        elif "k_ratio" in result.summary:
            ratio.plot(0.0, result.summary["k_ratio"], "ko")
    if runs and "first_order" in runs[0][1].groups:
        curve = runs[0][1].groups["first_order"]
        ratio.plot(curve["weissenberg"], curve["k_ratio_paper"], "C3--",
                   label="paper's first-order prediction, eq. darcy-visc")
        ratio.plot(curve["weissenberg"], curve["k_ratio_derived"], "k:",
                   label=f"first order derived from the model, 1 + {runs[0][1].summary.get('first_order_coefficient', 3):.3g} gτ")
    if study.model == "fem":
        ratio.plot([], [], "C3s", label="FEM, k from the multiplier p (the paper's)")
        ratio.plot([], [], "C2^", label="FEM, k from the mean axial stress (a measurement's)")
    ratio.plot([], [], "ko" if study.model == "viscous" else "C0-",
               label="growing Stokes (exact)" if study.model == "viscous" else "reduced 1-D model")
    profiles.set(xlabel="x", ylabel="v_y / <v_y>", title="axial velocity across the pore")
    ratio.set(xlabel="gτ", ylabel="k / k0", title="pore permeability")
    finish_legend(profiles)
    finish_legend(ratio)
    save_figure(fig, folder / "permeability.png")
    fields = [(result.summary["weissenberg"], result.summary["jet_strength"],
               result.summary["jet_height"], result.groups["velocity_grid"])
              for _, result in runs if "velocity_grid" in result.groups]
    if fields:
        jet_figure(fields, folder / "jet.png")


def jet_figure(fields: list[tuple[float, float, float, dict]], path) -> None:
    """The paper's fig:jet style: colour |v|, arrows its direction, one panel per
    (g tau, jet strength, jet height, velocity grid), the highest g tau first (the paper:
    g tau = 0.5 left, 5e-4 right); a last panel has v_y(x)/<v_y> across each jet."""
    fields = sorted(fields, key=lambda item: -item[0])
    fig, axes = new_figure(len(fields) + 1, width=2.6, height=4.2)
    for ax, (gtau, jet, height, grid) in zip(axes, fields):
        speed = np.hypot(grid["v_x"], grid["v_y"])
        image = ax.pcolormesh(grid["x"], grid["y"], speed, shading="gouraud", cmap="viridis")
        every = (slice(None, None, 4), slice(2, None, 4))
        arrow = 0.1 * (grid["x"][-1] - grid["x"][0])  # the arrows' length, in x units
        ax.quiver(grid["x"][every[1]], grid["y"][every[0]],
                  (grid["v_x"] / np.maximum(speed, 1e-300))[every],
                  (grid["v_y"] / np.maximum(speed, 1e-300))[every],
                  color="w", angles="xy", scale_units="xy", scale=1 / arrow, width=0.012)
        ax.set(title=f"gτ = {gtau:g}\nmax v_y(0)/<v_y> = {jet:.2f}", xlabel="x",
               aspect="equal", xticks=[grid["x"][0], 0.0, grid["x"][-1]])
        ax.set_xticklabels([f"{grid['x'][0]:.3g}", "0", f"{grid['x'][-1]:.3g}"])
        fig.colorbar(image, ax=ax, shrink=0.8, label="|v|")
        row = int(np.argmin(np.abs(grid["y"] - height)))
        v_y = grid["v_y"][row]
        axes[-1].plot(grid["x"], v_y / (simpson(v_y, x=grid["x"]) / np.ptp(grid["x"])),
                      label=f"gτ = {gtau:g}, y = {grid['y'][row]:.3g}")
    axes[0].set_ylabel("y")
    axes[-1].set(xlabel="x", ylabel="v_y / <v_y>", title="across the jet")
    finish_legend(axes[-1])
    save_figure(fig, path)


def headline(config, result: RunResult) -> tuple[str, float, float | None]:
    """The permeability; exactly k0 in the viscous model."""
    exact = result.summary["k0"] if "k_growing_viscous" in result.summary else None
    return "k", float(result.summary["permeability"]), exact
