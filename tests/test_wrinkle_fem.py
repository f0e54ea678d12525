"""The wrinkling layer by the FEM on a mesh that moves with it (``scenes/wrinkle/layer_fem.py``,
``fem/mesh_motion.py``).

- The flat layer (perturbation 0) is the exact uniformly thickening state: v = (0, g y) is
  in the P2 space and the stresses are uniform, so the only error is BDF2's in time: of
  order 2 (8e-5 of F at dt = 0.0125; 3.5e-6 and 8.8e-7 of S_xx, the largest, at g dt =
  0.0025 and 0.00125), below the issue's 1e-6 at the finer. At g tau = 1, where the
  channel's closed form has its removable singularity.
- Linearity: the response to the perturbation eps is linear while eps e^{growth} << a.
- ``mpirun -n 2`` gives the serial numbers; a run killed with SIGKILL and resumed ends at
  the numbers of an uninterrupted one (the node positions of both time levels are in the
  checkpoint).
"""

from __future__ import annotations

import h5py
import numpy as np
import pytest
import yaml
from conftest import kill_resume_and_rerun, run_cli
from test_results import ENV

from viscogrow.material import Material, MaxwellMode
from viscogrow.reference import channel_excess_stress

FLAT = (
    "scene: wrinkle\nmodel: fem\nmaterial: {mu: 1.0, tau: 1.0}\ngrowth: {rate: 1.0}\n"
    "time: {end: 1.0, dt: 0.0125}\n"
    "wrinkle: {thickness: 0.1, wall_separation: 1.0, perturbation: 0.0,\n"
    "          mesh: {cells_along: 8, cells_across: 2}, fem: {xdmf: false}}\n"
)
# a thick layer (k a0 = 0.3), whose fastest-growing mode is the imposed one
THICK = (
    "scene: wrinkle\nmodel: fem\nmaterial: {mu: 1.0, tau: 1.0}\ngrowth: {rate: 1.0}\n"
    "time: {end: 1.0, dt: 0.05}\n"
    "wrinkle: {thickness: 0.3, wall_separation: 3.141592653589793, drag: 0.3,\n"
    "          mesh: {cells_along: 16, cells_across: 4}, fem: {xdmf: false}}\n"
)


def run_study(tmp_path, name: str, text: str, *settings: str, ranks: int | None = None):
    study = tmp_path / f"{name}.yaml"
    study.write_text(text)
    out = tmp_path / name
    result = run_cli(
        "run",
        str(study),
        "--out",
        str(out),
        *[item for s in settings for item in ("--set", s)],
        mpi_ranks=ranks,
    )
    assert result.returncode == 0, result.stderr
    with h5py.File(out / "results.h5", "r") as h5:
        return (
            {key: h5["timeseries"][key][()] for key in h5["timeseries"]},
            {key: h5["summary"][key][()] for key in h5["summary"]},
        )


def exact_flat_layer(t, solvent_viscosity: float = 0.0):
    """a = a0 e^{g t}, F = -2 a (S_xx - S_yy - 2 eta_s g) and S_xx of the channel
    (g = tau = mu = 1)."""
    material = Material((MaxwellMode.from_parameters(mu=1.0, tau=1.0),))
    S_xx, S_yy = channel_excess_stress(t, 1.0, material)
    a = 0.1 * np.exp(t)
    return {
        "thickness": a,
        "load": -2 * a * (S_xx - S_yy - 2 * solvent_viscosity),
        "mean_S_xx": S_xx,
    }


