"""Thigh phase-portrait estimator on hand-worked sinusoids, and on every shipped Fukuchi trial.

For phi = c + A cos(2πt/T) the normalized portrait is the unit circle, θ = 2πt/T, and with anchors half
a cycle apart the phase is linear in time; with Winter's anchors it is linear on each half swing.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from controllers.prosthesis.phase_estimator import PhaseEstimator, PortraitScale
from kneecosim.gait import GaitReference, load_shipped_trial, shipped_trials
from kneecosim.gait.winter import winter_normal

TICK = 1e-3
A, C, PERIOD = 0.3, 0.05, 1.2
WINTER_MAX, WINTER_MIN = 0.8714, 0.5286  # Winter's thigh extrema, as the controller's defaults
WINTER_SCALE = PortraitScale(0.0953, 0.2871, 2.707, 1.396)


def wrapped(a: np.ndarray) -> np.ndarray:
    return (a + 0.5) % 1.0 - 0.5


def cosine(t: np.ndarray, a: float = A, period: float = PERIOD) -> tuple[np.ndarray, np.ndarray]:
    k = 2 * math.pi / period
    return C + a * np.cos(k * t), -a * k * np.sin(k * t)


def estimator(scale: PortraitScale, stride_s: float, **kw: float) -> PhaseEstimator:
    anchors = {"phase_at_max": 0.25, "phase_at_min": 0.75} | kw
    return PhaseEstimator(initial=scale, initial_stride_s=stride_s, **anchors)  # type: ignore[arg-type]


def run(est: PhaseEstimator, t: np.ndarray, phi: np.ndarray, w: np.ndarray) -> np.ndarray:
    return np.array([est.update(float(a), float(b), float(c)) for a, b, c in zip(t, phi, w, strict=True)])


EXACT = PortraitScale(C, A, A * 2 * math.pi / PERIOD, A * 2 * math.pi / PERIOD)


@pytest.mark.parametrize("tau", [0.0, 0.2])
def test_pure_sine_gives_a_phase_linear_in_time(tau: float) -> None:
    t = np.arange(0.0, 5 * PERIOD, TICK)
    est = estimator(EXACT, PERIOD, time_constant_s=tau)
    phase = run(est, t, *cosine(t))
    # the observer's clock starts once the thigh moves (|w| >= still_w, 4 ms after this start at rest); its
    # 0.01 lag then decays as exp(-t / 0.2 s)
    settled = t >= (0.0 if tau == 0.0 else 2 * PERIOD)
    assert np.max(np.abs(wrapped(phase - (0.25 + t / PERIOD))[settled])) < 1e-5
    assert est.strides == 3 and est.stride_s == pytest.approx(PERIOD, abs=1e-9)
    assert est.locked and est.rate == pytest.approx(1 / PERIOD, rel=1e-3)


def test_winter_anchors_map_the_extrema_and_are_linear_on_each_half_swing() -> None:
    t = np.arange(0.0, 3 * PERIOD, TICK)
    phase = run(estimator(EXACT, PERIOD, phase_at_max=WINTER_MAX, phase_at_min=WINTER_MIN), t, *cosine(t))
    back = (WINTER_MIN - WINTER_MAX) % 1.0  # 0.657 of the cycle from thigh maximum to minimum
    s = (t / PERIOD) % 1.0
    expected = np.where(s < 0.5, WINTER_MAX + 2 * s * back, WINTER_MIN + 2 * (s - 0.5) * (1 - back)) % 1.0
    assert np.max(np.abs(wrapped(phase - expected))) < 1e-5


def test_start_up_from_a_wrong_scale_locks_at_the_first_full_loop() -> None:
    """Before the first stride the Winter scale is wrong for this sine; the thigh maxima are still exact
    stride boundaries (θ = 0 wherever ω = 0 above mid-range), so the phase is exact from then on."""
    t = np.arange(0.3, 5 * PERIOD, TICK)  # start mid-stride, a quarter before the minimum
    est = estimator(WINTER_SCALE, 1.0)
    phase = run(est, t, *cosine(t, a=0.45))
    assert np.all((phase >= 0.0) & (phase < 1.0)) and np.all(np.isfinite(phase))
    late = t >= 2 * PERIOD
    assert np.max(np.abs(wrapped(phase - (0.25 + t / PERIOD))[late])) < 1e-5
    assert est.locked and est.strides == 3


def test_stopped_thigh_holds_the_phase() -> None:
    t = np.arange(0.0, 6.0, TICK)
    phi, w = cosine(t)
    t_stop = 1.7 * PERIOD
    stop = t >= t_stop
    phi[stop], w[stop] = phi[~stop][-1], 0.0
    for tau in (0.0, 0.2):
        est = estimator(EXACT, PERIOD, time_constant_s=tau, hold_s=0.1)
        phase = run(est, t, phi, w)
        at_stop = 0.25 + t[~stop][-1] / PERIOD
        # the portrait phase holds at once; the observer's stride clock runs on for hold_s at most
        assert np.max(np.abs(wrapped(phase[stop] - at_stop))) <= 0.1 / PERIOD + 1e-6
        assert np.ptp(phase[t >= t_stop + 0.1 + 5 * tau]) < 1e-9  # then it does not move at all
        assert est.rate == 0.0 and not est.moving


def test_thigh_moving_back_does_not_move_the_phase_back() -> None:
    t = np.arange(0.0, 2.0 * PERIOD, TICK)
    phi, w = cosine(t)
    back = (t > 1.3 * PERIOD) & (t < 1.45 * PERIOD)  # in mid-forward swing the thigh reverses briefly
    w[back] = -w[back]
    phase = run(estimator(EXACT, PERIOD), t, phi, w)
    steps = wrapped(np.diff(phase))
    assert np.all(steps >= -1e-12)


@pytest.mark.parametrize("tau", [0.0, 0.2])
def test_speed_change_relocks_within_three_strides(tau: float) -> None:
    """1.2 s strides of ±0.3 rad, then 0.8 s strides of ±0.2 rad, joined at a thigh maximum."""
    t1, a2, t2 = PERIOD, 0.2, 0.8
    t_switch = 3 * t1
    t = np.arange(0.0, t_switch + 5 * t2, TICK)
    after = t >= t_switch
    phi, w = cosine(t)
    phi2, w2 = cosine(t - t_switch, a=a2, period=t2)
    phi[after], w[after] = phi2[after], w2[after]
    est = estimator(EXACT, PERIOD, time_constant_s=tau)
    phase = run(est, t, phi, w)
    truth = np.where(after, 0.25 + (t - t_switch) / t2, 0.25 + t / t1)
    err = np.abs(wrapped(phase - truth))
    assert err[after & (t < t_switch + t2)].max() > 0.01  # the first new stride runs on the old scale
    settled = t >= t_switch + (1 if tau == 0.0 else 3) * t2  # the observer decays as exp(-t / 0.2 s)
    assert err[settled].max() < 1e-3
    assert est.stride_s == pytest.approx(t2, abs=1e-9)


def test_invalid_arguments() -> None:
    with pytest.raises(ValueError, match="phase_at_max"):
        estimator(EXACT, PERIOD, phase_at_max=1.0)
    with pytest.raises(ValueError, match="differ"):
        estimator(EXACT, PERIOD, phase_at_max=0.3, phase_at_min=0.3)
    est = estimator(EXACT, PERIOD)
    est.update(1.0, 0.0, 0.0)
    with pytest.raises(ValueError, match="advance in time"):
        est.update(1.0, 0.0, 0.0)


# --- real walking -------------------------------------------------------------------------------

STRIDES, SKIP = 6, 2  # evaluate strides 3..6: the first two include start-up and the first rescaling
#: What the phase must beat on real walking is computed per trial, not copied: (1) the portrait phase alone
#: (time constant 0), which the observer exists to improve on; (2) the error of the mistake the anchors are
#: there to avoid, phase 0 (heel strike) put at the thigh maximum: the distance from the trial's own thigh
#: maximum to heel strike, in cycles. An estimator that is not closer to the truth everywhere than that places
#: the knee template no better than ignoring where heel strike falls in the thigh's cycle.


def rmse(err: np.ndarray) -> float:
    return float(np.sqrt(np.mean(err**2)))


def misanchoring_error(subject: str, trial: str) -> float:
    """|phase of the thigh maximum - 0| in cycles, from the trial's own (periodic) thigh curve."""
    ref = GaitReference(load_shipped_trial(subject, trial))
    p = np.linspace(0.0, 1.0, 20001)[:-1]
    return float(abs(wrapped(p[ref.spline("thigh_phi")(p * ref.stride_s).argmax()])))


