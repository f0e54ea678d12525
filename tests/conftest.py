"""Shared test helpers: run the CLI in a subprocess, as a user would."""
from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

import h5py
import pytest

REPO = Path(__file__).resolve().parents[1]
# OpenMPI refuses root without these; CI runs as root.
MPI_ENV = {"OMPI_ALLOW_RUN_AS_ROOT": "1", "OMPI_ALLOW_RUN_AS_ROOT_CONFIRM": "1",
           "OMPI_MCA_rmaps_base_oversubscribe": "1"}


def run_cli(*args: str, cwd: Path | None = None, timeout: float = 600,
            mpi_ranks: int | None = None) -> subprocess.CompletedProcess:
    command = [sys.executable, "-m", "viscogrow", *args]
    if mpi_ranks:
        command = ["mpirun", "-n", str(mpi_ranks), *command]
    env = {**os.environ, **MPI_ENV, "PYTHONPATH": str(REPO / "src")}
    return subprocess.run(command, cwd=cwd, capture_output=True, text=True, timeout=timeout, env=env)


@pytest.fixture
def cli():
    return run_cli


def kill_resume_and_rerun(study: Path, out: Path, reference: Path, env: dict,
                          timeout: float = 300) -> None:
    """Run ``study`` into ``out``, SIGKILL it once its first checkpoint exists (as a
    crash would; it must still be running then), ``--resume`` it, and run it again
    uninterrupted into ``reference``."""
    import signal
    import time

    command = [sys.executable, "-m", "viscogrow", "run", str(study), "--out", str(out)]
    checkpoint = out / "run_checkpoint.rank0-of-1.pkl"
    process = subprocess.Popen(command, env=env, stdout=subprocess.DEVNULL,
                               stderr=subprocess.DEVNULL)
    deadline = time.time() + timeout
    try:
        while time.time() < deadline and not checkpoint.exists():
            time.sleep(0.1)
        time.sleep(0.5)
        assert process.poll() is None, "the run ended before it could be killed"
    finally:
        process.send_signal(signal.SIGKILL)
        process.wait()
    with h5py.File(out / "results.h5", "r") as h5:
        assert h5.attrs["status"] == "incomplete"
    resumed = subprocess.run(command + ["--resume"], env=env, capture_output=True, text=True)
    assert resumed.returncode == 0, resumed.stderr
    again = subprocess.run(command[:-1] + [str(reference)], env=env, capture_output=True,
                           text=True)
    assert again.returncode == 0, again.stderr
    assert not checkpoint.exists()  # a finished run removes its checkpoint
