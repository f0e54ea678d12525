"""How far towards the end of the steady branch the FEM pore converges, by Newton's start.

The no-slip pore (L = eta = g = 1) has steady states up to g tau = 0.5184, where the
midline stretching 2 g tau H(0) reaches 1 and the strand A ~ x^p at the midline
loses its bound (:mod:`viscogrow.reduced.pore`): that end is the model's. For the two
drives of the bundled pores (through-flow l = 4L with the developed outlet, the
dead-end cavity l = 8L with the traction-free one) and the two starts of
``porous.fem.start`` (``reduced``: the reduced fields at each g tau; ``continuation``:
the previous FEM state, :func:`viscogrow.fem.pore.continue_pore_fem`), the table
gives the last g tau on the grid 0, 0.05, ..., 0.4, 0.41, ... that converged, on two
meshes (the refinement check), with the errors of k against the reduced model and
the jet strength (:func:`viscogrow.fem.pore.jet_strength`) there, and the wall time
of the whole sweep up to the first failure.

    /usr/bin/python3 benchmarks/bench_pore_limit.py [--quick]   # --quick: h = L/4 only
"""
from __future__ import annotations

import sys
import time
from dataclasses import replace
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "src"))

from viscogrow.fem import FEMDivergence
from viscogrow.fem.pore import PoreFEMParameters, continue_pore_fem, solve_pore_fem
from viscogrow.reduced.pore import continue_in_gtau

GRID = np.round(np.concatenate([np.arange(0.0, 0.4, 0.05), np.arange(0.4, 0.525, 0.01)]), 6)
POROUS = {"through-flow": dict(drive="through_flow", outlet="developed", length=4.0),
          "dead end": dict(drive="dead_end", outlet="traction_free", length=8.0, mean_inflow=0.0)}


def last_converged(params: PoreFEMParameters, start: str):
    """(g tau, result) at the last converged grid value, and the reduced branch's end."""
    branch = [s for s in continue_in_gtau(params.reduced, GRID) if s.converged]
    if start == "continuation":
        results, _ = continue_pore_fem(params, branch)
        return branch[len(results) - 1].parameters.gtau, results[-1], branch[-1].parameters.gtau
    last = (None, None)
    for solution in branch:
        try:
            result = solve_pore_fem(replace(
                params, relaxation_time=solution.parameters.relaxation_time), solution)
        except FEMDivergence:
            break
        last = (solution.parameters.gtau, result)
    return (*last, branch[-1].parameters.gtau)


def main(quick: bool):
    sizes = (0.25,) if quick else (0.25, 0.125)
    print("no-slip pore, g = 1: the steady branch ends at g tau = 0.5184 (reduced model)")
    print(f"{'pore':<14}{'start':<14}{'h':>7}{'last g tau':>12}{'k_mult. err':>13}"
          f"{'k_stress err':>14}{'jet':>7}{'wall [s]':>10}")
    for name, pore in POROUS.items():
        for start in ("reduced", "continuation"):
            for mesh_size in sizes:
                params = PoreFEMParameters(mesh_size=mesh_size, **pore)
                begin = time.perf_counter()
                gtau, result, _ = last_converged(params, start)
                seconds = time.perf_counter() - begin
                errors = [abs(result[k] / result[f"reduced_{k}"] - 1)
                          for k in ("k_multiplier", "k_stress")]
                print(f"{name:<14}{start:<14}{f'L/{round(1 / mesh_size)}':>7}{gtau:>12.2f}"
                      f"{errors[0]:>13.1e}{errors[1]:>14.1e}{result['jet_strength']:>7.2f}"
                      f"{seconds:>10.1f}", flush=True)


if __name__ == "__main__":
    main("--quick" in sys.argv[1:])
