"""The config schema's building blocks: checked number types, the strict ``Section``
base, and the sections every study has (material, growth, time, output, converge).

Scenes declare their own sections from these (``viscogrow.scenes``); ``config``
assembles them into the study's schema. Nothing here imports a scene, so the
imports run one way: config -> scenes -> schema.
"""

from __future__ import annotations

import math
from pathlib import Path
from typing import Annotated, Any, Literal

from pydantic import AfterValidator, BaseModel, ConfigDict, Field, ValidationInfo, model_validator

from .expressions import Expression, ExpressionError
from .material import LAWS, Material, MaxwellMode


class ConfigError(Exception):
    """A bad study: ``str(err)`` is the one-line message the CLI prints."""

    def __init__(self, source: str, key: str, message: str, line: int | None = None):
        self.source, self.key, self.message, self.line = source, key, message, line
        where = f"{source}:{line}" if line else source
        super().__init__(f"{where}: {key}: {message}" if key else f"{where}: {message}")


# --------------------------------------------------------------------------- types
def _not_nan(value: float) -> float:
    if math.isnan(value):
        raise ValueError("expected a number, got NaN")
    return value


def _positive(value: float) -> float:
    if not value > 0:
        raise ValueError(f"expected a number > 0, got {value:g}")
    return value


def _non_negative(value: float) -> float:
    if not value >= 0:
        raise ValueError(f"expected a number >= 0, got {value:g}")
    return value


def _finite(value: float) -> float:
    if math.isinf(value):
        raise ValueError("expected a finite number, got inf")
    return value


def _study_path(value: str, info: ValidationInfo) -> str:
    """A file named in a study: relative paths are taken beside the study file (the
    validation context's ``base``), or in the working folder if only there it exists."""
    path = Path(value).expanduser()
    base = (info.context or {}).get("base")
    if not path.is_absolute() and base is not None:
        beside = Path(base) / path
        if beside.exists() or not path.exists():
            path = beside
    return str(path)


Number = Annotated[float, AfterValidator(_not_nan)]
StudyPath = Annotated[str, AfterValidator(_study_path)]
FiniteNumber = Annotated[Number, AfterValidator(_finite)]
PositiveNumber = Annotated[FiniteNumber, AfterValidator(_positive)]
NonNegativeNumber = Annotated[FiniteNumber, AfterValidator(_non_negative)]
RelaxationTime = Annotated[Number, AfterValidator(_non_negative)]  # .inf is legal: elastic


class Section(BaseModel):
    """Base of every config section: unknown keys and silent type coercion are errors."""

    model_config = ConfigDict(extra="forbid", strict=True, frozen=True)


def given(section: BaseModel, path: str) -> bool:
    """Whether the study itself set the dotted key ``path`` below ``section`` (a
    default is not given)."""
    node = section
    for part in path.split("."):
        if not isinstance(node, BaseModel) or part not in node.model_fields_set:
            return False
        node = getattr(node, part)
    return True


def unused_key(config, keys: dict[str, str]) -> tuple[str, str] | None:
    """(key, message) for the first of ``keys`` (dotted path -> what the run does
    instead) that the study set: a key a run would ignore is an error, never dropped."""
    for key, instead in keys.items():
        if given(config, key):
            return key, f"not used here: {instead}"
    return None


# --------------------------------------------------------------------------- common sections
def _mobility(value: float) -> float:
    if not 0 <= value <= 0.5:
        raise ValueError(f"expected a number in [0, 1/2] (the Giesekus mobility), got {value:g}")
    return value


def _extensibility(value: float) -> float:
    if not value > 3:
        raise ValueError(
            f"expected a number > 3 (L^2: the rest state tr C = D <= 3 must be "
            f"extensible), got {value:g}"
        )
    return value


Mobility = Annotated[FiniteNumber, AfterValidator(_mobility)]
Extensibility = Annotated[FiniteNumber, AfterValidator(_extensibility)]
LawName = Literal[tuple(LAWS)]
# each law's parameters (the keys of its material.Law) and the default of each
LAW_PARAMETERS = {
    "oldroyd_b": {},
    "giesekus": {"alpha": None},
    "ptt": {"epsilon": None, "ptt_form": "linear"},
    "fene_p": {"extensibility": None},
}
PARAMETER_MEANINGS = {
    "alpha": "the mobility, 0 <= alpha <= 1/2",
    "epsilon": "the extensibility parameter, >= 0",
    "ptt_form": "linear or exponential",
    "extensibility": "L^2 > 3",
}
MODE_KEYS = ("mu", "tau", "eta", "law", *PARAMETER_MEANINGS)


