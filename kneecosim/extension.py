"""What a domain package may add to a scenario, and what the engine hands it: the plug-in interface.

A package registers, through the registry its `register(registry)` receives (orchestrator/plugins.py reads
the entry points of group `kneecosim.plugins`):

- a **source kind**: a `SourceConfig` model (a component `kind` a scenario may write) and the function that
  builds its `TimeSource`;
- a **metric kind**: a `Metric` model, which checks itself when the scenario loads and evaluates itself on
  the recorded signals;
- a **duration unit**: a unit of run length and of windows besides seconds (`DurationUnit`), e.g. cycles
  of a periodic reference, written `duration: {<unit>: n}` and as `<unit>: [first, last]` on a metric or plot;
- a **plot decoration**: an optional plot key and how it draws (`PlotDecoration`);
- a CLI subcommand.

It lives apart from the engine, as kneecosim.component does, so that a domain package needs nothing of the
engine's internals; the engine implements the protocols below.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Mapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import Annotated, Any, Protocol

import numpy as np
from pydantic import AfterValidator, BaseModel, ConfigDict, Field

from kneecosim.component import TimeSource

#: A name a user writes for a component, metric or plot.
NAME = r"^[A-Za-z_][A-Za-z0-9_]*$"


class Strict(BaseModel):
    """A scenario model: unknown keys are errors, values are frozen once read."""

    model_config = ConfigDict(extra="forbid", frozen=True)


class FromSource(Strict):
    """A number taken at load time from another component, e.g. {from: act.pwm_full_scale}."""

    from_: str = Field(alias="from", pattern=r"^[A-Za-z_]\w*\.[A-Za-z_][\w.]*$")  # component.name (dots in name)


def _window_order(window: tuple[float, float]) -> tuple[float, float]:
    if window[1] <= window[0]:
        raise ValueError(f"window {list(window)} must end after it starts")
    return window


#: [first, last] of a window, in the unit of the field that holds it (a field named after a DurationUnit).
Window = Annotated[tuple[Annotated[float, Field(ge=0)], Annotated[float, Field(gt=0)]], AfterValidator(_window_order)]



def window_mask(window: tuple[float, float] | None, times_s: np.ndarray, unit_s: float) -> np.ndarray:
    """Samples inside a [first, last] window of `unit_s`-second units, ends included (all without a window):
    the one definition the engine's load-time checks, plots and metric kinds share."""
    if window is None:
        return np.ones(times_s.size, dtype=bool)
    lo, hi = window
    return (times_s >= lo * unit_s - 1e-12) & (times_s <= hi * unit_s + 1e-12)


Value = float | list[float | None] | None


@dataclass
class MetricValues:
    """The summary entries of one metric: `values` (name -> a finite float, a list, or None where undefined)
    and `undefined` (name -> why that entry is None), so that summary.json stays strict JSON."""

    values: dict[str, Value] = field(default_factory=dict)
    undefined: dict[str, str] = field(default_factory=dict)

    def put(self, name: str, value: float | None, reason: str) -> None:
        """Store a value, or None with `reason` when it is missing (or 'not finite' when it is NaN/Inf)."""
        if value is not None and math.isfinite(value):
            self.values[name] = float(value)
            return
        self.values[name] = None
        self.undefined[name] = reason if value is None else f"not finite ({value}): the signals hold NaN or Inf"


class LoadChecks(Protocol):
    """What a metric kind or plot decoration may ask when the scenario loads (the run length is known)."""

    step_s: float
    n_steps: int
    sources: Mapping[str, TimeSource]

    def fail(self, path: tuple[object, ...], problem: str) -> Exception:
        """The one-line error naming the scenario file, the field at `path` and its line: raise it."""
        ...

    def sources_of_kind(self, kind: str) -> list[str]:
        """The names of the scenario's source components of that kind, in the scenario's order."""
        ...

    def unit_seconds(self, unit: str) -> float | None:
        """Seconds per one `unit` in this scenario (1 for 's'), None when the scenario cannot define it."""
        ...

    def run_text(self, unit: str) -> str:
        """The run's length for messages, in the scenario's duration unit and in `unit`."""
        ...

    def lengthen(self, amount: float, unit: str) -> str:
        """A hint to make the run last `amount` `unit`s, in the scenario's own duration key."""
        ...

    def suggest(self, name: str, allowed: list[str]) -> str:
        """' (did you mean ...?)' for a close allowed name, else ''."""
        ...


