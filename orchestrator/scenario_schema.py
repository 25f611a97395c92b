"""The scenario file format, as pydantic models: unknown keys are errors, every value is checked.

The engine's own parts are static models here; the kinds plug-ins add (source kinds, metric kinds, duration
units, plot decorations: orchestrator/plugins.py) join them in `scenario_model(registry)`, the model a
scenario is validated against."""

from __future__ import annotations

import math
import re
from typing import TYPE_CHECKING, Annotated, Any, Literal, Union

from pydantic import (
    Field,
    PlainValidator,
    TypeAdapter,
    ValidationError,
    ValidatorFunctionWrapHandler,
    WrapValidator,
    create_model,
    field_validator,
    model_validator,
)
from pydantic_core import PydanticCustomError

from kneecosim.extension import NAME, FromSource, Metric, SourceConfig, Strict, Window

if TYPE_CHECKING:
    from orchestrator.plugins import Registry

_NAME = NAME
__all__ = ["FromSource", "Strict", "Window"]
_CONNECTION = re.compile(r"^\s*([A-Za-z_]\w*)\.([\w.\[\]]+)\s*->\s*([A-Za-z_]\w*)\.([\w.\[\]]+)\s*$")


def _one_error(kind: str, allowed: str) -> Any:
    """A wrap validator that reports one error saying what a value may be (instead of each union member's,
    e.g. the first member's 'valid boolean'); a mapping is reported as a malformed {from: ...}."""

    def validate(value: Any, handler: ValidatorFunctionWrapHandler) -> Any:
        try:
            return handler(value)
        except ValidationError:
            if isinstance(value, dict):
                return FromSource.model_validate(value)
            raise PydanticCustomError(kind, allowed) from None

    return WrapValidator(validate)


#: An FMU parameter value; the FMU's type is checked at load.
ParameterValue = Annotated[
    bool | int | float | str | FromSource,
    _one_error("parameter_value", "must be a number, true/false, an enumeration item or {from: <component>.<value>}"),
]


#: A number, or {from: act.pwm_full_scale}: an FMU component's parameter (its scenario value, else its start
#: value) or calculated parameter (evaluated from those), or a value a source offers (TimeSource.values).
ControllerValue = Annotated[
    float | FromSource,
    _one_error("controller_value", "must be a number or {from: <fmu component>.<parameter or calculated parameter>}"),
]

_INPUT_SCALAR: TypeAdapter[bool | float] = TypeAdapter(bool | float)


def _input_value(value: Any) -> bool | int | float | str:
    """An FMU input's constant: numbers and true/false as pydantic reads them ('1e3' is 1000.0); other
    text (an enumeration item, or a typo) and integers too large for a float are left for the load-time
    check against the FMU variable, whose message names its type, unit and range."""
    try:
        return _INPUT_SCALAR.validate_python(value)
    except ValidationError:
        if isinstance(value, str | int) and not isinstance(value, bool):
            return value
        raise PydanticCustomError("input_value", "must be a number, true/false or an enumeration item") from None


InputValue = Annotated[bool | int | float | str, PlainValidator(_input_value)]


class SineSignal(Strict):
    """offset + amplitude*sin(2*pi*f*t + phase), or its derivative of the given order (exact)."""

    type: Literal["sine"]
    unit: str
    amplitude: float
    frequency_hz: Annotated[float, Field(gt=0, le=1e4)]
    phase_rad: float = 0.0
    offset: float = 0.0
    derivative: Annotated[int, Field(ge=0, le=3)] = 0


class SquareSignal(Strict):
    """`high` for the first half of each period, `low` for the second."""

    type: Literal["square"]
    unit: str
    high: float
    low: float
    period_s: Annotated[float, Field(gt=0)]


class PulseSignal(Strict):
    """`value` from `start_s` until `start_s + width_s`, `base` otherwise (one rectangular pulse)."""

    type: Literal["pulse"]
    unit: str
    value: float
    start_s: Annotated[float, Field(ge=0)]
    width_s: Annotated[float, Field(gt=0)]
    base: float = 0.0


class ConstantSignal(Strict):
    type: Literal["constant"]
    unit: str
    value: float