class ModeConfig(Section):
    """One Maxwell mode: any two of mu (modulus), tau (relaxation time), eta = mu tau,
    and its constitutive ``law`` (:mod:`viscogrow.material`) with that law's parameters:
    ``giesekus`` takes ``alpha``, ``ptt`` ``epsilon`` and ``ptt_form`` (default linear),
    ``fene_p`` ``extensibility`` (L^2); ``oldroyd_b`` (the default) none."""

    mu: PositiveNumber | None = None
    """the shear modulus mu (stress)"""
    tau: RelaxationTime | None = None
    """the relaxation time tau; 0: viscous (give eta), .inf: elastic (give mu)"""
    eta: PositiveNumber | None = None
    """the viscosity eta = mu tau (stress x time)"""
    law: LawName = "oldroyd_b"
    """the constitutive law: oldroyd_b, giesekus, ptt or fene_p"""
    alpha: Mobility | None = None
    """giesekus: the mobility alpha, 0 <= alpha <= 1/2"""
    epsilon: NonNegativeNumber | None = None
    """ptt: the extensibility parameter epsilon"""
    ptt_form: Literal["linear", "exponential"] | None = None
    """ptt: the linear or the exponential form (default linear)"""
    extensibility: Extensibility | None = None
    """fene_p: the extensibility L^2 > 3"""

    @model_validator(mode="after")
    def _two_of_three(self) -> ModeConfig:
        given = [k for k in ("mu", "tau", "eta") if getattr(self, k) is not None]
        if len(given) != 2:
            raise ValueError(
                f"expected exactly two of mu, tau, eta, got {', '.join(given) or 'none'}"
            )
        if self.tau == 0 and self.eta is None:
            raise ValueError("tau = 0 (viscous) needs eta, the viscosity")
        if self.tau is not None and math.isinf(self.tau) and self.mu is None:
            raise ValueError("tau = .inf (elastic) needs mu, the modulus")
        self._check_law()
        return self

    def _check_law(self) -> None:
        """A parameter of another law, or a missing one, is an error; so is a nonlinear
        law where its nonlinearity does nothing (docs/model-laws.md)."""
        takes = LAW_PARAMETERS[self.law]
        for key in PARAMETER_MEANINGS:
            if getattr(self, key) is not None and key not in takes:
                raise ValueError(
                    f"{key}: not a parameter of law {self.law} (it takes "
                    f"{', '.join(takes) or 'none'})"
                )
        for key, default in takes.items():
            if default is None and getattr(self, key) is None:
                raise ValueError(f"law {self.law} needs {key} ({PARAMETER_MEANINGS[key]})")
        tau = self.to_mode().relaxation_time
        if self.law != "oldroyd_b" and tau == 0:
            raise ValueError(
                f"law {self.law}: tau = 0 is the viscous mode, Newtonian whatever the law "
                "(its parameters would do nothing); expected law oldroyd_b"
            )
        if self.law in ("giesekus", "ptt") and math.isinf(tau):
            raise ValueError(
                f"law {self.law}: tau = .inf relaxes nothing, so its nonlinear relaxation "
                "does nothing (the growing neo-Hookean solid); expected law oldroyd_b"
            )

    def to_mode(self) -> MaxwellMode:
        parameters = {
            key: default if getattr(self, key) is None else getattr(self, key)
            for key, default in LAW_PARAMETERS[self.law].items()
        }
        return MaxwellMode.from_parameters(
            mu=self.mu, tau=self.tau, eta=self.eta, law=LAWS[self.law](**parameters)
        )


