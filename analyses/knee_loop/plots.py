"""PNGs of the loop analysis: Bode of plant and loop gains, closed-loop steps, and the frequency-response
validation (model against co-simulation, with the error per line). Degrees only here, at the edge."""

from __future__ import annotations

import math
from collections.abc import Sequence
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import control
import matplotlib.pyplot as plt
import numpy as np

from analyses.knee_loop.freqresp import Validation
from analyses.knee_loop.loop_analysis import (
    LoopReport,
    closed_loop,
    frequency_grid,
    frequency_response,
    loop_gain,
    step_times,
)
from plants.knee_drive_linear import angle_from_pwm, discrete_cosim, discrete_zoh


def _db(x: np.ndarray) -> np.ndarray:
    return 20.0 * np.log10(np.abs(x))


def _deg(x: np.ndarray) -> np.ndarray:
    return np.degrees(np.unwrap(np.angle(x)))


def _finish(fig: plt.Figure, path: Path) -> None:
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


def plot_bode(plant: control.StateSpace, reports: Sequence[tuple[str, LoopReport]], delay: int, path: Path) -> None:
    """Plant pwm -> theta, and for each set of gains the loop gain L (crossover and margins marked) and the
    closed-loop r -> theta."""
    P = angle_from_pwm(plant)
    w = frequency_grid(plant.dt, 2 * math.pi * 0.01, 1500)
    f = w / (2 * math.pi)
    fig, (ax_m, ax_p, ax_t) = plt.subplots(3, 1, figsize=(9, 10), sharex=True)
    resp = frequency_response(P, w)
    ax_m.semilogx(f, _db(resp), color="0.4", label="plant P, rad/PWM")
    ax_p.semilogx(f, _deg(resp), color="0.4", label="plant P")
    for (label, report), color in zip(reports, ("C0", "C3"), strict=False):
        g, m = report.gains, report.margins
        L = frequency_response(loop_gain(P, g, delay), w)
        text = f"{label}: Kp {g.Kp:.4g}, Ki {g.Ki:.4g}, Kd {g.Kd:.3g}"
        ax_m.semilogx(f, _db(L), color=color, label=f"L, {text}")
        ax_p.semilogx(
            f, _deg(L), color=color, label=f"L: PM {m.phase_margin_deg:.1f} deg, GM {m.gain_margin_db:.1f} dB"
        )
        ax_m.axvline(m.crossover_hz, color=color, linestyle=":", linewidth=1)
        if math.isfinite(m.phase_crossover_hz):
            ax_p.axvline(m.phase_crossover_hz, color=color, linestyle=":", linewidth=1)
        if m.stable:
            T = frequency_response(closed_loop(plant, g, delay).theta, w)
            ax_t.semilogx(f, _db(T), color=color, label=f"{label}: -3 dB at {report.bandwidth_hz:.2f} Hz")
    ax_m.axhline(0.0, color="k", linewidth=0.6)
    ax_p.axhline(-180.0, color="k", linewidth=0.6)
    ax_t.axhline(-3.0, color="k", linewidth=0.6, linestyle="--")
    ax_m.set_ylabel("magnitude [dB]")
    ax_p.set_ylabel("phase [deg]")
    ax_t.set_ylabel("closed loop r -> theta [dB]")
    ax_t.set_ylim(-40, 10)
    ax_t.set_xlabel("frequency [Hz]")
    ax_m.set_title("Knee position loop (discrete co-simulation model, encoder delay included)")
    for ax in (ax_m, ax_p, ax_t):
        ax.grid(True, which="both", alpha=0.3)
        ax.legend(fontsize=8, loc="best")
    _finish(fig, path)


def plot_steps(plant: control.StateSpace, reports: Sequence[tuple[str, LoopReport]], delay: int, path: Path) -> None:
    """Closed-loop response of knee angle, PWM and current to a reference step of each report's size."""
    fig, axes = plt.subplots(3, 1, figsize=(9, 9), sharex=True)
    t_end = 1.0
    for (label, report), color in zip(reports, ("C0", "C3"), strict=False):
        if not report.margins.stable:
            continue
        loop = closed_loop(plant, report.gains, delay)
        t = step_times(plant.dt, t_end)
        step = report.step_rad
        theta = control.step_response(loop.theta, T=t).outputs.reshape(-1) * step
        u = control.step_response(loop.pwm, T=t).outputs.reshape(-1) * step
        text = (
            f"{label}: rise {1e3 * report.rise_time_s:.0f} ms, overshoot {report.overshoot_pct:.1f} %, "
            f"settling {1e3 * report.settling_time_s:.0f} ms"
        )
        axes[0].plot(t, np.degrees(theta), color=color, label=text)
        axes[1].plot(t, u, color=color, label=f"{label}: peak {report.peak_pwm:.0f} PWM")
        if loop.current is not None:
            i = control.step_response(loop.current, T=t).outputs.reshape(-1) * step
            axes[2].plot(t, i, color=color, label=f"{label}: peak {report.peak_current_a:.1f} A")
    step_deg = math.degrees(reports[0][1].step_rad)
    axes[0].set_ylabel("knee angle - theta0 [deg]")
    axes[0].set_title(f"Linear closed loop, {step_deg:.3g} deg reference step (no PWM clip, no current limit)")
    axes[1].set_ylabel("PWM - holding PWM")
    axes[2].set_ylabel("current - holding current [A]")
    axes[2].set_xlabel("time [s]")
    for ax in axes:
        ax.grid(True, alpha=0.3)
        ax.legend(fontsize=8, loc="best")
    _finish(fig, path)