def winter_estimator(tau: float) -> PhaseEstimator:
    return PhaseEstimator(
        phase_at_max=WINTER_MAX, phase_at_min=WINTER_MIN, initial=WINTER_SCALE, initial_stride_s=1.1396,
        time_constant_s=tau,
    )  # fmt: skip


@pytest.fixture(scope="module")
def fukuchi_errors() -> dict[tuple[str, str], dict[float, np.ndarray]]:
    out = {}
    for subject, trial in shipped_trials():
        ref = GaitReference(load_shipped_trial(subject, trial))
        t = np.arange(0.0, STRIDES * ref.stride_s, TICK)
        sample = ref.sample(t)
        keep = t >= SKIP * ref.stride_s
        out[(subject, trial)] = {
            tau: wrapped(run(winter_estimator(tau), t, sample["thigh_phi"], sample["thigh_w"]) - sample["phase"])[keep]
            for tau in (0.0, 0.2)
        }
    return out


@pytest.mark.parametrize(("subject", "trial"), shipped_trials())
def test_phase_error_on_every_shipped_trial(
    subject: str, trial: str, fukuchi_errors: dict[tuple[str, str], dict[float, np.ndarray]]
) -> None:
    """Observer (0.2 s, the controller's default) better than the portrait phase alone, and both closer to the
    truth everywhere than phase 0 at the thigh maximum would be (`pytest -s` prints the figures)."""
    err = fukuchi_errors[(subject, trial)]
    observer, portrait, bound = rmse(err[0.2]), rmse(err[0.0]), misanchoring_error(subject, trial)
    print(f"\n{subject} {trial}: phase RMSE {observer:.4f} (portrait alone {portrait:.4f}), max |error| "
          f"{np.abs(err[0.2]).max():.4f}, phase 0 at the thigh maximum would be {bound:.4f} off")  # fmt: skip
    assert observer < portrait, f"{subject} {trial}: observer {observer:.4f}, portrait alone {portrait:.4f}"
    assert np.abs(err[0.2]).max() < bound
    assert portrait < bound


