"""Running a validated study: output folder, provenance, the runs of a sweep, figures.

Data flows one way: config -> scene (geometry, model, solver) -> outputs. This
module owns the folder and the order of events:

1. resolve the output folder; refuse an existing ``results.h5`` unless
   ``overwrite`` (nothing is touched before this check passes);
2. write ``config.yaml`` (the resolved study) and an ``incomplete`` snapshot;
3. run each point of the sweep, snapshotting ``results.h5`` after a run when
   ``output.snapshot_interval`` seconds have passed since the last snapshot (and
   whenever a long run records its results so far, ``RunContext.record``);
4. draw the figures and mark the file ``complete`` (or ``failed``).

Under MPI the ranks form groups of ``ranks_per_run`` (a communicator split)
and the groups share out the runs: by default one rank per run for scenes
without a mesh, all ranks on each run for mesh models. Without MPI, ``jobs > 1``
spreads the runs of a mesh-free sweep over that many worker processes.
Rank 0 (the parent process) alone writes.
"""

from __future__ import annotations

import os
import platform
import socket
import subprocess
import sys
import time
import traceback
from dataclasses import dataclass, field
from pathlib import Path

from . import __version__
from .figures import new_figure, save_figure
from .outputs import ResultsFile, read_finished_runs, write_summary_csv
from .progress import Progress
from .runs import (
    STATUS_COMPLETE,
    STATUS_FAILED,
    STATUS_INCOMPLETE,
    RunContext,
    RunInputError,
    RunResult,
    SceneFailure,
)
from .schema import ConfigError
from .study import Study, study_from_data

RESULTS_NAME, CONFIG_NAME, SUMMARY_CSV = "results.h5", "config.yaml", "summary.csv"


@dataclass
class Outcome:
    """What a study's run leaves: its folder, the failed runs' reasons and every run's
    (swept values, RunResult) in order (on every rank)."""

    out_dir: Path
    failures: list[str]
    runs: list[tuple[dict, RunResult]] = field(default_factory=list)

    @property
    def exit_code(self) -> int:
        return 1 if self.failures else 0


# Set by the MPI launchers (Open MPI, MPICH/Hydra and Intel MPI, PMIx, MVAPICH) in every rank.
MPI_LAUNCHER_VARIABLES = ("OMPI_COMM_WORLD_SIZE", "PMI_SIZE", "PMIX_RANK", "MV2_COMM_WORLD_SIZE")


def world_communicator():
    """MPI's world, or None in a serial process: one that no MPI launcher started and that
    has not imported mpi4py (initialising MPI there costs ~0.3 s; a mesh scene imports it
    when it needs it)."""
    launched = any(name in os.environ for name in MPI_LAUNCHER_VARIABLES)
    if not launched and "mpi4py.MPI" not in sys.modules:
        return None
    try:
        from mpi4py import MPI
    except ImportError:  # serial use without MPI installed
        return None
    return MPI.COMM_WORLD


def output_folder(study: Study, out: str | None, overwrite: bool, resume: bool = False) -> Path:
    """The run's folder; ConfigError if it holds results and neither ``overwrite`` nor
    ``resume`` is set, if ``resume`` finds nothing to resume, or if it cannot be
    created. Only creates the folder (when missing)."""
    folder = Path(out or study.config.output.dir or f"results/{study.config.scene}")
    key = "--out" if out else "output.dir"
    results = folder / RESULTS_NAME
    if resume:
        if not results.exists():
            raise ConfigError(study.source, "--resume", f"no {results} to resume")
        previous = (folder / CONFIG_NAME).read_text() if (folder / CONFIG_NAME).exists() else ""
        if previous.splitlines()[1:] != _config_text(study).splitlines()[1:]:
            raise ConfigError(
                study.source,
                "--resume",
                f"the study differs from the one in "
                f"{folder / CONFIG_NAME}; resume it with the same config and --set",
            )
    elif results.exists() and not overwrite:
        raise ConfigError(
            study.source,
            key,
            f"{results} already exists; pass --overwrite to "
            "replace it, --resume to finish it, or --out for another folder",
        )
    if folder.exists() and not folder.is_dir():
        raise ConfigError(study.source, key, f"{folder} exists and is not a folder")
    try:
        folder.mkdir(parents=True, exist_ok=True)
        probe = folder / f".write-test-{os.getpid()}"
        probe.touch()
        probe.unlink()
    except OSError as err:
        raise ConfigError(study.source, key, f"cannot write to {folder}: {err.strerror}") from None
    return folder


def provenance(study: Study, mpi_size: int) -> dict:
    """Root attributes of results.h5: what ran, where, with which libraries."""
    from .compat import library_versions

    attrs = {
        "viscogrow_version": __version__,
        "scene": study.config.scene,
        "model": study.model,
        "source": study.source,
        "config": study.resolved_yaml(),
        "host": socket.gethostname(),
        "platform": platform.platform(),
        "python_version": platform.python_version(),
        "mpi_size": mpi_size,
        "git_revision": _git_revision(),
    }
    attrs.update({f"{name}_version": version for name, version in library_versions().items()})
    return attrs


