"""`class: module:Class` is looked up only in the project's packages, the scenario's folder and --controllers
folders, checked before anything is imported; every refusal is one line, and own controllers just work."""

from __future__ import annotations

import shlex
import sys
import textwrap
import tomllib
from pathlib import Path

import numpy as np
import pytest
import yaml

from orchestrator import paths
from orchestrator.cli import main
from orchestrator.errors import ScenarioError
from orchestrator.run import run_scenario
from orchestrator.scenario import Scenario, load_scenario

MY_GAIN = '''
from kneecosim.component import Controller, Parameter, Port


class MyGain(Controller):
    """y = k * u."""

    inputs = (Port("u", "1"),)
    outputs = (Port("y", "1"),)
    parameters = {"k": Parameter("1", 1.0)}

    def step(self, t, inputs):
        return self.values["k"] * inputs
'''


def _write(path: Path, text: str) -> Path:
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text(textwrap.dedent(text), encoding="utf-8")
    return path


def _scenario(folder: Path, cls: str, parameters: dict[str, float] | None = None) -> Path:
    """A sine source feeding one controller `gain` of class cls, 0.1 s."""
    data = {
        "name": "loader_check",
        "step_s": 0.01,
        "duration": {"seconds": 0.1},
        "components": {
            "src": {
                "kind": "signals",
                "outputs": {"u": {"type": "sine", "unit": "1", "amplitude": 1.0, "frequency_hz": 1.0}},
            },
            "gain": {"kind": "controller", "class": cls, "parameters": parameters or {}},
        },
        "connections": ["src.u -> gain.u"],
    }
    return _write(folder / "scenario.yaml", yaml.safe_dump(data, sort_keys=False))


def _refusal(path: Path, field: str = "components.gain.class", dirs: list[Path] | None = None) -> ScenarioError:
    with pytest.raises(ScenarioError) as info:
        load_scenario(path, **({"controller_dirs": dirs} if dirs else {}))
    assert "\n" not in str(info.value)
    assert info.value.field == field
    return info.value


def _runs(scenario: Scenario, k: float) -> None:
    """The run completes and the controller is the user's class, computing k * u."""
    controller = scenario.controllers["gain"].controller
    assert type(controller).__name__ == "MyGain"
    assert type(controller).__module__.startswith("_kneecosim_user_")  # private name: shadows nothing
    assert controller.step(0.0, np.array([2.0]))[0] == pytest.approx(2.0 * k)
    outcome = run_scenario(scenario)
    assert (outcome.output_dir / "summary.json").is_file()


def test_own_controller_next_to_the_scenario_runs(tmp_path: Path) -> None:
    _write(tmp_path / "my_helpers.py", "SCALE = 3.0\n")
    _write(tmp_path / "my_ctrl.py", MY_GAIN.replace("class MyGain", "from my_helpers import SCALE\n\n\nclass MyGain"))
    _runs(load_scenario(_scenario(tmp_path, "my_ctrl:MyGain", {"k": 3.0}), output_dir=tmp_path / "out"), 3.0)
    assert "my_helpers" not in sys.modules  # a sibling is importable while the module loads, not after


def test_own_controller_in_a_controllers_folder(tmp_path: Path) -> None:
    lib = tmp_path / "lib"
    _write(lib / "ctrl_lib.py", MY_GAIN)
    path = _scenario(tmp_path / "scen", "ctrl_lib:MyGain", {"k": 2.0})
    assert "or a --controllers folder" in _refusal(path).problem  # not without the folder
    _runs(load_scenario(path, output_dir=tmp_path / "out", controller_dirs=[lib]), 2.0)


def test_own_controller_in_a_subpackage(tmp_path: Path) -> None:
    _write(tmp_path / "pkg" / "helper.py", "SCALE = 4.0\n")
    _write(tmp_path / "pkg" / "mod.py", MY_GAIN.replace("class MyGain", "from .helper import SCALE\n\n\nclass MyGain"))
    _runs(load_scenario(_scenario(tmp_path, "pkg.mod:MyGain", {"k": 4.0}), output_dir=tmp_path / "out"), 4.0)


def test_own_module_does_not_shadow_an_installed_package(tmp_path: Path) -> None:
    _write(tmp_path / "yaml.py", MY_GAIN)  # same name as PyYAML
    _runs(load_scenario(_scenario(tmp_path, "yaml:MyGain"), output_dir=tmp_path / "out"), 1.0)
    assert sys.modules["yaml"] is yaml


