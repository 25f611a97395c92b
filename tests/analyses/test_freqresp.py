"""The frequency-response validation (analyses/knee_loop/freqresp.py): acceptance, estimator, experiment errors.

THE ACCEPTANCE TEST (issue 5): the co-simulated FMUs of scenarios/prosthesis_freqresp.yaml agree with the
discrete linear model within 1 dB and 5 deg at every excited line from 0.1 Hz to 1/(10 H), with coherence
above 0.95 at every line."""

from __future__ import annotations

import math
from typing import Any

import numpy as np
import pytest
from scipy.signal import lfilter

from analyses.knee_loop.freqresp import (
    Experiment,
    Validation,
    estimate_lines,
    find_experiment,
    validate,
)
from orchestrator import paths
from orchestrator.errors import ScenarioError
from orchestrator.scenario import load_scenario
from orchestrator.scenario_schema import MultisineSignal
from orchestrator.sources import SignalSource, multisine_phases

SCENARIO = paths.ROOT / "scenarios" / "prosthesis_freqresp.yaml"


def readme_quotes(text: str) -> bool:
    """Whether the project README ("Loop analysis") contains text, so that the figure it quotes is the one this
    test computed (line breaks and runs of spaces count as one)."""
    return " ".join(text.split()) in " ".join((paths.ROOT / "README.md").read_text(encoding="utf-8").split())


@pytest.fixture(scope="module")
def validation() -> Validation:
    for name in ("Actuator", "Leg", "Sensors"):
        if not paths.fmu_path(name).is_file():
            pytest.skip(f"{name}.fmu is not built: run `kneecosim build` first")
    return validate(load_scenario(SCENARIO))


def test_model_matches_the_cosimulation_within_1_db_and_5_deg(validation: Validation) -> None:
    """Acceptance: every excited line in [0.1 Hz, 1/(10 H)] within 1 dB, 5 deg, coherence > 0.95; `pytest -s`
    prints the figures the README quotes (the same ones `kneecosim analyze` writes to analysis.json)."""
    est = validation.estimates
    band = (est.f_hz >= 0.1 - 1e-12) & (est.f_hz <= 1.0 / (10.0 * validation.step_s) + 1e-9)
    assert validation.acceptance_hz == pytest.approx(100.0)
    assert band.sum() >= 20 and est.f_hz[band].min() == pytest.approx(0.1) and est.f_hz[band].max() > 90.0
    err_db, err_deg = validation.plant.error_db[band], validation.plant.error_deg[band]
    assert np.all(np.abs(err_db) < 1.0), dict(zip(est.f_hz[band], err_db, strict=True))
    assert np.all(np.abs(err_deg) < 5.0), dict(zip(est.f_hz[band], err_deg, strict=True))
    assert np.all(est.coherence[band] > 0.95)
    assert np.all(est.coherence_excitation[band] > 0.95)
    worst = est.f_hz[band][np.argmax(np.abs(err_deg))]
    coherence = math.floor(est.coherence[band].min() * 1e4) / 1e4
    quoted = [
        f"matches the model within {np.abs(err_db).max():.3f} dB and {np.abs(err_deg).max():.2f}° at every line",
        f"the largest phase error, at {worst:g} Hz,",
        f"coherence ≥ {coherence:.4f}",
    ]
    print("\nREADME, Loop analysis: " + "; ".join(quoted))
    for text in quoted:
        assert readme_quotes(text), text


def test_loop_gain_with_encoder_delay_matches_too(validation: Validation) -> None:
    """The PID's loop gain C_y z^-1 P measured at the injection point agrees as well: the one-sample encoder
    latency and KneePid's discrete form are right (`pytest -s` prints the figures the README quotes)."""
    assert validation.loop is not None and validation.loop_delay == 1
    band = validation.loop.within(validation.acceptance_hz)
    assert np.all(np.abs(band.error_db) < 1.0) and np.all(np.abs(band.error_deg) < 5.0)
    quoted = f"C z⁻¹ P within {np.abs(band.error_db).max():.3f} dB and {np.abs(band.error_deg).max():.2f}°"
    print(f"\nREADME, Loop analysis: the loop gain {quoted}")
    assert readme_quotes(quoted), quoted


