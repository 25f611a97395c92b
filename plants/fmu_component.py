"""An FMU as a scenario component: ports from its model description, fast buffered I/O."""

from __future__ import annotations

from collections.abc import Mapping
from pathlib import Path

import numpy as np

from kneecosim.component import Component, Port
from plants.fmu import FmuHandle, RealBuffer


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

    def initialize(self, t0: float, inputs: np.ndarray) -> None:
        self.enter_initialization(t0, inputs)
        self.exit_initialization()

    def enter_initialization(self, t0: float, inputs: np.ndarray) -> None:
        """Parameters and first inputs set, initialization mode entered: until exit_initialization the
        master may set inputs again and read outputs, to settle connected FMUs on consistent values."""
        self.handle.set_values(self._parameters)
        self.set_inputs(inputs)
        self.handle.enter_initialization(t0, self._stop_time)

    def exit_initialization(self) -> None:
        self.handle.exit_initialization()

    def set_inputs(self, inputs: np.ndarray) -> None:
        self._in.values[:] = inputs
        self.handle.push(self._in)

    def read_outputs(self) -> np.ndarray:
        return self.handle.pull(self._out)

    def step(self, t: float, h: float) -> None:
        self.handle.do_step(t, h)

    @property
    def input_buffer(self) -> RealBuffer:
        """The preallocated inputs pushed by set_inputs (a compiled master loop fills it directly)."""
        return self._in

    @property
    def output_buffer(self) -> RealBuffer:
        return self._out

    def calculated_parameters(self) -> dict[str, float]:
        """Values the FMU derived from its parameters (e.g. segment mass properties)."""
        return {
            v.name: self.handle.get_value(v.name)
            for v in self.handle.variables.values()
            if v.causality == "calculatedParameter"
        }

    def close(self) -> None:
        self.handle.close()
