"""YAML study -> typed, validated configuration.

A study file has a common part and one section per scene::

    scene: channel          # which scene (``viscogrow list``)
    model: reduced          # fidelity level; each scene documents its levels and default
    material: {mu: 1.0, tau: 1.0}   # or modes: [{mu: .., tau: ..}, ...]; tau: 0 viscous, .inf elastic
    growth: {rate: 0.5}     # g: a number or an expression of x, y, t (parsed, never eval'd)
    time: {end: 40.0, dt: 0.01}
    output: {dir: results/channel}
    sweep: {growth.rate: [0.1, 0.5, 0.9]}   # optional: one run per value
    channel: {...}          # the scene's own section (defaults documented in its module)

Every mistake becomes one :class:`ConfigError` naming the file, the YAML line
where there is one, the key path and what was expected.
"""
from __future__ import annotations

import difflib
import itertools
import math
import re
from dataclasses import dataclass, field
from pathlib import Path
from typing import Annotated, Any, Optional, Union, get_args

import numpy as np
import yaml
from pydantic import (AfterValidator, BaseModel, ConfigDict, Field, ValidationError,
                      create_model, model_validator)

from .expressions import Expression, ExpressionError
from .material import Material, MaxwellMode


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


Number = Annotated[float, AfterValidator(_not_nan)]
FiniteNumber = Annotated[Number, AfterValidator(_finite)]
PositiveNumber = Annotated[FiniteNumber, AfterValidator(_positive)]
NonNegativeNumber = Annotated[FiniteNumber, AfterValidator(_non_negative)]
RelaxationTime = Annotated[Number, AfterValidator(_non_negative)]  # .inf is legal: elastic


class Section(BaseModel):
    """Base of every config section: unknown keys and silent type coercion are errors."""

    model_config = ConfigDict(extra="forbid", strict=True, frozen=True)


# --------------------------------------------------------------------------- common sections
class ModeConfig(Section):
    """One Maxwell mode: any two of mu (modulus), tau (relaxation time), eta = mu tau."""

    mu: Optional[PositiveNumber] = None
    tau: Optional[RelaxationTime] = None
    eta: Optional[PositiveNumber] = None

    @model_validator(mode="after")
    def _two_of_three(self) -> "ModeConfig":
        given = [k for k in ("mu", "tau", "eta") if getattr(self, k) is not None]
        if len(given) != 2:
            raise ValueError(f"expected exactly two of mu, tau, eta, got {', '.join(given) or 'none'}")
        if self.tau == 0 and self.eta is None:
            raise ValueError("tau = 0 (viscous) needs eta, the viscosity")
        if self.tau is not None and math.isinf(self.tau) and self.mu is None:
            raise ValueError("tau = .inf (elastic) needs mu, the modulus")
        return self

    def to_mode(self) -> MaxwellMode:
        return MaxwellMode.from_parameters(mu=self.mu, tau=self.tau, eta=self.eta)


class MaterialConfig(Section):
    """``{mu, tau}`` (or eta) for one mode, or ``modes: [...]``; default mu = 1, tau = 1."""

    mu: Optional[PositiveNumber] = None
    tau: Optional[RelaxationTime] = None
    eta: Optional[PositiveNumber] = None
    modes: Optional[list[ModeConfig]] = None
    solvent_viscosity: NonNegativeNumber = 0.0

    @model_validator(mode="after")
    def _one_form(self) -> "MaterialConfig":
        single = any(getattr(self, k) is not None for k in ("mu", "tau", "eta"))
        if single and self.modes is not None:
            raise ValueError("give either mu/tau/eta or modes, not both")
        if self.modes is not None and not self.modes:
            raise ValueError("modes: expected at least one mode")
        if single:
            ModeConfig(mu=self.mu, tau=self.tau, eta=self.eta)
        return self

    def to_material(self) -> Material:
        if self.modes is not None:
            modes = tuple(m.to_mode() for m in self.modes)
        elif any(getattr(self, k) is not None for k in ("mu", "tau", "eta")):
            modes = (ModeConfig(mu=self.mu, tau=self.tau, eta=self.eta).to_mode(),)
        else:
            modes = (MaxwellMode.from_parameters(mu=1.0, tau=1.0),)
        return Material(modes, self.solvent_viscosity)


