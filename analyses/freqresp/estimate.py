"""The frequency-response estimator: period blocks, per-line DFT, instrumented H1 ratios and coherence.

The excitation d is exactly periodic on its period (a multisine, or a periodic chirp), so once the transient
has died every signal of a linear, time-invariant system is periodic too: the DFT of one period at an excited
line k holds that line alone, with no leakage. Cross-spectra are summed over the periods used (every period
of a realization after its settling periods). With d as instrument,

    H = S_d,y / S_d,u        (u the signal at the injected input, y an output)

is the ratio of two H1 estimates, unbiased in a closed loop, where an H1 from u to y would pick up whatever
the feedback returns (quantization, disturbances). The loop gain broken at the injection point, u = c + d
with c the signal that reaches the input from the rest of the diagram, is L = -S_d,c / S_d,u. Coherences are
magnitude-squared over the periods: gamma²(u, y) (1 for a noise-free linear system), and gamma² of the
excitation with u and y (with several phase realizations, nonlinear distortion lowers both).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np


def period_starts(n_per_period: int, n_samples: int, periods_per_realization: int, settle: int = 1) -> list[int]:
    """Start samples of the periods used: every whole period within n_samples except the first `settle` of
    each realization (its transient; a realization is `periods_per_realization` periods)."""
    if n_per_period < 1:
        raise ValueError("a period must hold at least one sample")
    return [p * n_per_period for p in range(n_samples // n_per_period) if p % periods_per_realization >= settle]


def line_spectra(x: np.ndarray, starts: list[int], n_per_period: int, k: np.ndarray) -> np.ndarray:
    """DFT of each period block at the harmonics k (periods x lines; line k is k / period)."""
    blocks = np.stack([x[s : s + n_per_period] for s in starts])
    return np.fft.rfft(blocks, axis=1)[:, k]


def cross(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Cross-spectrum summed over periods, per line: sum a conj(b)."""
    return np.sum(a * np.conj(b), axis=0)


def coherence(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Magnitude-squared coherence |S_ab|² / (S_aa S_bb) per line, over the periods (1 with one period)."""
    return np.abs(cross(a, b)) ** 2 / (cross(a, a).real * cross(b, b).real)


@dataclass(frozen=True)
class Response:
    """One output's estimate per line: H = S_d,y / S_d,u and its coherences."""

    frf: np.ndarray
    coherence: np.ndarray  # gamma²(u, y)
    coherence_excitation: np.ndarray  # min(gamma²(d, u), gamma²(d, y))


@dataclass(frozen=True)
class Estimate:
    """Per excited line: the responses of the outputs, the loop gain when asked, and the periods used."""

    f_hz: np.ndarray
    outputs: dict[str, Response]
    loop: np.ndarray | None  # L = -S_d,c / S_d,u
    coherence_loop: np.ndarray | None  # gamma²(u, c)
    periods: int


def estimate(
    d: np.ndarray,
    u: np.ndarray,
    outputs: dict[str, np.ndarray],
    k: np.ndarray,
    period_s: float,
    starts: list[int],
    n_per_period: int,
    feedback: np.ndarray | None = None,
) -> Estimate:
    """Per-line estimates at harmonics k of the excitation d, the injected input u (= feedback + d) and each
    output, from the periods starting at `starts` (every tick recorded)."""
    if not starts:
        raise ValueError("the run holds no period after the settling periods of its realization")
    D = line_spectra(d, starts, n_per_period, k)
    U = line_spectra(u, starts, n_per_period, k)
    S_dd, S_uu, S_ud = cross(D, D).real, cross(U, U).real, cross(U, D)
    responses = {}
    for name, y in outputs.items():
        Y = line_spectra(y, starts, n_per_period, k)
        S_yy, S_yd = cross(Y, Y).real, cross(Y, D)
        excitation = np.minimum(np.abs(S_ud) ** 2 / (S_dd * S_uu), np.abs(S_yd) ** 2 / (S_dd * S_yy))
        responses[name] = Response(S_yd / S_ud, np.abs(cross(Y, U)) ** 2 / (S_uu * S_yy), excitation)
    loop = coherence_loop = None
    if feedback is not None:
        C = line_spectra(feedback, starts, n_per_period, k)
        loop = -cross(C, D) / S_ud
        coherence_loop = np.abs(cross(C, U)) ** 2 / (S_uu * cross(C, C).real)
    return Estimate(np.asarray(k) / period_s, responses, loop, coherence_loop, len(starts))


@dataclass(frozen=True)
class Comparison:
    """Measured over model, per line, in dB and degrees."""

    f_hz: np.ndarray
    error_db: np.ndarray
    error_deg: np.ndarray

    def within(self, f_max_hz: float) -> Comparison:
        """The lines up to f_max_hz."""
        keep = self.f_hz <= f_max_hz * (1 + 1e-12)
        return Comparison(self.f_hz[keep], self.error_db[keep], self.error_deg[keep])

    def summary(self) -> dict[str, float | int]:
        """Band, number of lines and the largest errors."""
        return {
            "f_min_hz": float(self.f_hz.min()),
            "f_max_hz": float(self.f_hz.max()),
            "lines": int(self.f_hz.size),
            "max_abs_error_db": float(np.abs(self.error_db).max()),
            "max_abs_error_deg": float(np.abs(self.error_deg).max()),
        }


def compare(f_hz: np.ndarray, measured: np.ndarray, model: np.ndarray) -> Comparison:
    """Errors of measured against model: 20 log10 |measured / model| and its angle in degrees."""
    ratio = measured / model
    return Comparison(f_hz, 20.0 * np.log10(np.abs(ratio)), np.degrees(np.angle(ratio)))