@pytest.mark.slow
def test_flat_layer_is_exact_but_for_the_second_order_time_error(tmp_path):
    coarse, _ = run_study(tmp_path, "coarse", FLAT, "time.dt=0.0025")
    fine, _ = run_study(tmp_path, "fine", FLAT, "time.dt=0.00125")
    assert np.allclose(fine["t"][1::2], coarse["t"])
    exact = exact_flat_layer(coarse["t"])
    for key, value in exact.items():
        scale = np.max(np.abs(value))
        errors = [np.max(np.abs(run - value)) / scale for run in (coarse[key], fine[key][1::2])]
        assert 1.8 < np.log2(errors[0] / errors[1]) < 2.2, (key, errors)
        assert errors[1] < 1e-6, (key, errors)
    # the flat layer does not wrinkle (the round-off of its 800 steps does, by the wrinkle's
    # own growth: to 1.1e-10 here, 1e-9 of a0 = 0.1), and its cells only stretch: halves of w x h
    # rectangles, w = L/8, h = 2a/2, whose shape measure is sqrt(3) w h / (w^2 + h^2)
    assert np.max(np.abs(fine["amplitude"])) < 1e-9
    w, h = 1.0 / 8, fine["thickness"]
    np.testing.assert_allclose(fine["mesh_quality"], np.sqrt(3) * w * h / (w**2 + h**2), rtol=1e-9)


@pytest.mark.slow
def test_the_solvent_adds_its_exact_stress_to_the_flat_layer(tmp_path):
    """eta_s E(v) is exact for the linear v, so the load's error stays BDF2's stress error
    (8e-5 of F without solvent at this step)."""
    series, _ = run_study(
        tmp_path, "solvent", FLAT.replace("tau: 1.0}", "tau: 1.0, solvent_viscosity: 0.5}")
    )
    exact = exact_flat_layer(series["t"], solvent_viscosity=0.5)["load"]
    assert np.max(np.abs(series["load"] - exact)) / np.max(np.abs(exact)) < 1.5e-4


@pytest.mark.slow
def test_the_wrinkle_is_linear_in_its_initial_amplitude(tmp_path):
    one, summary = run_study(tmp_path, "one", THICK, "wrinkle.perturbation=1e-4")
    two, _ = run_study(tmp_path, "two", THICK, "wrinkle.perturbation=2e-4")
    # amplitudes are in units of Y_k(0): linearity makes them equal; the quadratic
    # remainder is ~ eps e^{growth} / a0 (here 1e-4 times the amplification)
    assert summary["max_amplitude"] > 1.5  # the wrinkle grows
    np.testing.assert_allclose(two["amplitude"], one["amplitude"], rtol=1e-3)


@pytest.mark.slow
def test_the_layer_thickens_twentyfold_without_degenerate_cells(tmp_path):
    """g t = 3 (a grows e^3 = 20.1 times) at g tau = 1, the wrinkle growing ~5000-fold: a(T)
    is e^{g T} to BDF2's error (the flat layer's 7.6e-5 at g dt = 0.0125 over g t = 1 is
    ~1e-2 at g dt = 0.1 over g t = 3), and the cells, made 1.3 times wider than tall, end 15
    times taller than wide: shape measure sqrt(3) w h/(w^2 + h^2) = 0.11 for halves of
    rectangles, the faces' tilt bringing the smallest to ~0.08 (the Lagrangian mesh's
    cells sheared until the run failed at g t ~ 2.3). Early on (g t = 0.5, k a <= 0.5) the
    wrinkle is the derived ODEs' to their slender-layer error (0.5 % measured on 32 x 4)."""
    series, summary = run_study(tmp_path, "twenty", THICK, "time.end=3.0", "time.dt=0.1")
    assert summary["thickness_final"] / 0.3 == pytest.approx(np.exp(3.0), rel=1.5e-2)
    assert 0.05 < summary["mesh_quality_min"] < 0.12
    assert summary["max_amplitude"] > 1e3
    early = np.searchsorted(series["t"], 0.5 - 1e-9)
    assert series["amplitude"][early] == pytest.approx(series["amplitude_derived"][early], rel=2e-2)


