"""The master steps nothing but the Component interface: hand-written Python components (a first-order lag, a
call recorder, a controller wrapped by ControllerComponent) in a hand-built Diagram, no scenario and no FMU,
run with the same algorithms as FMUs: Jacobi, Gauss-Seidel, multi-rate hold, rollback."""

from __future__ import annotations

import math

import numpy as np
import pytest

from kneecosim.component import Component, Controller, Port, TimeSource
from orchestrator.master import ControllerComponent, Diagram, FixedStepMaster, Link, RunResult, run_master

H = 1e-3
TAU = 0.05


def _lag(x: float, u: float, h: float, tau: float) -> float:
    """Exact zero-order-hold step of x' = (u - x) / tau."""
    return u + (x - u) * math.exp(-h / tau)


class Lag(Component):
    """y = x, x' = (u - x) / tau, integrated exactly; rejects steps longer than max_step."""

    def __init__(self, name: str, tau: float = TAU, max_step: float = math.inf) -> None:
        self.name = name
        self.inputs = (Port("u", "1"),)
        self.outputs = (Port("y", "1"),)
        self.feedthrough = False
        self.tau, self.max_step = tau, max_step
        self.x = self.u = 0.0

    def enter_initialization(self, t0: float, inputs: np.ndarray) -> None:
        self.x, self.u = 0.0, float(inputs[0])

    def set_inputs(self, t: float, inputs: np.ndarray) -> None:
        self.u = float(inputs[0])

    def read_outputs(self) -> np.ndarray:
        return np.array([self.x])

    def step(self, t: float, h: float) -> bool:
        if h > self.max_step:
            return False
        self.x = _lag(self.x, self.u, h, self.tau)
        return True

    def get_state(self) -> object:
        return self.x

    def set_state(self, state: object) -> None:
        assert isinstance(state, float)
        self.x = state


class Sine(TimeSource):
    def __init__(self, name: str, frequency_hz: float = 0.0) -> None:
        self.name = name
        self.outputs = (Port("u", "1"),)
        self.frequency_hz = frequency_hz

    def sample(self, t: np.ndarray) -> np.ndarray:
        if self.frequency_hz == 0.0:
            return np.ones((1, t.size))
        return np.asarray(np.sin(2 * np.pi * self.frequency_hz * t)[None, :], dtype=float)


def _col(result: RunResult, comp: str) -> np.ndarray:
    return result.channels[comp][1][:, 0]


def _chain(n_steps: int, jacobi: bool = True, **lag: float) -> Diagram:
    """u = 1 -> a -> b."""
    return Diagram(
        {"a": Lag("a", **lag), "b": Lag("b", tau=2 * TAU)},
        [Link("src", "u", "a", "u"), Link("a", "y", "b", "u")],
        H,
        n_steps,
        sources=[Sine("src")],
        jacobi=jacobi,
    )


@pytest.mark.parametrize("jacobi", [True, False])
def test_a_python_component_chain_is_stepped_jacobi_or_gauss_seidel(jacobi: bool) -> None:
    """Jacobi: b steps from a's value at t_k; Gauss-Seidel: from the value a reached at t_k+1 (exactly the
    recursions below); a itself is the exact step response 1 - exp(-t / tau)."""
    n = 300
    master = FixedStepMaster(_chain(n, jacobi))
    try:
        assert master.core is None and master.fmus == {}  # nothing but the interface to go by
        result = master.run()
    finally:
        master.close()
    assert result.error is None and result.steps_done == n
    a, b = np.zeros(n + 1), np.zeros(n + 1)
    for k in range(n):
        a[k + 1] = _lag(a[k], 1.0, H, TAU)
        b[k + 1] = _lag(b[k], a[k] if jacobi else a[k + 1], H, 2 * TAU)
    np.testing.assert_array_equal(_col(result, "a"), a)
    np.testing.assert_array_equal(_col(result, "b"), b)
    np.testing.assert_allclose(a, 1 - np.exp(-result.times_s / TAU), rtol=0, atol=1e-12)


class Double(Controller):
    inputs = (Port("u", "1"),)
    outputs = (Port("y", "1"),)

    def step(self, t: float, inputs: np.ndarray) -> np.ndarray:
        return np.asarray(2 * inputs, dtype=float)


def test_a_wrapped_controller_holds_its_outputs_between_its_ticks() -> None:
    """A 5-tick controller between two lags: it sees a's value at its ticks, holds twice it in between, and
    reads zero until its first tick (during initialization)."""
    n = 50
    diagram = Diagram(
        {"a": Lag("a"), "ctrl": ControllerComponent("ctrl", Double("ctrl")), "b": Lag("b")},
        [Link("src", "u", "a", "u"), Link("a", "y", "ctrl", "u"), Link("ctrl", "y", "b", "u")],
        H,
        n,
        sources=[Sine("src")],
        periods={"ctrl": 5},
    )
    result = run_master(diagram)
    assert result.error is None
    a, ctrl = _col(result, "a"), _col(result, "ctrl")
    held = np.repeat(2 * a[::5], 5)[: n + 1]
    np.testing.assert_array_equal(ctrl, held)
    b = np.zeros(n + 1)
    for k in range(n):
        b[k + 1] = _lag(b[k], held[k], H, TAU)
    np.testing.assert_array_equal(_col(result, "b"), b)