def _expression(value: Any) -> Any:
    try:
        Expression.parse(value)
    except ExpressionError as err:
        raise ValueError(str(err)) from None
    return value


class GrowthConfig(Section):
    """Volumetric growth rate g (1/time): a number or an expression of x, y, t."""

    rate: Annotated[Union[Number, str], AfterValidator(_expression)] = 0.5

    @property
    def expression(self) -> Expression:
        return Expression.parse(self.rate)


class TimeConfig(Section):
    end: PositiveNumber = 10.0
    dt: PositiveNumber = 0.01

    @model_validator(mode="after")
    def _dt_fits(self) -> "TimeConfig":
        if self.dt > self.end:
            raise ValueError(f"dt = {self.dt:g} is larger than end = {self.end:g}")
        return self


class OutputConfig(Section):
    dir: Optional[str] = None  # default results/<scene>
    figures: bool = True


class ConvergeConfig(Section):
    """``converge:`` the ladder of ``viscogrow converge`` (see viscogrow.converge):
    varied keys with their rungs (zipped), and the error to meet."""

    vary: dict[str, list[Union[Number, int, str]]] = Field(default_factory=dict)
    tol: Optional[PositiveNumber] = None


# --------------------------------------------------------------------------- the study
def _study_model() -> type[BaseModel]:
    """The top-level schema: common sections plus one section per registered scene."""
    from .scenes import SCENES

    sections = {name: (scene.Section, Field(default_factory=scene.Section))
                for name, scene in SCENES.items()}
    return create_model(
        "StudyConfig", __base__=Section,
        scene=(str, "channel"), model=(Optional[str], None),
        material=(MaterialConfig, Field(default_factory=MaterialConfig)),
        growth=(GrowthConfig, Field(default_factory=GrowthConfig)),
        time=(TimeConfig, Field(default_factory=TimeConfig)),
        output=(OutputConfig, Field(default_factory=OutputConfig)),
        sweep=(Optional[dict[str, Any]], None),
        converge=(Optional[ConvergeConfig], None),
        **sections)


@dataclass
class Run:
    """One run of a study: its resolved config and the swept values that made it."""

    config: Any
    swept: dict[str, Any] = field(default_factory=dict)


@dataclass
class Study:
    source: str
    config: Any  # the validated top-level model (the sweep's base values)
    runs: list[Run]
    raw: dict  # the resolved input mapping, for the provenance copy
    overrides: tuple[str, ...] = ()  # the --set assignments, to rebuild the study elsewhere

    @property
    def scene(self):
        from .scenes import SCENES

        return SCENES[self.config.scene]

    @property
    def model(self) -> str:
        return self.config.model or self.scene.default_model

    @property
    def swept_keys(self) -> list[str]:
        return list(self.runs[0].swept) if self.runs and self.runs[0].swept else []

    def resolved_yaml(self) -> str:
        data = self.config.model_dump(exclude_none=True)
        data["model"] = self.model
        return yaml.safe_dump(data, sort_keys=False)


# --------------------------------------------------------------------------- YAML with lines
class _Loader(yaml.SafeLoader):
    """YAML with the 1.2 float syntax: ``1e-6`` is a number (in PyYAML's 1.1 a string)."""


_Loader.add_implicit_resolver(
    "tag:yaml.org,2002:float",
    re.compile(r"""^(?:[-+]?(?:[0-9][0-9_]*)(?:\.[0-9_]*)?(?:[eE][-+]?[0-9]+)
                |[-+]?\.[0-9_]+(?:[eE][-+]?[0-9]+)?
                |[-+]?\.(?:inf|Inf|INF)|\.(?:nan|NaN|NAN))$""", re.X),
    list("-+0123456789."))