def test_the_zoh_model_alone_misses_the_coupling(validation: Validation) -> None:
    """The ZOH of the continuous plant ignores how Actuator and Leg exchange torque and knee state at each
    step (step-averaged torque, knee.a one step old): by 100 Hz it is off by more than the 5 deg the
    co-simulation model is held to, which is why the model comparison uses the co-simulation scheme. The
    difference is the two models' own (the co-simulation matches the co-simulation model, above), and
    `pytest -s` prints it as the README quotes it (analysis.json's zoh_model_plant)."""
    zoh = validation.zoh.within(validation.acceptance_hz)
    assert np.abs(zoh.error_deg).max() > 5.0
    assert np.abs(validation.zoh.error_deg[validation.estimates.f_hz < 10.0]).max() < 1.0
    top = int(np.argmax(zoh.f_hz))
    model_only = np.degrees(np.angle(validation.model_zoh / validation.model_plant))[top]
    assert abs(zoh.error_deg[top]) == pytest.approx(abs(model_only), abs=np.abs(validation.plant.error_deg).max())
    quoted = f"The plain ZOH of the continuous model is {np.abs(zoh.error_deg).max():.1f}° off at 100 Hz"
    print(f"\nREADME, Loop analysis: {quoted} (between the two models alone: {abs(model_only):.1f}°)")
    assert readme_quotes(quoted), quoted


def _multisine(**extra: Any) -> MultisineSignal:
    base: dict[str, Any] = {"type": "multisine", "unit": "1", "period_s": 2.0, "f_min_hz": 0.5, "f_max_hz": 100.0}
    return MultisineSignal.model_validate(base | {"amplitude": 1.0, **extra})


def _config(spec: MultisineSignal) -> Any:
    from orchestrator.scenario_schema import SignalSourceConfig

    return SignalSourceConfig(kind="signals", outputs={"x": spec})


def test_estimator_recovers_a_known_filter() -> None:
    """Per-line estimates of y = F(z) u from a periodic multisine through a discrete filter, after the
    transient period, equal F at the lines; coherence 1."""
    spec = _multisine(realizations=2, periods_per_realization=2)
    t = np.arange(4 * 2000) * 1e-3
    d = SignalSource("x", _config(spec), seed=1).sample(t)[0]
    b, a = [0.02, 0.01], [1.0, -1.5, 0.56]
    y = lfilter(b, a, d)
    exp = Experiment("x.d", spec, multisine_phases(spec, 1), "x.d", "p.y", None, "act", "leg")
    est = estimate_lines({"x.d": d, "p.y": y}, exp, 1e-3)
    z = np.exp(2j * math.pi * est.f_hz * 1e-3)
    model = (b[0] + b[1] / z) / (a[0] + a[1] / z + a[2] / z**2)
    np.testing.assert_allclose(est.plant, model, rtol=1e-7)
    assert est.periods == 2 and np.all(est.coherence > 1 - 1e-9)


@pytest.mark.parametrize(
    ("override", "field", "problem"),
    [
        ("excitation.outputs.d.periods_per_realization=1", "periods_per_realization", "at least 2"),
        ("duration.seconds=5", "duration", "shorter than one realization"),
        ("excitation.outputs.d.period_s=0.0105", "period_s", "multiple of step_s"),
    ],
)
def test_experiment_errors_name_the_field(override: str, field: str, problem: str) -> None:
    """An experiment the estimator cannot use is refused before it runs, at the scenario line."""
    with pytest.raises(ScenarioError) as err:
        find_experiment(load_scenario(SCENARIO, overrides=[override]))
    text = str(err.value)
    assert f"{field}: " in text and problem in text and text.split(":")[1].isdigit(), text
