"""Excitation blocks for identification experiments: a test signal added to a controller's command on its
way to the plant, as a frequency-response scenario wires it (scenarios/prosthesis_freqresp.yaml)."""

from __future__ import annotations

import numpy as np

from kneecosim.component import Controller, Parameter, Port


class PlantInputInjection(Controller):
    """Adds an excitation to a controller's command at the plant input: pwm = u + d, clipped to the PWM range."""

    inputs = (
        Port("u", "1", "controller command, PWM"),
        Port("d", "1", "excitation, PWM"),
    )
    outputs = (Port("pwm", "1", "command plus excitation, PWM"),)
    parameters = {  # noqa: RUF012
        "limit": Parameter(
            "1",
            None,
            0.0,
            float("inf"),
            "output clip: the Actuator's PWM full scale",
            "the Actuator FMU; a scenario writes {from: <actuator>.pwm_full_scale}",
        ),
    }

    def step(self, t: float, inputs: np.ndarray) -> np.ndarray:
        limit = self.values["limit"]
        return np.array([min(max(float(inputs[0]) + float(inputs[1]), -limit), limit)])
