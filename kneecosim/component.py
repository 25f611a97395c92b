"""The small interfaces the blocks of a scenario diagram implement.

`Component` is what the master steps: an FMU (plants.fmu_component.FmuComponent), a controller (a
`Controller`, pure signal code, wrapped by the master as a discrete component) or any hand-written block.
A `TimeSource` is sampled as a function of time instead. They live apart from the master so that plants
and controllers never import it or each other. A component has named, unit-carrying input and output
ports, like the connectors of a Modelica component, and is advanced from one communication point to the
next with its inputs held.
"""

from __future__ import annotations

from abc import ABC, abstractmethod
from dataclasses import dataclass
from typing import ClassVar

import numpy as np


@dataclass(frozen=True)
class Port:
    """One scalar connector: name inside its component, SI unit in FMI notation ('1' = none)."""

    name: str
    unit: str
    description: str = ""


class Component(ABC):
    """A block the master steps at its communication points; inputs are held constant over each step.

    At each of its communication points t the master gives the component its inputs at t (set_inputs) and,
    when its outputs depend on them at the same instant (feedthrough), reads its outputs again; then it
    advances the component to its next communication point (step) and reads the outputs reached there
    (read_outputs), which it publishes at that point. With step rejection on, the master saves the state of
    every component before a step (get_state) and, when one rejects the step, restores them all (set_state)
    and redoes the step in halves. FMUs (plants/fmu_component.py) and controllers (wrapped by the master)
    are Components; signal sources are not: a TimeSource is sampled, vectorized, never stepped.
    """

    name: str
    inputs: tuple[Port, ...]
    outputs: tuple[Port, ...]
    feedthrough: bool  # some output depends on an input at the same instant
    discrete: ClassVar[bool] = False
    """True for a discrete-time block (a controller): it computes its outputs when it takes its inputs at a
    communication point and holds them, nothing happens over a step. The master then never steps it, rolls it
    back, settles it during initialization or gives it inputs again within a step (Gauss-Seidel)."""

    @abstractmethod
    def enter_initialization(self, t0: float, inputs: np.ndarray) -> None:
        """Enter the experiment at t0 with the inputs at t0 (ordered as `inputs`). Until exit_initialization
        the master may set inputs again and read outputs, to settle connected components on consistent values."""

    def exit_initialization(self) -> None:  # noqa: B027 - optional hook, most blocks have nothing to fix
        """Leave initialization; next comes set_inputs at the first communication point."""

    def initialize(self, t0: float, inputs: np.ndarray) -> None:
        """Enter and leave initialization in one (a component used on its own)."""
        self.enter_initialization(t0, inputs)
        self.exit_initialization()

    @abstractmethod
    def set_inputs(self, t: float, inputs: np.ndarray) -> None:
        """Input values at the communication point t (ordered as `inputs`), held over the next step."""

    @abstractmethod
    def read_outputs(self) -> np.ndarray:
        """Output values at the current communication point (ordered as `outputs`); the caller copies what
        it keeps."""

    @abstractmethod
    def step(self, t: float, h: float) -> bool:
        """Advance from t to t + h with the inputs held. False: the component rejects a step this long (FMI's
        Discard), its state is then whatever the step left (the master restores a saved one or stops); raise on
        failure."""

    def get_state(self) -> object:
        """A snapshot of the state, taken before each step when step rejection is on."""
        raise NotImplementedError(f"{self.name} cannot save its state, so its steps cannot be rolled back")

    def set_state(self, state: object) -> None:
        """Return to a snapshot of get_state."""
        raise NotImplementedError(f"{self.name} cannot restore a saved state")

    def free_state(self, state: object) -> None:  # noqa: B027 - optional hook, most snapshots need no release
        """Release a snapshot of get_state (once the step it guarded is done)."""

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

    def values(self) -> dict[str, float | None]:
        """Numbers other components may take at load time, written {from: <source>.<name>} in a scenario
        (None: the source has no such value, e.g. a trial without a recorded height); none by default."""
        return {}

    def summary(self) -> dict[str, object]:
        """What summary.json records of this source (its data's provenance, derived figures); none by default."""
        return {}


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
