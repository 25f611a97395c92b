"""The linear model `kneecosim freqresp --model` compares with: a python-control system a function of the
user's returns (`pkg.module:function`, looked up like a scenario's `class:`: the project's packages, the
scenario's folder, --controllers folders), or a state-space file (`.npz` with arrays A, B, C, D and optional
dt; `.json` with the same keys). dt = 0 or absent: continuous, evaluated at s = j 2 pi f; dt > 0: discrete,
at z = exp(j 2 pi f dt); python-control's dt = True (discrete, unspecified) takes the scenario's step_s.
One input (the excited one) and one output per `--output`, in their order."""

from __future__ import annotations

import json
import math
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import control
import numpy as np

from orchestrator.controller_loader import ControllerRefError
from orchestrator.controller_loader import import_module_ref as import_user_module  # the `class:` lookup
from orchestrator.errors import ScenarioError


@dataclass(frozen=True)
class LinearModel:
    """A linear system and where it came from."""

    system: control.LTI
    source: str

    def response(self, f_hz: np.ndarray, step_s: float) -> np.ndarray:
        """Complex response, outputs x lines, of the single input at the frequencies f_hz."""
        dt = self.system.dt
        w = 2.0 * math.pi * np.asarray(f_hz, dtype=np.float64)
        continuous = dt is None or (dt is not True and float(dt) == 0.0)
        x = 1j * w if continuous else np.exp(1j * w * (step_s if dt is True else float(dt)))
        return np.asarray(self.system(x, squeeze=False))[:, 0, :]


def _error(ref: str, problem: str) -> ScenarioError:
    return ScenarioError("--model", ref, problem)


def _state_space(ref: str, arrays: dict[str, Any]) -> control.StateSpace:
    missing = [k for k in ("A", "B", "C", "D") if k not in arrays]
    if missing:
        raise _error(
            ref, f"a state-space file needs arrays A, B, C, D (and optionally dt); missing {', '.join(missing)}"
        )
    try:
        mats = [np.atleast_2d(np.asarray(arrays[k], dtype=np.float64)) for k in ("A", "B", "C", "D")]
        dt = float(np.asarray(arrays.get("dt", 0.0)))
        return control.ss(*mats, dt)
    except (ValueError, TypeError) as exc:
        raise _error(ref, f"not a state-space model: {exc}") from None


def _from_file(ref: str) -> LinearModel:
    path = Path(ref).expanduser()
    if not path.is_file():
        raise _error(ref, "file does not exist")
    try:
        if path.suffix == ".npz":
            with np.load(path, allow_pickle=False) as npz:
                arrays: dict[str, Any] = {k: npz[k] for k in npz.files}
        else:
            arrays = json.loads(path.read_text(encoding="utf-8"))
            if not isinstance(arrays, dict):
                raise _error(ref, "must hold a JSON object with keys A, B, C, D (and optionally dt)")
    except (OSError, ValueError) as exc:
        raise _error(ref, f"cannot be read ({exc.__class__.__name__}: {exc})") from None
    return LinearModel(_state_space(ref, arrays), str(path))


def _from_function(ref: str, scenario_dir: Path, folders: list[Path]) -> LinearModel:
    module_name, _, name = ref.partition(":")
    parts = [*module_name.split("."), name]
    if not all(p.isidentifier() for p in parts):
        raise _error(ref, "must read pkg.module:function (or name a .npz or .json state-space file)")
    try:
        module = import_user_module(ref, module_name, scenario_dir.resolve(), [f.resolve() for f in folders])
    except ControllerRefError as exc:
        raise _error(ref, str(exc)) from None
    function = getattr(module, name, None)
    if not callable(function):
        raise _error(ref, f"module '{module_name}' has no function '{name}'")
    system = function()
    if isinstance(system, control.TransferFunction | control.StateSpace):
        return LinearModel(system, ref)
    raise _error(ref, f"returned a {type(system).__name__}, not a control.TransferFunction or control.StateSpace")


def load_model(ref: str, scenario_dir: Path, folders: list[Path] | None = None) -> LinearModel:
    """The model `ref` names: a .npz/.json state-space file, or pkg.module:function returning a system."""
    if ref.endswith((".npz", ".json")):
        return _from_file(ref)
    return _from_function(ref, scenario_dir, list(folders or ()))


def check_shape(model: LinearModel, outputs: int) -> None:
    """One input, one output per --output."""
    sys = model.system
    if sys.ninputs != 1 or sys.noutputs != outputs:
        raise _error(
            model.source,
            f"has {sys.ninputs} input(s) and {sys.noutputs} output(s); it needs 1 input (the excited one) and "
            f"{outputs} output(s), one per --output in their order",
        )