def _line_map(node: yaml.Node, source: str, path: tuple = (), lines: dict | None = None) -> dict:
    """Key path -> 1-based line of every key and list item; duplicate keys are errors."""
    lines = {} if lines is None else lines
    if isinstance(node, yaml.MappingNode):
        seen = set()
        for key_node, value_node in node.value:
            key = key_node.value
            if key in seen:
                raise ConfigError(source, ".".join(map(str, path + (key,))),
                                  "duplicate key", key_node.start_mark.line + 1)
            seen.add(key)
            lines[path + (key,)] = key_node.start_mark.line + 1
            _line_map(value_node, source, path + (key,), lines)
    elif isinstance(node, yaml.SequenceNode):
        for index, item in enumerate(node.value):
            lines[path + (index,)] = item.start_mark.line + 1
            _line_map(item, source, path + (index,), lines)
    return lines


def load_yaml(path: Path) -> tuple[dict, dict]:
    """Read a study file: (mapping, line map). Missing or malformed files raise ConfigError."""
    source = str(path)
    try:
        text = path.read_text()
    except FileNotFoundError:
        raise ConfigError(source, "", "no such file") from None
    except (IsADirectoryError, PermissionError, UnicodeDecodeError) as err:
        raise ConfigError(source, "", f"cannot read: {err.__class__.__name__}") from None
    try:
        node = yaml.compose(text, Loader=_Loader)
        data = yaml.load(text, Loader=_Loader)
    except yaml.YAMLError as err:
        mark = getattr(err, "problem_mark", None)
        problem = getattr(err, "problem", None) or str(err).splitlines()[0]
        raise ConfigError(source, "", f"malformed YAML: {problem}",
                          mark.line + 1 if mark else None) from None
    if data is None:
        data, node = {}, None
    if not isinstance(data, dict):
        raise ConfigError(source, "", "expected a mapping of keys (scene:, material:, ...) at the top")
    return data, (_line_map(node, source) if node is not None else {})


# --------------------------------------------------------------------------- validation
_EXPECTED = {
    "float_type": "expected a number", "int_type": "expected an integer",
    "bool_type": "expected true or false", "string_type": "expected a string",
    "list_type": "expected a list", "dict_type": "expected a mapping",
    "model_type": "expected a mapping", "missing": "required key is missing",
    "int_from_float": "expected an integer", "float_parsing": "expected a number",
}


def _schema_keys(model: type[BaseModel], loc: tuple) -> list[str]:
    """The keys the schema allows at ``loc`` (for did-you-mean suggestions)."""
    for part in loc:
        if isinstance(part, int):
            continue
        annotation = model.model_fields[part].annotation if part in model.model_fields else None
        model = _model_in(annotation)
        if model is None:
            return []
    return list(model.model_fields)


def _model_in(annotation: Any) -> type[BaseModel] | None:
    if isinstance(annotation, type) and issubclass(annotation, BaseModel):
        return annotation
    for arg in get_args(annotation):
        found = _model_in(arg)
        if found is not None:
            return found
    return None


def _message(error: dict, model: type[BaseModel]) -> str:
    kind = error["type"]
    if kind == "extra_forbidden":
        key = str(error["loc"][-1])
        close = difflib.get_close_matches(key, _schema_keys(model, error["loc"][:-1]), n=1)
        return "unknown key" + (f"; did you mean '{close[0]}'?" if close else "")
    if kind == "value_error":
        return str(error["ctx"]["error"])
    if kind == "literal_error":
        return f"expected one of {error['ctx']['expected']}"
    if kind in ("greater_than", "greater_than_equal", "less_than", "less_than_equal"):
        bound = next(iter(error["ctx"].values()))
        symbol = {"greater_than": ">", "greater_than_equal": ">=",
                  "less_than": "<", "less_than_equal": "<="}[kind]
        return f"expected a number {symbol} {bound}, got {error['input']!r}"
    expected = _EXPECTED.get(kind, error["msg"])
    if kind != "missing":
        expected += f", got {error['input']!r}"
    return expected


