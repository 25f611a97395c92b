"""The periodic chirp of `kneecosim freqresp --signal chirp`: an exponential sweep from f_min_hz to f_max_hz
over one period, repeated. A controller (the signal sources have no chirp type), stepped at the base rate:
its output at tick k is the chirp at t_k, as a source's would be. Being exactly periodic on the period, it is
estimated like the multisine, line by line per period, at every harmonic of 1/period_s in its band."""

from __future__ import annotations

import math

import numpy as np

from kneecosim.component import Controller, Parameter, Port


def chirp(tau: np.ndarray | float, period_s: float, f_min_hz: float, f_max_hz: float, amplitude: float) -> np.ndarray:
    """A sin(phi(tau)) at the time within the period tau in [0, period_s): instantaneous frequency
    f_min (f_max / f_min)^(tau / period), phase 2 pi f_min T / ln r (r^(tau/T) - 1); a linear sweep when the
    band is one frequency."""
    tau = np.asarray(tau, dtype=np.float64)
    ratio = f_max_hz / f_min_hz
    if abs(ratio - 1.0) < 1e-12:
        phase = 2.0 * math.pi * f_min_hz * tau
    else:
        rate = math.log(ratio)
        phase = 2.0 * math.pi * f_min_hz * period_s / rate * np.expm1(rate * tau / period_s)
    return amplitude * np.sin(phase)


class PeriodicChirp(Controller):
    """Output d: an exponential chirp from f_min_hz to f_max_hz, restarting every period_s (SI units; its port
    takes the unit of the input it excites, '*')."""

    outputs = (Port("d", "*", "the chirp"),)
    parameters = {  # noqa: RUF012
        "period_s": Parameter("s", None, 1e-6, 3600.0, "sweep period", "kneecosim freqresp --period-s"),
        "f_min_hz": Parameter("Hz", None, 1e-6, 1e4, "start frequency", "kneecosim freqresp --f-min-hz"),
        "f_max_hz": Parameter("Hz", None, 1e-6, 1e4, "end frequency", "kneecosim freqresp --f-max-hz"),
        "amplitude": Parameter("*", None, 0.0, float("inf"), "peak amplitude", "kneecosim freqresp --amplitude"),
    }

    def step(self, t: float, inputs: np.ndarray) -> np.ndarray:
        v = self.values
        cycles = t / v["period_s"]
        fraction = max(cycles - math.floor(cycles + 1e-9), 0.0)  # t_k on a period boundary is 0, not 1 - eps
        return np.array(
            [float(chirp(fraction * v["period_s"], v["period_s"], v["f_min_hz"], v["f_max_hz"], v["amplitude"]))]
        )
