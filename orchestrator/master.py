"""Fixed-step, multi-rate master algorithm for the components of a diagram and its signal sources.

Everything the master steps is a kneecosim.component.Component: an FMU (plants.fmu_component.FmuComponent),
a controller (ControllerComponent below, a discrete component) or any Python block. Signal sources are
TimeSources, sampled in blocks, vectorized, never stepped.

Time is kept in integer ticks of the base step h (t_k = k*h), so nothing drifts. Each component has a period
of p base steps and is due at ticks k with k % p == 0. At every tick:

1. sources are sampled at t_k;
2. due components take their inputs at t_k (held until their next tick) in dependency order (the diagram's)
   and, with direct feedthrough, report their outputs again: an FMU's follow its inputs, a controller
   computes its outputs from them, held for its period;
3. the signal vector is checked for NaN/Inf and recorded;
4. due components that are not discrete step from t_k over their period. Jacobi: all step from the values
   of step 2. Gauss-Seidel: in dependency order, each one's inputs are refreshed first, so it sees the
   outputs its predecessors reached at the end of their step. Outputs are published at the tick where they
   are valid (a slow component's outputs appear at its next tick, held in between).

Step rejection: with algorithm.rollback_min_step_s set, the state of every stepped component is saved before
a step; if one rejects the step, all due ones return to t_k and the step is redone as two halves (sources
sampled at the half point, values exchanged between the halves), recursively down to the minimum step.

The compiled inner loop (orchestrator/core.py) takes over when every component is an FMU at the base rate and
no step may be rejected: it makes the FMI calls of the Python loop, in the same order, from C.
"""

from __future__ import annotations

from collections.abc import Callable, Iterable
from dataclasses import dataclass, field
from typing import ClassVar, NamedTuple

import numpy as np

from kneecosim.component import Component, Controller, Port, TimeSource
from orchestrator import core
from orchestrator.errors import RunError
from orchestrator.interrupt import Interrupted
from orchestrator.scenario import Scenario
from plants.fmu import FmuError
from plants.fmu_component import FmuComponent

_SOURCE_BLOCK = 4096
_INIT_PASSES = 5
_PROGRESS_TICKS = 1000


class ControllerComponent(Component):
    """A Controller as the master steps it: a discrete component that computes its outputs when it takes its
    inputs at one of its ticks (with the simulation time of the tick) and holds them until the next. Its
    outputs read zero until its first tick."""

    discrete: ClassVar[bool] = True

    def __init__(self, name: str, controller: Controller) -> None:
        self.name = name
        self.controller = controller
        self.inputs, self.outputs = controller.inputs, controller.outputs
        self.feedthrough = True
        self._held = np.zeros(len(self.outputs))

    def enter_initialization(self, t0: float, inputs: np.ndarray) -> None:
        """Reset the controller; it takes inputs from its first tick on."""
        self.controller.reset()
        self._held = np.zeros(len(self.outputs))

    def set_inputs(self, t: float, inputs: np.ndarray) -> None:
        """One controller step at t on a copy of the inputs; its outputs are checked and held."""
        try:
            out = np.asarray(self.controller.step(t, inputs.copy()), dtype=float)
        except Exception as exc:
            raise RunError(f"controller {self.name} failed at t = {t:.6f} s: {exc.__class__.__name__}: {exc}") from exc
        if out.shape != (len(self.outputs),):
            raise RunError(
                f"controller {self.name} returned {out.shape} values at t = {t:.6f} s, expected {len(self.outputs)}"
            )
        self._held = out

    def read_outputs(self) -> np.ndarray:
        return self._held

    def step(self, t: float, h: float) -> bool:
        """Nothing happens between ticks: the outputs are held."""
        return True

    def get_state(self) -> object:
        """Nothing changes over a step, so nothing to save."""
        return None

    def set_state(self, state: object) -> None:
        """Nothing changed over the step."""


class Link(NamedTuple):
    """One connection of a diagram: source.source_port -> target.target_port (a source is a component or a
    TimeSource)."""

    source: str
    source_port: str
    target: str
    target_port: str


