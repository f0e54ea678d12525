"""Wrinkling of a growing layer between two frictionless walls (SI, "Wrinkling of
a growing layer"): the mode Y(x, t) = Y_k(t) sin(k x), k = pi n / L.

Model ``reduced``: the SI's three ODEs for the bending-stress amplitudes
m_xx, m_yy and the wrinkle amplitude Y_k (see :mod:`viscogrow.reduced.wrinkle`),
linear in Y_k, so amplitudes are in units of Y_k(0). A sweep over g tau gives
the paper's ``fig:curves``: Y_k(t)/Y_k(0) vs g t, and max_t Y_k vs g tau,
largest at intermediate g tau. Model ``derived``: the same ODEs with the
coefficients that the constitutive law gives in the slender limit
(:mod:`viscogrow.reduced.wrinkle_derivation`: half the printed bending source, and a
(k a)^2/3 correction of the load term).

Model ``linear``: the full layer (no slender approximation) linearised about its uniformly
thickening state (:mod:`viscogrow.reduced.layer_linear`: Chebyshev collocation across the
thickness, Radau IIA in time, ``linear: {nodes}``), the reference the FEM meets while the
wrinkle is small; seconds per run, so it is the level to sweep g tau, thickness and k with.
``surface_tension`` gamma and ``skin_bending`` B_s regularise its short waves (the Laplace
pressure gamma kappa and a bending skin's B_s d^4/dx^4 in the faces' normal traction), and
``linear.modes: n`` adds the amplification of every mode number 1..n (the group ``modes``,
``/summary/fastest_mode``: the wavelength the layer selects).

Model ``fem``: the full growing-Maxwell model of the layer on a Gmsh mesh that follows
the layer (:mod:`.layer_fem`), from the same ``wrinkle:`` parameters, with
``perturbation`` (the initial midline amplitude over a0), ``mesh`` (cells along and
across, how the nodes move) and ``fem`` (the discretisation,
:mod:`viscogrow.scenes.fem_study`); the same
``/summary`` keys, Y_k measured from the faces of the mesh, and beside them both
reduced models at the same parameters (``max_amplitude_reduced``, ``_derived``, and
their Y_k(t)/Y_k(0) as ``amplitude_reduced``, ``amplitude_derived``).
"""

from __future__ import annotations

import math
from dataclasses import asdict
from typing import ClassVar, Literal

import numpy as np
from pydantic import Field, model_validator

from ...figures import finish_legend, new_figure, save_figure, weissenberg_label
from ...runs import RunContext, RunResult
from ...schema import NonNegativeNumber, PositiveNumber, nonlinear_law, unused_key
from ...schema import Section as _Base
from ..fem_options import FEMOptions, default, material_rule

NAME = "wrinkle"
DESCRIPTION = "layer between frictionless walls: wrinkle amplitude peaks at g*tau ~ 1"
MODELS = {
    "reduced": "the SI's m_xx, m_yy, Y_k ODE system (linear in the amplitude)",
    "derived": "the same ODEs as derived from the constitutive law (slender layer)",
    "linear": "the full layer linearised about its thickening state (Chebyshev, Radau)",
    "fem": "the full model on a Gmsh mesh moving with the layer (DOLFINx, PETSc Newton)",
}
DEFAULT_MODEL = "reduced"
MESH_MODELS = ("fem",)


class LayerMeshSection(_Base):
    """``wrinkle.mesh:`` the structured layer mesh, ``cells_along`` x ``cells_across``
    squares of two triangles (flat at first: they stretch across as the layer thickens),
    how its nodes move: ``lagrangian`` (with the material) or ``graph`` (keeping
    their x, the faces moving as material surfaces: :mod:`viscogrow.fem.mesh_motion`), and
    how that motion is solved: ``newton`` (inside Newton, its share in the Jacobian) or
    ``fixed_point`` (a fixed point of the nodes' velocities around each Newton solve)."""

    cells_along: int = Field(40, ge=1)
    """cells along the layer"""
    cells_across: int = Field(4, ge=1)
    """cells across it"""
    motion: Literal["lagrangian", "graph"] = "graph"
    """how the nodes move: with the material, or along y between the faces"""
    solver: Literal["newton", "fixed_point"] = "newton"
    """how the motion is solved: inside Newton, or by a fixed point around it"""


