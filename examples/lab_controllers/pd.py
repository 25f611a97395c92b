"""A lab's own controller, kept in its own repository: PD position control with a torque limit."""

from __future__ import annotations

import numpy as np

from kneecosim.component import Controller, Parameter, Port


class PdPosition(Controller):
    """tau = clip(kp·(ref.phi − phi) − kd·w, ±tau_max) + d: a PD position loop on a rotating body, with a
    disturbance torque d added at the plant input after the limit."""

    inputs = (
        Port("ref.phi", "rad", "reference angle"),
        Port("phi", "rad", "measured angle"),
        Port("w", "rad/s", "measured angular velocity"),
        Port("d", "N.m", "disturbance torque added at the plant input"),
    )
    outputs = (Port("tau", "N.m", "torque command to the plant"),)
    parameters = {  # noqa: RUF012 - declared per class, read-only
        "kp": Parameter("N.m/rad", 20.0, min=0.0, description="proportional gain", source="lab choice"),
        "kd": Parameter("N.m.s/rad", 1.5, min=0.0, description="derivative gain", source="lab choice"),
        "tau_max": Parameter("N.m", 3.0, min=0.0, description="torque limit of the drive", source="lab choice"),
    }

    def step(self, t: float, inputs: np.ndarray) -> np.ndarray:
        ref, phi, w, d = inputs
        v = self.values
        command = float(np.clip(v["kp"] * (ref - phi) - v["kd"] * w, -v["tau_max"], v["tau_max"]))
        return np.array([command + d])