@dataclass
class Diagram:
    """What the master runs, from a scenario or built by hand: components in evaluation (dependency) order,
    their connections, the signal sources and the schedule. The master owns the components: it closes them."""

    components: dict[str, Component]
    links: list[Link]
    step_s: float
    n_steps: int
    sources: list[TimeSource] = field(default_factory=list)
    constants: dict[str, dict[str, float]] = field(default_factory=dict)  # values of inputs, by component; others 0
    periods: dict[str, int] = field(default_factory=dict)  # in base steps, 1 when not listed
    jacobi: bool = True  # False: Gauss-Seidel
    rollback_min_step_s: float | None = None  # None: a rejected step stops the run


def _close(components: Iterable[Component]) -> None:
    for comp in components:
        comp.close()


def _constant_inputs(scenario: Scenario, name: str) -> dict[str, float]:
    ctrl = scenario.controllers.get(name)
    return scenario.fmus[name].inputs if ctrl is None else ctrl.inputs


def diagram_of(scenario: Scenario) -> Diagram:
    """A scenario's diagram, with its FMUs loaded and its controllers wrapped; RunError naming an FMU that
    does not load (the ones already loaded are released, as they are when an interrupt comes)."""
    components: dict[str, Component] = {}
    stop_time = scenario.n_steps * scenario.spec.step_s
    try:
        for name in scenario.order:
            ctrl = scenario.controllers.get(name)
            if ctrl is not None:
                components[name] = ControllerComponent(name, ctrl.controller)
            else:
                fmu = scenario.fmus[name]
                components[name] = FmuComponent(name, fmu.path, fmu.parameters, stop_time=stop_time)
    except FmuError as exc:
        _close(components.values())
        raise RunError(str(exc)) from None
    except BaseException:
        _close(components.values())
        raise
    return Diagram(
        components,
        [Link(c.source, c.source_port, c.target, c.target_port) for c in scenario.connections],
        scenario.spec.step_s,
        scenario.n_steps,
        sources=list(scenario.sources.values()),
        constants={name: dict(_constant_inputs(scenario, name)) for name in scenario.order},
        periods=dict(scenario.periods),
        jacobi=scenario.spec.algorithm.kind == "jacobi",
        rollback_min_step_s=scenario.spec.algorithm.rollback_min_step_s,
    )


@dataclass
class _Node:
    """A component in the signal graph: where its inputs come from and its outputs go."""

    name: str
    component: Component
    period: int
    values: np.ndarray  # input vector, constants pre-filled
    targets: np.ndarray  # positions in `values` that are connected
    sources: np.ndarray  # their indices in the signal vector
    out: slice
    pending: np.ndarray | None = None  # outputs at the end of the running step, published when due

    def gather(self, y: np.ndarray) -> np.ndarray:
        self.values[self.targets] = y[self.sources]
        return self.values


@dataclass
class _RunState:
    """Where a run is: the recorded ticks, the source block being used and the tick reached (which the
    error and interrupt bookkeeping reads)."""

    record: np.ndarray
    block: np.ndarray  # source values of ticks block_start .., one column a tick
    n_src: int  # source signals, first in the signal vector
    block_start: int = 0
    pending: tuple[int, str] | None = None  # first non-finite source value of the block: (column, message)
    k: int = 0
    chunk_end: int | None = None  # set while a compiled chunk runs


@dataclass
class RunResult:
    """Recorded signals (rows = recorded ticks) and how the run ended."""

    times_s: np.ndarray
    channels: dict[str, tuple[tuple[Port, ...], np.ndarray]]
    calculated: dict[str, dict[str, float]]
    steps_done: int
    error: str | None
    retries: int = 0


