"""The multisine signal source (orchestrator/sources.py, scenario_schema.MultisineSignal) that frequency-response
experiments excite a plant with: periodic on its lines, seeded, and one-line errors for bands it cannot fill."""

from __future__ import annotations

from collections.abc import Callable
from pathlib import Path
from typing import Any

import numpy as np
import pytest

from orchestrator.errors import ScenarioError
from orchestrator.scenario import load_scenario
from orchestrator.scenario_schema import MultisineSignal, SignalSourceConfig
from orchestrator.sources import SignalSource, multisine_lines, multisine_phases


def _multisine(**extra: Any) -> MultisineSignal:
    """A 2 s multisine of 0.5-100 Hz at amplitude 1, with `extra` fields."""
    base: dict[str, Any] = {"type": "multisine", "unit": "1", "period_s": 2.0, "f_min_hz": 0.5, "f_max_hz": 100.0}
    return MultisineSignal.model_validate(base | {"amplitude": 1.0, **extra})


def _config(spec: MultisineSignal) -> SignalSourceConfig:
    """A signals component with the one output x."""
    return SignalSourceConfig(kind="signals", outputs={"x": spec})


def test_multisine_is_periodic_on_its_lines_and_seeded() -> None:
    """Exactly periodic, energy only at the (odd) excited harmonics with the given amplitudes, the same signal
    for the same seed, another for another seed, new phases for each realization."""
    spec = _multisine(slope_db_per_decade=-20.0, realizations=2, periods_per_realization=2)
    k, amplitude = multisine_lines(spec)
    assert np.all(k % 2 == 1) and amplitude[0] == 1.0
    assert amplitude[-1] == pytest.approx((k[-1] / k[0]) ** -1.0)
    n = 2000  # samples per period at 1 kHz
    t = np.arange(8 * n) * 1e-3
    src = SignalSource("s", _config(spec), seed=7)
    x = src.sample(t)[0]
    np.testing.assert_allclose(x[:n], x[n : 2 * n], atol=1e-12)
    assert not np.allclose(x[:n], x[2 * n : 3 * n])  # second realization
    np.testing.assert_allclose(x[:n], x[4 * n : 5 * n], atol=1e-11)  # realizations cycle
    spectrum = np.abs(np.fft.rfft(x[:n])) * 2 / n
    np.testing.assert_allclose(spectrum[k], amplitude, rtol=1e-9)
    others = np.delete(spectrum, k)
    assert others.max() < 1e-9
    np.testing.assert_array_equal(SignalSource("s", _config(spec), seed=7).sample(t), src.sample(t))
    assert not np.array_equal(multisine_phases(spec, 7), multisine_phases(spec, 8))


def test_bad_multisine_gives_one_line_errors(
    base_scenario: dict[str, Any], write_scenario: Callable[..., Path]
) -> None:
    """A band with no harmonic, or f_max below f_min, is refused with file, line and field."""
    for bad, problem in (
        ({"f_min_hz": 0.21, "f_max_hz": 0.29, "period_s": 10.0}, "no odd harmonic"),
        ({"f_min_hz": 5.0, "f_max_hz": 1.0}, "lies below f_min_hz"),
    ):
        data = dict(base_scenario)
        spec = {"type": "multisine", "unit": "1", "period_s": 1.0, "amplitude": 1.0, **bad}
        data["components"] = {**data["components"], "probe": {"kind": "signals", "outputs": {"d": spec}}}
        with pytest.raises(ScenarioError) as err:
            load_scenario(write_scenario(data))
        text = str(err.value)
        assert "components.probe.outputs.d" in text and problem in text and "\n" not in text
        assert text.split(":")[1].isdigit()  # file:line: field: problem