class LinearSection(_Base):
    """``wrinkle.linear:`` the linear theory's discretisation and spectrum: ``nodes``, the
    (odd) number N of Chebyshev intervals across the thickness (its (N + 1)/2 nodes on one
    side of the midline carry the sinuous family; default: enough for the run's largest
    k a, :func:`viscogrow.reduced.layer_linear.default_nodes`); its steps are controlled to
    ``wrinkle.rtol`` within each ``time.dt``. ``modes``: also the amplification of every
    mode number 1..modes (0: only the imposed one)."""

    nodes: int | None = Field(None, ge=3)
    """odd number of Chebyshev intervals across the thickness"""
    modes: int = Field(0, ge=0)
    """also the amplification of every mode number 1..modes"""

    @model_validator(mode="after")
    def _odd(self) -> LinearSection:
        if self.nodes is not None and self.nodes % 2 == 0:
            raise ValueError(
                f"nodes: expected an odd number (no node on the midline), got {self.nodes}"
            )
        return self


class LayerFEMOptions(FEMOptions):
    """``wrinkle.fem:`` the shared FEM options; the layer writes its fields every 10 steps
    and stops Newton at an error estimate of 1e-7 |w|, far below its time error
    (docs/findings/layer-fem.md measures both)."""

    xdmf_every: int = default("xdmf_every", 10)
    newton_tolerance: float = default("newton_tolerance", 1e-7)


class Section(_Base):
    """``wrinkle:`` section; unset keys take the defaults of
    :class:`viscogrow.reduced.wrinkle.WrinkleParameters` (recorded in results.h5).
    ``perturbation``, ``mesh`` and ``fem`` are the FEM's: the initial midline amplitude
    eps / a0, the mesh, the discretisation (``fem.drag``: a substrate drag, 0); the ODE
    levels, linear in the amplitude, accept and do not need them, so that one study runs
    at every level (``--set model=reduced``)."""

    thickness: PositiveNumber | None = None  # a(0), half-thickness of the layer
    wall_separation: PositiveNumber | None = None  # L
    mode_number: int | None = None  # n, k = pi n / L (default 1)
    wavenumber: PositiveNumber | None = None  # k directly, instead of mode_number
    drag: PositiveNumber | None = None  # chi, friction with the surrounding medium
    initial_amplitude: PositiveNumber | None = None  # Y_k(0)
    rtol: PositiveNumber = 1e-9  # relative tolerance of the stiff ODE integrator (all models)
    surface_tension: NonNegativeNumber = 0.0  # gamma: Laplace pressure gamma kappa (linear, fem)
    skin_bending: NonNegativeNumber = 0.0  # B_s: a bending skin on each face (linear)
    perturbation: NonNegativeNumber = 1e-3  # FEM: Y(x, 0) = perturbation a0 cos(k x)
    # FEM: which modes the perturbation seeds: the imposed one, or every m = 1..cells_along/2
    # (each with the amplitude perturbation a0: the mode that dominates is the one selected)
    seed: Literal["imposed", "all"] = "imposed"
    mesh: LayerMeshSection = Field(default_factory=LayerMeshSection)
    """FEM: the layer's mesh"""
    fem: LayerFEMOptions = Field(default_factory=LayerFEMOptions)
    """FEM: the discretisation (the shared FEM options; fem.drag: a substrate drag)"""
    linear: LinearSection = Field(default_factory=LinearSection)
    """linear: the Chebyshev discretisation and the spectrum"""

    REDUCED_ONLY: ClassVar = {
        "wrinkle.initial_amplitude": "the FEM starts from wrinkle.perturbation times the thickness"
    }
    # what each model level cannot honour (check): key -> what to run instead
    NOT_IN: ClassVar = {
        "reduced": {
            "wrinkle.surface_tension": "the slender ODEs have no surface tension (model "
            "linear or fem)",
            "wrinkle.skin_bending": "the slender ODEs have no bending skin (model linear)",
            "material.solvent_viscosity": "the wrinkle's m- and Y-equations have Maxwell "
            "modes only",
        },
        "linear": {
            "wrinkle.initial_amplitude": "the linear theory is in units of Y_k(0)",
        },
        "fem": {
            "wrinkle.skin_bending": "the FEM's faces carry no bending skin (model linear)",
        },
    }


def _parameters(config):
    from ...reduced.wrinkle import WrinkleParameters

    return WrinkleParameters(
        **config.wrinkle.model_dump(
            exclude_none=True,
            exclude={
                "rtol",
                "perturbation",
                "seed",
                "mesh",
                "fem",
                "linear",
                "surface_tension",
                "skin_bending",
            },
        )
    )