class MultisineSignal(Strict):
    """offset + sum of sines at log-spaced harmonics k of f0 = 1/period_s between f_min_hz and f_max_hz, each of
    amplitude `amplitude` at f_min_hz scaled by slope_db_per_decade, with random phases drawn from the
    scenario seed: exactly periodic on the period, for per-line frequency-response estimates. With
    `realizations` > 1 the phases are drawn anew every `periods_per_realization` periods (cyclically), so
    nonlinear distortion shows as loss of coherence instead of a bias."""

    type: Literal["multisine"]
    unit: str
    period_s: Annotated[float, Field(gt=0, le=3600)]
    f_min_hz: Annotated[float, Field(gt=0, le=1e4)]
    f_max_hz: Annotated[float, Field(gt=0, le=1e4)]
    amplitude: Annotated[float, Field(ge=0)]
    lines_per_decade: Annotated[int, Field(ge=1, le=1000)] = 10
    odd_only: bool = True
    slope_db_per_decade: Annotated[float, Field(ge=-60, le=60)] = 0.0
    offset: float = 0.0
    realizations: Annotated[int, Field(ge=1, le=1000)] = 1
    periods_per_realization: Annotated[int, Field(ge=1, le=1000)] = 1

    @model_validator(mode="after")
    def _band(self) -> MultisineSignal:
        if self.f_max_hz < self.f_min_hz:
            raise ValueError(f"f_max_hz = {self.f_max_hz} lies below f_min_hz = {self.f_min_hz}")
        if not self.harmonics():
            kind = "odd harmonic" if self.odd_only else "harmonic"
            raise ValueError(
                f"no {kind} of 1/period_s = {1.0 / self.period_s:g} Hz lies in "
                f"[{self.f_min_hz:g}, {self.f_max_hz:g}] Hz"
            )
        return self

    def harmonics(self) -> list[int]:
        """The excited harmonic numbers k (line frequency k / period_s): a log-spaced grid of lines_per_decade
        points from f_min_hz to f_max_hz rounded to the nearest (odd) harmonic, duplicates removed."""
        k_lo = math.ceil(self.f_min_hz * self.period_s - 1e-9)
        k_hi = math.floor(self.f_max_hz * self.period_s + 1e-9)
        if self.odd_only:
            k_lo += 1 - k_lo % 2
            k_hi -= 1 - k_hi % 2
        k_lo = max(k_lo, 1)
        if k_hi < k_lo:
            return []
        n = max(1, round(math.log10(k_hi / k_lo) * self.lines_per_decade))
        picked = set()
        for j in range(n + 1):
            x = k_lo * (k_hi / k_lo) ** (j / n)
            k = 2 * round((x - 1.0) / 2.0) + 1 if self.odd_only else round(x)
            picked.add(min(max(k, k_lo), k_hi))
        return sorted(picked)


Signal = Annotated[
    SineSignal | SquareSignal | PulseSignal | ConstantSignal | MultisineSignal, Field(discriminator="type")
]


class SignalSourceConfig(SourceConfig):
    """Test signals as functions of time, one output port each."""

    kind: Literal["signals"]
    outputs: dict[str, Signal] = Field(min_length=1)


Period = Annotated[float, Field(gt=0, le=3600)]


class FmuConfig(Strict):
    """A compiled FMU: a model name built by `kneecosim build`, or a path to a .fmu file."""

    kind: Literal["fmu"]
    fmu: str
    parameters: dict[str, ParameterValue] = Field(default_factory=dict)
    inputs: dict[str, InputValue] = Field(default_factory=dict)
    period_s: Period | None = None


class ControllerConfig(Strict):
    """A Python controller class ('package.module:Class') stepped at its own period."""

    kind: Literal["controller"]
    class_: str = Field(alias="class", pattern=r"^[A-Za-z_][\w.]*:[A-Za-z_]\w*$")
    parameters: dict[str, ControllerValue] = Field(default_factory=dict)
    inputs: dict[str, ControllerValue] = Field(default_factory=dict)
    period_s: Period | None = None


#: A component entry (the static type; scenario_model adds the registered source kinds as tagged members).
ComponentConfig = SourceConfig | FmuConfig | ControllerConfig


class Algorithm(Strict):
    """Master algorithm: Gauss-Seidel (FMUs step in dependency order, each seeing the new outputs of
    those before it) or Jacobi (all step from the same values); optional step rejection."""

    kind: Literal["gauss_seidel", "jacobi"] = "gauss_seidel"
    rollback_min_step_s: Annotated[float, Field(gt=0)] | None = None


class Duration(Strict):
    """Run length: seconds, or a number of a registered duration unit (scenario_model adds one field each)."""

    seconds: Annotated[float, Field(gt=0, le=36000)] | None = None

    @model_validator(mode="after")
    def _exactly_one(self) -> Duration:
        if sum(getattr(self, key) is not None for key in type(self).model_fields) != 1:
            raise ValueError(f"give exactly one of {' or '.join(type(self).model_fields)}")
        return self

    @property
    def unit(self) -> str:
        """The key the run length is given in ('seconds' or a duration unit)."""
        return next(key for key in type(self).model_fields if getattr(self, key) is not None)

    @property
    def amount(self) -> float:
        """The run length in that unit."""
        value = getattr(self, self.unit)
        assert isinstance(value, float)
        return value


