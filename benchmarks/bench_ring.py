"""The rim of a biofilm (issues 11 and 30): a growing ring on a non-growing core, with a
surface tension on its rim: which wrinkle mode does it select? One command:

    .venv/bin/python benchmarks/bench_ring.py [--quick] [--ranks 2]

The ring R0 <= r <= R0 + h (R0 = 1, h = 0.3) grows uniformly at g; its inner boundary is
attached to the core (v = 0), its rim rubs on the medium around it (friction chi = 0.3)
and carries a surface tension gamma = ``--capillary`` mu h (default 0.1: an
elastocapillary length a tenth of the thickness; the Laplace pressure, the layer's
``friction`` face with ``surface_tension``), mu = tau = 1. Held at the core, the ring can
lengthen only as fast as its rim moves out, v_r / r = g (1 - R0^2/r^2) / 2 < g / 2: the
growth it cannot accommodate compresses it along the rim, which wrinkles. The rim starts
as r = R0 + h + eps sum_n cos(n theta), n = 2..SEEDED (eps = 1e-6 h, linear: the
axisymmetric state's Fourier modes grow independently), the mesh follows the material
(``mesh_motion = "lagrangian"``, solved inside Newton), and after every step the rim's
nodes give each mode's amplitude, |c_n + i s_n| with

    c_n + i s_n = (1/pi) int r(theta) e^{i n theta} d theta

of the piecewise-linear r(theta) through them (exact, closed curve). Without the tension
(issue 11) the growth was flat to 3 % over n ~ 12-28 and its short end rose with the mesh:
no mode was selected. The table: per g tau (each run to g t = 1.5 in 30 steps per
refinement) and mesh (128 x 4, 160 x 5 and 192 x 6 cells around x across, every seeded
wavelength at least 4 cells), the three largest |c_n(T)|/|c_n(0)| and the selected n;
R(T) beside the exact mean radius of a ring whose area grows e^{g t},
sqrt(R0^2 + ((R0 + h)^2 - R0^2) e^{g T}). The runs share the ranks (one rank each).
``--quick``: g tau = 1 on 128 x 4 only. ``--capillary``, ``--rates``, ``--meshes``
(indices into MESHES, which goes from 64 x 2 to 320 x 10) and ``--seeded`` choose other
runs, e.g. the weaker tension, whose selected mode at g tau = 10 drifts with the mesh,

    .venv/bin/python benchmarks/bench_ring.py --capillary 0.05 --rates 10 --meshes 2 3 4 5 6
"""

from __future__ import annotations

import argparse
import os
import subprocess
import sys
import time
from pathlib import Path

import numpy as np

REPO = Path(__file__).resolve().parents[1]
CORE_RADIUS, THICKNESS, DRAG = 1.0, 0.3, 0.3
CAPILLARY = 0.1  # gamma / (mu h), --capillary
SEEDED = 32  # modes n = 2..SEEDED (--seeded), 4 cells per wavelength on 128 x 4
EPSILON = 1e-6 * THICKNESS
END = 1.5  # g t
STEPS = 30
MESHES = ((64, 2), (96, 3), (128, 4), (160, 5), (192, 6), (256, 8), (320, 10))  # around, across
ENV = {
    **os.environ,
    "OMPI_ALLOW_RUN_AS_ROOT": "1",
    "OMPI_ALLOW_RUN_AS_ROOT_CONFIRM": "1",
    "OMPI_MCA_rmaps_base_oversubscribe": "1",
    "PYTHONPATH": str(REPO / "src"),
}


def rim_amplitudes(x: np.ndarray, y: np.ndarray, modes: np.ndarray) -> np.ndarray:
    """|c_n + i s_n| of the closed piecewise-linear r(theta) through the rim's nodes
    (module docstring), n in MODES: on each segment r = r0 + s (theta - theta0), and around
    the closed curve the boundary terms cancel, leaving (1/pi) sum s [e^{i n theta}] / n^2
    (with the factor -i of the integration by parts, of no account in the modulus), for
    n in ``modes``."""
    theta, r = np.arctan2(y, x), np.hypot(x, y)
    order = np.argsort(theta)
    theta = np.append(theta[order], theta[order][0] + 2 * np.pi)
    r = np.append(r[order], r[order][0])
    slope = np.diff(r) / np.diff(theta)
    phase = np.exp(1j * modes[:, None] * theta)
    return np.abs(np.sum(slope * np.diff(phase, axis=1), axis=1)) / (np.pi * modes**2)