def check(config) -> tuple[str, str] | None:
    model = config.model or DEFAULT_MODEL
    # perturbation, mesh, fem and linear stay allowed at every level: the levels share one
    # study, so that --set model=reduced runs a FEM study's ODEs (amplitudes in units of Y_k(0))
    unused = unused_key(
        config,
        {**(Section.REDUCED_ONLY if model == "fem" else {}), **Section.NOT_IN[_family(model)]},
    )
    if not unused and model == "fem":
        unused = material_rule(config.wrinkle.fem, config.material.to_material(), "wrinkle.fem")
    if not unused and model != "fem":
        unused = nonlinear_law(
            config,
            "the linear theory and the m- and Y-equations are linear in the stress "
            "(model fem takes the laws)",
        )
    if unused:
        return unused
    if model == "linear" and config.wrinkle.fem.drag > 0:
        return "wrinkle.fem.drag", (
            "the linear theory's base state is the drag-free thickening layer; "
            f"expected 0, got {config.wrinkle.fem.drag:g}"
        )
    growth = config.growth.expression
    if not growth.is_constant or not growth.value() > 0:
        return (
            "growth.rate",
            f"the wrinkle model needs a uniform growth rate > 0, got {growth.source!r}",
        )
    if growth.value() * config.time.end > 12:
        # the bending stiffness grows as e^{3 g t}: the ODEs become too stiff to finish,
        # and the slender-layer model holds only to k a ~ 1 (g t ~ 2.3 by default)
        return "time.end", (
            f"expected g * end <= 12, got {growth.value() * config.time.end:g}; "
            "the maximum amplitude comes at g t ~ 2"
        )
    try:
        parameters = _parameters(config)
    except ValueError as err:
        key, _, message = str(err).partition(": ")
        return f"wrinkle.{key}", message or str(err)
    modes = parameters.k * parameters.wall_separation / math.pi
    if (config.model or DEFAULT_MODEL) == "fem" and abs(modes - round(modes)) > 1e-9:
        return "wrinkle.wavenumber", (
            f"the FEM layer's modes are cos(pi n x / L): expected a "
            f"multiple of pi/L = {math.pi / parameters.wall_separation:g}, "
            f"got {parameters.k:g}"
        )
    return None


def _family(model: str) -> str:
    """The key of Section.NOT_IN for a model level (the two ODE systems share one)."""
    return model if model in ("linear", "fem") else "reduced"


def run(config, model: str, context: RunContext) -> RunResult:
    parameters = _parameters(config)
    if model == "fem":
        from .layer_fem import run_layer

        result = run_layer(config, parameters, context)
    elif model == "linear":
        result = _run_linear(config, parameters)
    else:
        result = _run_reduced(config, parameters, SYSTEM[model])
    material = config.material.to_material()
    if len(material.modes) == 1:
        result.summary["weissenberg"] = material.modes[0].weissenberg(
            config.growth.expression.value()
        )
    result.attrs.update({f"wrinkle_{k}": v for k, v in asdict(parameters).items()})
    return result


SYSTEM = {"reduced": "printed", "derived": "derived"}  # model level -> integrate_wrinkle's


def reduced_solution(config, parameters, system: str) -> dict[str, np.ndarray]:
    """The ODEs of ``system`` at the config's parameters, sampled every ``time.dt``."""
    from ...reduced.wrinkle import integrate_wrinkle

    n_output = int(round(config.time.end / config.time.dt)) + 1
    solution = integrate_wrinkle(
        parameters,
        config.material.to_material(),
        config.growth.expression.value(),
        config.time.end,
        n_output=n_output,
        rtol=config.wrinkle.rtol,
        system=system,
    )
    return {name: np.asarray(values) for name, values in solution.items()}


def linear_solution(config, parameters, wavenumber: float | None = None) -> dict:
    """The linear theory (:mod:`viscogrow.reduced.layer_linear`) at the config's parameters
    (at ``wavenumber`` instead of the config's k if given), one step per ``time.dt``."""
    from ...reduced.channel import output_times
    from ...reduced.layer_linear import integrate_layer

    section = config.wrinkle
    return integrate_layer(
        parameters.thickness,
        parameters.k if wavenumber is None else wavenumber,
        parameters.drag,
        config.material.to_material(),
        config.growth.expression.value(),
        output_times(config.time.end, config.time.dt),
        nodes=section.linear.nodes,
        surface_tension=section.surface_tension,
        skin_bending=section.skin_bending,
        rtol=section.rtol,
    )


def _run_linear(config, parameters) -> RunResult:
    """``model: linear``: the imposed mode, and with ``linear.modes`` every mode number up to
    it (each from the same Y(0); the fastest at the end is the one a layer seeded evenly
    across the modes would show)."""
    series = linear_solution(config, parameters)
    result = RunResult(series, amplitude_summary(series["t"], series["amplitude"]))
    count = config.wrinkle.linear.modes
    if count:
        numbers = np.arange(1, count + 1)
        runs = [
            linear_solution(config, parameters, math.pi * n / parameters.wall_separation)
            for n in numbers
        ]
        logs = np.array([run["log_amplitude"] for run in runs]).T
        fastest = int(np.argmax(logs[-1]))
        result.groups["modes"] = {
            "t": series["t"],
            "mode_number": numbers,
            "amplitude": np.array([run["amplitude"] for run in runs]).T,
            "log_amplitude": logs,
        }
        result.summary.update(
            fastest_mode=int(numbers[fastest]),
            fastest_mode_log_amplitude=float(logs[-1, fastest]),
        )
    return result


