"""A source kind, a duration unit and a metric kind defined outside the project (sawtooth_plugin.py, declared
through a temporary dist-info) load, check and run in a scenario like the shipped kinds: nothing in
orchestrator/ names them."""

from __future__ import annotations

import json
from collections.abc import Iterator
from pathlib import Path

import numpy as np
import pytest
from plugin_support import installed

from orchestrator import paths
from orchestrator.cli import main
from orchestrator.errors import ScenarioError
from orchestrator.scenario import load_scenario

STEP_S, PERIOD_S, AMPLITUDE = 0.001, 0.25, 2.0

SCENARIO = f"""
name: sawtooth_peak
step_s: {STEP_S}
duration: {{teeth: 3}}
components:
  saw: {{kind: sawtooth, amplitude: {AMPLITUDE}, period_s: {PERIOD_S}}}
  ctl:
    kind: controller
    class: controllers.excitation:PlantInputInjection
    parameters: {{limit: {{from: saw.amplitude}}}}
    inputs: {{d: 0.0}}
connections: [saw.y -> ctl.u]
metrics:
  - {{kind: peak, name: p, signal: ctl.pwm}}
  - {{kind: peak, name: second, signal: saw.y, teeth: [1, 1.5]}}
"""


@pytest.fixture
def outside(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> Iterator[Path]:
    with installed({"sawtooth": "sawtooth_plugin"}, tmp_path, monkeypatch):
        yield tmp_path


def _scenario(folder: Path, text: str = SCENARIO) -> Path:
    path = folder / "saw.yaml"
    path.write_text(text, encoding="utf-8")
    return path


def test_an_outside_metric_kind_runs_in_a_scenario(outside: Path, capsys: pytest.CaptureFixture[str]) -> None:
    """Duration in the outside unit (3 teeth), a window in it, and the peaks against the sawtooth's samples."""
    out = outside / "out"
    assert main(["run", str(_scenario(outside)), "--out", str(out)]) == 0
    summary = json.loads((out / "summary.json").read_text(encoding="utf-8"))
    t = np.arange(round(3 * PERIOD_S / STEP_S) + 1) * STEP_S  # the run's communication points
    y = AMPLITUDE * np.mod(t / PERIOD_S, 1.0)
    assert summary["steps"] == t.size - 1
    assert summary["metrics"]["p"] == pytest.approx(y.max(), abs=1e-12)
    second = (t >= PERIOD_S - 1e-12) & (t <= 1.5 * PERIOD_S + 1e-12)
    assert summary["metrics"]["second"] == pytest.approx(y[second].max(), abs=1e-12)
    assert summary["metrics"]["second_t"] == pytest.approx(t[second][np.argmax(y[second])], abs=1e-12)
    assert summary["sawteeth"] == {"saw": {"period_s": PERIOD_S}}  # the kind's summary section
    capsys.readouterr()
    assert main(["list"]) == 0
    listing = capsys.readouterr().out
    assert "peak" in listing and "sawtooth" in listing and "teeth" in listing


def test_outside_kinds_get_the_engines_load_checks(outside: Path) -> None:
    """A window past the run is refused in the outside unit's own terms, the metric kind's own check runs,
    an unknown kind names the outside ones, and {from:} read the outside source's values (the run's clip)."""
    cases = [
        (SCENARIO.replace("teeth: [1, 1.5]", "teeth: [2, 5]"), "metrics.1.teeth", "set duration.teeth to 5 or more"),
        (SCENARIO.replace("signal: ctl.pwm}", "signal: saw.y, at_least: 3}"), "metrics.0.at_least", "never reaches 3"),
        (SCENARIO.replace("kind: peak, name: p", "kind: peek, name: p"), "metrics.0", "(did you mean peak?)"),
        (SCENARIO.replace("amplitude: 2.0", "amplitude: -1"), "components.saw.amplitude", "must be > 0"),
        (SCENARIO.replace("duration: {teeth: 3}", "duration: {seconds: 0.5}").replace("[1, 1.5]", "[1, 3]"),
         "metrics.1.teeth", "set duration.seconds to 0.75 or more"),
    ]
    for text, field, problem in cases:
        with pytest.raises(ScenarioError) as info:
            load_scenario(_scenario(outside, text))
        assert info.value.field == field and problem in info.value.problem, (field, info.value)
    assert load_scenario(_scenario(outside)).controllers["ctl"].controller.values["limit"] == AMPLITUDE


def test_the_outside_kinds_are_unknown_without_their_plugin(tmp_path: Path) -> None:
    with pytest.raises(ScenarioError, match=r"duration\.teeth: unknown key; allowed: seconds, strides"):
        load_scenario(_scenario(tmp_path))
    text = SCENARIO.replace("duration: {teeth: 3}", "duration: {seconds: 1}")
    with pytest.raises(ScenarioError, match=r"components\.saw: unknown kind 'sawtooth'; allowed: signals, "):
        load_scenario(_scenario(tmp_path, text))


def test_the_engine_names_no_domain() -> None:
    """orchestrator/ (Python and C) names no gait, stance, stride, prosthesis, knee, body segment or seed paper:
    those live in the packages that plug in (the project's name, kneecosim, is not a knee)."""
    import re

    words = re.compile(
        r"(?<![a-z])(knee(?!cosim)|gait|stance|stride|prosthe|thigh|shank|exoskelet|perturbat|wbds|mlascs|"
        r"hip(?![a-z])|swing(?![a-z])|seed (paper|0\d\d))",
        re.IGNORECASE,
    )
    found = [
        f"{path.relative_to(paths.ROOT)}:{n}: {line.strip()}"
        for path in sorted((paths.ROOT / "orchestrator").rglob("*"))
        if path.suffix in (".py", ".c", ".h")
        for n, line in enumerate(path.read_text(encoding="utf-8").splitlines(), 1)
        if words.search(line)
    ]
    assert not found, "\n".join(found)