def test_a_python_component_that_rejects_steps_is_rolled_back() -> None:
    """a rejects steps above 0.3 ms: each 1 ms step is redone as four quarters, sources sampled at each; the
    result equals the run at 0.25 ms, and without rollback the run stops naming a."""
    n = 200
    coarse = _chain(n, max_step=3e-4)
    coarse.sources = [Sine("src", 3.0)]
    coarse.rollback_min_step_s = 1e-4
    result = run_master(coarse)
    assert result.error is None and result.retries == 3 * n
    fine = _chain(4 * n)
    fine.step_s = H / 4
    fine.sources = [Sine("src", 3.0)]
    reference = run_master(fine)
    for comp in ("a", "b"):
        np.testing.assert_allclose(_col(result, comp), _col(reference, comp)[::4], rtol=0, atol=1e-12)
    stopped = run_master(_chain(n, max_step=3e-4))
    assert stopped.error == (
        "a discarded the step at t = 0.000000 s (h = 0.001 s); set algorithm.rollback_min_step_s to let the "
        "master retry shorter steps"
    )
    assert stopped.steps_done == 0


class Clocked(Lag):
    """A lag that keeps the time it has reached and notes every step that does not start there (FMI's rule:
    a step starts where the last accepted one ended, or where a restored state left it)."""

    def __init__(self, name: str, **lag: float) -> None:
        super().__init__(name, **lag)
        self.t_reached = 0.0
        self.out_of_time: list[tuple[float, float]] = []  # (step start, time reached)

    def step(self, t: float, h: float) -> bool:
        if abs(t - self.t_reached) > 1e-12:
            self.out_of_time.append((t, self.t_reached))
        if not super().step(t, h):
            return False
        self.t_reached = t + h
        return True

    def get_state(self) -> object:
        return (self.x, self.t_reached)

    def set_state(self, state: object) -> None:
        assert isinstance(state, tuple)
        self.x, self.t_reached = state


def test_a_rollback_halves_each_component_over_its_own_period() -> None:
    """At tick 0 a (every tick) and b (every 4 ticks) are both due; a rejects 1 ms steps, so both are halved:
    b's second half must start at 2 ms, halfway through its own 4 ms step, not at a's 0.5 ms. Every step of
    both starts where the component is, and b ends each of its steps where an unhalved run ends it."""
    n = 40
    a, b = Clocked("a", max_step=6e-4), Clocked("b", tau=2 * TAU)
    diagram = Diagram(
        {"a": a, "b": b}, [Link("src", "u", "a", "u"), Link("a", "y", "b", "u")], H, n, sources=[Sine("src")],
        periods={"b": 4}, rollback_min_step_s=1e-4,
    )
    result = run_master(diagram)
    assert result.error is None and result.retries > 0
    assert a.out_of_time == [] and b.out_of_time == []
    assert a.t_reached == pytest.approx(n * H) and b.t_reached == pytest.approx(n * H)


class Recorder(Component):
    """Logs every call the master makes; its output is its input (feedthrough as given)."""

    def __init__(self, feedthrough: bool) -> None:
        self.name = "rec"
        self.inputs = (Port("u", "1"),)
        self.outputs = (Port("y", "1"),)
        self.feedthrough = feedthrough
        self.calls: list[tuple[object, ...]] = []
        self.u = 0.0

    def enter_initialization(self, t0: float, inputs: np.ndarray) -> None:
        self.u = float(inputs[0])
        self.calls.append(("enter_initialization", t0, self.u))

    def exit_initialization(self) -> None:
        self.calls.append(("exit_initialization",))

    def set_inputs(self, t: float, inputs: np.ndarray) -> None:
        self.u = float(inputs[0])
        self.calls.append(("set_inputs", t, self.u))

    def read_outputs(self) -> np.ndarray:
        self.calls.append(("read_outputs",))
        return np.array([self.u])

    def step(self, t: float, h: float) -> bool:
        self.calls.append(("step", t, h))
        return True

    def close(self) -> None:
        self.calls.append(("close",))


@pytest.mark.parametrize("feedthrough", [True, False])
def test_the_master_makes_the_calls_of_the_interface_protocol(feedthrough: bool) -> None:
    """Initialization (enter, settle, exit), then per tick: inputs at t_k, outputs again only with
    feedthrough, step over [t_k, t_k + h], outputs at its end; the last tick is only evaluated; close."""
    rec = Recorder(feedthrough)
    run_master(Diagram({"rec": rec}, [Link("src", "u", "rec", "u")], H, 2, sources=[Sine("src")]))
    again = [("read_outputs",)] if feedthrough else []
    tick = [
        [("set_inputs", k * H, 1.0), *again, ("step", k * H, H), ("read_outputs",)] for k in range(2)
    ]  # the source is sampled before the component is initialized, so it reads 1.0 throughout
    assert rec.calls == [
        ("enter_initialization", 0.0, 1.0),
        ("read_outputs",),
        ("set_inputs", 0.0, 1.0),  # one settling pass: nothing changed
        ("read_outputs",),
        ("exit_initialization",),
        ("read_outputs",),
        *tick[0],
        *tick[1],
        ("set_inputs", 2 * H, 1.0),
        *again,
        ("close",),
    ]