@pytest.mark.slow
def test_graph_and_lagrangian_meshes_agree_while_the_wrinkle_is_small(tmp_path):
    """The two mesh motions differ by the nodes' motion along x, of the order of the
    wrinkle's slope (eps k e^{growth} ~ 1e-3 here), and solve the same equations: their
    Y_k/Y_k(0) agree to far below the mesh's own error (1e-7 measured to g t = 1)."""
    settings = ("wrinkle.perturbation=1e-4",)
    graph, _ = run_study(tmp_path, "graph", THICK, *settings)
    lagrangian, _ = run_study(
        tmp_path, "lagrangian", THICK, *settings, "wrinkle.mesh.motion=lagrangian"
    )
    np.testing.assert_allclose(lagrangian["amplitude"], graph["amplitude"], rtol=1e-4)


@pytest.mark.slow
def test_thin_layer_follows_the_derived_odes(tmp_path):
    """k a0 = 0.05 at g tau = 0.01 to g t = 0.8 (k a <= 0.11), where the thin layer grows
    most while its imposed mode stays pure: on 64 x 4 cells the FEM is 1.0 % above the
    derived ODEs (its own discretisation error, mostly dt's: the mesh and step of
    docs/findings/wrinkle-fem.md
    ladders converge to 10.918, the derived 10.911), the printed ODEs are 6 % below it."""
    thin = (
        THICK.replace("thickness: 0.3", "thickness: 0.05")
        .replace("drag: 0.3", "drag: 0.05")
        .replace("cells_along: 16, cells_across: 4", "cells_along: 64, cells_across: 4")
    )
    _, summary = run_study(
        tmp_path,
        "thin",
        thin,
        "growth.rate=0.01",
        "time.end=80",
        "time.dt=2.5",
        "wrinkle.perturbation=1e-3",
    )
    fem = summary["max_amplitude"]
    assert abs(fem / summary["max_amplitude_derived"] - 1) < 0.02
    assert fem / summary["max_amplitude_reduced"] - 1 > 0.04


# the thin layer: k a0 = 0.01 pi, chi = 1 (its short modes, n ~ 8-16, amplify
# 1e8-1e9 by g t = 1.5 and take over near g t = 1.9 from round-off)
THIN = (
    "scene: wrinkle\nmodel: fem\nmaterial: {mu: 1.0, tau: 1.0}\ngrowth: {rate: 1.0}\n"
    "time: {end: 1.5, dt: 0.02}\n"
    "wrinkle: {thickness: 0.01, wall_separation: 1.0, mode_number: 1, drag: 1.0,\n"
    "          mesh: {cells_along: 40, cells_across: 4}, fem: {xdmf: false}}\n"
    "output: {figures: false}\n"
)


def deviation_at(series, time: float) -> float:
    """FEM / linear theory - 1 at the step nearest ``time``."""
    step = int(np.argmin(np.abs(series["t"] - time)))
    return series["amplitude"][step] / series["amplitude_linear"][step] - 1


def test_the_thick_layer_converges_to_its_linear_theory(tmp_path):
    """k a0 = 0.3, g tau = 1 to g t = 2 (Y_k/Y_k(0) = 144.2 in the linear theory), mesh and
    step refined together (benchmarks/bench_layer_fem.py): the FEM's deviation at g t = 2 is
    +16.5 % on 8 x 2 cells, dt 0.1 and +3.46 % on 16 x 4, dt 0.05 (order 2.3), +0.31 % at
    g t = 0.5 on the finer; the tolerances are those numbers with a 20 % margin."""
    coarse, _ = run_study(
        tmp_path,
        "coarse",
        THICK,
        "time.end=2.0",
        "time.dt=0.1",
        "wrinkle.mesh.cells_along=8",
        "wrinkle.mesh.cells_across=2",
    )
    fine, summary = run_study(tmp_path, "fine", THICK, "time.end=2.0")
    assert summary["max_amplitude_linear"] == pytest.approx(144.1998, rel=1e-5)
    assert 0 < deviation_at(fine, 2.0) < 0.042
    assert 0 < deviation_at(fine, 0.5) < 0.0037
    assert deviation_at(coarse, 2.0) / deviation_at(fine, 2.0) > 3.5
    assert "overtaken_at" not in summary and summary["dominant_mode"] == 1


