"""The pytest plug-in (orchestrator/testing/) used as a user would: a temporary user project with its own
scenario folder, its own controller and a regression test, run by pytest (pytester): it passes, fails with a
report and a plot, `--kneecosim-update` writes the goldens, a missing golden names the command that creates
it. Plus determinism (same scenario and seed, same bytes) and a plug-in import light enough for every run."""

from __future__ import annotations

import importlib.metadata
import json
import re
import shlex
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from orchestrator.errors import ScenarioError
from orchestrator.testing.golden import GoldenError, Tolerance, compare_golden, dumps, make_golden, sha256_f64
from orchestrator.testing.runs import ScenarioRun, run_for_test

pytest_plugins = ["pytester"]

#: A 50 ms run: a seeded multisine torque through the user's own gain controller into an Inertia FMU.
SCENARIO = """\
name: tiny
step_s: 0.001
duration: {seconds: 0.05}
seed: 3
components:
  drive:
    kind: signals
    outputs:
      u: {type: multisine, unit: N.m, period_s: 0.05, f_min_hz: 20, f_max_hz: 200, amplitude: 0.1}
  gain: {kind: controller, class: lab_gain:Scale, period_s: 0.001}
  body: {kind: fmu, fmu: Inertia, parameters: {J: 0.01}}
connections: [drive.u -> gain.u, gain.y -> body.tau]
"""

CONTROLLER = '''\
"""The user's own controller, in a folder of its own."""

import numpy as np

from kneecosim.component import Controller, Parameter, Port


class Scale(Controller):
    """y = k u."""

    inputs = (Port("u", "N.m", "torque in"),)
    outputs = (Port("y", "N.m", "torque out"),)
    parameters = {"k": Parameter("1", 2.0, description="gain", source="user")}

    def step(self, t, inputs):
        return self.values["k"] * inputs
'''

TEST = """\
def test_spin(kneecosim_run, assert_matches_golden):
    run = kneecosim_run("scenarios/tiny.yaml", set={overrides!r}, controllers=["ctl"])
    assert run.ok, run.error
    assert run.units["body.phi"] == "rad" and run.times_s[-1] == 0.05
    assert [(e.kind, e.message) for e in run.events] == [("status", "ok: 50 of 50 steps of 0.001 s")]
    assert_matches_golden(run, signals=["body.phi", "gain.y"], metrics=[], rtol={rtol!r}, atol={atol!r})
"""


@pytest.fixture(autouse=True, scope="module")
def _engine_imported() -> None:
    """The engine imported and its plug-ins registered before the in-process pytest runs: pytester drops the
    modules a run imported when it ends, and the cached registry must go on meaning the same classes."""
    import matplotlib.pyplot  # noqa: F401 - the mismatch plot

    import orchestrator.run  # noqa: F401
    from orchestrator.plugins import registry

    registry()


def _project(pytester: pytest.Pytester, overrides: tuple[str, ...] = (), rtol: float = 0.0, atol: float = 0.0) -> Path:
    """The user's project: scenarios/tiny.yaml, ctl/lab_gain.py and test_user.py (goldens/ once written)."""
    (pytester.path / "scenarios").mkdir(exist_ok=True)
    (pytester.path / "scenarios" / "tiny.yaml").write_text(SCENARIO, encoding="utf-8")
    (pytester.path / "ctl").mkdir(exist_ok=True)
    (pytester.path / "ctl" / "lab_gain.py").write_text(CONTROLLER, encoding="utf-8")
    pytester.makepyfile(test_user=TEST.format(overrides=list(overrides), rtol=rtol, atol=atol))
    return pytester.path / "goldens" / "test_user" / "test_spin.json"


def _pytest(pytester: pytest.Pytester, *args: str) -> pytest.RunResult:
    """pytest in the user's project, in this process (seconds faster than a subprocess); hypothesis' plug-in,
    which imports all of hypothesis at the end of every run, left out."""
    return pytester.runpytest("-p", "no:hypothesispytest", "-p", "no:cacheprovider", *args)


def test_the_plugin_is_installed_as_a_pytest11_entry_point() -> None:
    found = {e.name: e.value for e in importlib.metadata.entry_points(group="pytest11")}
    assert found.get("kneecosim") == "orchestrator.testing.plugin", (
        "the pytest11 entry point is not installed: reinstall the package (make setup)"
    )


