"""`kneecosim freqresp` (analyses/freqresp/): the acceptance test on analytic systems, the injection, the model
comparison and the errors.

THE ACCEPTANCE TEST: Inertia.fmu with its own spring-damper to a fixed flange (J phi'' = tau - k phi - b w),
excited at tau, matches the exact response of the co-simulation within 0.1 dB and 1 deg up to 1/(10 H), with
coherence > 0.99. The co-simulation holds tau over each step (zero-order hold) and records phi at the step
instants, and the FMU integrates the spring-damper inside the step (RK4 at 0.1 ms, omega_n h = 0.002): the
exact response is that of the ZOH discretization, G(z) = C (z I - e^{A H})^-1 (int_0^H e^{A s} ds) B, here in
closed form from the matrix exponential. The continuous G(j omega) would not do: the hold alone lags by
omega H / 2, 18 deg at 1/(10 H) = 100 Hz (test_the_continuous_form_would_be_off_by_the_hold shows it).
"""

from __future__ import annotations

import csv
import json
import math
from pathlib import Path
from typing import Any

import numpy as np
import pytest
from scipy.linalg import expm

from analyses.freqresp.analysis import signals_of
from analyses.freqresp.inject import ExcitationSettings, inject
from orchestrator.cli import main
from orchestrator.scenario import load_scenario
from orchestrator.scenario_schema import parse_connection

H = 1e-3
J, K, B = 0.01, 4.0, 0.1  # kg.m2, N.m/rad, N.m.s/rad: omega_n = 20 rad/s (3.2 Hz), zeta = 0.25
F_10H = 1.0 / (10.0 * H)
#: A short experiment: period 2 s (lines from 0.5 Hz), one settling period, two estimated.
FAST = ["--period-s", "2", "--periods", "2", "--amplitude", "0.01"]

OPEN = f"""\
name: inertia_spring
step_s: {H}
duration: {{seconds: 1.0}}
components:
  load: {{kind: fmu, fmu: Inertia, parameters: {{J: {J}, k: {K}, b: {B}}}}}
"""

SPRING_DAMPER = """\
import numpy as np

from kneecosim.component import Controller, Parameter, Port


class SpringDamper(Controller):
    inputs = (Port("phi", "rad", "angle"), Port("w", "rad/s", "speed"))
    outputs = (Port("tau", "N.m", "-k phi - b w"),)
    parameters = {"k": Parameter("N.m/rad", 4.0), "b": Parameter("N.m.s/rad", 0.1)}

    def step(self, t, inputs):
        return np.array([-self.values["k"] * inputs[0] - self.values["b"] * inputs[1]])
"""

CLOSED = f"""\
name: inertia_feedback
step_s: {H}
duration: {{seconds: 1.0}}
components:
  load: {{kind: fmu, fmu: Inertia, parameters: {{J: {J}}}}}
  pd: {{kind: controller, class: "spring_damper:SpringDamper", parameters: {{k: {K}, b: {B}}}}}
connections:
  - load.phi -> pd.phi
  - load.w -> pd.w
  - pd.tau -> load.tau
"""