@pytest.mark.slow
def test_the_thin_layer_converges_to_its_linear_theory_while_it_is_linear(tmp_path):
    """The issue's thin layer to g t = 1.5 (Y_1/Y_1(0) = 1.5712 in the linear theory): the
    deviation at g t = 1.5 is +0.36 % on 20 x 2 cells, dt 0.04 and +0.093 % on 40 x 4, dt
    0.02 (order 2); its largest while linear, summary/linear_deviation, 0.093 %. Beyond,
    its short modes take over (the next test)."""
    coarse, _ = run_study(
        tmp_path,
        "coarse",
        THIN,
        "time.dt=0.04",
        "wrinkle.mesh.cells_along=20",
        "wrinkle.mesh.cells_across=2",
    )
    fine, summary = run_study(tmp_path, "fine", THIN)
    assert 0 < deviation_at(fine, 1.5) < 1.2e-3
    assert summary["linear_deviation"] < 1.2e-3
    assert 3.0 < deviation_at(coarse, 1.5) / deviation_at(fine, 1.5) < 5.0


def test_a_layer_taken_over_by_its_short_modes_says_so(tmp_path):
    """The thin layer on 20 x 2 cells, dt 0.04, to g t = 2.2: mode 9 (k a0 = 0.28), seeded
    by the discretisation at 1e-13 of the imposed mode, amplified 1e13-fold, outgrows it
    near g t = 2 (in the linear theory mode 9 grows 1e13-fold by g t = 2, mode 1 3-fold);
    the even modes, which the mirror symmetry forbids and only round-off seeds, reach the
    imposed mode's size too. The run says both, in one line each and in /summary."""
    text = THIN.replace("end: 1.5", "end: 2.2")
    study = tmp_path / "late.yaml"
    study.write_text(text)
    out = tmp_path / "late"
    result = run_cli(
        "run",
        str(study),
        "--out",
        str(out),
        "--set",
        "time.dt=0.04",
        "--set",
        "wrinkle.mesh.cells_along=20",
        "--set",
        "wrinkle.mesh.cells_across=2",
    )
    warnings = [line for line in result.stderr.splitlines() if "warning" in line]
    assert any("outgrew the imposed n = 1" in line for line in warnings), result.stderr
    assert any("depend on the partition" in line for line in warnings), result.stderr
    with h5py.File(out / "results.h5", "r") as h5:
        summary = {key: h5["summary"][key][()] for key in h5["summary"]}
        assert "outgrew" in h5.attrs["warnings"]
        modes = h5["modes/midline"][()]
    assert 1.5 < summary["overtaken_at"] < 2.2
    assert summary["dominant_mode"] != 1 and summary["noise_modes_max"] > 1e-4
    assert modes.shape[1] == 20  # every mode the nodes resolve


@pytest.fixture(scope="module")
def strict_thick(tmp_path_factory):
    """The thick layer with Newton converged to round-off (newton_tolerance 0)."""
    return run_study(
        tmp_path_factory.mktemp("strict"), "strict", THICK, "wrinkle.fem.newton_tolerance=0"
    )


def test_newton_takes_two_iterations_per_step_with_the_mesh_inside(tmp_path, strict_thick):
    """The mesh motion inside Newton (its shape derivative in the Jacobian) and the
    extrapolated start: converged to round-off (newton_tolerance 0), 2 iterations per
    step on the thick layer to g t = 1 (7 for the Richardson start's three solves); the
    fixed point around Newton takes 6-7 per step (10-12 before Newton started from the
    extrapolation). Both solve the same equations: Y_k/Y_k(0) agree to 1e-7, the fixed
    point's tolerance being 1e-9."""
    newton, summary = strict_thick
    fixed, _ = run_study(
        tmp_path,
        "fixed",
        THICK,
        "wrinkle.fem.newton_tolerance=0",
        "wrinkle.mesh.solver=fixed_point",
    )
    assert list(newton["newton_iterations"][1:]) == [2] * (len(newton["t"]) - 1)
    assert summary["newton_iterations_mean"] < 2.3
    assert np.mean(fixed["newton_iterations"][1:]) > 5
    np.testing.assert_allclose(newton["amplitude"], fixed["amplitude"], rtol=1e-7)


