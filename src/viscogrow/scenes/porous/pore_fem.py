"""The porous scene's ``fem`` level on the pore (:mod:`viscogrow.fem.pore`): fed by the
reduced model's developed state, started from it or from the FEM's own continuation."""
from __future__ import annotations

import math

import numpy as np

from ...runs import RunContext, RunResult, SceneFailure
from .reduced import reduced_branch


def run_pore_fem(config, context: RunContext) -> RunResult:
    """The 2-D pore by the FEM, fed by the reduced model's developed state and started
    from it or from the FEM's own continuation in g tau (``porous.start``)."""
    from mpi4py import MPI

    from ...fem import FEMDivergence
    from ...fem.fields import FieldWriter
    from ...fem.pore import PoreFEMParameters, continue_pore_fem, solve_pore_fem

    section, mesh = config.porous, config.porous.mesh
    mode = config.material.to_material().modes[0]
    branch, summary, groups = reduced_branch(config)
    parameters = PoreFEMParameters(
        half_width=section.half_width, length=mesh.length, viscosity=mode.viscosity,
        relaxation_time=mode.relaxation_time, slip=section.slip,
        growth_rate=config.growth.expression.value(), mean_inflow=section.mean_inflow,
        drive=section.drive, outlet=section.outlet, mesh_size=mesh.size,
        wall_mesh_size=mesh.wall_size, reduced_points=section.points,
        stress_formulation=section.fem.stress_formulation)
    comm = context.comm or MPI.COMM_WORLD
    k0 = summary["k0"]
    if section.start == "continuation":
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
    if section.fem.xdmf:
        writer = FieldWriter(str(context.folder / f"{context.name}_fields.xdmf"),
                             result["velocity"].function_space.mesh, 1)
        writer.write(0.0, result["velocity"], result["pressure"], result["stress"])
        writer.close()
    return RunResult(summary=summary, groups=groups,
                     attrs={"drive": section.drive, "outlet": section.outlet,
                            "start": section.start})
