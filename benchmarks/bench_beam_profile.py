"""Where the bundled ``beam`` study (paper Fig. 1, 16 runs) spends its time, one table:

    .venv/bin/python benchmarks/bench_beam_profile.py [--repeat 3]

The study's phases as ``viscogrow run beam`` goes through them, in one process, each timed
in CPU seconds (``time.process_time``, medians of ``--repeat``; imports once, in a fresh
process): importing the CLI and what the beam needs, validating the study, the 16 solves
(and within them the equilibrium solves of eq. q-balance: residual, Jacobian, linear solve),
the results.h5 snapshots the runner writes (at the start, after a run once
``output.snapshot_interval`` has passed, at the end), the scene's figure and the
sweep figure. Run it with ``PYTHONPATH=OTHER/src`` to profile another tree the same way.
"""

from __future__ import annotations

import argparse
import json
import os
import statistics
import subprocess
import sys
import tempfile
from pathlib import Path

REPO = Path(__file__).resolve().parents[1]

PHASES = r"""
import functools, json, sys, time
from pathlib import Path

start = time.process_time()
import viscogrow.cli
import viscogrow.runner
import viscogrow.scenes.beam
import viscogrow.beam
import matplotlib.pyplot
imports = time.process_time() - start

from viscogrow.beam import equilibrium
from viscogrow.api import bundled_studies
from viscogrow.outputs import ResultsFile
from viscogrow.runner import headline_figure
from viscogrow.runs import RunContext
from viscogrow.study import load_study

spent = {"equilibrium solves": 0.0}
solve = equilibrium.Equilibrium.solve

@functools.wraps(solve)
def timed_solve(self, x):
    began = time.process_time()
    try:
        return solve(self, x)
    finally:
        spent["equilibrium solves"] += time.process_time() - began

equilibrium.Equilibrium.solve = timed_solve
folder = Path(sys.argv[1])
rows = {"imports (CLI, h5py, pyplot, the beam's solver)": imports}
began = time.process_time()
study = load_study(bundled_studies()["beam"], [])
rows["validating the study"] = time.process_time() - began
results = ResultsFile(folder / "results.h5", {"scene": "beam"})
began = time.process_time()
results.write(sweep=True)
runs, solving, writing = [], 0.0, time.process_time() - began
for index, run in enumerate(study.runs):
    began = time.process_time()
    result = study.scene.run(run.config, study.model, RunContext(lambda f: None, None, folder))
    solving += time.process_time() - began
    runs.append((run.swept, result))
    results.add(index, run.swept, result)
    began = time.process_time()
    results.write_if_due(study.config.output.snapshot_interval, sweep=True)
    writing += time.process_time() - began
began = time.process_time()
results.write("complete", sweep=True)
writing += time.process_time() - began
rows["16 solves"] = solving
rows["  of which equilibrium solves"] = spent["equilibrium solves"]
rows["  of which the time loop around them"] = solving - spent["equilibrium solves"]
rows["results.h5 snapshots (start, every output.snapshot_interval, end)"] = writing
began = time.process_time()
study.scene.figures(study, runs, folder)
rows["beam_fig1.png"] = time.process_time() - began
began = time.process_time()
headline_figure(study, runs, folder)
rows["sweep.png"] = time.process_time() - began
print(json.dumps(rows))
"""


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeat", type=int, default=3)
    args = parser.parse_args()
    env = {**os.environ, "MPLBACKEND": "Agg"}
    env.setdefault("PYTHONPATH", str(REPO / "src"))
    python = str(REPO / ".venv" / "bin" / "python") if (REPO / ".venv").exists() else sys.executable
    measured = []
    with tempfile.TemporaryDirectory() as scratch:
        for _ in range(args.repeat):
            done = subprocess.run(
                [python, "-c", PHASES, scratch], env=env, capture_output=True, text=True
            )
            if done.returncode:
                raise SystemExit(done.stderr[-2000:])
            measured.append(json.loads(done.stdout.splitlines()[-1]))
    print(
        f"load average {' '.join(f'{x:.2f}' for x in os.getloadavg())}; "
        f"PYTHONPATH={env['PYTHONPATH']}; CPU seconds, median of {args.repeat}"
    )
    print("| phase | CPU [s] |")
    print("|---|---:|")
    total = 0.0
    for name in measured[0]:
        value = statistics.median(m[name] for m in measured)
        total += 0.0 if name.startswith("  ") else value
        print(f"| {name} | {value:.3f} |")
    print(f"| total | {total:.3f} |")


if __name__ == "__main__":
    main()