def test_newton_stops_at_its_error_estimate_by_default(tmp_path, strict_thick):
    """The layer's default newton_tolerance 1e-7 stops Newton once the update times the
    residual's contraction is below 1e-7 |w|: a step whose extrapolated start leaves a
    contraction ~1e-4 ends after one iteration. Fewer iterations than the strict solve's
    two per step, and Y_k/Y_k(0) within 1e-5 of it (measured 3.1e-6): a thousandth of this
    mesh's deviation from the linear theory (1.1e-2 at g t = 1), which is thus unchanged."""
    strict, strict_summary = strict_thick
    default, summary = run_study(tmp_path, "default", THICK)
    assert summary["newton_iterations_mean"] < strict_summary["newton_iterations_mean"] - 0.1
    assert min(default["newton_iterations"][1:]) == 1
    np.testing.assert_allclose(default["amplitude"], strict["amplitude"], rtol=1e-5)
    assert summary["linear_deviation"] == pytest.approx(
        strict_summary["linear_deviation"], rel=1e-2
    )


def test_surface_tension_on_the_faces_meets_the_linear_theory(tmp_path):
    """gamma = 0.1 (gamma / mu = a0 / 3) on the thick layer to g t = 1: the Laplace pressure
    (the mesh faces' surface divergence) slows the wrinkle from 3.55 to 2.63-fold in the
    linear theory, and the FEM on 16 x 4 cells, dt 0.05, follows it to 0.45 % (its
    deviation without tension at this resolution: 1.1 %)."""
    series, summary = run_study(tmp_path, "tension", THICK, "wrinkle.surface_tension=0.1")
    assert summary["max_amplitude_linear"] == pytest.approx(2.6329, rel=1e-4)
    assert summary["linear_deviation"] < 6e-3
    assert "max_amplitude_derived" not in summary  # the ODEs have no surface tension


def test_friction_faces_take_a_surface_tension_from_the_yaml():
    from viscogrow.fem import SurfaceFriction
    from viscogrow.scenes.fem_study import BoundarySection, _boundary_condition

    condition = _boundary_condition(
        BoundarySection(kind="friction", drag=0.3, surface_tension=0.05)
    )
    assert condition == SurfaceFriction(drag=0.3, surface_tension=0.05)
    with pytest.raises(ValueError, match="surface tension must be >= 0"):
        SurfaceFriction(0.3, -1.0)


@pytest.mark.mpi
@pytest.mark.slow
def test_two_ranks_give_the_serial_numbers(tmp_path):
    """The thick layer to g t = 0.3 and the thin one to g t = 1 (while its round-off-seeded
    modes stay below 1e-8 of the imposed one): mpirun -n 2 = serial to 1e-8 (measured
    3e-13 on the thick layer)."""
    for name, text, settings in (
        ("thick", THICK, ("time.end=0.3",)),
        ("thin", THIN, ("time.end=1.0",)),
    ):
        serial, _ = run_study(tmp_path, f"{name}_serial", text, *settings)
        parallel, _ = run_study(tmp_path, f"{name}_parallel", text, *settings, ranks=2)
        np.testing.assert_array_equal(parallel["t"], serial["t"])
        for key in ("amplitude", "thickness", "load", "bending_moment"):
            np.testing.assert_allclose(
                parallel[key], serial[key], rtol=1e-8, err_msg=f"{name}: {key}"
            )


