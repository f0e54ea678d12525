"""Growth in a channel with frictionless walls (paper, main text).

The walls block growth along x (v_x = 0), growth along y is free: v = (0, g y).
In that flow the excess stress of eq. ``const-viscoel-grow`` is uniform and its
two normal components obey two linear ODEs; the stress on the walls,
sigma_xx = S_xx - S_yy (the multiplier p set by sigma_yy = 0 along the free
axis), stays bounded for g tau < 1 and grows as exp((g tau - 1) t / tau)
above. Models:

- ``reduced``: the two ODEs integrated numerically, compared with the closed form;
- ``fem``: the full model on a Gmsh channel (DOLFINx), see :mod:`viscogrow.fem`.
"""
from __future__ import annotations

import numpy as np

from ..config import Section as _Base
from ..outputs import RunContext, RunResult, new_figure, save_figure, weissenberg_label

NAME = "channel"
DESCRIPTION = "frictionless channel: stress bounded below g*tau = 1, exponential above"
MODELS = {"reduced": "two stress ODEs (exact model of this flow), checked against the closed form"}
DEFAULT_MODEL = "reduced"


class Section(_Base):
    """``channel:`` section. ``rtol``: relative tolerance of the ODE integrator."""

    rtol: float = 1e-10


def check(config) -> tuple[str, str] | None:
    growth = config.growth.expression
    if growth.variables - {"t"}:
        return "growth.rate", ("the reduced channel is uniform in space: expected a number or "
                               f"an expression of t only, got {growth.source!r}")
    if not 0 < config.channel.rtol < 1:
        return "channel.rtol", f"expected a number in (0, 1), got {config.channel.rtol!r}"
    return None


def run(config, model: str, context: RunContext) -> RunResult:
    from ..reduced.channel import integrate_channel
    from ..reference import (channel_growth_exponent, channel_sigma_xx,
                             channel_stationary_sigma_xx)

    material = config.material.to_material()
    growth = config.growth.expression
    rate = growth.value() if growth.is_constant else (lambda t: float(growth(t=t)))
    solution = integrate_channel(material, rate, config.time.end, config.time.dt,
                                 rtol=config.channel.rtol)
    t = solution["t"]
    series = {"t": t, "sigma_xx": solution["sigma_xx"], "sigma_yy": np.zeros_like(t),
              "S_xx": solution["S_xx"], "S_yy": solution["S_yy"]}
    summary = {"sigma_xx_final": series["sigma_xx"][-1]}
    if growth.is_constant:
        g = growth.value()
        exact = channel_sigma_xx(t, g, material)
        series["sigma_xx_exact"] = exact
        scale = np.maximum(np.abs(exact), np.finfo(float).tiny)
        summary["max_relative_error"] = float(np.max(np.abs(series["sigma_xx"] - exact) / scale)[()]
                                              if t.size > 1 else 0.0)
        summary["stationary_sigma_xx"] = float(channel_stationary_sigma_xx(g, material))
        if len(material.modes) == 1:
            mode = material.modes[0]
            summary["weissenberg"] = mode.weissenberg(g)
            summary["growth_exponent_exact"] = float(channel_growth_exponent(g, mode))
            summary["growth_exponent_measured"] = _late_exponent(t, series["sigma_xx"])
    return RunResult(series, summary)


def _late_exponent(t: np.ndarray, sigma: np.ndarray) -> float:
    """d log|sigma| / dt over the last quarter of the run (the rate above g tau = 1)."""
    late = t >= t[0] + 0.75 * (t[-1] - t[0])
    magnitude = np.abs(sigma[late])
    if late.sum() < 2 or np.any(magnitude <= 0) or not np.all(np.isfinite(magnitude)):
        return float("nan")
    return float(np.polyfit(t[late], np.log(magnitude), 1)[0])


def figures(study, runs, folder) -> None:
    """sigma_xx(t) per run; over a sweep, the stationary value and the exponent vs g tau."""
    fig, (curves,) = new_figure()
    for run, (swept, result) in zip(study.runs, runs):
        if "t" not in result.timeseries:
            continue
        series = result.timeseries
        line, = curves.plot(series["t"], -series["sigma_xx"], label=weissenberg_label(swept, run.config))
        if "sigma_xx_exact" in series:
            curves.plot(series["t"][::max(1, len(series["t"]) // 25)],
                        -series["sigma_xx_exact"][::max(1, len(series["t"]) // 25)],
                        "o", ms=3, mfc="none", color=line.get_color())
    curves.set(xlabel="t", ylabel="−σ_xx (wall compression)", yscale="log",
               title="channel: σ_xx(t), lines ODE, circles closed form")
    curves.legend(fontsize=7)
    save_figure(fig, folder / "sigma_xx.png")

    points = [(r.summary["weissenberg"], r) for _, r in runs if "weissenberg" in r.summary]
    if len(points) < 2:
        return
    from ..reference import channel_stationary_sigma_xx

    material = study.runs[0].config.material.to_material()
    fig, (stationary, exponent) = new_figure(2)
    gtau = np.linspace(0.0, 0.97, 200)
    tau = material.modes[0].relaxation_time
    stationary.plot(gtau, [-channel_stationary_sigma_xx(w / tau, material) for w in gtau], "k-",
                    label="closed form")
    below = [(w, -r.summary["sigma_xx_final"]) for w, r in points if w < 1]
    if below:
        stationary.plot(*zip(*below), "o", label="ODE at t = end")
    stationary.axvline(1.0, color="grey", ls=":")
    stationary.set(xlabel="gτ", ylabel="−σ_xx stationary / μ", yscale="log",
                   title="bounded below gτ = 1")
    stationary.legend(fontsize=7)
    above = [(w, r.summary["growth_exponent_measured"] * tau) for w, r in points if w > 1]
    grid = np.linspace(1.0, max([w for w, _ in points] + [2.0]), 50)
    exponent.plot(grid, grid - 1.0, "k-", label="(gτ − 1)/τ")
    if above:
        exponent.plot(*zip(*above), "o", label="ODE, late-time slope")
    exponent.set(xlabel="gτ", ylabel="growth exponent × τ", title="exponential above gτ = 1")
    exponent.legend(fontsize=7)
    save_figure(fig, folder / "transition.png")
