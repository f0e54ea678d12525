"""results.h5: layout, provenance, sweeps, crash safety, MPI equality."""

from __future__ import annotations

import os
import subprocess
import sys

import h5py
import numpy as np
import pytest
from conftest import MPI_ENV, REPO, cache_copy_env, kill_when_ready, recorded

CHANNEL = """scene: channel
material: {mu: 1, tau: 1}
growth: {rate: 0.5}
time: {end: 40}
"""


def test_channel_reaches_the_stationary_stress(cli, tmp_path):
    """The foundation issue's acceptance run: sigma_xx(40) = -4/3 to 1e-8.
    The transient left at t = 40 is 2 e^{-20} ~ 4e-9 (closed form)."""
    study = tmp_path / "channel.yaml"
    study.write_text(CHANNEL)
    result = cli("run", str(study), "--out", str(tmp_path / "out"))
    assert result.returncode == 0, result.stderr
    with h5py.File(tmp_path / "out" / "results.h5", "r") as h5:
        sigma = h5["timeseries/sigma_xx"][()]
        t = h5["timeseries/t"][()]
        assert t[-1] == pytest.approx(40.0)
        assert abs(sigma[-1] - (-4.0 / 3.0)) < 1e-8
        assert h5["summary/stationary_sigma_xx"][()] == pytest.approx(-4.0 / 3.0, rel=1e-14)
        assert np.all(h5["timeseries/sigma_yy"][()] == 0.0)
        attrs = dict(h5.attrs)
    for key in (
        "viscogrow_version",
        "git_revision",
        "dolfinx_version",
        "petsc_version",
        "gmsh_version",
        "h5py_version",
        "mpi_size",
        "host",
        "start_time",
        "end_time",
        "wall_time",
        "status",
        "config",
    ):
        assert key in attrs, key
    assert attrs["status"] == "complete" and attrs["mpi_size"] == 1
    resolved = (tmp_path / "out" / "config.yaml").read_text()
    assert "rtol: 1.0e-10" in resolved and "dt: 0.01" in resolved  # defaults written out


@pytest.mark.slow
def test_sweep_layout_and_overrides(cli, tmp_path):
    study = tmp_path / "sweep.yaml"
    study.write_text(
        CHANNEL + "sweep: {growth.rate: {start: 0.2, stop: 0.6, num: 3}, "
        "material.tau: [1.0, 2.0]}\n"
    )
    result = cli("run", str(study), "--out", str(tmp_path / "out"), "--set", "time.end=5")
    assert result.returncode == 0, result.stderr
    with h5py.File(tmp_path / "out" / "results.h5", "r") as h5:
        assert sorted(h5["runs"], key=int) == [str(k) for k in range(6)]
        rates = h5["summary/growth.rate"][()]
        taus = h5["summary/material.tau"][()]
        np.testing.assert_allclose(rates, [0.2, 0.2, 0.4, 0.4, 0.6, 0.6])
        np.testing.assert_allclose(taus, [1, 2, 1, 2, 1, 2])
        np.testing.assert_allclose(h5["summary/weissenberg"][()], rates * taus)
        assert h5["runs/3"].attrs["growth.rate"] == pytest.approx(0.4)
        assert h5["runs/3/timeseries/t"][-1] == pytest.approx(5.0)  # --set applied
        assert h5["runs/3"].attrs["status"] == "complete"
        summary = {name: h5["summary"][name][()] for name in h5["summary"]}
    rows = (tmp_path / "out" / "summary.csv").read_text().splitlines()
    header = rows[0].split(",")
    table = np.array([[float(v) for v in row.split(",")] for row in rows[1:]])
    assert header[:2] == ["growth.rate", "material.tau"] and table.shape == (6, len(header))
    for column, name in enumerate(header):
        np.testing.assert_allclose(table[:, column], summary[name], rtol=1e-11)
    assert (tmp_path / "out" / "sweep.png").exists()


ENV = {**os.environ, **MPI_ENV, "PYTHONPATH": str(REPO / "src")}


def kill_mid_sweep(command: list[str], out, finished_runs: int, timeout: float = 120) -> None:
    """Start the sweep, SIGKILL it once results.h5 holds ``finished_runs`` runs."""
    kill_when_ready(
        command, ENV, recorded(out, lambda h5: len(h5.get("runs", {})), finished_runs), timeout
    )


