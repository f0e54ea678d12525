"""The HDF5 file of a study's results (h5py) and its CSV summary.

Layout of ``results.h5`` (the documentation's results reference)::

    /                      attrs: viscogrow_version, git_revision, <library>_version, mpi_size,
                           host, start_time, end_time, wall_time, status, scene, model, config
    /timeseries/t          1-D over t            (single run)
    /timeseries/<q>        1-D over t
    /summary/<name>        per-run scalars
    /<group>/<name>        scene-specific arrays (profiles, snaps, curves)
    /runs/<k>/...          a sweep: the same layout per run; attrs hold the swept values and status
    /summary/<name>        a sweep: arrays over the runs, beside /summary/<swept key>

Crash safety: the file is never edited in place. Every write goes to a
temporary file in the same folder which then atomically replaces
``results.h5`` (``os.replace``), so a run killed at any instant leaves either
the previous complete snapshot or the new one, never a torn file. The status
attribute says ``incomplete`` until the study has finished.

Every dataset carries the attributes ``meaning`` and ``units`` of its entry in
:mod:`viscogrow.datasets` (none if the catalogue lacks it).
"""

from __future__ import annotations

import os
import shutil
import time
from pathlib import Path
from typing import Any

import h5py
import numpy as np

from .datasets import describe
from .runs import STATUS_COMPLETE, STATUS_INCOMPLETE, RunResult


def _dataset(group: h5py.Group, where: str, name: str, values: Any) -> None:
    """A dataset with the catalogue's ``meaning`` and ``units`` attributes."""
    dataset = group.create_dataset(name, data=np.asarray(values))
    entry = describe(where, name)
    if entry is not None:
        dataset.attrs["meaning"] = entry.meaning
        dataset.attrs["units"] = entry.units


def _write_run(group: h5py.Group, result: RunResult) -> None:
    if result.timeseries:
        series = group.create_group("timeseries")
        for name, values in result.timeseries.items():
            _dataset(series, "timeseries", name, values)
    summary = group.require_group("summary")
    for name, value in result.summary.items():
        _dataset(summary, "summary", name, value)
    for group_name, arrays in result.groups.items():
        sub = group.create_group(group_name)
        for name, values in arrays.items():
            _dataset(sub, group_name, name, values)
    for name, value in result.attrs.items():
        group.attrs[name] = _attribute(value)
    group.attrs["status"] = result.status


def _attribute(value: Any) -> Any:
    """HDF5 attributes hold numbers, strings and arrays of them; None is "none"."""
    if value is None:
        return "none"
    if isinstance(value, (bool, int, float, str, np.number, np.ndarray)):
        return value
    return str(value)


def sweep_summary(runs: list[tuple[dict, RunResult]]) -> dict[str, np.ndarray]:
    """Arrays over the runs: each swept key's values and every scalar summary entry
    (NaN where a run lacks it, e.g. a failed run)."""
    table: dict[str, np.ndarray] = {}
    if not runs:
        return table
    for key in runs[0][0]:
        table[key] = np.array([swept[key] for swept, _ in runs])
    names = []
    for _, result in runs:
        names += [
            n
            for n, v in result.summary.items()
            if np.ndim(v) == 0 and n not in names and n not in table
        ]
    for name in names:
        table[name] = np.array([float(result.summary.get(name, np.nan)) for _, result in runs])
    return table