def grow(weissenberg: float, mesh_index: int, capillary: float, seeded: int) -> dict:
    """One ring at g tau = ``weissenberg`` (tau = 1) on MESHES[mesh_index] (and STEPS times
    its refinement of steps), seeded in n = 2..``seeded``, on this process's own
    communicator: |c_n(T)|/|c_n(0)|, the final mean radius and the smallest cell
    quality."""
    from mpi4py import MPI

    from viscogrow.expressions import Expression
    from viscogrow.fem import FEMProblem, NoSlip, SurfaceFriction, solve_fem
    from viscogrow.geometry import ring_mesh
    from viscogrow.material import Material, MaxwellMode

    modes = np.arange(2, seeded + 1)

    def rim(theta):
        return EPSILON * np.cos(np.multiply.outer(theta, modes)).sum(axis=-1)

    around, across = MESHES[mesh_index]
    refinement = around / MESHES[0][0]
    mesh, facet_tags, names = ring_mesh(CORE_RADIUS, THICKNESS, around, across, rim, MPI.COMM_SELF)
    x = mesh.geometry.x
    on_rim = np.hypot(x[:, 0], x[:, 1]) > CORE_RADIUS + THICKNESS - 10 * EPSILON * seeded

    def amplitudes():
        return {"rim": rim_amplitudes(x[on_rim, 0], x[on_rim, 1], modes)}

    initial = amplitudes()["rim"]
    g = weissenberg
    problem = FEMProblem(
        mesh,
        facet_tags,
        names,
        Material((MaxwellMode.from_parameters(mu=1.0, tau=1.0),)),
        Expression.parse(repr(g)),
        {"inner": NoSlip(), "outer": SurfaceFriction(DRAG, capillary * THICKNESS)},
        end_time=END / g,
        dt=END / g / round(STEPS * refinement),
        mesh_motion="lagrangian",
        mesh_in_newton=True,
        extrapolate_start=True,
        initial_velocity=lambda x: g * (1 - CORE_RADIUS**2 / (x[0] ** 2 + x[1] ** 2)) / 2 * x,
        step_values=amplitudes,
    )
    result = solve_fem(problem)
    radius = np.mean(np.hypot(x[on_rim, 0], x[on_rim, 1]))
    return {
        "growth": result.diagnostics["rim"][-1] / initial,
        "radius": radius,
        "quality": float(np.min(result.diagnostics["mesh_quality"])),
        "newton": float(np.mean(result.diagnostics["newton_iterations"])),
    }


def worker(arguments: list[str]) -> None:
    """Under mpirun: rank k grows ring k of the list, rank 0 prints the rows."""
    from mpi4py import MPI

    jobs = [
        (float(g), int(mesh), float(capillary), int(seeded))
        for g, mesh, capillary, seeded in (item.split(":") for item in arguments)
    ]
    comm = MPI.COMM_WORLD
    mine = {}
    for k in range(comm.rank, len(jobs), comm.size):
        start = time.perf_counter()
        mine[k] = (grow(*jobs[k]), time.perf_counter() - start)
    everything = {}
    for part in comm.gather(mine, root=0) or []:
        everything.update(part)
    if comm.rank == 0:
        exact = np.sqrt(
            CORE_RADIUS**2 + ((CORE_RADIUS + THICKNESS) ** 2 - CORE_RADIUS**2) * np.exp(END)
        )
        print(f"(exact R(T) = {exact:.4f})")
        print(
            f"{'g tau':>6} {'cells':>7} {'the three largest |c_n(T)|/|c_n(0)|':>40} "
            f"{'selected':>8} {'R(T)':>6} {'quality':>7} {'Newton':>6} {'s':>5}"
        )
        for k, (weissenberg, mesh, _, seeded) in enumerate(jobs):
            row, seconds = everything[k]
            growth = row["growth"]
            largest = np.argsort(-growth)[:3]
            modes = np.arange(2, seeded + 1)
            values = "  ".join(f"n={modes[i]:>2}: {growth[i]:7.4g}" for i in largest)
            cells = "x".join(str(c) for c in MESHES[mesh])
            print(
                f"{weissenberg:6.3g} {cells:>7} {values:>40} {modes[largest[0]]:8d} "
                f"{row['radius']:6.3f} {row['quality']:7.3f} {row['newton']:6.2f} "
                f"{seconds:5.0f}",
                flush=True,
            )


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--quick", action="store_true")
    parser.add_argument("--ranks", type=int, default=2)
    parser.add_argument("--capillary", type=float, default=CAPILLARY, help="gamma / (mu h)")
    parser.add_argument("--rates", type=float, nargs="+", help="g tau values (0.1 1 10)")
    parser.add_argument("--meshes", type=int, nargs="+", help="indices into MESHES (0 1 2)")
    parser.add_argument("--seeded", type=int, default=SEEDED, help="seed n = 2..SEEDED")
    parser.add_argument("--worker", nargs="+", help=argparse.SUPPRESS)
    args = parser.parse_args()
    if args.worker:
        worker(args.worker)
        return
    rates = args.rates or ([1.0] if args.quick else [0.1, 1.0, 10.0])
    meshes = args.meshes or ([2] if args.quick else [2, 3, 4])
    jobs = [f"{g}:{mesh}:{args.capillary}:{args.seeded}" for g in rates for mesh in meshes]
    # no idle rank: --quick on two ranks hung, rank 0 in a broadcast the rank without a
    # ring never joined (PETSc's initialisation, collective over all ranks, it seems)
    ranks = min(args.ranks, len(jobs))
    print(
        f"Ring R0 = {CORE_RADIUS}, h = {THICKNESS}, chi = {DRAG}, gamma = {args.capillary:g} mu h,"
        f" to g t = {END}: the rim's modes n = 2..{args.seeded} ({len(jobs)} runs on {ranks} "
        "ranks)"
    )
    start = time.perf_counter()
    subprocess.run(
        ["mpirun", "-n", str(ranks), sys.executable, __file__, "--worker", *jobs],
        env=ENV,
        check=True,
    )
    print(f"({time.perf_counter() - start:.0f} s)")


if __name__ == "__main__":
    main()
