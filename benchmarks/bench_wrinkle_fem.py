"""The wrinkling layer by the FEM beside both reduced models (issue 11): max_t Y_k vs g tau
for a thin and a thick layer. One command:

    .venv/bin/python benchmarks/bench_wrinkle_fem.py [--quick] [--ranks 2]

Each layer (k a0 = 0.05 and 0.3 at k = 1, L = pi, drag chi = mu a0 k^2 tau, the reduced
study's scaling) is swept over g tau = 0.01 ... 100 at tau = 1, each run to g t = 2.5
with dt = 0.05/g on its own structured mesh (``viscogrow run`` under ``mpirun -n R
--ranks-per-run 1``: the runs share the ranks). The table: per g tau, max_t Y_k/Y_k(0) of
the FEM (over the run; ``*`` marks a run whose maximum is its last step, i.e. still
growing, ``!`` a run that failed, with the maximum up to its failure), of the SI's
printed ODEs and of the derived ones, and the FEM's wall time. ``--quick``: g tau = 0.1,
1, 10 only.
"""
from __future__ import annotations

import argparse
import os
import subprocess
import sys
import tempfile
from pathlib import Path

import h5py
import numpy as np

REPO = Path(__file__).resolve().parents[1]
LAYERS = {"thin (k a0 = 0.05)": (0.05, 32, 2), "thick (k a0 = 0.3)": (0.3, 16, 4)}
ENV = {**os.environ, "OMPI_ALLOW_RUN_AS_ROOT": "1", "OMPI_ALLOW_RUN_AS_ROOT_CONFIRM": "1",
       "OMPI_MCA_rmaps_base_oversubscribe": "1"}


def study(thickness: float, along: int, across: int, rates: list[float]) -> str:
    ends = [2.5 / g for g in rates]
    steps = [0.05 / g for g in rates]
    return (f"scene: wrinkle\nmodel: fem\nmaterial: {{mu: 1.0, tau: 1.0}}\n"
            f"growth: {{rate: 1.0}}\ntime: {{end: 2.5, dt: 0.05}}\n"
            f"wrinkle: {{thickness: {thickness}, wall_separation: {np.pi!r}, drag: {thickness},\n"
            f"          mesh: {{cells_along: {along}, cells_across: {across}}}, fem: {{xdmf: false}}}}\n"
            f"sweep: {{growth.rate: {rates}, time.end: {ends}, time.dt: {steps}, combine: zip}}\n")


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--quick", action="store_true")
    parser.add_argument("--ranks", type=int, default=2)
    args = parser.parse_args()
    rates = [0.1, 1.0, 10.0] if args.quick else [float(g) for g in np.logspace(-2, 2, 9)]
    folder = Path(tempfile.mkdtemp(prefix="bench_wrinkle_fem_"))
    for name, (thickness, along, across) in LAYERS.items():
        path = folder / f"{thickness}.yaml"
        path.write_text(study(thickness, along, across, rates))
        out = folder / f"out{thickness}"
        command = ["mpirun", "-n", str(args.ranks), sys.executable, "-m", "viscogrow", "run",
                   str(path), "--out", str(out), "--ranks-per-run", "1"]
        subprocess.run(command, env={**ENV, "PYTHONPATH": str(REPO / "src")},
                       capture_output=True, text=True)
        print(f"\n{name}, mesh {along} x {across}, dt = 0.05/g, to g t = 2.5")
        print(f"{'g tau':>8} {'FEM':>12} {'printed':>10} {'derived':>12} {'g t of max':>10} "
              f"{'wall s':>7}")
        with h5py.File(out / "results.h5", "r") as h5:
            for k, g in enumerate(rates):
                run = h5[f"runs/{k}"]
                summary = {key: run["summary"][key][()] for key in run["summary"]}
                mark = "!" if run.attrs.get("status") == "failed" else (
                    "*" if summary.get("time_of_max", 0) >= 0.999 * 2.5 / g else " ")
                print(f"{g:8.3g} {summary.get('max_amplitude', np.nan):11.4g}{mark} "
                      f"{summary.get('max_amplitude_reduced', np.nan):10.4g} "
                      f"{summary.get('max_amplitude_derived', np.nan):12.4g} "
                      f"{g * summary.get('time_of_max', np.nan):10.3g} "
                      f"{run.attrs.get('wall_time', np.nan):7.1f}")


if __name__ == "__main__":
    main()