@pytest.mark.slow
def test_killed_sweep_leaves_a_readable_incomplete_file(tmp_path):
    """SIGKILL mid-sweep: results.h5 opens, says incomplete, keeps finished runs."""
    study = tmp_path / "long.yaml"
    study.write_text(
        CHANNEL
        + "output: {snapshot_interval: 0}\n"
        + "sweep: {growth.rate: {start: 0.05, stop: 0.95, num: 400}}\n"
    )
    out = tmp_path / "out"
    kill_mid_sweep(
        [sys.executable, "-m", "viscogrow", "run", str(study), "--out", str(out)], out, 3
    )
    with h5py.File(out / "results.h5", "r") as h5:
        assert h5.attrs["status"] == "incomplete"
        runs = h5["runs"]
        assert 3 <= len(runs) < 400
        for key in runs:
            assert runs[key].attrs["status"] == "complete"
            assert runs[key]["timeseries/sigma_xx"].shape == (4001,)
    assert (out / "config.yaml").exists()


@pytest.mark.parametrize(("interval", "snapshots"), [(0.0, 2 + 6), (1.0e9, 2)])
def test_snapshots_are_written_at_the_interval(tmp_path, monkeypatch, interval, snapshots):
    """``output.snapshot_interval``: 0 snapshots after each of the 6 runs besides the one
    at the start and the one at the end; an interval longer than the sweep, only those
    two. Either way the final file holds every run."""
    from viscogrow import api
    from viscogrow.outputs import ResultsFile

    written = []
    write = ResultsFile.write
    monkeypatch.setattr(
        ResultsFile, "write", lambda self, *a, **k: written.append(1) or write(self, *a, **k)
    )
    study = api.load(
        {
            "scene": "channel",
            "material": {"mu": 1, "tau": 1},
            "time": {"end": 1},
            "output": {"snapshot_interval": interval, "figures": False},
            "sweep": {"growth.rate": [0.1, 0.2, 0.3, 0.4, 0.5, 0.6]},
        }
    )
    study.run(out=tmp_path / "out")
    assert len(written) == snapshots
    with h5py.File(tmp_path / "out" / "results.h5", "r") as h5:
        assert h5.attrs["status"] == "complete" and len(h5["runs"]) == 6


@pytest.mark.mpi
@pytest.mark.slow
def test_sweep_under_mpirun_matches_serial(cli, tmp_path):
    study = tmp_path / "sweep.yaml"
    study.write_text(
        CHANNEL.replace("time: {end: 40}", "time: {end: 10}")
        + "sweep: {growth.rate: [0.3, 0.9, 1.0, 1.5, 2.0]}\n"
    )
    serial = cli("run", str(study), "--out", str(tmp_path / "serial"))
    parallel = cli("run", str(study), "--out", str(tmp_path / "mpi"), mpi_ranks=2)
    assert serial.returncode == 0 and parallel.returncode == 0, parallel.stderr
    assert parallel.stdout.count("viscogrow:") == 1  # only rank 0 prints
    with (
        h5py.File(tmp_path / "serial" / "results.h5") as a,
        h5py.File(tmp_path / "mpi" / "results.h5") as b,
    ):
        assert b.attrs["mpi_size"] == 2
        for name in a["summary"]:
            np.testing.assert_allclose(
                b["summary"][name][()], a["summary"][name][()], rtol=1e-12, err_msg=name
            )