class MaterialConfig(Section):
    """``{mu, tau}`` (or eta; with ``law`` and its parameters, :class:`ModeConfig`) for
    one mode, or ``modes: [...]``; default mu = 1, tau = 1, law oldroyd_b. A
    self-contained section: nothing in it refers to a scene."""

    mu: PositiveNumber | None = None
    """the one mode's shear modulus mu (stress)"""
    tau: RelaxationTime | None = None
    """its relaxation time tau; 0: viscous (give eta), .inf: elastic (give mu)"""
    eta: PositiveNumber | None = None
    """its viscosity eta = mu tau (stress x time)"""
    law: LawName = "oldroyd_b"
    """the constitutive law: oldroyd_b, giesekus, ptt or fene_p"""
    alpha: Mobility | None = None
    """giesekus: the mobility alpha, 0 <= alpha <= 1/2"""
    epsilon: NonNegativeNumber | None = None
    """ptt: the extensibility parameter epsilon"""
    ptt_form: Literal["linear", "exponential"] | None = None
    """ptt: the linear or the exponential form (default linear)"""
    extensibility: Extensibility | None = None
    """fene_p: the extensibility L^2 > 3"""
    modes: list[ModeConfig] | None = None
    """several Maxwell modes, each any two of mu, tau, eta; their stresses add"""
    solvent_viscosity: NonNegativeNumber = 0.0
    """a Newtonian solvent's viscosity eta_s beside the modes (Oldroyd-B)"""

    def _single(self) -> dict[str, Any]:
        """The single-mode keys the study set."""
        return {key: getattr(self, key) for key in MODE_KEYS if key in self.model_fields_set}

    @model_validator(mode="after")
    def _one_form(self) -> MaterialConfig:
        single = self._single()
        if single and self.modes is not None:
            raise ValueError(
                f"give either {', '.join(single)} or modes (each with its own law), not both"
            )
        if self.modes is not None and not self.modes:
            raise ValueError("modes: expected at least one mode")
        if single:
            self._single_mode()
        return self

    def _single_mode(self) -> ModeConfig:
        single = self._single()
        if not {"mu", "tau", "eta"} & set(single):  # a law alone: the default mode's
            single.update(mu=1.0, tau=1.0)
        return ModeConfig(**single)

    def to_material(self) -> Material:
        if self.modes is not None:
            modes = tuple(m.to_mode() for m in self.modes)
        elif self._single():
            modes = (self._single_mode().to_mode(),)
        else:
            modes = (MaxwellMode.from_parameters(mu=1.0, tau=1.0),)
        return Material(modes, self.solvent_viscosity)


def nonlinear_law(config, why: str) -> tuple[str, str] | None:
    """(key, message) naming the first mode of the study whose law is not oldroyd_b, for
    a model that has only the paper's law (``why``: what that model is)."""
    section = config.material
    if section.modes is None:
        if section.law != "oldroyd_b":
            return "material.law", f"expected oldroyd_b, got {section.law}: {why}"
        return None
    for k, mode in enumerate(section.modes):
        if mode.law != "oldroyd_b":
            return f"material.modes.{k}.law", f"expected oldroyd_b, got {mode.law}: {why}"
    return None


def _expression(value: Any) -> Any:
    try:
        Expression.parse(value)
    except ExpressionError as err:
        raise ValueError(str(err)) from None
    return value


class GrowthConfig(Section):
    """Volumetric growth rate g (1/time): a number or an expression of x, y, t."""

    rate: Annotated[Number | str, AfterValidator(_expression)] = 0.5
    """g: a number, or an expression of x, y, t such as 0.5*(1 + 0.1*sin(t))"""

    @property
    def expression(self) -> Expression:
        return Expression.parse(self.rate)


class TimeConfig(Section):
    """The time span of a time-dependent run (the steady scenes have none)."""

    end: PositiveNumber = 10.0
    """the end time T"""
    dt: PositiveNumber = 0.01
    """the output interval, and the step of the fixed-step models"""

    @model_validator(mode="after")
    def _dt_fits(self) -> TimeConfig:
        if self.dt > self.end:
            raise ValueError(f"dt = {self.dt:g} is larger than end = {self.end:g}")
        return self


class OutputConfig(Section):
    """Where a study writes its results."""

    dir: str | None = None
    """the results folder (--out overrides it); null: results/<scene>"""
    figures: bool = True
    """draw the scene's figures (PNG)"""
    snapshot_interval: NonNegativeNumber = 1.0
    """seconds between results.h5 snapshots while a sweep runs (0: after every run); a kill
    loses at most the runs of the last interval"""


class ConvergeConfig(Section):
    """``converge:`` the ladder of ``viscogrow converge`` (see viscogrow.converge):
    varied keys with their rungs (zipped), and the error to meet."""

    vary: dict[str, list[Number | int | str]] = Field(default_factory=dict)
    """key path -> its values, one per rung (several keys are zipped rung by rung)"""
    tol: PositiveNumber | None = None
    """the relative error to meet: the cheapest rung that meets it is named"""
