"""Continuous gait phase from the thigh angle and its rate: a phase portrait, after seed 001's ref. 21.

Ref. 21 (Quintero et al. 2018) drives a prosthesis with one continuous phase variable computed from the
thigh's motion. Here it comes from the thigh's stride-long loop in the angle-rate plane (what the thigh
IMU measures), normalized by the previous stride's extremes: the angle about its
mid-range by its half range, and forward and backward rates each by their own peak. The thigh swings
forward about twice as fast as it moves back in stance, and normalizing the two sides separately puts
polar angle θ = atan2(-ω_n, φ_n) at exactly 0 at a thigh maximum and π at a minimum. θ is unwrapped
and held monotonic, so a thigh that stops or moves back holds the phase. Two anchors place it in the
gait cycle: phase_at_max at θ = 0, phase_at_min at θ = π, and the phase is linear in θ between them.
Heel strike (phase 0) is not at the thigh maximum: Winter's template peaks at 0.87 of the cycle.

Around the thigh maximum (terminal swing to loading response) the thigh barely moves and the portrait
first runs ahead, then stalls. An optional first-order observer smooths this: the output phase advances
at 1/stride_s and is pulled toward the portrait phase with time constant `time_constant_s`; the stride
clock runs only while the thigh moves (it stops once the thigh has been still for `hold_s`), so a stopped
thigh holds the phase after at most hold_s / stride_s of run-on. Updated per sample; pure Python.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

TWO_PI = 2.0 * math.pi
#: Smallest half range of thigh angle and smallest peak rates used to normalize, so that a nearly
#: still stride (standing, shuffling) cannot divide by zero. Assumption: 1° and 0.1 rad/s.
MIN_HALF_RANGE_RAD = math.radians(1.0)
MIN_PEAK_RATE = 0.1
#: Strides longer than this (a stop inside the stride) do not update the stride time. Assumption;
#: the slowest shipped Fukuchi stride is 1.84 s.
MAX_STRIDE_S = 3.0


@dataclass(frozen=True)
class PortraitScale:
    """How the thigh angle and rate are normalized: one stride's extremes, SI units."""

    phi_mid: float  # rad: (max + min) / 2
    phi_half: float  # rad: (max - min) / 2, > 0
    w_forward: float  # rad/s: peak forward (+) rate, > 0
    w_backward: float  # rad/s: magnitude of the peak backward (-) rate, > 0

    @classmethod
    def from_extremes(cls, phi_min: float, phi_max: float, w_min: float, w_max: float) -> PortraitScale:
        """Scale from a stride's angle and rate extremes, floored by the module minima."""
        return cls(
            phi_mid=0.5 * (phi_max + phi_min),
            phi_half=max(0.5 * (phi_max - phi_min), MIN_HALF_RANGE_RAD),
            w_forward=max(w_max, MIN_PEAK_RATE),
            w_backward=max(-w_min, MIN_PEAK_RATE),
        )

    def angle(self, phi: float, w: float) -> float:
        """Polar angle θ in (-π, π] of (phi, w) on the normalized portrait: 0 at a maximum, π at a minimum."""
        x = (phi - self.phi_mid) / self.phi_half
        y = w / self.w_forward if w > 0.0 else w / self.w_backward
        return math.atan2(-y, x)