def test_update_writes_the_golden_then_the_test_passes(pytester: pytest.Pytester) -> None:
    golden = _project(pytester)
    result = _pytest(pytester, "--kneecosim-update")
    result.assert_outcomes(passed=1)
    result.stdout.fnmatch_lines(["*kneecosim goldens*", f"created: {golden}", "1 golden file(s) written, 0 unchanged"])
    data = json.loads(golden.read_text(encoding="utf-8"))
    assert data["format"] == "kneecosim-golden/1"
    assert sorted(data["signals"]) == ["body.phi", "gain.y"]
    assert data["signals"]["body.phi"]["unit"] == "rad" and data["time"]["n"] == 51
    _pytest(pytester).assert_outcomes(passed=1)
    again = _pytest(pytester, "--kneecosim-update")
    again.assert_outcomes(passed=1)
    again.stdout.fnmatch_lines(["0 golden file(s) written, 1 unchanged"])


def test_a_missing_golden_fails_with_the_command_that_creates_it(pytester: pytest.Pytester) -> None:
    golden = _project(pytester)
    result = _pytest(pytester)
    result.assert_outcomes(failed=1)
    result.stdout.fnmatch_lines(["*golden goldens/test_user/test_spin.json does not exist; create it with:*"])
    command = re.search(r"^\s+(pytest --kneecosim-update \S+)$", result.stdout.str(), re.MULTILINE)
    assert command is not None, result.stdout.str()
    assert command.group(1) == "pytest --kneecosim-update test_user.py::test_spin"
    assert not golden.exists()
    _pytest(pytester, *shlex.split(command.group(1))[1:]).assert_outcomes(passed=1)  # the command, as printed
    assert golden.is_file()
    _pytest(pytester).assert_outcomes(passed=1)


def test_a_changed_run_fails_with_a_report_and_a_plot(pytester: pytest.Pytester) -> None:
    _project(pytester)
    _pytest(pytester, "--kneecosim-update").assert_outcomes(passed=1)
    _project(pytester, overrides=("gain.k=2.5",))
    result = _pytest(pytester)
    result.assert_outcomes(failed=1)
    text = result.stdout.str()
    result.stdout.fnmatch_lines(
        [
            "*run 'tiny' does not match golden goldens/test_user/test_spin.json*",
            "*signal body.phi [[]rad[]]: * stored samples off; worst at t = * s: expected *, got *, |diff| * > 0 "
            "(exact (rtol = atol = 0))*",
            "*signal gain.y [[]N.m[]]: *",
            "*refresh the golden with:*",
            "*pytest --kneecosim-update test_user.py::test_spin*",
        ]
    )
    worst = re.search(r"signal body\.phi \[rad\]: .* worst at t = (\S+) s", text)
    assert worst is not None and 0.0 < float(worst.group(1)) <= 0.05
    plot = re.search(r"plot: (\S+\.png)", text)
    assert plot is not None, text
    assert Path(plot.group(1)).read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    assert Path(plot.group(1)).parent.name == "kneecosim-golden"  # in the user's test's tmp_path
    obtained = re.search(r"obtained golden: (\S+\.json)", text)
    assert obtained is not None and json.loads(Path(obtained.group(1)).read_text(encoding="utf-8"))["set"] == [
        "gain.k=2.5"
    ]


def test_a_tolerance_accepts_what_the_exact_comparison_refuses(pytester: pytest.Pytester) -> None:
    _project(pytester)
    _pytest(pytester, "--kneecosim-update").assert_outcomes(passed=1)
    _project(pytester, overrides=("gain.k=2.000000002",))  # every signal scaled by 1 + 1e-9
    _pytest(pytester).assert_outcomes(failed=1)
    _project(pytester, overrides=("gain.k=2.000000002",), rtol=1e-6, atol=1e-15)
    _pytest(pytester).assert_outcomes(passed=1)
    _project(pytester, overrides=("gain.k=2.0002",), rtol=1e-6, atol=1e-15)  # 1e-4 is beyond it
    result = _pytest(pytester)
    result.assert_outcomes(failed=1)
    result.stdout.fnmatch_lines(["*signal body.phi*> *(rtol 1e-06, atol 1e-15)*"])