def amplitude_summary(t: np.ndarray, amplitude: np.ndarray) -> dict[str, float]:
    """max_amplitude (largest |Y_k|/Y_k(0)), time_of_max and amplitude_final."""
    peak = int(np.argmax(np.abs(amplitude)))
    return {
        "max_amplitude": float(amplitude[peak]),
        "time_of_max": float(t[peak]),
        "amplitude_final": float(amplitude[-1]),
    }


def _run_reduced(config, parameters, system: str) -> RunResult:
    series = reduced_solution(config, parameters, system)
    return RunResult(series, amplitude_summary(series["t"], series["amplitude"]))


# the FEM run's companions in wrinkle.png: (series key, line style, what it is)
COMPANIONS = (
    ("amplitude_linear", "-.", "linear theory"),
    ("amplitude_reduced", "--", "printed ODEs"),
    ("amplitude_derived", ":", "derived ODEs"),
)


def figures(study, runs, folder) -> None:
    """wrinkle.png: Y_k(t)/Y_k(0) of every run (a FEM run beside its linear theory and the
    two slender ODEs, their k a -> 0 limit), and max_t Y_k against g tau (the FEM's beside
    its linear theory's); layer.png for a FEM study."""
    fig, (curves, peaks) = new_figure(2)
    points, linear_points = [], []
    for run, (swept, result) in zip(study.runs, runs, strict=False):
        series = result.timeseries
        if "t" not in series or "amplitude" not in series:
            continue
        g = run.config.growth.expression.value()
        (line,) = curves.plot(
            g * series["t"], series["amplitude"], label=weissenberg_label(swept, run.config)
        )
        for key, style, _ in COMPANIONS:
            if key in series:  # the FEM's run carries them
                curves.plot(g * series["t"], series[key], style, color=line.get_color())
        if "weissenberg" in result.summary:
            points.append((result.summary["weissenberg"], abs(result.summary["max_amplitude"])))
            if "max_amplitude_linear" in result.summary:
                linear_points.append(
                    (result.summary["weissenberg"], result.summary["max_amplitude_linear"])
                )
    if study.model == "fem":
        shown = ", ".join(f"{name} ({style})" for _, style, name in COMPANIONS)
        title = f"wrinkle amplitude: FEM (solid), {shown}"
    else:
        title = f"wrinkle amplitude ({study.model})"
    curves.set(xlabel="g t", ylabel="Y_k(t) / Y_k(0)", title=title, yscale="log")
    finish_legend(curves)
    for values, style, label in ((points, "o-", study.model), (linear_points, "s-.", "linear")):
        if values:
            values.sort()
            peaks.plot(*zip(*values, strict=False), style, label=label)
    peaks.set(
        xlabel="gτ",
        ylabel="max_t Y_k / Y_k(0)",
        xscale="log",
        yscale="log",
        title="the largest wrinkle against gτ",
    )
    if linear_points:
        finish_legend(peaks)
    save_figure(fig, folder / "wrinkle.png")
    shaped = [
        (swept, result)
        for (swept, result), run in zip(runs, study.runs, strict=False)
        if "shape" in result.groups and len(result.groups["shape"]["t"])
    ]
    if shaped:
        _layer_figure(study, *shaped[len(shaped) // 2], folder)


def _layer_figure(study, swept, result, folder) -> None:
    """layer.png: the FEM layer's faces at a few times (to scale), and its midline
    (the faces' mean) in units of the initial amplitude."""
    shape = result.groups["shape"]
    epsilon = result.summary.get("initial_amplitude") or 1.0
    fig, (outline, midline) = new_figure(2)
    for j, t in enumerate(shape["t"]):
        (line,) = outline.plot(shape["top_x"][j], shape["top_y"][j], label=f"t = {t:.3g}")
        outline.plot(shape["bottom_x"][j], shape["bottom_y"][j], color=line.get_color())
        x = shape["top_x"][j]
        middle = 0.5 * (
            shape["top_y"][j] + np.interp(x, shape["bottom_x"][j], shape["bottom_y"][j])
        )
        midline.plot(x, middle / epsilon, color=line.get_color())
    outline.set(xlabel="x", ylabel="y", title="the layer's faces", aspect="equal")
    finish_legend(outline)
    midline.set(xlabel="x", ylabel="Y(x, t) / Y_k(0)", title="midline")
    save_figure(fig, folder / "layer.png")


def headline(config, result: RunResult) -> tuple[str, float, None]:
    """max_t Y_k / Y_k(0): no closed form, converged against the finest rung."""
    return "max_t Y_k", float(result.summary["max_amplitude"]), None