def _git_revision() -> str:
    try:
        here = Path(__file__).resolve().parent
        revision = subprocess.run(
            ["git", "-C", str(here), "rev-parse", "HEAD"], capture_output=True, text=True, timeout=5
        )
        return revision.stdout.strip() if revision.returncode == 0 else "none"
    except (OSError, subprocess.SubprocessError):
        return "none"


def _label(swept: dict) -> str:
    return ", ".join(f"{k}={v:g}" if isinstance(v, float) else f"{k}={v}" for k, v in swept.items())


def _run_one(
    study: Study,
    index: int,
    comm,
    progress: Progress,
    folder: Path,
    resume: bool = False,
    record=None,
) -> tuple[RunResult, str | None]:
    """Run ``index`` of the study; ``record(index, partial)`` keeps what the run reports
    as it goes (:class:`RunContext`)."""
    run = study.runs[index]
    progress.start_run(index, _label(run.swept))
    context = RunContext(
        progress, comm, folder, f"run{index}" if study.swept_keys else "run", resume
    )
    if record is not None:
        context.record = lambda partial: record(index, partial)
    try:
        result = study.scene.run(run.config, study.model, context)
    except SceneFailure as err:
        result = err.partial or RunResult()
        result.status = STATUS_FAILED
        result.attrs["error"] = str(err)
        return result, str(err)
    progress(1.0)
    return result, None


def _pool_run(job: tuple) -> tuple[RunResult, str | None]:
    """One run in a worker process: the study is rebuilt from its mapping (configs are
    validated again there: cheap, and nothing unpicklable crosses)."""
    raw, source, base, index, folder, resume = job
    study = study_from_data(raw, source, base=base)
    return _run_one(study, index, None, Progress(1, rank=1), folder, resume)


def _pooled_runs(study: Study, pending: list[int], jobs: int, folder: Path, resume: bool):
    """(index, result, failure) in order, from ``jobs`` spawned worker processes."""
    import multiprocessing

    tasks = [(study.raw, study.source, study.base, index, folder, resume) for index in pending]
    with multiprocessing.get_context("spawn").Pool(min(jobs, len(tasks))) as pool:
        for index, (result, failure) in zip(pending, pool.imap(_pool_run, tasks), strict=False):
            yield index, result, failure


def _spread_runs(
    study: Study,
    pending: list[int],
    world,
    progress: Progress,
    folder: Path,
    ranks_per_run: int,
    resume: bool,
    record,
):
    """(index, result, failure) from groups of ``ranks_per_run`` ranks (a communicator
    split), one run per group at a time, round-robin; each round's results are
    gathered on rank 0 from the group leaders (other ranks yield nothing)."""
    groups = world.size // ranks_per_run
    group = world.rank // ranks_per_run
    comm = world.Split(group, world.rank)
    try:
        for first in range(0, len(pending), groups):
            chunk = pending[first : first + groups]
            mine = (
                _run_one(study, chunk[group], comm, progress, folder, resume, record)
                if group < len(chunk)
                else None
            )
            gathered = world.gather(mine if comm.rank == 0 else None, root=0)
            if world.rank == 0:
                for k, index in enumerate(chunk):
                    yield (index, *gathered[k * ranks_per_run])
    finally:
        comm.Free()


def _finished_runs(study: Study, folder: Path) -> dict[int, tuple[dict, RunResult]]:
    """The complete runs of an interrupted study whose swept values still match."""
    _, finished = read_finished_runs(folder / RESULTS_NAME, study.swept_keys)
    matching = {}
    for index, (swept, result) in finished.items():
        if index < len(study.runs) and all(
            str(swept.get(k)) == str(v) or swept.get(k) == v
            for k, v in study.runs[index].swept.items()
        ):
            matching[index] = (study.runs[index].swept, result)
    return matching