class PhaseEstimator:
    """Per-sample thigh-portrait phase in [0, 1), 0 = heel strike; also stride time and last stride's extremes.

    Before the first stride closes (the portrait passes θ = 0, a thigh maximum) the portrait is
    normalized by `initial`; a stride then rescales it from the extremes seen since the previous
    maximum. `locked` is True once a measured scale is in use.
    """

    def __init__(
        self,
        *,
        phase_at_max: float,
        phase_at_min: float,
        initial: PortraitScale,
        initial_stride_s: float,
        time_constant_s: float = 0.0,
        still_w: float = 0.1,
        hold_s: float = 0.1,
    ) -> None:
        for name, value in (("phase_at_max", phase_at_max), ("phase_at_min", phase_at_min)):
            if not 0.0 <= value < 1.0:
                raise ValueError(f"{name} must lie in [0, 1), got {value}")
        backward = (phase_at_min - phase_at_max) % 1.0
        if not 0.0 < backward < 1.0:
            raise ValueError("phase_at_min must differ from phase_at_max")
        if initial_stride_s <= 0.0:
            raise ValueError("initial_stride_s must be positive")
        if time_constant_s < 0.0 or still_w < 0.0 or hold_s < 0.0:
            raise ValueError("time_constant_s, still_w and hold_s must not be negative")
        self.phase_at_max = phase_at_max
        self.phase_at_min = phase_at_min
        self._backward = backward  # share of the cycle from thigh maximum to minimum
        self.initial = initial
        self.initial_stride_s = initial_stride_s
        self.time_constant_s = time_constant_s  # 0: the output is the portrait phase itself
        self.still_w = still_w
        self.hold_s = hold_s
        self.reset()

    def reset(self) -> None:
        """Forget every sample: back to the initial scale and stride time."""
        self.scale = self.initial
        self.stride_s = self.initial_stride_s
        self.strides = 0  # complete strides (maximum to maximum) seen
        self.locked = False
        self.last_extremes: tuple[float, float, float, float] | None = None  # (phi_min, phi_max, w_min, w_max)
        self.phase = 0.0  # output phase
        self.portrait_phase = 0.0  # phase of the held portrait angle alone
        self.rate = 0.0  # 1/s: how fast `phase` advanced over the last sample
        self.moving = False  # False until the thigh moves, and once it has been still for hold_s
        self.stride_closed = False  # True on the sample that closed a stride
        self.t_advanced: float | None = None  # last time the portrait phase moved forward
        self._t: float | None = None
        self._still_since: float | None = -math.inf  # a thigh that has not moved yet counts as still
        self._theta = 0.0  # unwrapped portrait angle, rad
        self._theta_held = 0.0  # its running maximum (monotonic)
        self._turn = 0  # completed turns of _theta_held
        self._theta_start = 0.0
        self._t_turn: float | None = None  # time of the last thigh maximum (turn completed)
        self._prev_angle = 0.0
        self._ext = (0.0, 0.0, 0.0, 0.0)

    def update(self, t: float, phi: float, w: float) -> float:
        """Take one sample (s, rad, rad/s) and return the phase; `stride_closed` tells whether it closed a stride."""
        self.stride_closed = False
        angle = self.scale.angle(phi, w)
        first = self._t is None
        held_before = self._theta_held
        if first:
            self._theta = self._theta_held = self._theta_start = angle
            self._turn = math.floor(angle / TWO_PI)
            self._ext = (phi, phi, w, w)
            dt = 0.0
        else:
            assert self._t is not None
            if t <= self._t:
                raise ValueError(f"samples must advance in time: {t} after {self._t}")
            dt = t - self._t
            self._theta += _wrap(angle - self._prev_angle)
            lo, hi, wlo, whi = self._ext
            self._ext = (min(lo, phi), max(hi, phi), min(wlo, w), max(whi, w))
            if self._theta > self._theta_held:
                self._theta_held = self._theta
                self.t_advanced = t
        t_before, self._t = self._t, t
        self._prev_angle = angle
        if math.floor(self._theta_held / TWO_PI) > self._turn:
            # the maximum lies between the two samples: place it by linear interpolation of θ
            t_max = t
            if t_before is not None and self._theta_held > held_before:
                crossing = TWO_PI * math.floor(self._theta_held / TWO_PI)
                t_max = t_before + (t - t_before) * (crossing - held_before) / (self._theta_held - held_before)
            self._close_stride(t_max, phi, w)
        self._track_stillness(t, w)
        previous = self.phase
        self.portrait_phase = self._phase_of(self._theta_held)
        if first or self.time_constant_s == 0.0:
            self.phase = self.portrait_phase
        else:
            self.phase = self._observe(dt)
        self.rate = ((self.phase - previous) % 1.0) / dt if dt > 0.0 else 0.0
        return self.phase

    def _track_stillness(self, t: float, w: float) -> None:
        """`moving` turns False once |w| has stayed below still_w for hold_s (the stride clock stops)."""
        if abs(w) >= self.still_w:
            self._still_since = None
        elif self._still_since is None:
            self._still_since = t
        self.moving = self._still_since is None or t - self._still_since < self.hold_s

    def _observe(self, dt: float) -> float:
        """Advance at the stride clock, pulled toward the portrait phase (exact first-order step); never back."""
        error = (self.portrait_phase - self.phase + 0.5) % 1.0 - 0.5
        clock = dt / self.stride_s if self.moving else 0.0
        pull = (1.0 - math.exp(-dt / self.time_constant_s)) * (error - clock)
        return (self.phase + max(clock + pull, 0.0)) % 1.0

    def _close_stride(self, t: float, phi: float, w: float) -> None:
        """A thigh maximum at time t: rescale from this stride's extremes, measure its duration."""
        self._turn = math.floor(self._theta_held / TWO_PI)
        full = self._t_turn is not None
        # a partial first stride (from reset) is used once it spanned at least half a loop
        if full or self._theta_held - self._theta_start >= math.pi:
            self.last_extremes = self._ext
            self.scale = PortraitScale.from_extremes(*self._ext)
            self.locked = True
        if full:
            assert self._t_turn is not None
            self.strides += 1
            if t - self._t_turn <= MAX_STRIDE_S:
                self.stride_s = t - self._t_turn
        self.stride_closed = True
        self._t_turn = t
        self._ext = (phi, phi, w, w)
        # the new scale moves θ a little: restart the unwrapping from the turn just completed
        base = TWO_PI * self._turn
        self._prev_angle = self.scale.angle(phi, w)
        self._theta = base + _wrap(self._prev_angle)
        self._theta_held = max(self._theta, self._theta_held)

    def _phase_of(self, theta: float) -> float:
        """Gait phase of a portrait angle: linear from phase_at_max (θ = 0) to phase_at_min (θ = π) and back."""
        s = (theta / TWO_PI) % 1.0
        if s < 0.5:
            phase = self.phase_at_max + 2.0 * s * self._backward
        else:
            phase = self.phase_at_min + 2.0 * (s - 0.5) * (1.0 - self._backward)
        return phase % 1.0


def _wrap(angle: float) -> float:
    """Angle wrapped to [-π, π)."""
    return (angle + math.pi) % TWO_PI - math.pi