def _zoh(A: np.ndarray, Bm: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Exact ZOH discretization (Ad, Bd) from one matrix exponential of [[A, B], [0, 0]] H."""
    n = A.shape[0]
    M = np.zeros((n + 1, n + 1))
    M[:n, :n], M[:n, n:] = A, Bm
    E = expm(M * H)
    return E[:n, :n], E[:n, n:]


def _response(Ad: np.ndarray, Bd: np.ndarray, C: np.ndarray, f_hz: np.ndarray) -> np.ndarray:
    """C (z I - Ad)^-1 Bd at z = exp(j 2 pi f H)."""
    z = np.exp(2j * math.pi * f_hz * H)
    return np.array([(C @ np.linalg.solve(zk * np.eye(Ad.shape[0]) - Ad, Bd)).item() for zk in z])


def spring_damper_zoh(f_hz: np.ndarray, output: str = "phi") -> np.ndarray:
    """phi / tau (or w / tau) of J phi'' = tau - k phi - b w, tau held over each step: the exact discrete
    response."""
    Ad, Bd = _zoh(np.array([[0.0, 1.0], [-K / J, -B / J]]), np.array([[0.0], [1.0 / J]]))
    return _response(Ad, Bd, np.array([[1.0, 0.0]] if output == "phi" else [[0.0, 1.0]]), f_hz)


def _run(tmp_path: Path, text: str, args: list[str], capsys: pytest.CaptureFixture[str]) -> Path:
    scenario = tmp_path / "scenario.yaml"
    scenario.write_text(text, encoding="utf-8")
    out = tmp_path / "out"
    assert main(["freqresp", str(scenario), *args, "--out", str(out)]) == 0, capsys.readouterr().err
    return out


def _table(out: Path) -> dict[str, np.ndarray]:
    with (out / "freqresp.csv").open(encoding="utf-8") as fh:
        rows = list(csv.DictReader(fh))
    return {key: np.array([float(r[key]) for r in rows]) for key in rows[0]}


def _errors(measured_db: np.ndarray, measured_deg: np.ndarray, model: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    ratio = 10 ** (measured_db / 20) * np.exp(1j * np.radians(measured_deg)) / model
    return 20 * np.log10(np.abs(ratio)), np.degrees(np.angle(ratio))


@pytest.mark.parametrize("signal", ["multisine", "chirp"])
def test_acceptance_open_loop_matches_the_exact_response(
    tmp_path: Path, signal: str, capsys: pytest.CaptureFixture[str]
) -> None:
    """THE ACCEPTANCE TEST: within 0.1 dB and 1 deg up to 1/(10 H), coherence > 0.99 (module docstring)."""
    args = ["--input", "load.tau", "--output", "load.phi", "--output", "load.w", "--signal", signal, *FAST]
    t = _table(_run(tmp_path, OPEN, args, capsys))
    out = tmp_path / "out"
    keep = t["f_hz"] <= F_10H * (1 + 1e-12)
    assert keep.sum() >= 15 and t["f_hz"][keep].max() > 0.9 * F_10H
    for output in ("phi", "w"):
        name = f"load.{output}"
        err_db, err_deg = _errors(t[f"{name}_db"], t[f"{name}_deg"], spring_damper_zoh(t["f_hz"], output))
        worst = (np.abs(err_db[keep]).max(), np.abs(err_deg[keep]).max(), t[f"{name}_coherence"][keep].min())
        print(
            f"\n{signal}, {name}: {keep.sum()} lines to {F_10H:g} Hz: {worst[0]:.2g} dB, {worst[1]:.2g} deg, "
            f"coherence {worst[2]}"
        )
        assert worst[0] < 0.1 and worst[1] < 1.0 and worst[2] > 0.99
    summary = json.loads((out / "freqresp.json").read_text())
    assert summary["signal"] == signal and summary["input"] == "load.tau" and summary["driver"] is None
    assert summary["periods_used"] == 2 and len(summary["lines"]) == keep.size
    assert (out / "freqresp.png").stat().st_size > 10_000
    if signal == "multisine":  # the phases come from the scenario seed: recorded, and the same run to run
        assert summary["seed"] == 0 and all(len(line["phase_rad"]) == 1 for line in summary["lines"])


def test_the_continuous_form_would_be_off_by_the_hold() -> None:
    """Why the acceptance compares with the ZOH discretization: near 1/(10 H) the continuous closed form is
    about omega H / 2 (18 deg at 100 Hz) away from the response of a held input, far beyond 1 deg."""
    f = np.array([1.0, 10.0, F_10H])
    continuous = 1.0 / (J * (2j * math.pi * f) ** 2 + B * 2j * math.pi * f + K)
    lag = np.degrees(np.angle(spring_damper_zoh(f) / continuous))
    np.testing.assert_allclose(lag, -np.degrees(2 * math.pi * f * H / 2), atol=0.05)
    assert lag[-1] < -17.0


def test_closed_loop_plant_and_loop_gain(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    """A spring-damper controller of the user's (in the scenario's folder) closes the loop around a bare
    inertia: with the excitation as instrument the estimate is still the plant phi / tau (the ZOH of
    1 / (J s²), H² (z + 1) / (2 J (z - 1)²)), and --loop gives L = [k b] (z I - Ad)^-1 Bd, the loop broken at
    the injection point (the controller reads the outputs of the same tick)."""
    (tmp_path / "spring_damper.py").write_text(SPRING_DAMPER, encoding="utf-8")
    out = _run(tmp_path, CLOSED, ["--input", "load.tau", "--output", "load.phi", "--loop", *FAST], capsys)
    t = _table(out)
    keep = t["f_hz"] <= F_10H * (1 + 1e-12)
    z = np.exp(2j * math.pi * t["f_hz"] * H)
    plant = H**2 * (z + 1) / (2 * J * (z - 1) ** 2)
    Ad, Bd = _zoh(np.array([[0.0, 1.0], [0.0, 0.0]]), np.array([[0.0], [1.0 / J]]))
    loop = _response(Ad, Bd, np.array([[K, B]]), t["f_hz"])
    for prefix, model in (("load.phi", plant), ("loop", loop)):
        err_db, err_deg = _errors(t[f"{prefix}_db"], t[f"{prefix}_deg"], model)
        assert np.abs(err_db[keep]).max() < 0.1 and np.abs(err_deg[keep]).max() < 1.0, prefix
        assert t[f"{prefix}_coherence"][keep].min() > 0.99
    summary = json.loads((out / "freqresp.json").read_text())
    assert summary["driver"] == "pd.tau" and summary["loop"]["signal"] == "pd.tau"


def _experiment(tmp_path: Path, text: str, sets: list[str] | None = None) -> tuple[Any, Any]:
    scenario = tmp_path / "scenario.yaml"
    scenario.write_text(text, encoding="utf-8")
    base = load_scenario(scenario, overrides=sets)
    settings = ExcitationSettings(amplitude=0.01, period_s=0.5, periods=1, f_min_hz=2.0, f_max_hz=50.0)
    return base, inject(base, sets or [], "load.tau", settings)


def test_injection_adds_to_the_connected_signal(tmp_path: Path) -> None:
    """`pd.tau -> load.tau` becomes `pd.tau -> sum.u`, `excitation.d -> sum.d`, `sum.y -> load.tau`: the
    input gets exactly what it had plus the excitation, and the rest of the scenario is unchanged."""
    (tmp_path / "spring_damper.py").write_text(SPRING_DAMPER, encoding="utf-8")
    base, injection = _experiment(tmp_path, CLOSED)
    exp = injection.scenario
    sum_, source = injection.adder, injection.excitation.split(".")[0]
    assert set(exp.spec.components) == {*base.spec.components, sum_, source}
    for name, cfg in base.spec.components.items():
        assert exp.spec.components[name] == cfg, name
    rewired = {parse_connection(c) for c in exp.spec.connections}
    expected = {parse_connection(c) for c in base.spec.connections} - {("pd", "tau", "load", "tau")}
    expected |= {("pd", "tau", sum_, "u"), (source, "d", sum_, "d"), (sum_, "y", "load", "tau")}
    assert rewired == expected
    assert exp.spec.step_s == base.spec.step_s and exp.spec.seed == base.spec.seed
    assert exp.spec.duration.seconds == pytest.approx(1.0)  # (1 settling + 1) periods of 0.5 s
    s = signals_of(exp)
    np.testing.assert_array_equal(s[f"{sum_}.y"], s["pd.tau"] + s[injection.excitation])
    assert np.std(s[injection.excitation]) > 0.005


def test_a_constant_input_becomes_the_adders_constant(tmp_path: Path) -> None:
    """An input given a constant (here by --set) keeps it, as the adder's u; the FMU no longer lists it."""
    base, injection = _experiment(tmp_path, OPEN, ["load.tau=0.25"])
    exp = injection.scenario
    assert base.fmus["load"].inputs["tau"] == 0.25 and injection.constant == 0.25 and injection.driver is None
    assert "tau" not in exp.spec.components["load"].inputs  # type: ignore[union-attr]
    s = signals_of(exp)
    np.testing.assert_allclose(s[f"{injection.adder}.y"], 0.25 + s[injection.excitation], rtol=0, atol=1e-15)