class FixedStepMaster:
    """Runs a validated scenario, or a hand-built Diagram, on a fixed base step."""

    def __init__(self, scenario: Scenario | Diagram, use_core: bool = True) -> None:
        diagram = scenario if isinstance(scenario, Diagram) else diagram_of(scenario)
        self.components = diagram.components
        self.fmus = {name: c for name, c in diagram.components.items() if isinstance(c, FmuComponent)}
        self.h = diagram.step_s
        self.n_steps = diagram.n_steps
        self.jacobi = diagram.jacobi
        self.min_step = diagram.rollback_min_step_s
        self.sources = diagram.sources
        # Signal vector layout: every output of every source and component, in a fixed order.
        outputs = [(s.name, s.outputs) for s in self.sources] + [(n, c.outputs) for n, c in self.components.items()]
        self.layout: dict[str, tuple[tuple[Port, ...], slice]] = {}
        offset = 0
        for name, ports in outputs:
            self.layout[name] = (ports, slice(offset, offset + len(ports)))
            offset += len(ports)
        self.index = {
            f"{name}.{p.name}": sl.start + k for name, (ports, sl) in self.layout.items() for k, p in enumerate(ports)
        }
        self.names = {v: k for k, v in self.index.items()}
        self.y = np.zeros(offset)
        self.nodes = [self._node(name, comp, diagram) for name, comp in self.components.items()]
        self.stepped = [node for node in self.nodes if not node.component.discrete]
        self.retries = 0
        self._core_fmus = [(n, n.component) for n in self.nodes if isinstance(n.component, FmuComponent)]
        self.core = self._compiled_loop() if use_core else None

    def _node(self, name: str, comp: Component, diagram: Diagram) -> _Node:
        position = {p.name: k for k, p in enumerate(comp.inputs)}
        values = np.zeros(len(comp.inputs))
        for iname, value in diagram.constants.get(name, {}).items():
            values[position[iname]] = value
        targets, sources = [], []
        for c in diagram.links:
            if c.target == name:
                targets.append(position[c.target_port])
                sources.append(self.index[f"{c.source}.{c.source_port}"])
        return _Node(
            name,
            comp,
            diagram.periods.get(name, 1),
            values,
            np.array(targets, dtype=int),
            np.array(sources, dtype=int),
            self.layout[name][1],
        )

    def _compiled_loop(self) -> core.CompiledLoop | None:
        """The compiled loop, when every component is an FMU at the base rate and no step may be rejected
        (and the loop is built)."""
        base_rate = [n for n, _ in self._core_fmus if n.period == 1]
        if len(base_rate) < len(self.nodes) or self.min_step is not None:
            return None
        lib = core.load()
        if lib is None:
            return None
        rows = [
            core.CoreRow(fmu.fmi_endpoints(), node.values, node.targets, node.sources, node.out.start)
            for node, fmu in self._core_fmus
        ]
        return core.CompiledLoop(lib, rows)

    def _core_chunk(
        self, loop: core.CompiledLoop, block: np.ndarray, block_start: int, k: int, k_end: int, record: np.ndarray
    ) -> None:
        """Ticks k .. k_end - 1 in the compiled loop; raises like the Python loop would."""
        rc, why = loop.run(self.y, block, block_start, k, k_end, self.n_steps, self.h, self.jacobi, record)
        if rc == core.OK:
            return
        t = why.tick * self.h
        self._core_tick = int(why.tick)
        if rc == core.NOT_FINITE:
            raise RunError(f"signal {self.names[why.signal]} = {self.y[why.signal]} at t = {t:.6f} s is not finite")
        node, fmu = self._core_fmus[why.fmu]
        if rc == core.DISCARD:
            raise RunError(
                f"{node.name} discarded the step at t = {t:.6f} s (h = {self.h} s); set "
                "algorithm.rollback_min_step_s to let the master retry shorter steps"
            )
        stage = core.STAGES.get(why.stage, "FMI call")
        raise FmuError(f"{node.name}: {stage} at t = {t:.6f} s failed: {fmu.last_message()}")

    # ---- checks

    def _source_error(self, block: np.ndarray, times: np.ndarray) -> tuple[int, str] | None:
        """First non-finite source value of a block (column, message): raised when the run gets there,
        before the value reaches any FMU."""
        bad = ~np.isfinite(block)
        if not bad.any():
            return None
        col = int(np.flatnonzero(bad.any(axis=0))[0])
        row = int(np.flatnonzero(bad[:, col])[0])
        return col, f"signal {self.names[row]} = {block[row, col]} at t = {float(times[col]):.6f} s is not finite"

    def _check_finite(self, t: float) -> None:
        if not np.isfinite(self.y).all():
            k = int(np.flatnonzero(~np.isfinite(self.y))[0])
            raise RunError(f"signal {self.names[k]} = {self.y[k]} at t = {t:.6f} s is not finite")

    # ---- one tick

    def _evaluate(self, k: int, t: float) -> None:
        """Step 2 of the module docstring: due components take their inputs, in dependency order."""
        for node in self.nodes:
            if k % node.period:
                continue
            if node.pending is not None:
                self.y[node.out] = node.pending
            node.component.set_inputs(t, node.gather(self.y))
            if node.component.feedthrough:
                self.y[node.out] = node.component.read_outputs()

    def _step(self, due: list[_Node], t: float, h_base: float, depth: int = 0) -> None:
        """Step 4: advance the due components over their periods (all equal to h_base * period)."""
        states = [node.component.get_state() for node in due] if self.min_step is not None else None
        try:
            rejected = None
            for node in due:
                if not self.jacobi and depth == 0:
                    node.component.set_inputs(t, node.gather(self.y))
                if not node.component.step(t, node.period * h_base):
                    rejected = node
                    break
                out = node.component.read_outputs()
                if node.period == 1 and not self.jacobi:
                    self.y[node.out] = out  # Gauss-Seidel: successors see the new values
                node.pending = out.copy()
            if rejected is None:
                return
            if self.min_step is None or states is None:  # (states are saved exactly when min_step is set)
                raise RunError(
                    f"{rejected.name} discarded the step at t = {t:.6f} s (h = {h_base} s); set "
                    "algorithm.rollback_min_step_s to let the master retry shorter steps"
                )
            for node, state in zip(due, states, strict=True):
                node.component.set_state(state)
            half = 0.5 * h_base
            if half < self.min_step:
                raise RunError(
                    f"{rejected.name} still discards at t = {t:.6f} s with h = {h_base} s; the "
                    f"minimum step is {self.min_step} s"
                )
            self.retries += 1
            self._half_steps(due, t, half, depth)
        finally:
            if states is not None:
                for node, state in zip(due, states, strict=True):
                    node.component.free_state(state)

    def _half_steps(self, due: list[_Node], t: float, half: float, depth: int) -> None:
        """Redo a rejected step as two halves, exchanging values between them. Each component's second half
        starts halfway through its own period, so components of different periods due at one tick (tick 0)
        take their second halves group by group, in dependency order."""
        saved_y = self.y.copy()
        self._step(due, t, half, depth + 1)
        for node in due:
            self.y[node.out] = node.pending
        for period in dict.fromkeys(node.period for node in due):
            group = [node for node in due if node.period == period]
            t_mid = t + half * period
            if self.sources:
                n_src = sum(len(s.outputs) for s in self.sources)
                self.y[:n_src] = np.concatenate([s.sample(np.array([t_mid]))[:, 0] for s in self.sources])
            for node in group:  # as at a tick: inputs in dependency order, feedthrough outputs refreshed
                node.component.set_inputs(t_mid, node.gather(self.y))
                if node.component.feedthrough:
                    self.y[node.out] = node.component.read_outputs()
            self._step(group, t_mid, half, depth + 1)
        self.y[:] = saved_y

    # ---- the run

    def _initialize(self) -> None:
        """Initialize connected components on consistent values at t = 0: all enter initialization, then the
        stepped ones exchange inputs and outputs in dependency order until nothing changes (a few passes: an
        FMU whose initial state comes from an input, such as a coupling that starts relaxed between two
        bodies, needs its neighbour's initial outputs), then all leave it. Discrete ones (controllers) are
        reset, their outputs zero."""
        for node in self.nodes:
            node.component.enter_initialization(0.0, node.gather(self.y))
            self.y[node.out] = node.component.read_outputs()
        for _ in range(_INIT_PASSES):
            before = self.y.copy()
            for node in self.stepped:
                node.component.set_inputs(0.0, node.gather(self.y))
                self.y[node.out] = node.component.read_outputs()
            if np.array_equal(before, self.y):
                break
        for node in self.nodes:
            node.component.exit_initialization()
            self.y[node.out] = node.component.read_outputs()

    # ---- the run loops

    def _refill(self, st: _RunState, k: int) -> None:
        """Sample the sources for the block of ticks from k on, noting its first non-finite value."""
        n, h = self.n_steps, self.h
        ticks = np.arange(k, min(k + _SOURCE_BLOCK, n + 1))
        st.block_start = k
        if self.sources:
            st.block = np.vstack([src.sample(ticks * h) for src in self.sources])
            st.pending = self._source_error(st.block, ticks * h)
        else:
            st.block, st.pending = np.zeros((0, ticks.size)), None

    def _run_compiled(self, loop: core.CompiledLoop, st: _RunState, progress: Callable[[int], None] | None) -> None:
        """The compiled loop: one chunk per source block, cut short at a non-finite source value (raised
        once the ticks before it have run)."""
        n = self.n_steps
        while st.k <= n:
            if st.k - st.block_start >= st.block.shape[1]:
                self._refill(st, st.k)
            k_end = st.block_start + st.block.shape[1]
            if st.pending is not None:
                k_end = min(k_end, st.block_start + st.pending[0])
            if st.k == 0:
                if st.n_src:
                    self.y[: st.n_src] = st.block[:, 0]
                self._initialize()
            if st.k < k_end:
                st.chunk_end = k_end  # a signal is handled only once the compiled chunk has returned
                self._core_chunk(loop, st.block, st.block_start, st.k, k_end, st.record)
                st.chunk_end = None
            st.k = k_end
            if progress is not None:
                progress(min(st.k, n))
            if st.pending is not None and st.k == st.block_start + st.pending[0]:
                raise RunError(st.pending[1])

    def _python_tick(self, st: _RunState, k: int, progress: Callable[[int], None] | None) -> None:
        """One tick of the Python loop: steps 1-4 of the module docstring (the last tick is only recorded)."""
        n, h = self.n_steps, self.h
        t = k * h
        if k - st.block_start >= st.block.shape[1]:
            self._refill(st, k)
        if st.pending is not None and k - st.block_start == st.pending[0]:
            raise RunError(st.pending[1])
        if st.n_src:
            self.y[: st.n_src] = st.block[:, k - st.block_start]
        if k == 0:
            self._initialize()
        self._evaluate(k, t)
        self._check_finite(t)
        st.record[k] = self.y
        if k == n:
            return
        if progress is not None and k % _PROGRESS_TICKS == 0:
            progress(k)
        due = [node for node in self.stepped if k % node.period == 0]
        self._step(due, t, h)
        for node in due:
            if node.period == 1:
                self.y[node.out] = node.pending
                node.pending = None

    def _failed(self, st: _RunState, exc: FmuError | RunError) -> str:
        """Keep the ticks recorded before the failure (the compiled loop reports its own tick) and return
        the message."""
        if self.core is not None:
            st.k = min(self._core_tick, self.n_steps) if self._core_tick else st.k
        st.record = st.record[: st.k]
        return str(exc)

    def _interrupted_at(self, st: _RunState) -> float:
        """The time an interrupt stopped the run: the tick reached, or the end of the compiled chunk that
        was running (the signal is handled only once it has returned)."""
        return min(st.chunk_end if st.chunk_end is not None else st.k, self.n_steps) * self.h

    def run(self, progress: Callable[[int], None] | None = None) -> RunResult:
        """Step the whole run, recording every tick (metrics need the full rate; recording.decimation
        thins only what is written). `progress(k)` is told the tick reached now and then."""
        n, h = self.n_steps, self.h
        st = _RunState(np.zeros((n + 1, self.y.size)), np.zeros((0, 0)), sum(len(s.outputs) for s in self.sources))
        error: str | None = None
        self._core_tick = 0
        try:
            if self.core is not None:
                self._run_compiled(self.core, st, progress)
            else:
                for k in range(n + 1):
                    st.k = k
                    self._python_tick(st, k, progress)
        except (FmuError, RunError) as exc:
            error = self._failed(st, exc)
        except Interrupted as exc:
            exc.t_s = self._interrupted_at(st)
            raise
        k = min(st.k, n)  # the compiled loop's counter ends one past the last tick
        if progress is not None:
            progress(k)
        times = np.arange(st.record.shape[0]) * h
        channels = {name: (ports, st.record[:, sl]) for name, (ports, sl) in self.layout.items()}
        calculated = {} if error else {name: c.calculated_parameters() for name, c in self.fmus.items()}
        # steps_done: base steps completed (equal to the diagram's n_steps unless the run stopped early).
        return RunResult(times, channels, calculated, k, error, self.retries)

    def close(self) -> None:
        _close(self.components.values())


def run_master(scenario: Scenario | Diagram, progress: Callable[[int], None] | None = None) -> RunResult:
    """Run a scenario (or diagram) in memory (no files) and release its components, however the run ends."""
    master = FixedStepMaster(scenario)
    try:
        return master.run(progress)
    finally:
        master.close()