def run_study(
    study: Study,
    out: str | None = None,
    overwrite: bool = False,
    log=sys.stdout,
    jobs: int = 1,
    resume: bool = False,
    ranks_per_run: int | None = None,
) -> Outcome:
    world = world_communicator()
    rank, size = (world.rank, world.size) if world is not None else (0, 1)
    if ranks_per_run is None:  # mesh models: every rank on each run; else one rank per run
        ranks_per_run = size if study.scene.parallel(study.model) == "mesh" else 1
    if size % ranks_per_run:
        raise ConfigError(
            study.source,
            "--ranks-per-run",
            f"expected a divisor of the {size} MPI ranks, got {ranks_per_run}",
        )
    folder = None
    if rank == 0:
        try:
            folder = output_folder(study, out, overwrite, resume)
        except ConfigError as err:
            folder = err
    if world is not None and size > 1:
        folder = world.bcast(folder, root=0)
    if isinstance(folder, ConfigError):
        raise folder

    sweep = bool(study.swept_keys)
    results = None
    attrs = provenance(study, size)  # on every rank: importing PETSc is collective
    finished = {}
    if rank == 0:
        if resume:
            finished = _finished_runs(study, folder)
            attrs["resumed_with_finished_runs"] = len(finished)
        else:
            (folder / CONFIG_NAME).write_text(_config_text(study))
        results = ResultsFile(folder / RESULTS_NAME, attrs)
        for index, (swept, result) in finished.items():
            results.add(index, swept, result)
        results.write(STATUS_INCOMPLETE, sweep=sweep)
    if world is not None and size > 1:
        finished = world.bcast(sorted(finished), root=0)
    pending = [index for index in range(len(study.runs)) if index not in finished]
    progress = Progress(len(study.runs), rank=rank)
    failures: list[str] = []

    def record(index: int, partial: RunResult) -> None:
        """A run's results so far, into results.h5 marked incomplete (rank 0 writes: in a
        split over groups of ranks, only its own group's run is kept as it goes)."""
        if rank == 0:
            partial.status = STATUS_INCOMPLETE
            results.add(index, study.runs[index].swept, partial)
            results.write(STATUS_INCOMPLETE, sweep=sweep)

    started = time.time()
    try:
        pooled = (
            study.scene.parallel(study.model) == "runs"
            and size == 1
            and jobs > 1
            and len(pending) > 1
        )
        if size > 1:
            outcomes = _spread_runs(
                study, pending, world, progress, folder, ranks_per_run, resume, record
            )
        elif pooled:
            outcomes = _pooled_runs(study, pending, jobs, folder, resume)
        else:
            outcomes = (
                (index, *_run_one(study, index, world, progress, folder, resume, record))
                for index in pending
            )
        for index, result, failure in outcomes:
            run = study.runs[index]
            if pooled:  # workers do not draw: count finished runs
                progress.start_run(index, _label(run.swept))
                progress(1.0)
            if rank == 0:
                results.add(index, run.swept, result)
                results.write_if_due(study.config.output.snapshot_interval, sweep=sweep)
                if failure:
                    failures.append(f"run {index} ({_label(run.swept) or 'single'}): {failure}")
        progress.close()
        if rank == 0 and sweep:
            write_summary_csv(folder / SUMMARY_CSV, results.ordered)
        if rank == 0 and study.config.output.figures:
            study.scene.figures(study, results.ordered, folder)
            if sweep:
                headline_figure(study, results.ordered, folder)
    except BaseException as error:
        progress.close()
        if rank == 0 and results is not None:
            results.attrs["error"] = traceback.format_exc(limit=3)
            results.write(STATUS_FAILED, sweep=sweep)
        if isinstance(error, RunInputError):
            raise ConfigError(study.source, error.key, error.message) from None
        raise
    if rank == 0:
        results.write(STATUS_FAILED if failures else STATUS_COMPLETE, sweep=sweep)
        skipped = f", {len(finished)} already finished" if finished else ""
        print(
            f"viscogrow: {len(pending)} run(s) of scene {study.config.scene!r} "
            f"({study.model}){skipped} in {time.time() - started:.1f} s -> "
            f"{folder / RESULTS_NAME}",
            file=log,
        )
        for failure in failures:
            print(f"viscogrow: failed: {failure}", file=sys.stderr)
    runs = results.ordered if rank == 0 else None
    if world is not None and size > 1:
        runs, failures = world.bcast((runs, failures), root=0)
    return Outcome(folder, failures, runs)


def headline_figure(study: Study, runs: list[tuple[dict, RunResult]], folder: Path) -> None:
    """``sweep.png``: the scene's headline quantity against the first swept key
    (log axis for a positive key spanning more than a decade); failed runs are left out."""
    key = study.swept_keys[0]
    points, name = [], "headline"
    for run, (swept, result) in zip(study.runs, runs, strict=False):
        if result.status != STATUS_COMPLETE or not isinstance(swept[key], (int, float)):
            continue
        name, value, _ = study.scene.headline(run.config, result)
        points.append((float(swept[key]), value))
    if len(points) < 2:
        return
    points.sort()
    fig, (axes,) = new_figure()
    axes.plot(*zip(*points, strict=False), "o-")
    keys = [p for p, _ in points]
    if keys[0] > 0 and keys[-1] / keys[0] > 10:
        axes.set_xscale("log")
    magnitudes = [abs(v) for _, v in points if v]
    if magnitudes and max(magnitudes) / min(magnitudes) > 1e3:  # e.g. across g tau = 1
        axes.set_yscale("symlog", linthresh=min(magnitudes))
    axes.set(
        xlabel=key, ylabel=name, title=f"{study.config.scene} ({study.model}): {name} vs {key}"
    )
    save_figure(fig, folder / "sweep.png")


def _config_text(study: Study) -> str:
    import yaml

    text = study.resolved_yaml()
    if study.raw.get("sweep") is not None:
        text += yaml.safe_dump({"sweep": study.raw["sweep"]}, sort_keys=False)
    return f"# resolved from {study.source} by viscogrow {__version__}\n" + text
