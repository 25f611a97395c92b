"""The seven hip-angle features of the last complete stride (seed 001, section 2.1.2, Fig. 7).

A stride runs from one hip maximum (end of the forward swing, near heel strike) to the next. Extrema
are confirmed with a hysteresis: a maximum once the angle has fallen below it by the larger of
`hysteresis_rad` and `hysteresis_ratio` × the swing leading to it (the maximum minus the last confirmed
minimum), a minimum likewise above it, so that small wiggles of a real hip trace are not strides. The
relative part matters at fast walking: the thigh dips 3–5° in terminal swing before its final maximum
(Fukuchi WBDS T07 trials), more than any fixed hysteresis small enough for slow walking would tolerate.
The hip velocity is the difference of consecutive samples, placed at their middle time. Features 6 and 7,
the starts of backward and forward deceleration, are the instants of peak backward and peak forward hip
velocity, where the deceleration of Eq. 4 begins.
"""

from __future__ import annotations

from dataclasses import dataclass


@dataclass(frozen=True)
class StrideFeatures:
    """Seed 001's seven features of one stride (SI units; times absolute, phases in [0, 1) of the stride)."""

    hip_min: float  # feature 1, rad: the minimum between the two maxima
    hip_max: float  # feature 2, rad: the maximum that closes the stride
    hip_pp: float  # feature 3, rad: hip_max - hip_min, the forward swing's excursion
    period: float  # feature 4, s: time between the two maxima
    hip_w_mean: float  # feature 5, rad/s: mean velocity of the forward swing, hip_pp / (t_max - t_min)
    t_backward_decel: float  # feature 6, s: peak backward velocity, start of backward deceleration
    t_forward_decel: float  # feature 7, s: peak forward velocity, start of forward deceleration
    t_start: float  # s: the maximum that opens the stride
    t_min: float  # s: time of hip_min

    @property
    def phase_backward_decel(self) -> float:
        """Feature 6 as a fraction of the stride from its opening maximum."""
        return (self.t_backward_decel - self.t_start) / self.period

    @property
    def phase_forward_decel(self) -> float:
        """Feature 7 as a fraction of the stride from its opening maximum."""
        return (self.t_forward_decel - self.t_start) / self.period


class HipFeatureTracker:
    """Updated sample by sample with (t, hip angle); `last` holds the features of the last complete stride."""

    def __init__(self, hysteresis_rad: float = 0.035, hysteresis_ratio: float = 0.0) -> None:
        if hysteresis_rad <= 0.0:
            raise ValueError("hysteresis_rad must be positive")
        if not 0.0 <= hysteresis_ratio < 1.0:
            raise ValueError("hysteresis_ratio must be in [0, 1)")
        self.hysteresis_abs = hysteresis_rad
        self.hysteresis_ratio = hysteresis_ratio
        self.reset()

    def _hysteresis(self, swing: float) -> float:
        """Confirmation distance of an extremum reached after a swing of `swing` rad."""
        return max(self.hysteresis_abs, self.hysteresis_ratio * swing)

    def reset(self) -> None:
        """Forget every sample and stride."""
        self.last: StrideFeatures | None = None
        self.strides = 0
        self._prev: tuple[float, float] | None = None
        self._seeking_max = True
        self._ext = (0.0, 0.0)  # running extremum being sought: (t, angle)
        self._wext = (0.0, 0.0)  # running velocity extremum of the current half swing: (t, w)
        self._t_max: float | None = None  # last confirmed maximum's time
        self._max_value: float | None = None  # and its angle
        self._min: tuple[float, float] | None = None  # confirmed minimum after it: (t, angle)
        self._t_bwd: float | None = None

    def update(self, t: float, phi: float) -> bool:
        """Take one sample; True when it confirmed a maximum that completed a stride."""
        if self._prev is None:
            self._prev = (t, phi)
            self._ext = (t, phi)
            return False
        t0, phi0 = self._prev
        self._prev = (t, phi)
        if t <= t0:
            raise ValueError(f"samples must advance in time: {t} after {t0}")
        w = (phi - phi0) / (t - t0)
        t_w = 0.5 * (t0 + t)  # a backward difference is the velocity at the interval's middle
        if self._seeking_max:
            return self._seek_max(t, phi, t_w, w)
        self._seek_min(t, phi, t_w, w)
        return False

    def _seek_max(self, t: float, phi: float, t_w: float, w: float) -> bool:
        if w > self._wext[1]:
            self._wext = (t_w, w)
        if phi > self._ext[1]:
            self._ext = (t, phi)
            return False
        swing = self._ext[1] - self._min[1] if self._min is not None else 0.0
        if phi >= self._ext[1] - self._hysteresis(swing):
            return False
        t_max, hip_max = self._ext
        t_fwd = self._wext[0]
        completed = False
        if self._t_max is not None and self._min is not None and self._t_bwd is not None:
            t_min, hip_min = self._min
            self.last = StrideFeatures(
                hip_min=hip_min,
                hip_max=hip_max,
                hip_pp=hip_max - hip_min,
                period=t_max - self._t_max,
                hip_w_mean=(hip_max - hip_min) / (t_max - t_min),
                t_backward_decel=self._t_bwd,
                t_forward_decel=t_fwd,
                t_start=self._t_max,
                t_min=t_min,
            )
            self.strides += 1
            completed = True
        self._t_max = t_max
        self._max_value = hip_max
        self._min = None
        self._seeking_max = False
        self._ext = (t, phi)
        self._wext = (t_w, w)
        return completed

    def _seek_min(self, t: float, phi: float, t_w: float, w: float) -> None:
        if w < self._wext[1]:
            self._wext = (t_w, w)
        if phi < self._ext[1]:
            self._ext = (t, phi)
            return
        swing = self._max_value - self._ext[1] if self._max_value is not None else 0.0
        if phi <= self._ext[1] + self._hysteresis(swing):
            return
        self._min = self._ext
        self._t_bwd = self._wext[0]
        self._seeking_max = True
        self._ext = (t, phi)
        self._wext = (t_w, w)