class RunSignals(Protocol):
    """What a metric kind gets after a run: full-rate times and every recorded signal by 'component.port'."""

    times_s: np.ndarray
    signals: Mapping[str, np.ndarray]

    def unit_seconds(self, unit: str) -> float | None:
        """Seconds per one `unit` in this run, None when the scenario does not define it."""
        ...


class Metric(Strict):
    """Base of a metric kind. A subclass declares `kind: Literal['<kind>']` and `name` as its first fields (the
    order the resolved scenario lists them in), a window as a field named after its unit (e.g.
    `seconds: Window | None` or a registered unit), and implements `entries` and `evaluate`. A field written
    {from: ...} is replaced by the number it names when the scenario loads."""

    def signals(self) -> dict[str, str]:
        """field -> the 'component.port' signal it names: checked to exist when the scenario loads."""
        return {}

    def check(self, load: LoadChecks, at: tuple[object, ...]) -> None:
        """Refuse at load (raise load.fail((*at, field), ...)) what would leave the metric empty after the run."""

    def entries(self) -> list[str]:
        """The float entries the metric adds to summary.json's `metrics`."""
        raise NotImplementedError

    def list_entries(self) -> list[str]:
        """The list entries (one number per window, stride, ...) it adds; a sweep tables them apart."""
        return []

    def evaluate(self, run: RunSignals) -> MetricValues:
        """Every entry (finite or None) and, for each None, why."""
        raise NotImplementedError

    def write(self, values: Mapping[str, object], folder: Path) -> None:
        """Write the metric's own result files (e.g. a table) into the run's folder; none by default."""


class SourceConfig(Strict):
    """Base of a source kind's component entry: a subclass declares `kind: Literal['<kind>']` first."""


class SourceContext(Protocol):
    """What building a source may use: the scenario's folder, the component's seed, and errors at its fields."""

    folder: Path
    seed: int  # derived from the scenario seed and the component name

    def fail(self, path: tuple[object, ...], problem: str) -> Exception:
        """The one-line error for the field at `path` inside the component."""
        ...

    def path(self, text: str) -> Path:
        """A file path the scenario wrote: `~` expanded, relative to the scenario's folder."""
        ...


BuildSource = Callable[[str, Any, SourceContext], TimeSource]


@dataclass(frozen=True)
class DurationUnit:
    """A unit of run length and windows besides seconds: `seconds(sources)` gives its length in this scenario,
    or None when the scenario has no source that defines it (then `needs` says what is missing)."""

    singular: str  # '1 <singular>' in messages
    seconds: Callable[[Mapping[str, TimeSource]], float | None]
    needs: str  # e.g. 'a <kind> component'
    max: float = 1e4  # the largest run length allowed in this unit


@dataclass(frozen=True)
class PlotDecoration:
    """An optional plot key: its value's type, a load-time check, and how it draws on every panel."""

    annotation: Any  # the value's pydantic type (None is always allowed: no decoration)
    check: Callable[[Any, LoadChecks, tuple[object, ...]], None]
    draw: Callable[[Any, np.ndarray, Mapping[str, np.ndarray], Any], None]  # (axes, times, signals in window, value)
    note: str = ""  # appended to the time axis label, e.g. '; grey: stance'


class Registrar(Protocol):
    """The registry a plug-in's register() fills (orchestrator.plugins.Registry)."""

    def add_source_kind(self, config: type[SourceConfig], build: BuildSource, summary_section: str = "") -> None: ...

    def add_metric_kind(self, config: type[Metric]) -> None: ...

    def add_duration_unit(self, name: str, unit: DurationUnit) -> None: ...

    def add_plot_decoration(self, name: str, decoration: PlotDecoration) -> None: ...

    def add_command(
        self, name: str, help: str, configure: Callable[[Any], None], run: Callable[[Any], int]
    ) -> None: ...  # configure(argparse parser), run(argparse namespace) -> exit code
