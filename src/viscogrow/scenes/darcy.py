"""A pore as a channel of width 2L with Navier-slip walls (SI, "Viscoelastic
Growing Matter in a Channel"): Darcy's law <v> = -k grad p.

Model ``exact``: the growing Stokes fluid (the tau -> 0 limit) has exact
profiles v_x(x), v_y(x, y), p(x, y) (derived in :mod:`viscogrow.reference`; the
SI's printed ones hold only for xi -> inf). The permeability is measured from
them, the cross-section mean of v_y over -dp/dy, for the non-growing and the
growing fluid: both equal k0 = L/xi + L^2/(3 eta). Beside it the paper's
first-order viscoelastic prediction k/k0(g tau), eq. ``darcy-visc`` in the
ratio form of DESIGN.md, is drawn and labelled as such.
"""
from __future__ import annotations

import math

import numpy as np

from ..config import NonNegativeNumber, PositiveNumber, Section as _Base
from ..outputs import RunContext, RunResult, finish_legend, new_figure, save_figure

NAME = "darcy"
DESCRIPTION = "Navier-slip pore: growing Stokes permeability = k0; paper's first-order g*tau rise"
MODELS = {"exact": "closed-form growing Stokes profiles + the paper's first-order k/k0(g tau)"}
DEFAULT_MODEL = "exact"


class Section(_Base):
    """``darcy:`` section.

    half_width: L; slip: Navier coefficient xi (.inf = no-slip); mean_inflow: v0,
    the mean axial velocity at y = 0; points: samples across the pore;
    weissenberg_max: right end of the first-order curve (the paper's expansion
    breaks down near g tau ~ 0.4).
    """

    half_width: PositiveNumber = 1.0
    slip: float = math.inf
    mean_inflow: NonNegativeNumber = 1.0
    points: int = 101
    weissenberg_max: PositiveNumber = 0.35


def check(config) -> tuple[str, str] | None:
    section = config.darcy
    if not section.slip > 0:
        return "darcy.slip", f"expected a number > 0 or .inf (no-slip), got {section.slip!r}"
    if section.points < 3:
        return "darcy.points", f"expected an integer >= 3, got {section.points}"
    if not config.growth.expression.is_constant:
        return "growth.rate", "the darcy scene needs a uniform growth rate (a number)"
    if len(config.material.to_material().modes) != 1:
        return "material.modes", "the darcy scene models one Maxwell mode"
    if math.isinf(config.material.to_material().modes[0].viscosity):
        return "material.tau", "the growing Stokes limit needs a finite viscosity eta = mu tau"
    return None


def _permeability(x: np.ndarray, flow, y: float) -> float:
    """k = <v_y>(y) / (-dp/dy)(y) from the profiles: Gauss mean, central difference."""
    nodes, weights = np.polynomial.legendre.leggauss(12)
    half_width = x[-1]
    mean_v = 0.5 * float(np.sum(weights * flow(half_width * nodes, y)[1]))
    h = 1e-3 * max(half_width, 1.0)
    dpdy = (flow(np.array([0.0]), y + h)[2][0] - flow(np.array([0.0]), y - h)[2][0]) / (2 * h)
    return mean_v / -dpdy


def run(config, model: str, context: RunContext) -> RunResult:
    from ..reference import (darcy_first_order_ratio, darcy_permeability,
                             navier_slip_channel_flow)

    section = config.darcy
    mode = config.material.to_material().modes[0]
    eta, L, slip, v0 = mode.viscosity, section.half_width, section.slip, section.mean_inflow
    g = config.growth.expression.value()
    x = np.linspace(-L, L, section.points)

    def flow(growth):
        return lambda xs, y: navier_slip_channel_flow(xs, y, L, eta, slip, growth, v0)

    k0 = darcy_permeability(L, eta, slip)
    k_viscous = _permeability(x, flow(0.0), 0.0)
    k_growing = _permeability(x, flow(g), 0.5 * L)
    vx, vy, p = navier_slip_channel_flow(x, 0.0, L, eta, slip, g, v0)
    weissenberg = mode.weissenberg(g)
    curve = np.linspace(0.0, section.weissenberg_max, 200)
    summary = {"k0": k0, "k_viscous": k_viscous, "k_growing_viscous": k_growing,
               "k_growing_viscous_relative_error": abs(k_growing / k0 - 1),
               "k_viscous_relative_error": abs(k_viscous / k0 - 1),
               "weissenberg": weissenberg,
               "k_ratio_first_order": float(darcy_first_order_ratio(weissenberg, L, eta, slip))}
    groups = {"profiles": {"x": x, "v_x": vx, "v_y": vy, "p": p,
                           "v_y_nongrowing": flow(0.0)(x, 0.0)[1]},
              "first_order": {"weissenberg": curve,
                              "k_ratio": darcy_first_order_ratio(curve, L, eta, slip)}}
    return RunResult(summary=summary, groups=groups,
                     attrs={"profiles_note": "profiles at y = 0; v0 = mean axial velocity at y = 0"})


def figures(study, runs, folder) -> None:
    fig, (axial, transverse, ratio) = new_figure(3, width=4.2)
    for run, (_, result) in zip(study.runs, runs):
        if "profiles" not in result.groups:
            continue
        prof, g = result.groups["profiles"], run.config.growth.expression.value()
        axial.plot(prof["x"], prof["v_y"], label=f"g = {g:g}")
        transverse.plot(prof["x"], prof["v_x"], label=f"g = {g:g}")
        ratio.plot(0.0, result.summary["k_growing_viscous"] / result.summary["k0"], "ko")
    if runs and "first_order" in runs[0][1].groups:
        curve = runs[0][1].groups["first_order"]
        ratio.plot(curve["weissenberg"], curve["k_ratio"], "C3-",
                   label="paper's first-order prediction, eq. darcy-visc")
    ratio.plot([], [], "ko", label="growing Stokes (exact): k = k0")
    axial.set(xlabel="x", ylabel="v_y(x, y = 0)", title="axial velocity (any g at y = 0)")
    transverse.set(xlabel="x", ylabel="v_x(x)", title="inflow from the walls, v_x = g h(x)")
    ratio.set(xlabel="gτ", ylabel="k / k0", title="pore permeability")
    for axes in (axial, transverse, ratio):
        finish_legend(axes)
    save_figure(fig, folder / "permeability.png")


def headline(config, result: RunResult) -> tuple[str, float, float]:
    """The growing fluid's measured permeability, exactly k0."""
    return "k (growing Stokes)", float(result.summary["k_growing_viscous"]), float(result.summary["k0"])
