"""Elementary signal blocks (Modelica.Blocks-like) usable as controllers in any scenario."""

from __future__ import annotations

import numpy as np

from kneecosim.component import Controller, Parameter, Port


class Gain(Controller):
    """y = k·u, sampled at the block's rate: with k = 1 a sample-and-hold of its input. Its ports take
    the unit of whatever is connected ('*')."""

    inputs = (Port("u", "*", "input"),)
    outputs = (Port("y", "*", "k times the input"),)
    parameters = {"k": Parameter("1", 1.0, description="gain", source="user choice")}  # noqa: RUF012

    def step(self, t: float, inputs: np.ndarray) -> np.ndarray:
        return self.values["k"] * inputs


class Sum(Controller):
    """y = u + d, sampled at the block's rate: an excitation d added to the signal u on its way to an input, as
    `kneecosim freqresp` wires it (unclipped; PlantInputInjection clips to a PWM range). Its ports take the
    unit of whatever is connected ('*'); u is a constant when nothing drives the input."""

    inputs = (Port("u", "*", "the signal (or constant) the input had"), Port("d", "*", "the excitation"))
    outputs = (Port("y", "*", "u + d"),)

    def step(self, t: float, inputs: np.ndarray) -> np.ndarray:
        return np.array([float(inputs[0]) + float(inputs[1])])