@pytest.mark.slow
def test_sigkill_then_resume_ends_at_the_uninterrupted_numbers(tmp_path):
    study = tmp_path / "long.yaml"
    study.write_text(
        THICK.replace("fem: {xdmf: false}", "fem: {xdmf: false, checkpoint_every: 10}").replace(
            "dt: 0.05", "dt: 0.01"
        )
    )
    out = tmp_path / "out"
    kill_resume_and_rerun(study, out, tmp_path / "reference", ENV)
    with (
        h5py.File(out / "results.h5", "r") as a,
        h5py.File(tmp_path / "reference" / "results.h5", "r") as b,
    ):
        assert a.attrs["status"] == "complete"
        assert 0 < a["summary/restarted_at"][()] < 1.0
        np.testing.assert_array_equal(a["timeseries/t"][()], b["timeseries/t"][()])
        for key in ("amplitude", "thickness", "load", "mesh_quality"):
            np.testing.assert_allclose(
                a[f"timeseries/{key}"][()],
                b[f"timeseries/{key}"][()],
                rtol=1e-12,
                atol=1e-14,
                err_msg=key,
            )


def test_ring_mesh_is_structured_round_and_shifts_its_rim_exactly():
    """The ring builder (``geometry.ring_mesh``, for ``benchmarks/bench_ring.py``): 2 x
    around x across triangles, the core's nodes on r = R0 and the rim's on r = R0 + h +
    dr(theta) exactly, and the area that of the inscribed polygons, (n/2) sin(2 pi/n)
    (R_out^2 - R0^2) for n = cells_around (the radial shift moves the rim's nodes only
    along their rays, which at this dr keeps the area to 1e-5)."""
    import ufl
    from dolfinx import fem
    from mpi4py import MPI

    from viscogrow.geometry import ring_mesh

    def rim(theta):
        return 1e-3 * np.cos(8 * theta)

    around, across = 32, 2
    mesh, facet_tags, names = ring_mesh(1.0, 0.3, around, across, rim, MPI.COMM_SELF)
    assert set(names) == {"inner", "outer"}
    assert mesh.topology.index_map(2).size_local == 2 * around * across
    x = mesh.geometry.x
    r, theta = np.hypot(x[:, 0], x[:, 1]), np.arctan2(x[:, 1], x[:, 0])
    on_rim = r > 1.3 - 2e-3
    assert np.count_nonzero(np.abs(r - 1.0) < 1e-12) == around
    assert np.count_nonzero(on_rim) == around
    np.testing.assert_allclose(r[on_rim], 1.3 + rim(theta[on_rim]), atol=1e-12)
    area = fem.assemble_scalar(fem.form(fem.Constant(mesh, 1.0) * ufl.dx(domain=mesh)))
    polygon = around / 2 * np.sin(2 * np.pi / around) * (1.3**2 - 1.0)
    assert area == pytest.approx(polygon, rel=1e-5)


def test_seeding_every_mode_and_measuring_each(tmp_path):
    """``wrinkle.seed: all`` on 16 cells along: eps cos(m pi x / L) for m = 1..8, sampled at
    the nodes; the face's piecewise-linear interpolant has, exactly, the amplitude
    eps (sin q / q)^2, q = m pi / (2 x 16) (the hat functions' transfer), in each seeded mode
    and none in the others (the round-off of coordinates of size a0)."""
    _, summary = run_study(
        tmp_path,
        "all",
        THICK,
        "wrinkle.seed=all",
        "time.end=0.05",
        "wrinkle.perturbation=1e-6",
    )
    with h5py.File(tmp_path / "all" / "results.h5", "r") as h5:
        initial = h5["modes/midline"][0]
    epsilon = 1e-6 * 0.3
    q = np.arange(1, 9) * np.pi / 32
    np.testing.assert_allclose(initial[:8], epsilon * (np.sin(q) / q) ** 2, rtol=1e-9)
    assert np.max(np.abs(initial[8:])) < 1e-15 * 0.3  # round-off of coordinates ~ a0
    assert "noise_modes_max" not in summary  # no parity is forbidden when all are seeded