def test_same_scenario_and_seed_give_the_same_bytes(tmp_path: Path) -> None:
    """Two runs of one scenario and seed: the same log, summary and golden, byte for byte; another seed draws
    other multisine phases, so the hashes of an exact golden tell the runs apart."""
    (tmp_path / "ctl").mkdir()
    (tmp_path / "ctl" / "lab_gain.py").write_text(CONTROLLER, encoding="utf-8")
    scenario = tmp_path / "tiny.yaml"
    scenario.write_text(SCENARIO, encoding="utf-8")
    dirs = [tmp_path / "ctl"]
    first, second = (run_for_test(scenario, tmp_path / name, [], dirs) for name in ("a", "b"))
    for file in ("run.mcap", "summary.json", "scenario.resolved.yaml"):
        assert (first.folder / file).read_bytes() == (second.folder / file).read_bytes(), file
    assert dumps(make_golden(first)) == dumps(make_golden(second))
    assert compare_golden(make_golden(first), second, lambda _: Tolerance()) == []
    other = run_for_test(scenario, tmp_path / "c", ["seed=4"], dirs)
    assert sha256_f64(other["drive.u"]) != sha256_f64(first["drive.u"])
    entries = {f.entry for f in compare_golden(make_golden(first), other, lambda _: Tolerance())}
    assert {"signal drive.u [N.m]", "signal gain.y [N.m]", "signal body.phi [rad]"} <= entries


def test_a_run_that_stops_returns_its_error_in_the_events(tmp_path: Path) -> None:
    """A run the FMU stops (it discards every step) is returned, not raised: status, error and events as the
    result folder has them; a scenario that does not load raises as `kneecosim run` reports it."""
    (tmp_path / "ctl").mkdir()
    (tmp_path / "ctl" / "lab_gain.py").write_text(CONTROLLER, encoding="utf-8")
    scenario = tmp_path / "tiny.yaml"
    scenario.write_text(SCENARIO, encoding="utf-8")
    run = run_for_test(scenario, tmp_path / "out", ["body.discard_above_s=0.0001"], [tmp_path / "ctl"])
    assert (run.ok, run.status) == (False, "error")
    assert run.error is not None and "body discarded the step at t = 0.000000 s" in run.error
    assert [e.kind for e in run.events[:2]] == ["status", "error"]
    assert run.events[0].message == "error: 0 of 50 steps of 0.001 s" and run.events[1].message == run.error
    assert run.folder == tmp_path / "out" and (run.folder / "summary.json").is_file() and run.times_s.size == 0
    with pytest.raises(ScenarioError, match="nobody: unknown key"):
        run_for_test(scenario, tmp_path / "out2", ["nobody.k=1"], [tmp_path / "ctl"])


def _synthetic(values: np.ndarray) -> ScenarioRun:
    """A run without a simulation: one signal 'a.x' on 1 kHz ticks."""
    t = np.arange(values.size) * 1e-3
    return ScenarioRun(
        Path("s.yaml"), "s", (), Path("."), "ok", None, {"m": 1.0}, t, {"a.x": values}, {"a.x": "rad"}, (), {}
    )


def test_a_change_between_stored_samples_is_caught() -> None:
    """A golden keeps at most max_samples values, but its hash and statistics cover every tick: exact comparison
    names the change between samples, and a tolerance comparison still sees the spike in max and rms."""
    base = np.sin(np.linspace(0.0, 3.0, 1001))
    golden = make_golden(_synthetic(base), max_samples=11)
    assert 2 < len(golden["signals"]["a.x"]["samples"]) <= 11
    nudged = base.copy()
    nudged[55] += 1e-15
    exact = compare_golden(golden, _synthetic(nudged), lambda _: Tolerance())
    assert [f.entry for f in exact] == ["signal a.x [rad]"], exact
    assert exact[0].message.endswith("although every stored sample and statistic agrees: a change between samples")
    spiked = base.copy()
    spiked[55] += 2.0  # above the sine's maximum
    within = compare_golden(golden, _synthetic(spiked), lambda _: Tolerance(rtol=1e-6))
    assert len(within) == 1 and within[0].message.startswith("statistics off (rtol 1e-06, atol 0): max 0.99"), within
    assert "-> 2.16" in within[0].message and "; rms " in within[0].message
    assert compare_golden(golden, _synthetic(nudged), lambda _: Tolerance(atol=1e-12)) == []


def test_an_unknown_name_is_refused_with_a_suggestion() -> None:
    run = _synthetic(np.zeros(5))
    with pytest.raises(GoldenError, match=r"no recorded signal 'a\.y' \(did you mean a\.x\?\)"):
        make_golden(run, signals=["a.y"])
    with pytest.raises(GoldenError, match="no metric 'n'"):
        make_golden(run, metrics=["n"])


def test_loading_the_plugin_imports_nothing_heavy() -> None:
    """pytest loads the plug-in in every run of the environment: it must not pull in the engine's libraries."""
    code = (
        "import sys, orchestrator.testing.plugin, orchestrator.testing; "
        "print(sorted({'numpy', 'matplotlib', 'fmpy', 'mcap', 'pydantic', 'scipy'} & set(sys.modules)))"
    )
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True).stdout
    assert out.strip() == "[]"
