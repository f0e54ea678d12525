"""Shared test helpers: run the CLI in a subprocess, as a user would."""
from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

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