@pytest.mark.slow
def test_sigkill_then_resume_keeps_finished_runs(tmp_path):
    """Kill a sweep, --resume it: the finished runs are kept (not recomputed) and the
    completed file equals an uninterrupted run."""
    study = tmp_path / "sweep.yaml"
    study.write_text(
        CHANNEL
        + "output: {snapshot_interval: 0}\n"
        + "sweep: {growth.rate: {start: 0.05, stop: 0.95, num: 24}}\n"
    )
    out = tmp_path / "out"
    command = [sys.executable, "-m", "viscogrow", "run", str(study), "--out", str(out)]
    kill_mid_sweep(command, out, 2)
    with h5py.File(out / "results.h5", "r") as h5:
        kept = {key: h5["runs"][key]["timeseries/sigma_xx"][()] for key in h5["runs"]}
    resumed = subprocess.run(command + ["--resume"], env=ENV, capture_output=True, text=True)
    assert resumed.returncode == 0, resumed.stderr
    assert f"{len(kept)} already finished" in resumed.stdout
    reference = subprocess.run(
        [
            sys.executable,
            "-m",
            "viscogrow",
            "run",
            str(study),
            "--out",
            str(tmp_path / "reference"),
        ],
        env=ENV,
        capture_output=True,
    )
    assert reference.returncode == 0
    with (
        h5py.File(out / "results.h5", "r") as h5,
        h5py.File(tmp_path / "reference" / "results.h5", "r") as ref,
    ):
        assert h5.attrs["status"] == "complete" and len(h5["runs"]) == 24
        assert h5.attrs["resumed_with_finished_runs"] == len(kept)
        for key, sigma in kept.items():
            np.testing.assert_array_equal(h5["runs"][key]["timeseries/sigma_xx"][()], sigma)
        for name in ref["summary"]:
            np.testing.assert_allclose(
                h5["summary"][name][()], ref["summary"][name][()], rtol=1e-12, err_msg=name
            )


@pytest.mark.slow
def test_an_unfinished_jit_entry_is_one_line_not_a_traceback(tmp_path):
    """A form compile killed half-way leaves FFCx's cache entry without its .c.cached
    marker; a later run compiling that form waits for the marker (10 s) and gives up.
    That is reported in one line naming the entry and what to do, exit 1, no traceback.
    Made here on a copy of the cache: the one-step FEM channel run once, then every
    marker removed."""
    env = cache_copy_env(tmp_path)
    command = [
        sys.executable,
        "-m",
        "viscogrow",
        "run",
        "channel-fem",
        "--set",
        "sweep={growth.rate: [0.5]}",
        "--set",
        "time.end=0.05",
        "--out",
    ]
    first = subprocess.run(
        command + [str(tmp_path / "first")], env=env, capture_output=True, text=True
    )
    assert first.returncode == 0, first.stderr
    markers = list((tmp_path / "cache" / "fenics").glob("libffcx_*.c.cached"))
    assert markers
    for marker in markers:
        marker.unlink()
    second = subprocess.run(
        command + [str(tmp_path / "second")], env=env, capture_output=True, text=True
    )
    assert second.returncode == 1 and "Traceback" not in second.stderr, second.stderr
    last = second.stderr.strip().splitlines()[-1]
    assert last.startswith(
        "viscogrow: error: a form's JIT compilation waited for an unfinished entry of FFCx's cache"
    ), last
    assert f"remove {tmp_path / 'cache' / 'fenics'}/libffcx_" in last


@pytest.mark.slow
def test_resume_refuses_a_changed_study(cli, tmp_path):
    study = tmp_path / "study.yaml"
    study.write_text(CHANNEL.replace("time: {end: 40}", "time: {end: 2}"))
    assert cli("run", str(study), "--out", str(tmp_path / "out")).returncode == 0
    result = cli(
        "run", str(study), "--out", str(tmp_path / "out"), "--resume", "--set", "growth.rate=0.7"
    )
    assert result.returncode == 2
    assert "--resume: the study differs" in result.stderr


@pytest.mark.slow
def test_worker_processes_give_the_serial_numbers(cli, tmp_path):
    study = tmp_path / "sweep.yaml"
    study.write_text(
        CHANNEL.replace("time: {end: 40}", "time: {end: 5}")
        + "sweep: {growth.rate: [0.3, 0.9, 1.0, 2.0]}\n"
    )
    serial = cli("run", str(study), "--out", str(tmp_path / "serial"))
    pooled = cli("run", str(study), "--out", str(tmp_path / "pooled"), "--jobs", "2")
    assert serial.returncode == 0 and pooled.returncode == 0, pooled.stderr
    with (
        h5py.File(tmp_path / "serial" / "results.h5") as a,
        h5py.File(tmp_path / "pooled" / "results.h5") as b,
    ):
        for name in a["summary"]:
            np.testing.assert_array_equal(b["summary"][name][()], a["summary"][name][()])
