"""A growing viscoelastic beam with pinned ends (paper Sec. II, SI "Unidirectionally
growing beam"): theta(s, t) in the initial arclength s in [0, L0].

Models:

- ``small-angle`` (SI ``sec:small-angle``): theta = A(t) cos(pi s / L0) with
  A = 2 sqrt(1 - e^{-g t}) (eq. ``sa-amplitude``), independent of g tau, and the
  load F(t) by quadrature of eq. ``sa-force-full``, beside its elastic limit
  (the Euler load -I pi^2 / L(t)^2) and its viscous limit. Valid for g t << 1.
"""
from __future__ import annotations

import numpy as np

from ..config import PositiveNumber, Section as _Base
from ..outputs import RunResult, new_figure, save_figure, weissenberg_label

NAME = "beam"
DESCRIPTION = "pinned growing beam: snaps and a tip-angle staircase at g*tau ~ 1 (Fig. 1)"
MODELS = {"small-angle": "A(t) = 2 sqrt(1 - e^{-gt}) and the load by quadrature (g t << 1)"}
DEFAULT_MODEL = "small-angle"


class Section(_Base):
    """``beam:`` section. length: L0; bending_modulus: I (mu absorbed, eq. ``bending-modulus``)."""

    length: PositiveNumber = 1.0
    bending_modulus: PositiveNumber = 1.0


def check(config) -> tuple[str, str] | None:
    growth = config.growth.expression
    if not growth.is_constant or not growth.value() > 0:
        return "growth.rate", f"the beam needs a uniform growth rate > 0, got {growth.source!r}"
    if len(config.material.to_material().modes) != 1:
        return "material.modes", "the beam models one Maxwell mode"
    return None


def run(config, model: str, progress, comm) -> RunResult:
    from ..reference import (euler_load, small_angle_amplitude, small_angle_load,
                             small_angle_viscous_load)

    section = config.beam
    mode = config.material.to_material().modes[0]
    g = config.growth.expression.value()
    t = np.arange(0.0, config.time.end + 0.5 * config.time.dt, config.time.dt)[1:]
    arguments = (g, mode.relaxation_time, section.bending_modulus, section.length)
    series = {"t": t, "amplitude": small_angle_amplitude(t, g),
              "length_ratio": np.exp(g * t),
              "load": small_angle_load(t, *arguments),
              "load_elastic_limit": euler_load(t, g, section.bending_modulus, section.length),
              "load_viscous_limit": small_angle_viscous_load(t, *arguments)}
    progress(1.0)
    return RunResult(series, {"weissenberg": mode.weissenberg(g),
                              "amplitude_final": series["amplitude"][-1],
                              "load_final": series["load"][-1]})


def figures(study, runs, folder) -> None:
    fig, (amplitude, load) = new_figure(2)
    for run, (swept, result) in zip(study.runs, runs):
        series = result.timeseries
        if "t" not in series:
            continue
        label = weissenberg_label(swept, run.config)
        amplitude.plot(series["length_ratio"], series["amplitude"], label=label)
        line, = load.plot(series["t"], -series["load"], label=label)
    if runs and "t" in runs[0][1].timeseries:
        series = runs[0][1].timeseries
        load.plot(series["t"], -series["load_elastic_limit"], "k--", label="Euler load (elastic)")
    amplitude.set(xlabel="L / L0", ylabel="A = 2√(1 − e^{−gt})", title="small-angle shape (any gτ)")
    load.set(xlabel="t", ylabel="−F (compression)", yscale="log", title="small-angle load")
    amplitude.legend(fontsize=7)
    load.legend(fontsize=7)
    save_figure(fig, folder / "small_angle.png")