MODEL = f"""\
import control


def zoh():
    return control.c2d(control.tf([1.0], [{J}, {B}, {K}]), {H}, "zoh")


def continuous():
    return control.tf([1.0], [{J}, {B}, {K}])
"""


def test_model_comparison(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    """--model: a python-control function in the scenario's folder, or a state-space file; the CSV has the
    model and the errors per line, the JSON their largest values. The exact discrete model agrees; the
    continuous one (as an .npz state space) shows the hold's lag as its error."""
    (tmp_path / "models.py").write_text(MODEL, encoding="utf-8")
    base = ["--input", "load.tau", "--output", "load.phi", *FAST]
    out = _run(tmp_path, OPEN, [*base, "--model", "models:zoh"], capsys)
    t = _table(out)
    assert np.abs(t["load.phi_error_db"]).max() < 0.01 and np.abs(t["load.phi_error_deg"]).max() < 0.05
    np.testing.assert_allclose(t["load.phi_error_db"], t["load.phi_db"] - t["load.phi_model_db"], atol=1e-6)
    model = json.loads((out / "freqresp.json").read_text())["outputs"]["load.phi"]["model_up_to_1_over_10H"]
    assert model["lines"] == t["f_hz"].size and model["max_abs_error_deg"] < 0.05
    assert "model within" in capsys.readouterr().out

    npz = tmp_path / "continuous.npz"
    np.savez(npz, A=[[0.0, 1.0], [-K / J, -B / J]], B=[[0.0], [1.0 / J]], C=[[1.0, 0.0]], D=[[0.0]])
    (tmp_path / "out").rename(tmp_path / "first")
    t = _table(_run(tmp_path, OPEN, [*base, "--model", str(npz)], capsys))
    w = 2 * math.pi * t["f_hz"]
    continuous = 1.0 / (J * (1j * w) ** 2 + B * 1j * w + K)
    np.testing.assert_allclose(t["load.phi_model_db"], 20 * np.log10(np.abs(continuous)), atol=1e-6)
    np.testing.assert_allclose(t["load.phi_error_deg"], -np.degrees(w * H / 2), atol=0.05)


@pytest.mark.parametrize(
    ("args", "expected"),
    [
        (["--input", "load.tua"], "--input: 'load' has no input 'tua' (did you mean tau?); allowed: load.tau"),
        (["--input", "lod.tau"], "--input: unknown component 'lod' (did you mean load?); components with inputs: load"),
        (
            ["--input", "load.phi"],
            "--input: 'load' has no input 'phi'; allowed: load.tau, load.other.phi, load.other.w",
        ),
        (
            ["--input", "load.tau", "--output", "load.angle"],
            "--output: 'load' has no output 'angle' (did you mean load.a?); allowed: load.phi, load.w, load.a",
        ),
        (["--input", "load.tau", "--loop"], "--loop: nothing is connected to load.tau: name the signal"),
        (["--input", "load.tau", "--model", "models:nothing"], "--model: models:nothing: "),
        (["--input", "load.tau", "--period-s", "0.0105"], "--period-s: 0.0105 s must be a multiple of step_s"),
        (["--input", "load.tau", "--f-max-hz", "600"], "--f-max-hz: 600 Hz must lie below the Nyquist frequency"),
    ],
)
def test_errors_are_one_line(
    tmp_path: Path, args: list[str], expected: str, capsys: pytest.CaptureFixture[str]
) -> None:
    """A port, option or model the command cannot use: exit 2, one line naming what is allowed."""
    scenario = tmp_path / "scenario.yaml"
    scenario.write_text(OPEN, encoding="utf-8")
    outputs = [] if "--output" in args else ["--output", "load.phi"]
    code = main(["freqresp", str(scenario), *args, *outputs, "--amplitude", "1", "--out", str(tmp_path / "out")])
    err = capsys.readouterr().err
    assert code == 2 and err.startswith("error: ") and err.count("\n") == 1, err
    assert expected in err, err
    assert not (tmp_path / "out").exists()


def test_an_input_that_is_not_real_is_refused(capsys: pytest.CaptureFixture[str], tmp_path: Path) -> None:
    """A Boolean FMU input (a Sensors fault switch) cannot carry an excitation: the Real inputs are named."""
    from orchestrator import paths

    scenario = paths.ROOT / "scenarios" / "prosthesis_freqresp.yaml"
    args = ["--input", "sensors.encoder.fault_dropout", "--output", "leg.knee.phi", "--amplitude", "1"]
    assert main(["freqresp", str(scenario), *args, "--out", str(tmp_path / "out")]) == 2
    err = capsys.readouterr().err
    assert "--input: sensors.encoder.fault_dropout is a Boolean input: only a Real input can carry" in err, err
    assert "allowed: sensors.knee.phi, sensors.knee.w" in err and err.count("\n") == 1


# ---------------------------------------------------------------- --excitation: the scenario's own multisine

PROSTHESIS = Path(__file__).resolve().parents[2] / "scenarios" / "prosthesis_freqresp.yaml"
#: The knee-loop validation's experiment, by the generic command: its multisine, the PWM the Actuator gets
#: (u = c + d, from controllers.excitation:PlantInputInjection), the knee angle, the PID's command as c; one
#: settling period per realization, as analyses/knee_loop/freqresp.py estimates.
VALIDATION_ARGS = [
    "--excitation",
    "excitation.d",
    "--input",
    "act.pwm",
    "--output",
    "leg.knee.phi",
    "--loop",
    "pid.pwm",
    "--settle-periods",
    "1",
]


@pytest.fixture(scope="module")
def prosthesis(tmp_path_factory: pytest.TempPathFactory) -> tuple[Any, Any, Path]:
    """`kneecosim freqresp scenarios/prosthesis_freqresp.yaml --excitation ...` (its FreqResp, taken from
    measure) and the knee-loop validation of the same scenario, each run once for the module (~8 s a run)."""
    import analyses.freqresp.analysis as analysis
    from analyses.knee_loop.freqresp import validate
    from orchestrator import paths

    for name in ("Actuator", "Leg", "Sensors"):
        if not paths.fmu_path(name).is_file():
            pytest.skip(f"{name}.fmu is not built: run `kneecosim build` first")
    out = tmp_path_factory.mktemp("prosthesis") / "out"
    measured: list[Any] = []

    def measure(*args: Any) -> Any:
        measured.append(analysis.measure.__wrapped__(*args))  # type: ignore[attr-defined]
        return measured[-1]

    measure.__wrapped__ = analysis.measure  # type: ignore[attr-defined]
    with pytest.MonkeyPatch.context() as mp:
        mp.setattr(analysis, "measure", measure)
        assert main(["freqresp", str(PROSTHESIS), *VALIDATION_ARGS, "--out", str(out)]) == 0
    return measured[0], validate(load_scenario(PROSTHESIS)), out


def test_excitation_reproduces_the_knee_loop_validation(prosthesis: tuple[Any, Any, Path]) -> None:
    """ACCEPTANCE (issue 11, "on the prosthesis loop it reproduces today's validation figures"): with the
    scenario's own multisine as the instrument, the generic command's plant and loop-gain estimates are those
    of analyses/knee_loop/freqresp.py validate() bit for bit, line by line, and so are the figures the README
    quotes (the model errors of the plant and of the loop gain up to 1/(10 H))."""
    from analyses.freqresp.estimate import compare

    result, validation, out = prosthesis
    est, ref = result.estimate, validation.estimates
    np.testing.assert_array_equal(est.f_hz, ref.f_hz)
    assert est.periods == ref.periods == 2
    plant = est.outputs["leg.knee.phi"]
    for got, expected in (
        (plant.frf, ref.plant),
        (est.loop, ref.loop),
        (plant.coherence, ref.coherence),
        (plant.coherence_excitation, ref.coherence_excitation),
        (est.coherence_loop, ref.coherence_loop),
    ):
        np.testing.assert_array_equal(got, expected)
    np.testing.assert_array_equal(result.injection.phases, validation.experiment.phases)
    f_acc = validation.acceptance_hz
    figures = validation.summary()
    assert compare(est.f_hz, plant.frf, validation.model_plant).within(f_acc).summary() == figures["plant"]
    assert compare(est.f_hz, est.loop, validation.model_loop).within(f_acc).summary() == figures["loop_gain"]
    print(f"\nfreqresp --excitation: plant {figures['plant']}, loop gain {figures['loop_gain']}")
    summary = json.loads((out / "freqresp.json").read_text())
    assert summary["injected"] is False and summary["excitation"] == "excitation.d"
    assert summary["input"] == "act.pwm" and summary["driver"] == "inject.pwm"
    assert summary["loop"]["signal"] == "pid.pwm" and summary["periods_used"] == 2
    assert summary["settings"]["duration_s"] == pytest.approx(40.0) and summary["settings"]["periods"] == 1
    t = _table(out)
    np.testing.assert_allclose(t["leg.knee.phi_db"], 20 * np.log10(np.abs(ref.plant)), rtol=1e-8)


@pytest.mark.parametrize(
    ("args", "expected"),
    [
        (["--excitation", "excitation.e"], "--excitation: 'excitation.e' is not the multisine output of a `kind: "),
        (["--excitation", "pid.pwm"], "multisine outputs: excitation.d"),
        (["--excitation", "excitation.d", "--amplitude", "1"], "--amplitude: with --excitation the scenario's"),
        (["--excitation", "excitation.d", "--period-s", "5"], "drop --period-s"),
        (["--excitation", "excitation.d", "--loop"], "--loop: with --excitation name the signal c that returns"),
        (["--excitation", "excitation.d", "--settle-periods", "2"], "--settle-periods: 2 leaves no period"),
        (["--input", "act.pwm"], "--amplitude: required"),
    ],
)
def test_excitation_errors_are_one_line(
    tmp_path: Path, args: list[str], expected: str, capsys: pytest.CaptureFixture[str]
) -> None:
    """--excitation names a multisine output the scenario has, replaces the injection's options and needs
    --loop to name c; refused before anything runs."""
    inputs = [] if "--input" in args else ["--input", "act.pwm"]
    out = tmp_path / "out"
    code = main(["freqresp", str(PROSTHESIS), *args, *inputs, "--output", "leg.knee.phi", "--out", str(out)])
    err = capsys.readouterr().err
    assert code == 2 and err.startswith("error: ") and err.count("\n") == 1, err
    assert expected in err, err
    assert not out.exists()


def test_an_excitation_that_does_not_reach_the_input_is_refused(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    """--excitation must drive the input through the scenario's connections: a multisine beside the loop is
    refused, naming what drives the input."""
    text = (
        OPEN
        + """\
  ms:
    kind: signals
    outputs:
      d: {type: multisine, unit: "N.m", period_s: 0.5, f_min_hz: 2.0, f_max_hz: 50.0, amplitude: 0.01}
  bias:
    kind: signals
    outputs: {tau: {type: constant, unit: "N.m", value: 0.0}}
connections:
  - bias.tau -> load.tau
"""
    )
    scenario = tmp_path / "scenario.yaml"
    scenario.write_text(text, encoding="utf-8")
    args = ["--excitation", "ms.d", "--input", "load.tau", "--output", "load.phi", "--out", str(tmp_path / "out")]
    assert main(["freqresp", str(scenario), *args]) == 2
    err = capsys.readouterr().err
    assert "--excitation: ms.d does not reach load.tau (driven by bias.tau)" in err and err.count("\n") == 1, err