def test_observer_beats_the_portrait_alone_on_average(
    fukuchi_errors: dict[tuple[str, str], dict[float, np.ndarray]],
) -> None:
    """Over the shipped trials the observer removes at least a fifth of the portrait phase's RMSE."""
    mean = {tau: np.mean([rmse(e[tau]) for e in fukuchi_errors.values()]) for tau in (0.0, 0.2)}
    print(f"\nmean phase RMSE: observer {mean[0.2]:.4f}, portrait alone {mean[0.0]:.4f}")
    assert mean[0.2] < 0.8 * mean[0.0]


@pytest.mark.parametrize(("subject", "trial"), shipped_trials())
def test_winter_anchors_agree_with_fukuchi_heel_strike_timing(subject: str, trial: str) -> None:
    """Heel strike (phase 0) is not at the thigh maximum: on every trial the thigh's maximum and minimum fall
    near Winter's anchors and the maximum late in the cycle (`pytest -s` prints each trial's)."""
    ref = GaitReference(load_shipped_trial(subject, trial))
    p = np.linspace(0.0, 1.0, 20001)[:-1]
    thigh = ref.spline("thigh_phi")(p * ref.stride_s)
    print(f"\n{subject} {trial}: thigh maximum at {p[thigh.argmax()]:.3f}, minimum at {p[thigh.argmin()]:.3f}")
    assert abs(p[thigh.argmax()] - WINTER_MAX) < 0.045
    assert abs(p[thigh.argmin()] - WINTER_MIN) < 0.055
    assert p[thigh.argmax()] > 0.84


def test_default_anchors_and_scale_are_winters() -> None:
    w = winter_normal()
    p = np.linspace(0.0, 1.0, 100001)[:-1]
    hip, rate = w.at("hip", p), w.at("hip", p, 1) / w.stride_s
    assert p[hip.argmax()] == pytest.approx(WINTER_MAX, abs=2e-4)
    assert p[hip.argmin()] == pytest.approx(WINTER_MIN, abs=2e-4)
    expected = PortraitScale.from_extremes(hip.min(), hip.max(), rate.min(), rate.max())
    for name in ("phi_mid", "phi_half", "w_forward", "w_backward"):
        assert getattr(WINTER_SCALE, name) == pytest.approx(getattr(expected, name), abs=1e-3), name


@pytest.mark.parametrize(
    ("first", "then"),
    [(("WBDS01", "T03"), ("WBDS01", "T07")), (("WBDS03", "T07"), ("WBDS03", "T01")),
     (("WBDS04", "T01"), ("WBDS04", "T07")), (("WBDS02", "T07"), ("WBDS02", "T01"))],
)  # fmt: skip
def test_speed_change_on_real_walking_relocks_by_the_third_stride(
    first: tuple[str, str], then: tuple[str, str], fukuchi_errors: dict[tuple[str, str], dict[float, np.ndarray]]
) -> None:
    """Three strides of one trial, then the subject's other speed from its heel strike on (the thigh jumps
    there): the first stride after the change runs on the old scale, and strides 3-6 are back within 20 % of
    the new trial's own figure from a standing start (the same strides in `fukuchi_errors`)."""
    ref1, ref2 = (GaitReference(load_shipped_trial(*key)) for key in (first, then))
    t_switch = 3 * ref1.stride_s
    t = np.arange(0.0, t_switch + 6 * ref2.stride_s, TICK)
    before = t < t_switch
    s1, s2 = ref1.sample(t), ref2.sample(t - t_switch)
    phi, w, truth = (np.where(before, s1[k], s2[k]) for k in ("thigh_phi", "thigh_w", "phase"))
    err = wrapped(run(winter_estimator(0.2), t, phi, w) - truth)
    first_stride = (~before) & (t < t_switch + ref2.stride_s)
    settled = t >= t_switch + 2 * ref2.stride_s
    own = rmse(fukuchi_errors[then][0.2])
    print(f"\n{first} -> {then}: RMSE {rmse(err[first_stride]):.4f} in the first stride after the change, "
          f"{rmse(err[settled]):.4f} in strides 3-6 ({own:.4f} on {then} alone)")  # fmt: skip
    assert rmse(err[first_stride]) > 2.0 * own  # the change is seen: the test can tell relocking from not
    assert rmse(err[settled]) <= 1.2 * own
