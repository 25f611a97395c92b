"""An FMU as a scenario component: ports from its model description, fast buffered I/O."""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from kneecosim.component import Component, Port
from plants.fmu import FmuHandle

_DISCARD = 2  # fmi2Discard


@dataclass(frozen=True)
class FmiEndpoints:
    """What a compiled master loop needs to step the FMU with direct FMI calls: the instance and the
    addresses of fmi2SetReal, fmi2GetReal and fmi2DoStep (see FmuHandle.entry_points), and the value
    references of the input and output ports, in port order (uint32 arrays the component keeps alive)."""

    instance: int
    set_real: int
    get_real: int
    do_step: int
    input_vrs: np.ndarray
    output_vrs: np.ndarray
    feedthrough: bool


class FmuComponent(Component):
    """Wraps an FmuHandle: every Real input and output becomes a port with the FMU's unit."""

    def __init__(
        self,
        name: str,
        fmu_path: Path,
        parameters: Mapping[str, float | int | bool | str],
        stop_time: float | None = None,
    ) -> None:
        self.name = name
        self.handle = FmuHandle(fmu_path, name)
        try:
            self._parameters = dict(parameters)
            self._stop_time = stop_time
            reals = [v for v in self.handle.variables.values() if v.type == "Real"]
            self.inputs = tuple(Port(v.name, v.unit or "1", v.description) for v in reals if v.causality == "input")
            self.outputs = tuple(Port(v.name, v.unit or "1", v.description) for v in reals if v.causality == "output")
            # Direct feedthrough: some output depends on an input at the same instant (ModelStructure;
            # a missing dependency list means "depends on everything").
            self.feedthrough = any(
                u.dependencies is None or len(u.dependencies) > 0 for u in self.handle.model_description.outputs
            )
            self._in = self.handle.buffer([p.name for p in self.inputs])
            self._out = self.handle.buffer([p.name for p in self.outputs])
        except BaseException:  # the handle owns an unpacked FMU and a loaded library: release them
            self.handle.close()
            raise

    def enter_initialization(self, t0: float, inputs: np.ndarray) -> None:
        """Parameters and first inputs set, initialization mode entered: until exit_initialization the
        master may set inputs again and read outputs, to settle connected FMUs on consistent values."""
        self.handle.set_values(self._parameters)
        self.set_inputs(t0, inputs)
        self.handle.enter_initialization(t0, self._stop_time)

    def exit_initialization(self) -> None:
        self.handle.exit_initialization()

    def set_inputs(self, t: float, inputs: np.ndarray) -> None:
        """One fmi2SetReal of all inputs (the FMU keeps its own time: t is not passed on)."""
        self._in.values[:] = inputs
        self.handle.push(self._in)

    def read_outputs(self) -> np.ndarray:
        """One fmi2GetReal of all outputs, into a buffer that the next call overwrites."""
        return self.handle.pull(self._out)

    def step(self, t: float, h: float) -> bool:
        """fmi2DoStep: False when the FMU discards the step, FmuError on Error or Fatal."""
        return self.handle.do_step(t, h) != _DISCARD

    def get_state(self) -> object:
        return self.handle.get_state()

    def set_state(self, state: object) -> None:
        self.handle.set_state(state)

    def free_state(self, state: object) -> None:
        self.handle.free_state(state)

    def fmi_endpoints(self) -> FmiEndpoints:
        """The FMI entry points and value references, for a compiled master loop that calls them directly."""
        instance, set_real, get_real, do_step = self.handle.entry_points()
        return FmiEndpoints(instance, set_real, get_real, do_step, self._in.vrs, self._out.vrs, self.feedthrough)

    def last_message(self) -> str:
        """What the FMU logged last (for an error found outside this class, in a compiled loop)."""
        return self.handle.last_message()

    def calculated_parameters(self) -> dict[str, float]:
        """Values the FMU derived from its parameters (e.g. segment mass properties)."""
        return {
            v.name: self.handle.get_value(v.name)
            for v in self.handle.variables.values()
            if v.causality == "calculatedParameter"
        }

    def close(self) -> None:
        self.handle.close()
