"""The scenario file format, as pydantic models: unknown keys are errors, every value is checked."""

from __future__ import annotations

import math
import re
from typing import Annotated, Any, Literal

from pydantic import (
    AfterValidator,
    BaseModel,
    ConfigDict,
    Field,
    PlainValidator,
    TypeAdapter,
    ValidationError,
    ValidatorFunctionWrapHandler,
    WrapValidator,
    field_validator,
    model_validator,
)
from pydantic_core import PydanticCustomError

_NAME = r"^[A-Za-z_][A-Za-z0-9_]*$"
_CONNECTION = re.compile(r"^\s*([A-Za-z_]\w*)\.([\w.\[\]]+)\s*->\s*([A-Za-z_]\w*)\.([\w.\[\]]+)\s*$")


class Strict(BaseModel):
    model_config = ConfigDict(extra="forbid", frozen=True)


class FromSource(Strict):
    """A parameter taken from another component's data, e.g. {from: gait.mass_kg}."""

    from_: str = Field(alias="from", pattern=r"^[A-Za-z_]\w*\.[A-Za-z_][\w.]*$")  # component.name (dots in name)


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
    _one_error("parameter_value", "must be a number, true/false, an enumeration item or {from: <gait>.mass_kg}"),
]


#: A number, or {from: act.pwm_full_scale}: an FMU component's parameter (its scenario value, else its start
#: value) or calculated parameter (evaluated from those), or a gait source's mass_kg / height_m.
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


class TrialSpec(Strict):
    """A walking trial: a shipped one by subject and trial, or any WBDS file pair by path."""

    subject: str | None = None
    trial: str | None = None
    ang: str | None = None
    knt: str | None = None
    mass_kg: Annotated[float, Field(gt=0, le=300)] | None = None
    height_m: Annotated[float, Field(gt=0.5, le=2.5)] | None = None
    stride_s: Annotated[float, Field(gt=0.3, le=5.0)] | None = None
    speed_m_s: Annotated[float, Field(gt=0, le=10.0)] | None = None
    side: Literal["R", "L"] = "R"

    @model_validator(mode="after")
    def _one_way(self) -> TrialSpec:
        shipped = self.subject is not None or self.trial is not None
        files = self.ang is not None or self.knt is not None
        if shipped == files:
            raise ValueError("give either subject + trial (shipped data) or ang + knt (file paths)")
        if shipped and (self.subject is None or self.trial is None):
            raise ValueError("a shipped trial needs both subject and trial")
        if files and (self.ang is None or self.knt is None or self.mass_kg is None or self.stride_s is None):
            raise ValueError("a trial from files needs ang, knt, mass_kg and stride_s")
        return self


class GaitReferenceConfig(Strict):
    """Signal source replaying a recorded mean gait cycle as a periodic reference."""

    kind: Literal["gait_reference"]
    trial: TrialSpec
    start_phase: Annotated[float, Field(ge=0.0, lt=1.0)] = 0.0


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


class SignalSourceConfig(Strict):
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


ComponentConfig = Annotated[
    GaitReferenceConfig | SignalSourceConfig | FmuConfig | ControllerConfig, Field(discriminator="kind")
]


class Algorithm(Strict):
    """Master algorithm: Gauss-Seidel (FMUs step in dependency order, each seeing the new outputs of
    those before it) or Jacobi (all step from the same values); optional step rejection."""

    kind: Literal["gauss_seidel", "jacobi"] = "gauss_seidel"
    rollback_min_step_s: Annotated[float, Field(gt=0)] | None = None


class Duration(Strict):
    """Run length: seconds, or a number of strides of the scenario's gait reference."""

    seconds: Annotated[float, Field(gt=0, le=36000)] | None = None
    strides: Annotated[float, Field(gt=0, le=10000)] | None = None

    @model_validator(mode="after")
    def _exactly_one(self) -> Duration:
        if (self.seconds is None) == (self.strides is None):
            raise ValueError("give exactly one of seconds or strides")
        return self


def _window_order(window: tuple[float, float]) -> tuple[float, float]:
    if window[1] <= window[0]:
        raise ValueError(f"strides window {list(window)} must end after it starts")
    return window


#: [first, last] stride of a window, in strides of the gait reference (fractions allowed).
StrideWindow = Annotated[
    tuple[Annotated[float, Field(ge=0)], Annotated[float, Field(gt=0)]], AfterValidator(_window_order)
]


class RmseMetric(Strict):
    """Root-mean-square difference of two signals, optionally over a window of strides."""

    kind: Literal["rmse"]
    name: str = Field(pattern=_NAME)
    signal: str
    reference: str
    unit: Literal["rad", "deg"] = "rad"
    strides: StrideWindow | None = None
    per_stride: bool = False


class GaitPhaseRmseMetric(Strict):
    """RMSE overall and per gait phase of the reference trial (seed 001 Table 3): stance (heel strike to
    toe-off), swing flexion (toe-off to the recorded knee's swing peak), swing extension (peak to heel
    strike); raw, and with one constant offset removed (the mean error over the window; seed 001 section
    4.2 removes its 6.6° initial-posture offset)."""

    kind: Literal["gait_phase_rmse"]
    name: str = Field(pattern=_NAME)
    signal: str
    reference: str
    gait: str = Field(pattern=_NAME)
    unit: Literal["rad", "deg"] = "rad"
    strides: StrideWindow | None = None


class SaturationMetric(Strict):
    """Fraction of time a command sits at its limit (|signal| >= limit·(1 − 1e-9)), overall and, with
    `gait`, per gait phase as in gait_phase_rmse; `limit` a number, another signal (e.g. a speed limit) or a
    component's value taken at load time as for a controller parameter (e.g. {from: act.pwm_full_scale})."""

    kind: Literal["saturation"]
    name: str = Field(pattern=_NAME)
    signal: str
    limit: Annotated[float, Field(gt=0)] | str | FromSource
    gait: str | None = Field(default=None, pattern=_NAME)
    strides: StrideWindow | None = None


Metric = Annotated[RmseMetric | GaitPhaseRmseMetric | SaturationMetric, Field(discriminator="kind")]


class PlotSpec(Strict):
    """A PNG of signals against time, converted to degrees where asked: one panel of `signals` (with their
    difference below when there are two), or several `panels`; optionally over a window of strides, with
    the stance phases of a gait reference shaded (seed 001 Fig. 18 style)."""

    name: str = Field(pattern=_NAME)
    signals: list[str] = Field(default_factory=list)
    panels: list[Annotated[list[str], Field(min_length=1)]] = Field(default_factory=list)
    unit: Literal["rad", "deg"] = "rad"
    title: str = ""
    strides: StrideWindow | None = None
    shade_stance: str | None = Field(default=None, pattern=_NAME)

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
    metrics: list[Metric] = Field(default_factory=list)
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