def _validate(data: dict, source: str, lines: dict, key_prefix: str = "",
              fallback_line: int | None = None) -> Any:
    model = _study_model()
    try:
        config = model(**data) if isinstance(data, dict) else model()
    except ValidationError as err:
        error = err.errors()[0]
        loc = _data_path(model, data, error["loc"])
        key = ".".join(str(p) for p in loc)
        raise ConfigError(source, key_prefix + key, _message(error, model),
                          _nearest_line(lines, loc) or fallback_line) from None
    from .scenes import SCENES

    if config.scene not in SCENES:
        close = difflib.get_close_matches(config.scene, list(SCENES), n=1)
        raise ConfigError(source, "scene", f"unknown scene {config.scene!r}; expected one of "
                          f"{', '.join(SCENES)}" + (f" (did you mean '{close[0]}'?)" if close else ""),
                          lines.get(("scene",)))
    scene = SCENES[config.scene]
    if config.model is not None and config.model not in scene.models:
        raise ConfigError(source, "model", f"scene {scene.name!r} has models "
                          f"{', '.join(scene.models)}, got {config.model!r}", lines.get(("model",)))
    problem = scene.check(config)
    if problem:
        key, message = problem
        raise ConfigError(source, key_prefix + key, message,
                          _nearest_line(lines, tuple(key.split("."))) or fallback_line)
    return config


def _data_path(model: type[BaseModel], data: Any, loc: tuple) -> tuple:
    """The part of a pydantic error location that names config keys: union
    members add their type names (``float``, ``str``) to the location."""
    path, node = [], data
    for part in loc:
        if isinstance(part, int):
            ok = isinstance(node, list)
        else:
            ok = (isinstance(node, dict) and part in node) or part in _schema_keys(model, tuple(path))
        if ok:
            path.append(part)
            node = node[part] if isinstance(node, (dict, list)) and (
                isinstance(part, int) or part in node) else None
    return tuple(path)


def _nearest_line(lines: dict, loc: tuple) -> int | None:
    for end in range(len(loc), 0, -1):
        if loc[:end] in lines:
            return lines[loc[:end]]
    return None


# --------------------------------------------------------------------------- overrides, sweeps
def read_value(text: str) -> Any:
    """A value given on the command line, read as YAML (1.2 numbers)."""
    return yaml.load(text, Loader=_Loader)


def parse_assignment(text: str) -> tuple[str, Any]:
    """``key.path=value`` from the command line; the value is a YAML scalar or list."""
    if "=" not in text:
        raise ConfigError("--set", text, "expected key.path=value")
    key, value = text.split("=", 1)
    key = key.strip()
    if not key or any(not part for part in key.split(".")):
        raise ConfigError("--set", text, "expected key.path=value")
    try:
        parsed = yaml.load(value, Loader=_Loader) if value.strip() else None
    except yaml.YAMLError:
        raise ConfigError("--set", key, f"cannot read value {value!r}") from None
    return key, parsed


def assign(data: dict, key: str, value: Any, source: str) -> None:
    """Set ``data[a][b][c] = value`` for ``key = 'a.b.c'``, making mappings on the way."""
    parts = key.split(".")
    node = data
    for depth, part in enumerate(parts[:-1]):
        child = node.setdefault(part, {})
        if not isinstance(child, dict):
            raise ConfigError(source, ".".join(parts[:depth + 1]), "expected a mapping to set "
                              f"{parts[depth + 1]!r} in, got {child!r}")
        node = child
    node[parts[-1]] = value


