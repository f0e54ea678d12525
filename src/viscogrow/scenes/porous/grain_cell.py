"""The porous scene's ``fem`` level on a channel with grains (:mod:`viscogrow.fem.grain_cell`):
k_cell and the force on each grain, continued in tau."""
from __future__ import annotations

import numpy as np

from ...reference import darcy_permeability
from ...runs import RunContext, RunResult, SceneFailure


def grain_cell_parameters(config):
    """The config's grain cell (:class:`viscogrow.fem.grain_cell.GrainCellParameters`)."""
    from ...fem.grain_cell import GrainCellParameters, Packing

    section, mesh = config.porous, config.porous.mesh
    grains = section.grains
    mode = config.material.to_material().modes[0]
    return GrainCellParameters(
        half_width=section.half_width, length=mesh.length,
        grains=(tuple(map(tuple, grains.positions)) if grains.positions is not None else
                Packing(grains.porosity, grains.radius, grains.seed, grains.margin)),
        viscosity=mode.viscosity, relaxation_time=mode.relaxation_time, slip=section.slip,
        growth_rate=config.growth.expression.value(), mean_inflow=section.mean_inflow,
        mesh_size=mesh.size, grain_mesh_size=mesh.grain_size,
        continuation_step=section.continuation_step,
        stress_formulation=section.fem.stress_formulation)


def run_grain_cell(config, context: RunContext) -> RunResult:
    """The grain cell by the FEM, continued in tau: k_cell and the force on each grain."""
    from mpi4py import MPI

    from ...fem.fields import FieldWriter
    from ...fem.grain_cell import GrainCellDivergence, solve_grain_cell

    parameters = grain_cell_parameters(config)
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