def plot_freqresp(validation: Validation, path: Path) -> None:
    """Model (discrete co-simulation model, and ZOH of the continuous plant) against the co-simulated lines;
    below, the error of each line in dB and degrees, and the coherence. A second column for the loop gain."""
    est, H = validation.estimates, validation.step_s
    has_loop = validation.loop is not None
    cols = 2 if has_loop else 1
    fig, axes = plt.subplots(5, cols, figsize=(8 * cols, 13), sharex=True, squeeze=False)
    w = frequency_grid(H, 2 * math.pi * est.f_hz.min() * 0.7, 1500)
    f = w / (2 * math.pi)
    P_cosim = frequency_response(angle_from_pwm(discrete_cosim(validation.drive, H)), w)
    P_zoh = frequency_response(angle_from_pwm(discrete_zoh(validation.drive, H)), w)
    columns = [("plant P = theta / pwm [rad/PWM]", P_cosim, P_zoh, est.plant, validation.plant, est.coherence)]
    if has_loop and validation.loop is not None and est.loop is not None and est.coherence_loop is not None:
        loop = find_loop_model(validation, w)
        title = f"loop gain L = C_y z^-{validation.loop_delay} P"
        columns.append((title, loop, None, est.loop, validation.loop, est.coherence_loop))
    f_acc = validation.acceptance_hz
    for c, (title, model, zoh, measured, cmp, coherence) in enumerate(columns):
        ax = axes[:, c]
        ax[0].semilogx(f, _db(model), color="C0", label="linear model (co-simulation scheme)")
        ax[1].semilogx(f, _deg(model), color="C0")
        if zoh is not None:
            ax[0].semilogx(f, _db(zoh), color="C2", linestyle="--", label="ZOH of the continuous model")
            ax[1].semilogx(f, _deg(zoh), color="C2", linestyle="--")
        ax[0].semilogx(est.f_hz, _db(measured), "o", color="C3", markersize=4, label="co-simulation (FMUs)")
        phase_model = np.interp(np.log(est.f_hz), np.log(f), _deg(model))
        ax[1].semilogx(est.f_hz, phase_model + cmp.error_deg, "o", color="C3", markersize=4)
        keep = est.f_hz <= f_acc * (1 + 1e-12)
        s = cmp.within(f_acc).summary()
        ax[2].semilogx(est.f_hz, cmp.error_db, "o-", color="C3", markersize=3)
        ax[3].semilogx(est.f_hz, cmp.error_deg, "o-", color="C3", markersize=3)
        if zoh is not None:
            ax[2].semilogx(est.f_hz, validation.zoh.error_db, "s--", color="C2", markersize=3, label="ZOH model")
            ax[3].semilogx(est.f_hz, validation.zoh.error_deg, "s--", color="C2", markersize=3, label="ZOH model")
        for row, limit in ((2, 1.0), (3, 5.0)):
            ax[row].axhline(limit, color="k", linestyle=":", linewidth=0.8)
            ax[row].axhline(-limit, color="k", linestyle=":", linewidth=0.8)
        label = "gamma² (pwm, theta)" if zoh is not None else "gamma² (pwm, controller command)"
        ax[4].semilogx(est.f_hz, coherence, "o-", color="C1", markersize=3, label=label)
        if zoh is not None:
            ax[4].semilogx(
                est.f_hz, est.coherence_excitation, "x", color="C4", label="min gamma² (excitation, pwm | theta)"
            )
        ax[4].axhline(0.95, color="k", linestyle=":", linewidth=0.8)
        ax[0].set_title(
            f"{title}\n{s['f_min_hz']:g}-{s['f_max_hz']:g} Hz: max |error| {s['max_abs_error_db']:.3f} dB, "
            f"{s['max_abs_error_deg']:.2f} deg; min coherence {coherence[keep].min():.5f}"
        )
        ax[0].set_ylabel("magnitude [dB]")
        ax[1].set_ylabel("phase [deg]")
        ax[2].set_ylabel("error [dB]")
        ax[3].set_ylabel("error [deg]")
        ax[4].set_ylabel("coherence")
        ax[4].set_ylim(min(0.9, float(coherence.min()) - 0.01), 1.005)
        ax[4].set_xlabel("frequency [Hz]")
        for a in ax:
            a.axvline(f_acc, color="0.5", linestyle="--", linewidth=0.8)
            a.grid(True, which="both", alpha=0.3)
        for a in (ax[0], ax[2], ax[3], ax[4]):
            if a.get_legend_handles_labels()[0]:
                a.legend(fontsize=8, loc="best")
    _finish(fig, path)


def find_loop_model(validation: Validation, w: np.ndarray) -> np.ndarray:
    """The loop-gain model of a validation on a dense grid (the gains and delay of its comparison)."""
    assert validation.loop_gains is not None
    P = angle_from_pwm(discrete_cosim(validation.drive, validation.step_s))
    return frequency_response(loop_gain(P, validation.loop_gains, validation.loop_delay), w)