class PlotSpec(Strict):
    """A PNG of signals against time, converted to degrees where asked: one panel of `signals` (with their
    difference below when there are two), or several `panels`; optionally over a window in a duration unit
    (a key named after the unit) and with the registered decorations a plot sets."""

    name: str = Field(pattern=_NAME)
    signals: list[str] = Field(default_factory=list)
    panels: list[Annotated[list[str], Field(min_length=1)]] = Field(default_factory=list)
    unit: Literal["rad", "deg"] = "rad"
    title: str = ""

    @model_validator(mode="after")
    def _one_layout(self) -> PlotSpec:
        if bool(self.signals) == bool(self.panels):
            raise ValueError("give exactly one of signals (one panel) or panels (a list of signal lists)")
        return self

    @property
    def all_signals(self) -> list[str]:
        """Every signal the plot draws."""
        return self.signals or [name for panel in self.panels for name in panel]


class Recording(Strict):
    """Which signals go to the log ('component' or 'component.port'; empty = all) and how often."""

    decimation: Annotated[int, Field(ge=1, le=100000)] = 1
    select: list[str] = Field(default_factory=list)


class ScenarioFile(Strict):
    """Top level of a scenario YAML."""

    name: str = Field(pattern=_NAME)
    description: str = ""
    step_s: Annotated[float, Field(gt=0, le=0.1)]
    duration: Duration
    components: dict[str, ComponentConfig] = Field(min_length=1)
    connections: list[str] = Field(default_factory=list)
    metrics: list[Metric] = Field(default_factory=list)  # registered metric kinds (scenario_model)
    plots: list[PlotSpec] = Field(default_factory=list)
    recording: Recording = Recording()
    algorithm: Algorithm = Algorithm()
    break_loops_at: list[str] = Field(default_factory=list)
    output_dir: str | None = None
    seed: Annotated[int, Field(ge=0, le=2**63 - 1)] = 0

    @field_validator("components")
    @classmethod
    def _names(cls, value: dict[str, ComponentConfig]) -> dict[str, ComponentConfig]:
        for name in value:
            if not re.match(_NAME, name):
                raise ValueError(f"component name '{name}' must match {_NAME}")
        return value

    @field_validator("connections", "break_loops_at")
    @classmethod
    def _connections(cls, value: list[str]) -> list[str]:
        for k, text in enumerate(value):
            if not _CONNECTION.match(text):
                raise ValueError(f"connection {k} '{text}' must read 'component.port -> component.port'")
        return value


def parse_connection(text: str) -> tuple[str, str, str, str]:
    """(source component, source port, target component, target port) of 'a.x -> b.y'."""
    match = _CONNECTION.match(text)
    assert match is not None  # checked by the schema
    return match.group(1), match.group(2), match.group(3), match.group(4)


def _tagged(members: list[type[Any]]) -> Any:
    """A union of models told apart by their `kind` (a lone member needs no tag)."""
    if len(members) == 1:
        return members[0]
    return Annotated[Union[tuple(members)], Field(discriminator="kind")]  # noqa: UP007 - a tuple of members


def _no_metric(value: Any) -> Any:
    raise PydanticCustomError("no_metric_kind", "no metric kind is registered (no plug-in adds one)")


_MODELS: dict[int, tuple[Registry, type[ScenarioFile]]] = {}


def scenario_model(registry: Registry) -> type[ScenarioFile]:
    """ScenarioFile with the registry's kinds: source kinds among the components, metric kinds among the
    metrics, one duration key and one window key (metrics declare their own) per duration unit, one plot key
    per decoration. Built once per registry."""
    cached = _MODELS.get(id(registry))
    if cached is not None and cached[0] is registry:
        return cached[1]
    units = registry.duration_units
    duration = create_model(
        "Duration",
        __base__=Duration,
        __doc__=Duration.__doc__,
        **{u: (Annotated[float, Field(gt=0, le=x.unit.max)] | None, None) for u, x in units.items()},
    )
    plot = create_model(
        "PlotSpec",
        __base__=PlotSpec,
        __doc__=PlotSpec.__doc__,
        **{u: (Window | None, None) for u in units},
        **{d: (x.decoration.annotation | None, None) for d, x in registry.plot_decorations.items()},
    )
    components = _tagged([k.config for k in registry.source_kinds.values()] + [FmuConfig, ControllerConfig])
    metric_models = [k.config for k in registry.metric_kinds.values()]
    metric = _tagged(metric_models) if metric_models else Annotated[Any, PlainValidator(_no_metric)]
    model = create_model(
        "ScenarioFile",
        __base__=ScenarioFile,
        __doc__=ScenarioFile.__doc__,
        duration=(duration, ...),
        components=(dict[str, components], Field(min_length=1)),
        metrics=(list[metric], Field(default_factory=list)),
        plots=(list[plot], Field(default_factory=list)),
    )
    _MODELS[id(registry)] = (registry, model)
    return model