def test_module_on_sys_path_is_not_imported(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    marker = tmp_path / "ran.txt"
    _write(tmp_path / "elsewhere" / "sneaky_module.py", f"open({str(marker)!r}, 'w').write('ran')\nclass X: pass\n")
    monkeypatch.syspath_prepend(str(tmp_path / "elsewhere"))
    err = _refusal(_scenario(tmp_path / "scen", "sneaky_module:X"))
    assert err.problem == (
        "'sneaky_module:X' is not in the project's packages (controllers, kneecosim, plants, orchestrator, analyses), "
        f"the scenario's folder ({tmp_path / 'scen'}) or a --controllers folder"
    )
    assert err.line is not None
    assert not marker.exists()
    assert "sneaky_module" not in sys.modules


def test_this_is_refused_and_prints_nothing(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    err = _refusal(_scenario(tmp_path, "this:x"))
    assert err.problem.startswith("'this:x' is not in the project's packages")
    assert capsys.readouterr().out == ""


def test_abstract_controller(tmp_path: Path) -> None:
    err = _refusal(_scenario(tmp_path, "kneecosim.component:Controller"))
    assert err.problem == "'kneecosim.component:Controller' is abstract: it does not implement step"


def test_misspelt_class_suggests_the_controller(tmp_path: Path) -> None:
    err = _refusal(_scenario(tmp_path, "controllers.signal_blocks:Gian"))
    assert err.problem.startswith("module 'controllers.signal_blocks' has no class 'Gian' (did you mean Gain?); ")


@pytest.mark.parametrize(
    ("cls", "problem"),
    [
        ("kneecosim.component:Port", "'kneecosim.component:Port' is a class but not a kneecosim.component.Controller"),
        ("orchestrator.cli:main", "'orchestrator.cli:main' is not a class (it is a function)"),
        ("controllers.signal_blocks.x:Gain", "'controllers.signal_blocks.x:Gain' is not in the project's packages"),
        ("controllers.class:Gain", "'controllers.class:Gain' must read package.module:Class"),
    ],
)
def test_names_that_are_no_controller(tmp_path: Path, cls: str, problem: str) -> None:
    assert _refusal(_scenario(tmp_path, cls)).problem.startswith(problem)


def test_own_module_that_does_not_import(tmp_path: Path) -> None:
    _write(tmp_path / "broken.py", "def f(:\n")
    assert "broken.py:1: invalid Python" in _refusal(_scenario(tmp_path, "broken:X")).problem
    _write(tmp_path / "needs.py", "import no_such_package_here\n")
    problem = _refusal(_scenario(tmp_path, "needs:X")).problem
    assert "cannot be imported (ModuleNotFoundError: No module named 'no_such_package_here')" in problem


WINDOW = '''
from kneecosim.component import Controller, Parameter, Port


class Window(Controller):
    """Mean of the last `samples` inputs."""

    inputs = (Port("u", "1"),)
    outputs = (Port("y", "1"),)
    parameters = {"samples": Parameter("1", 2.0, min=1.0)}

    def reset(self):
        self.buffer = [0.0] * self.values["samples"]  # a float: TypeError

    def step(self, t, inputs):
        return inputs
'''


@pytest.mark.parametrize(
    ("parameters", "problem"),
    [
        ({"samples": 3}, "Window rejects them (TypeError: can't multiply sequence by non-int of type 'float')"),
        ({"samples": 0.5}, "samples = 0.5 must lie in [1, inf] 1"),
    ],
)
def test_bad_parameter_is_one_line_on_parameters(tmp_path: Path, parameters: dict[str, float], problem: str) -> None:
    _write(tmp_path / "window.py", WINDOW)
    err = _refusal(_scenario(tmp_path, "window:Window", parameters), field="components.gain.parameters")
    assert err.problem == problem


def test_cli_one_line_exit_2_and_controllers_option(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    path = _scenario(tmp_path / "scen", "ctrl_lib:MyGain")
    out = tmp_path / "out"
    assert main(["run", str(path), "--out", str(out), "--set", "gain.class=this:x"]) == 2
    captured = capsys.readouterr()
    assert captured.out == ""
    assert captured.err.count("\n") == 1 and "components.gain.class: 'this:x' is not in" in captured.err
    assert not out.exists()
    assert main(["run", str(path), "--out", str(out), "--controllers", str(tmp_path / "lib")]) == 2
    assert capsys.readouterr().err == f"error: --controllers: {tmp_path / 'lib'}: is not a folder\n"
    _write(tmp_path / "lib" / "ctrl_lib.py", MY_GAIN)
    assert main(["run", str(path), "--out", str(out), "--controllers", str(tmp_path / "lib")]) == 0
    assert (out / "summary.json").is_file()


def test_sweep_passes_the_folders_to_every_point_and_command(tmp_path: Path) -> None:
    lib = tmp_path / "lib"
    _write(lib / "ctrl_lib.py", MY_GAIN)
    base = _scenario(tmp_path / "scen", "ctrl_lib:MyGain")
    sweep = _write(
        tmp_path / "sweep.yaml", yaml.safe_dump({"name": "own", "base": str(base), "grid": {"gain.k": [1.0, 2.0]}})
    )
    out = tmp_path / "out"
    assert main(["sweep", str(sweep), "--out", str(out), "--workers", "1"]) == 2  # not without the folder
    assert main(["sweep", str(sweep), "--out", str(out), "--workers", "1", "--controllers", str(lib)]) == 0
    commands = sorted(out.glob("*/command.txt"))
    assert len(commands) == 2
    words = shlex.split(commands[0].read_text())
    assert words[words.index("--controllers") + 1] == str(lib)
    point = commands[0].parent
    swept = {name: (point / name).read_bytes() for name in ("run.mcap", "summary.json")}
    again = tmp_path / "again"
    assert main([*words[1 : words.index("--out")], "--out", str(again)]) == 0  # it finds the controller too
    assert {name: (again / name).read_bytes() for name in swept} == swept


def test_project_packages_are_those_of_pyproject() -> None:
    from orchestrator.controller_loader import PROJECT_PACKAGES

    setuptools = tomllib.loads((paths.ROOT / "pyproject.toml").read_text())["tool"]["setuptools"]
    assert sorted(PROJECT_PACKAGES) == sorted(p.rstrip("*") for p in setuptools["packages"]["find"]["include"])