def test_the_newton_operator_of_the_moving_layer_is_the_residual_s_derivative(
    tmp_path, monkeypatch
):
    """With the mesh inside Newton the operator is the Jacobian plus the mesh's share (the
    shape derivative of the residual, its derivative in the mesh velocity). Checked
    against the central difference (F(w + e d) - F(w - e d)) / 2e of the residual, the
    mesh placed by each point's velocity, along a random d, at g t = 2.4 of the thick
    layer (8 x 2 cells), where the wrinkle is nonlinear: equal to 1e-8 (1.4e-11 measured
    on 16 x 4; e = 1e-6 leaves ~1e-10 of round-off). With the shape derivative integrated
    by another quadrature rule than the upwind flux it differentiates the operator was
    wrong by 3.5e-4 here (1.2e-3 on 16 x 4), and Newton contracted by ~0.005 per
    iteration instead of quadratically (forms.with_estimated_degrees)."""
    from viscogrow import api
    from viscogrow.fem import stepping
    from viscogrow.fem.mesh_motion import _bc_dofs

    errors = []
    advance = stepping.TimeStepper._advance

    def checked(self, t_new, dt, previous_steps):
        iterations = advance(self, t_new, dt, previous_steps)
        if t_new >= 2.4 and not errors:
            solver = self.solver
            x = solver.w_vector.copy()
            solver._assemble_jacobian(None, x, solver.operator, solver.P)
            direction = x.duplicate()
            direction.array[:] = np.random.default_rng(1).standard_normal(len(x.array))
            for bc in self.dirichlet.bcs:  # the operator's Dirichlet rows are the identity
                dofs = _bc_dofs(bc)
                direction.array[dofs[dofs < len(x.array)]] = 0.0
            product = x.duplicate()
            solver.operator.mult(direction, product)
            residuals = []
            for sign in (1.0, -1.0):
                point, residual = x.copy(), x.duplicate()
                point.axpy(sign * 1e-6, direction)
                solver._assemble_residual(None, point, residual)
                residuals.append(residual.array.copy())
            solver._set_w(x)  # back on the solution's mesh
            difference = (residuals[0] - residuals[1]) / 2e-6
            errors.append(np.linalg.norm(product.array - difference) / np.linalg.norm(difference))
        return iterations

    monkeypatch.setattr(stepping.TimeStepper, "_advance", checked)
    study = api.load(
        yaml.safe_load(THICK),
        ["time.end=2.45", "wrinkle.mesh.cells_along=8", "wrinkle.mesh.cells_across=2"],
    )
    assert study.run(out=tmp_path / "out").ok
    assert errors and errors[0] < 1e-8, errors


def test_a_cut_step_is_halved_once_then_the_run_returns_to_its_step(tmp_path, monkeypatch):
    """A Newton failure at the fifth solve of the flat layer (dt = 0.0125; the first step's
    Richardson start takes three): that step is retried at dt/2, the next ones at dt
    again, and the run ends on t = 0.25 after 21 steps (the last one dt/2, to land on
    the end), with F(t) at the exact uniformly thickening state's to BDF2's error (8e-5
    of F at dt = 0.0125, module docstring). Before, the rest of the run kept dt/2."""
    from viscogrow import api
    from viscogrow.fem import newton

    calls = []
    solve = newton.NewtonSolver.solve

    def failing(self):
        calls.append(1)
        if len(calls) == 5:
            raise RuntimeError("a forced divergence")
        return solve(self)

    monkeypatch.setattr(newton.NewtonSolver, "solve", failing)
    study = api.load(yaml.safe_load(FLAT.replace("end: 1.0", "end: 0.25")))
    result = study.run(out=tmp_path / "out")
    assert result.ok
    t, steps = result.timeseries["t"], result.timeseries["dt"]
    assert len(t) == 21 and t[-1] == pytest.approx(0.25, rel=1e-12)
    np.testing.assert_allclose(steps[[2, 20]], 0.00625, rtol=1e-12)
    np.testing.assert_allclose(np.delete(steps, [2, 20]), 0.0125, rtol=1e-12)
    exact = exact_flat_layer(t)["load"]
    assert np.max(np.abs(result.timeseries["load"] - exact)) / np.max(np.abs(exact)) < 1.5e-4
