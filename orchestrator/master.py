"""Fixed-step, multi-rate master algorithm for FMUs, Python controllers and signal sources.

Time is kept in integer ticks of the base step h (t_k = k*h), so nothing drifts. Each FMU and
controller has a period of p base steps and is due at ticks k with k % p == 0. At every tick:

1. sources are sampled at t_k;
2. due blocks are evaluated in dependency order (scenario.order): an FMU gets its inputs sampled at
   t_k (held until its next tick) and, if it has direct feedthrough, reports its outputs again; a
   controller computes its outputs from its inputs at t_k, held for its period;
3. the signal vector is checked for NaN/Inf and recorded;
4. due FMUs step from t_k over their period. Jacobi: all step from the values of step 2.
   Gauss-Seidel: in dependency order, each FMU's inputs are refreshed first, so it sees the outputs
   its predecessors reached at the end of their step. Outputs are published at the tick where they
   are valid (a slow FMU's outputs appear at its next tick, held in between).

Step rejection: with algorithm.rollback_min_step_s set, every FMU state is saved before a step; if an
FMU discards, all due FMUs return to t_k and the step is redone as two halves (sources sampled at the
half point, values exchanged between the halves), recursively down to the minimum step.
"""

from __future__ import annotations

import ctypes
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from kneecosim.component import Controller, Port
from orchestrator import core
from orchestrator.errors import RunError
from orchestrator.interrupt import Interrupted
from orchestrator.scenario import Scenario
from plants.fmu import FmuError
from plants.fmu_component import FmuComponent

_SOURCE_BLOCK = 4096
_DISCARD = 2
_INIT_PASSES = 5
_PROGRESS_TICKS = 1000


