"""The small interface every block of a scenario diagram implements.

Plants (FMU wrappers) and controllers implement it; the orchestrator steps it. It lives apart from
all three so that plants and controllers never import the master or each other. A component has
named, unit-carrying input and output ports, like the connectors of a Modelica component, and is
advanced by the master from one communication point to the next with its inputs held.
"""

from __future__ import annotations

from abc import ABC, abstractmethod
from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True)
class Port:
    """One scalar connector: name inside its component, SI unit in FMI notation ('1' = none)."""

    name: str
    unit: str
    description: str = ""


class Component(ABC):
    """A block stepped at communication points; inputs are held constant over each step."""

    name: str
    inputs: tuple[Port, ...]
    outputs: tuple[Port, ...]

    @abstractmethod
    def initialize(self, t0: float, inputs: np.ndarray) -> None:
        """Enter the experiment at t0 with the inputs given at t0 (ordered as `inputs`)."""

    @abstractmethod
    def set_inputs(self, inputs: np.ndarray) -> None:
        """New input values at the current communication point (ordered as `inputs`)."""

    @abstractmethod
    def read_outputs(self) -> np.ndarray:
        """Output values at the current communication point (ordered as `outputs`)."""

    @abstractmethod
    def step(self, t: float, h: float) -> None:
        """Advance from t to t + h with the inputs held; raise on failure."""

    def close(self) -> None:  # noqa: B027 - optional hook, most blocks hold nothing to release
        """Release resources (FMU instances, files); safe to call twice."""


class TimeSource(ABC):
    """A block whose outputs are a known function of simulation time only (recorded data, test
    signals). The master samples it in blocks, vectorized, instead of stepping it."""

    name: str
    outputs: tuple[Port, ...]

    @abstractmethod
    def sample(self, t: np.ndarray) -> np.ndarray:
        """Outputs at the times t, shape (len(outputs), len(t))."""


@dataclass(frozen=True)
class Parameter:
    """A declared controller parameter: unit, default, allowed range, and where the value comes from. A default
    of None makes the parameter required: its value is a property of another component that the controller
    cannot know (e.g. the actuator's PWM full scale; a scenario gives it as {from: act.pwm_full_scale})."""

    unit: str
    default: float | None
    min: float = -float("inf")
    max: float = float("inf")
    description: str = ""
    source: str = ""


class Controller(ABC):
    """Pure signal code stepped at its own rate: it gets its inputs (held since they were sampled) and
    the simulation time, and returns its outputs, which the master holds until its next tick. It never
    sees FMU handles or the wall clock."""

    inputs: tuple[Port, ...] = ()
    outputs: tuple[Port, ...] = ()
    parameters: dict[str, Parameter] = {}  # noqa: RUF012 - declared per subclass, read-only

    def __init__(self, name: str, **values: float) -> None:
        self.name = name
        unknown = sorted(set(values) - set(self.parameters))
        if unknown:
            raise ValueError(f"unknown parameter {unknown[0]}; allowed: {', '.join(self.parameters) or 'none'}")
        self.values: dict[str, float] = {}
        for key, spec in self.parameters.items():
            given = values.get(key, spec.default)
            if given is None:
                raise ValueError(f"{key} has no default and must be given: {spec.description} ({spec.source})")
            value = float(given)
            if not spec.min <= value <= spec.max:
                raise ValueError(f"{key} = {value} must lie in [{spec.min:g}, {spec.max:g}] {spec.unit}")
            self.values[key] = value
        self.reset()

    def reset(self) -> None:  # noqa: B027 - stateless controllers need nothing
        """Return to the initial state (called before a run)."""

    @abstractmethod
    def step(self, t: float, inputs: np.ndarray) -> np.ndarray:
        """Outputs at simulation time t from the inputs sampled at t (ordered as `inputs`)."""