class ResultsFile:
    """In-memory results of a study, by run index, snapshotted atomically to ``path``.

    A sweep's snapshot after its k-th run costs that run, not k runs: the last snapshot
    (every earlier run in it already) is copied, the runs added since are written into
    the copy, the summary and the root attributes rewritten, and the copy renamed over
    ``results.h5`` (module docstring: a kill at any instant still leaves a whole
    snapshot). A run replaced since (a long run's partial results, then its final ones)
    makes the snapshot whole again, so that no dead space stays in the file."""

    def __init__(self, path: Path, attrs: dict[str, Any]):
        self.path = Path(path)
        self.attrs = dict(attrs)
        self.runs: dict[int, tuple[dict, RunResult]] = {}
        self.changed: set[int] = set()  # runs added or replaced since the last snapshot
        self.snapshot: set[int] = set()  # the runs in the last snapshot this object wrote
        self.snapshot_written = False  # this object wrote self.path (it may copy it)
        self.started = time.time()
        self.written = time.monotonic()  # when the last snapshot was written
        self.attrs.setdefault("start_time", time.strftime("%Y-%m-%dT%H:%M:%S%z"))
        self.attrs["status"] = STATUS_INCOMPLETE

    def add(self, index: int, swept: dict, result: RunResult) -> None:
        self.runs[index] = (swept, result)
        self.changed.add(index)

    @property
    def ordered(self) -> list[tuple[dict, RunResult]]:
        return [self.runs[k] for k in sorted(self.runs)]

    def write_if_due(self, interval: float, sweep: bool = False) -> None:
        """An ``incomplete`` snapshot if ``interval`` seconds have passed since the last:
        a sweep of runs shorter than a snapshot (the reduced models' take milliseconds)
        is not made to spend its time writing snapshots."""
        if time.monotonic() - self.written >= interval:
            self.write(STATUS_INCOMPLETE, sweep=sweep)

    def write(self, status: str = STATUS_INCOMPLETE, sweep: bool = False) -> None:
        """Snapshot everything so far. ``sweep`` selects the /runs/<k> layout."""
        self.attrs["status"] = status
        self.attrs["wall_time"] = time.time() - self.started
        if status != STATUS_INCOMPLETE:
            self.attrs["end_time"] = time.strftime("%Y-%m-%dT%H:%M:%S%z")
        temporary = self.path.with_name(f".{self.path.name}.{os.getpid()}.tmp")
        # only new runs are appended: a replaced run's old group would stay as dead space
        incremental = (
            sweep
            and self.snapshot_written
            and self.path.exists()
            and not self.changed & self.snapshot
        )
        if incremental:
            shutil.copyfile(self.path, temporary)
        with h5py.File(temporary, "r+" if incremental else "w") as h5:
            h5.attrs.clear()
            for name, value in self.attrs.items():
                h5.attrs[name] = _attribute(value)
            if sweep:
                runs = h5.require_group("runs")
                for index in sorted(self.changed if incremental else self.runs):
                    swept, result = self.runs[index]
                    group = runs.create_group(str(index))
                    for key, value in swept.items():
                        group.attrs[key] = _attribute(value)
                    _write_run(group, result)
                if "summary" in h5:
                    del h5["summary"]
                summary = h5.create_group("summary")
                table = sweep_summary(self.ordered)
                if table:
                    table["run"] = np.array(sorted(self.runs))
                for name, values in table.items():
                    _dataset(summary, "summary", name, values)
            elif self.runs:
                _write_run(h5, self.runs[0][1])
            h5.flush()
            os.fsync(h5.id.get_vfd_handle())
        os.replace(temporary, self.path)
        self.snapshot = set(self.runs)
        self.changed.clear()
        self.snapshot_written = True
        self.written = time.monotonic()


def _read_run(group: h5py.Group, swept_keys: list[str]) -> RunResult:
    result = RunResult(status=str(group.attrs.get("status", STATUS_INCOMPLETE)))
    for name, item in group.items():
        if name in ("runs",) or not isinstance(item, h5py.Group):
            continue
        arrays = {key: data[()] for key, data in item.items()}
        if name == "timeseries":
            result.timeseries = arrays
        elif name == "summary":
            result.summary = arrays
        else:
            result.groups[name] = arrays
    result.attrs = {k: v for k, v in group.attrs.items() if k not in swept_keys and k != "status"}
    return result


def read_finished_runs(
    path: Path, swept_keys: list[str]
) -> tuple[dict, dict[int, tuple[dict, RunResult]]]:
    """(root attributes, {index: (swept values, RunResult)}) of the complete runs of an
    existing results.h5, to resume a study from."""
    with h5py.File(path, "r") as h5:
        attrs = dict(h5.attrs)
        if "runs" not in h5:
            single = _read_run(h5, [])
            return attrs, ({0: ({}, single)} if attrs.get("status") == STATUS_COMPLETE else {})
        finished = {}
        for key, group in h5["runs"].items():
            result = _read_run(group, swept_keys)
            if result.status == STATUS_COMPLETE:
                swept = {k: group.attrs[k] for k in swept_keys if k in group.attrs}
                finished[int(key)] = (swept, result)
        return attrs, finished


def write_summary_csv(path: Path, runs: list[tuple[dict, RunResult]]) -> None:
    """The sweep's /summary table as CSV: one row per run, swept keys first."""
    import csv

    table = sweep_summary(runs)
    with open(path, "w", newline="") as handle:
        writer = csv.writer(handle)
        writer.writerow(list(table))
        for row in zip(*table.values(), strict=False):
            writer.writerow(
                [
                    f"{value:.12g}" if isinstance(value, (float, np.floating)) else value
                    for value in row
                ]
            )