def _sweep_values(spec: Any, key: str, source: str, line: int | None) -> list:
    """A list, or ``{start, stop, num}`` (linear), or the same with ``log: true``."""
    if isinstance(spec, list):
        if not spec:
            raise ConfigError(source, f"sweep.{key}", "expected a non-empty list of values", line)
        return spec
    if isinstance(spec, dict):
        unknown = set(spec) - {"start", "stop", "num", "log"}
        if unknown:
            raise ConfigError(source, f"sweep.{key}.{sorted(unknown)[0]}",
                              "unknown key; expected start, stop, num, log", line)
        try:
            start, stop, num = float(spec["start"]), float(spec["stop"]), spec["num"]
        except (KeyError, TypeError, ValueError):
            raise ConfigError(source, f"sweep.{key}", "a range needs numbers start, stop and "
                              "an integer num", line) from None
        if not isinstance(num, int) or isinstance(num, bool) or num < 1:
            raise ConfigError(source, f"sweep.{key}.num", f"expected an integer >= 1, got {num!r}", line)
        if spec.get("log", False):
            if start <= 0 or stop <= 0:
                raise ConfigError(source, f"sweep.{key}", "a log range needs start, stop > 0", line)
            return [float(v) for v in np.geomspace(start, stop, num)]
        return [float(v) for v in np.linspace(start, stop, num)]
    raise ConfigError(source, f"sweep.{key}", "expected a list of values or "
                      "{start, stop, num[, log]}", line)


def _expand_sweep(data: dict, source: str, lines: dict) -> list[dict[str, Any]]:
    """Swept values of every run: ``grid`` (product, default) or ``zip`` over the keys."""
    sweep = data.get("sweep")
    if sweep is None:
        return [{}]
    line = lines.get(("sweep",))
    if not isinstance(sweep, dict) or not sweep:
        raise ConfigError(source, "sweep", "expected a mapping of key paths to value lists", line)
    sweep = dict(sweep)
    combine = sweep.pop("combine", "grid")
    if combine not in ("grid", "zip"):
        raise ConfigError(source, "sweep.combine", f"expected grid or zip, got {combine!r}",
                          lines.get(("sweep", "combine")))
    if not sweep:
        raise ConfigError(source, "sweep", "expected at least one key path to sweep", line)
    values = {key: _sweep_values(spec, key, source, lines.get(("sweep", key)))
              for key, spec in sweep.items()}
    if combine == "zip":
        lengths = {len(v) for v in values.values()}
        if len(lengths) > 1:
            raise ConfigError(source, "sweep", "zip needs lists of equal length, got "
                              + ", ".join(f"{k}: {len(v)}" for k, v in values.items()), line)
        combos = zip(*values.values())
    else:
        combos = itertools.product(*values.values())
    return [dict(zip(values, combo)) for combo in combos]


def load_study(path: str | Path | None, overrides: list[str] = (), default: Path | None = None) -> Study:
    """Read, override, expand and validate a study. Raises ConfigError, never writes."""
    path = Path(path) if path is not None else default
    data, lines = load_yaml(path)
    source = str(path)
    for text in overrides:
        key, value = parse_assignment(text)
        assign(data, key, value, "--set")
    base = _validate(data, source, lines)
    runs = []
    for swept in _expand_sweep(data, source, lines):
        run_data = _deep_copy(data)
        run_data.pop("sweep", None)
        for key, value in swept.items():
            assign(run_data, key, value, source)
        prefix = "sweep: " if swept else ""
        if swept:
            context = ", ".join(f"{k}={v!r}" for k, v in swept.items())
            prefix = f"sweep ({context}): "
        runs.append(Run(_validate(run_data, source, lines, prefix, lines.get(("sweep",))), swept))
    return Study(source, base, runs, data, tuple(overrides))


def _deep_copy(data: Any) -> Any:
    if isinstance(data, dict):
        return {k: _deep_copy(v) for k, v in data.items()}
    if isinstance(data, list):
        return [_deep_copy(v) for v in data]
    return data