@dataclass
class _Block:
    """An FMU or controller in the signal graph: where its inputs come from and its outputs go."""

    name: str
    period: int
    values: np.ndarray  # input vector, constants pre-filled
    targets: np.ndarray  # positions in `values` that are connected
    sources: np.ndarray  # their indices in the signal vector
    out: slice
    fmu: FmuComponent | None = None
    controller: Controller | None = None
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
    """Runs a validated scenario on a fixed base step."""

    def __init__(self, scenario: Scenario, use_core: bool = True) -> None:
        self.scenario = scenario
        self.h = scenario.spec.step_s
        self.jacobi = scenario.spec.algorithm.kind == "jacobi"
        self.min_step = scenario.spec.algorithm.rollback_min_step_s
        self.sources = list(scenario.sources.values())
        self.fmus: dict[str, FmuComponent] = {}
        stop_time = scenario.n_steps * self.h
        try:
            for name in scenario.order:
                fmu = scenario.fmus.get(name)
                if fmu is not None:
                    self.fmus[name] = FmuComponent(name, fmu.path, fmu.parameters, stop_time=stop_time)
        except FmuError as exc:
            self.close()
            raise RunError(str(exc)) from None
        except BaseException:  # an interrupt while FMUs load: release those already loaded
            self.close()
            raise
        # Signal vector layout: every output of every block, in a fixed order.
        outputs: list[tuple[str, tuple[Port, ...]]] = [(s.name, s.outputs) for s in self.sources]
        for name in scenario.order:
            ctrl = scenario.controllers.get(name)
            outputs.append((name, self.fmus[name].outputs if ctrl is None else ctrl.controller.outputs))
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
        self.blocks = [self._block(name) for name in scenario.order]
        self.fmu_blocks = [b for b in self.blocks if b.fmu is not None]
        self.retries = 0
        # The compiled loop takes over when only base-rate FMUs run and no step may be rejected.
        eligible = all(b.fmu is not None and b.period == 1 for b in self.blocks) and self.min_step is None
        self.core = core.load() if eligible and use_core else None
        self._core_buffers = self._core_setup() if self.core is not None else None

    def _block(self, name: str) -> _Block:
        ctrl = self.scenario.controllers.get(name)
        inputs = self.fmus[name].inputs if ctrl is None else ctrl.controller.inputs
        constants = self.scenario.fmus[name].inputs if ctrl is None else ctrl.inputs
        position = {p.name: k for k, p in enumerate(inputs)}
        values = np.zeros(len(inputs))
        for iname, value in constants.items():
            values[position[iname]] = value
        targets, sources = [], []
        for c in self.scenario.connections:
            if c.target == name:
                targets.append(position[c.target_port])
                sources.append(self.index[f"{c.source}.{c.source_port}"])
        return _Block(
            name,
            self.scenario.periods[name],
            values,
            np.array(targets, dtype=int),
            np.array(sources, dtype=int),
            self.layout[name][1],
            fmu=self.fmus.get(name),
            controller=None if ctrl is None else ctrl.controller,
        )

    def _core_setup(self) -> core.CoreBuffers:
        keep: list[np.ndarray] = []
        fmus = (core.CoreFmu * len(self.fmu_blocks))()
        for entry, b in zip(fmus, self.fmu_blocks, strict=True):
            assert b.fmu is not None
            comp, set_real, get_real, do_step = b.fmu.handle.entry_points()
            inp, out = b.fmu.input_buffer, b.fmu.output_buffer
            targets = np.ascontiguousarray(b.targets, dtype=np.int64)
            sources = np.ascontiguousarray(b.sources, dtype=np.int64)
            pending = np.zeros(out.size)
            keep += [targets, sources, pending]
            entry.component, entry.set_real, entry.get_real, entry.do_step = comp, set_real, get_real, do_step
            entry.in_vr, entry.n_in, entry.in_values = inp.vr_ptr, inp.size, inp.value_ptr
            entry.in_targets = core.pointer(targets, ctypes.POINTER(ctypes.c_long))
            entry.in_sources = core.pointer(sources, ctypes.POINTER(ctypes.c_long))
            entry.n_conn = targets.size
            entry.out_vr, entry.n_out, entry.out_offset = out.vr_ptr, out.size, b.out.start
            entry.feedthrough = int(b.fmu.feedthrough)
            entry.pending = core.pointer(pending, ctypes.POINTER(ctypes.c_double))
        return core.CoreBuffers(keep, fmus)

    def _core_chunk(self, block: np.ndarray, block_start: int, k: int, k_end: int, record: np.ndarray) -> None:
        """Ticks k .. k_end - 1 in the compiled loop; raises like the Python loop would."""
        assert self.core is not None and self._core_buffers is not None
        for b in self.fmu_blocks:  # the C loop fills the FMU's own input buffer: start from the constants
            assert b.fmu is not None
            b.fmu.input_buffer.values[:] = b.values
        src = np.ascontiguousarray(block, dtype=np.float64)
        why = core.CoreFailure()
        rc = self.core.kc_run(
            self._core_buffers.fmus,
            len(self.fmu_blocks),
            core.pointer(self.y, ctypes.POINTER(ctypes.c_double)),
            self.y.size,
            core.pointer(src, ctypes.POINTER(ctypes.c_double)) if src.size else None,
            src.shape[0] if src.size else 0,
            src.shape[1] if src.size else 1,
            block_start,
            k,
            k_end,
            self.scenario.n_steps,
            self.h,
            int(self.jacobi),
            core.pointer(record, ctypes.POINTER(ctypes.c_double)),
            1,  # every tick: the run's result is full rate, decimation applies to the log
            ctypes.byref(why),
        )
        for b in self.fmu_blocks:  # keep the Python view of the inputs in step with the FMU's
            assert b.fmu is not None
            b.values[:] = b.fmu.input_buffer.values
        if rc == core.OK:
            return
        t = why.tick * self.h
        self._core_tick = int(why.tick)
        if rc == core.NOT_FINITE:
            raise RunError(f"signal {self.names[why.signal]} = {self.y[why.signal]} at t = {t:.6f} s is not finite")
        b = self.fmu_blocks[why.fmu]
        assert b.fmu is not None
        if rc == core.DISCARD:
            raise RunError(
                f"{b.name} discarded the step at t = {t:.6f} s (h = {self.h} s); set "
                "algorithm.rollback_min_step_s to let the master retry shorter steps"
            )
        stage = core.STAGES.get(why.stage, "FMI call")
        raise FmuError(f"{b.name}: {stage} at t = {t:.6f} s failed: {b.fmu.handle.last_message()}")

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
        """Step 2 of the module docstring: due blocks take their inputs, in dependency order."""
        for b in self.blocks:
            if k % b.period:
                continue
            if b.fmu is not None:
                if b.pending is not None:
                    self.y[b.out] = b.pending
                b.fmu.set_inputs(b.gather(self.y))
                if b.fmu.feedthrough:
                    self.y[b.out] = b.fmu.read_outputs()
            else:
                assert b.controller is not None
                try:
                    out = np.asarray(b.controller.step(t, b.gather(self.y).copy()), dtype=float)
                except Exception as exc:
                    raise RunError(
                        f"controller {b.name} failed at t = {t:.6f} s: {exc.__class__.__name__}: {exc}"
                    ) from exc
                if out.shape != (b.out.stop - b.out.start,):
                    raise RunError(
                        f"controller {b.name} returned {out.shape} values at t = {t:.6f} s, expected "
                        f"{b.out.stop - b.out.start}"
                    )
                self.y[b.out] = out

    def _step_fmus(self, due: list[_Block], t: float, h_base: float, depth: int = 0) -> None:
        """Step 4: advance the due FMUs over their periods (all equal to h_base * period)."""
        states = [b.fmu.handle.get_state() for b in due] if self.min_step is not None else None  # type: ignore[union-attr]
        try:
            discarded = None
            for b in due:
                assert b.fmu is not None
                if not self.jacobi and depth == 0:
                    b.fmu.set_inputs(b.gather(self.y))
                if b.fmu.handle.do_step(t, b.period * h_base) == _DISCARD:
                    discarded = b
                    break
                out = b.fmu.read_outputs()
                if b.period == 1 and not self.jacobi:
                    self.y[b.out] = out  # Gauss-Seidel: successors see the new values
                b.pending = out.copy()
            if discarded is None:
                return
            if self.min_step is None:
                raise RunError(
                    f"{discarded.name} discarded the step at t = {t:.6f} s (h = {h_base} s); set "
                    "algorithm.rollback_min_step_s to let the master retry shorter steps"
                )
            assert states is not None
            for b, state in zip(due, states, strict=True):
                b.fmu.handle.set_state(state)  # type: ignore[union-attr]
            half = 0.5 * h_base
            if half < self.min_step:
                raise RunError(
                    f"{discarded.name} still discards at t = {t:.6f} s with h = {h_base} s; the "
                    f"minimum step is {self.min_step} s"
                )
            self.retries += 1
            self._half_steps(due, t, half, depth)
        finally:
            if states is not None:
                for b, state in zip(due, states, strict=True):
                    b.fmu.handle.free_state(state)  # type: ignore[union-attr]

    def _half_steps(self, due: list[_Block], t: float, half: float, depth: int) -> None:
        """Redo a rejected step as two halves, exchanging values between them."""
        saved_y = self.y.copy()
        for j in range(2):
            t_j = t + j * half * due[0].period
            if j == 1:
                for b in due:
                    self.y[b.out] = b.pending
                if self.sources:
                    n_src = sum(len(s.outputs) for s in self.sources)
                    self.y[:n_src] = np.concatenate([s.sample(np.array([t_j]))[:, 0] for s in self.sources])
                for b in due:  # as at a tick: inputs in dependency order, feedthrough outputs refreshed
                    assert b.fmu is not None
                    b.fmu.set_inputs(b.gather(self.y))
                    if b.fmu.feedthrough:
                        self.y[b.out] = b.fmu.read_outputs()
            self._step_fmus(due, t_j, half, depth + 1)
        self.y[:] = saved_y

    # ---- the run

    def _initialize(self) -> None:
        """Initialize connected FMUs on consistent values at t = 0: all enter initialization mode, then
        inputs and outputs are exchanged in dependency order until nothing changes (a few passes: an
        FMU whose initial state comes from an input, such as a cuff starting relaxed on the knee,
        needs its neighbour's initial outputs), then all leave it. Controllers are reset."""
        for b in self.blocks:
            if b.fmu is not None:
                b.fmu.enter_initialization(0.0, b.gather(self.y))
                self.y[b.out] = b.fmu.read_outputs()
            else:
                assert b.controller is not None
                b.controller.reset()
        for _ in range(_INIT_PASSES):
            before = self.y.copy()
            for b in self.fmu_blocks:
                assert b.fmu is not None
                b.fmu.set_inputs(b.gather(self.y))
                self.y[b.out] = b.fmu.read_outputs()
            if np.array_equal(before, self.y):
                break
        for b in self.fmu_blocks:
            assert b.fmu is not None
            b.fmu.exit_initialization()
            self.y[b.out] = b.fmu.read_outputs()

    # ---- the run loops

    def _refill(self, st: _RunState, k: int) -> None:
        """Sample the sources for the block of ticks from k on, noting its first non-finite value."""
        n, h = self.scenario.n_steps, self.h
        ticks = np.arange(k, min(k + _SOURCE_BLOCK, n + 1))
        st.block_start = k
        if self.sources:
            st.block = np.vstack([src.sample(ticks * h) for src in self.sources])
            st.pending = self._source_error(st.block, ticks * h)
        else:
            st.block, st.pending = np.zeros((0, ticks.size)), None

    def _run_compiled(self, st: _RunState, progress: Callable[[int], None] | None) -> None:
        """The compiled loop: one chunk per source block, cut short at a non-finite source value (raised
        once the ticks before it have run)."""
        n = self.scenario.n_steps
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
                self._core_chunk(st.block, st.block_start, st.k, k_end, st.record)
                st.chunk_end = None
            st.k = k_end
            if progress is not None:
                progress(min(st.k, n))
            if st.pending is not None and st.k == st.block_start + st.pending[0]:
                raise RunError(st.pending[1])

    def _python_tick(self, st: _RunState, k: int, progress: Callable[[int], None] | None) -> None:
        """One tick of the Python loop: steps 1-4 of the module docstring (the last tick is only recorded)."""
        n, h = self.scenario.n_steps, self.h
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
        due = [b for b in self.fmu_blocks if k % b.period == 0]
        self._step_fmus(due, t, h)
        for b in due:
            if b.period == 1:
                self.y[b.out] = b.pending
                b.pending = None

    def _failed(self, st: _RunState, exc: FmuError | RunError) -> str:
        """Keep the ticks recorded before the failure (the compiled loop reports its own tick) and return
        the message."""
        if self.core is not None:
            st.k = min(self._core_tick, self.scenario.n_steps) if self._core_tick else st.k
        st.record = st.record[: st.k]
        return str(exc)

    def _interrupted_at(self, st: _RunState) -> float:
        """The time an interrupt stopped the run: the tick reached, or the end of the compiled chunk that
        was running (the signal is handled only once it has returned)."""
        return min(st.chunk_end if st.chunk_end is not None else st.k, self.scenario.n_steps) * self.h

    def run(self, progress: Callable[[int], None] | None = None) -> RunResult:
        """Step the whole run, recording every tick (metrics need the full rate; recording.decimation
        thins only what is written). `progress(k)` is told the tick reached now and then."""
        n, h = self.scenario.n_steps, self.h
        st = _RunState(np.zeros((n + 1, self.y.size)), np.zeros((0, 0)), sum(len(s.outputs) for s in self.sources))
        error: str | None = None
        self._core_tick = 0
        try:
            if self.core is not None:
                self._run_compiled(st, progress)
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
        # steps_done: base steps completed (equal to scenario.n_steps unless the run stopped early).
        return RunResult(times, channels, calculated, k, error, self.retries)

    def close(self) -> None:
        for comp in self.fmus.values():
            comp.close()


def run_master(scenario: Scenario, progress: Callable[[int], None] | None = None) -> RunResult:
    """Run a scenario in memory (no files) and release its FMUs, however the run ends."""
    master = FixedStepMaster(scenario)
    try:
        return master.run(progress)
    finally:
        master.close()
