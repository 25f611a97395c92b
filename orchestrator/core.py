"""ctypes view of the compiled inner loop (orchestrator/native/master_core.c).

The master hands it stretches of ticks where only base-rate FMUs run; the C loop makes the same FMI
calls in the same order as the Python loop, so results are bit-identical (tested), only faster.
"""

from __future__ import annotations

import ctypes
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from orchestrator import paths
from plants.fmu_component import FmiEndpoints

LIBRARY = paths.BUILD_DIR / "libkneecosim_core.so"

_D = ctypes.POINTER(ctypes.c_double)
_U = ctypes.POINTER(ctypes.c_uint32)
_L = ctypes.POINTER(ctypes.c_long)


class CoreFmu(ctypes.Structure):
    _fields_ = [
        ("component", ctypes.c_void_p),
        ("set_real", ctypes.c_void_p),
        ("get_real", ctypes.c_void_p),
        ("do_step", ctypes.c_void_p),
        ("in_vr", _U),
        ("n_in", ctypes.c_size_t),
        ("in_values", _D),
        ("in_targets", _L),
        ("in_sources", _L),
        ("n_conn", ctypes.c_size_t),
        ("out_vr", _U),
        ("n_out", ctypes.c_size_t),
        ("out_offset", ctypes.c_long),
        ("feedthrough", ctypes.c_int),
        ("pending", _D),
    ]


class CoreFailure(ctypes.Structure):
    _fields_ = [
        ("tick", ctypes.c_long),
        ("fmu", ctypes.c_long),
        ("signal", ctypes.c_long),
        ("status", ctypes.c_int),
        ("stage", ctypes.c_int),
    ]


OK, FMU_ERROR, NOT_FINITE, DISCARD = 0, 1, 2, 3
STAGES = {1: "fmi2SetReal", 2: "fmi2GetReal", 3: "fmi2DoStep"}


@dataclass(frozen=True)
class CoreRow:
    """One FMU as the C loop steps it: its FMI entry points and its place in the signal vector."""

    fmi: FmiEndpoints
    inputs: np.ndarray  # the master's float64 input vector of the FMU, constants pre-filled: gathered into, then set
    targets: np.ndarray  # positions in `inputs` that are connected
    sources: np.ndarray  # their indices in the signal vector
    out_offset: int  # first index of the FMU's outputs in the signal vector


class CompiledLoop:
    """The compiled loop bound to the FMUs of one run (in evaluation order), with the arrays it reads and
    writes kept alive here for the duration of the run."""

    def __init__(self, lib: ctypes.CDLL, rows: Sequence[CoreRow]) -> None:
        self.lib = lib
        self._keep: list[np.ndarray] = []
        self.fmus = (CoreFmu * len(rows))()
        for entry, row in zip(self.fmus, rows, strict=True):
            fmi = row.fmi
            if row.inputs.dtype != np.float64 or row.inputs.size != fmi.input_vrs.size:
                raise ValueError(f"{row.inputs.size} {row.inputs.dtype} input values for {fmi.input_vrs.size} inputs")
            targets = np.ascontiguousarray(row.targets, dtype=np.int64)
            sources = np.ascontiguousarray(row.sources, dtype=np.int64)
            pending = np.zeros(fmi.output_vrs.size)
            self._keep += [row.inputs, fmi.input_vrs, fmi.output_vrs, targets, sources, pending]
            entry.component = fmi.instance
            entry.set_real, entry.get_real, entry.do_step = fmi.set_real, fmi.get_real, fmi.do_step
            entry.in_vr, entry.n_in = pointer(fmi.input_vrs, _U), fmi.input_vrs.size
            entry.in_values = pointer(row.inputs, _D)  # the C loop gathers into the master's own vector
            entry.in_targets, entry.in_sources, entry.n_conn = pointer(targets, _L), pointer(sources, _L), targets.size
            entry.out_vr, entry.n_out = pointer(fmi.output_vrs, _U), fmi.output_vrs.size
            entry.out_offset = row.out_offset
            entry.feedthrough = int(fmi.feedthrough)
            entry.pending = pointer(pending, _D)

    def run(
        self,
        y: np.ndarray,
        block: np.ndarray,
        block_start: int,
        k: int,
        k_end: int,
        n_steps: int,
        h: float,
        jacobi: bool,
        record: np.ndarray,
    ) -> tuple[int, CoreFailure]:
        """Ticks k .. k_end - 1 (sources of tick k in column k - block_start of block), every tick recorded:
        the status (OK, FMU_ERROR, NOT_FINITE, DISCARD) and, when not OK, where and why it stopped."""
        src = np.ascontiguousarray(block, dtype=np.float64)
        why = CoreFailure()
        rc = self.lib.kc_run(
            self.fmus,
            len(self.fmus),
            pointer(y, _D),
            y.size,
            pointer(src, _D) if src.size else None,
            src.shape[0] if src.size else 0,
            src.shape[1] if src.size else 1,
            block_start,
            k,
            k_end,
            n_steps,
            h,
            int(jacobi),
            pointer(record, _D),
            1,  # every tick: the run's result is full rate, decimation applies to the log
            ctypes.byref(why),
        )
        return int(rc), why


def load() -> ctypes.CDLL | None:
    """The compiled loop, or None when it is not built (the master then runs its Python loop)."""
    if not LIBRARY.is_file():
        return None
    lib = ctypes.CDLL(str(LIBRARY))
    lib.kc_run.restype = ctypes.c_long
    lib.kc_run.argtypes = [
        ctypes.POINTER(CoreFmu),
        ctypes.c_size_t,
        _D,
        ctypes.c_size_t,
        _D,
        ctypes.c_size_t,
        ctypes.c_long,
        ctypes.c_long,
        ctypes.c_long,
        ctypes.c_long,
        ctypes.c_long,
        ctypes.c_double,
        ctypes.c_int,
        _D,
        ctypes.c_long,
        ctypes.POINTER(CoreFailure),
    ]
    return lib


def pointer(array: np.ndarray, kind: type) -> object:
    """C pointer to a contiguous numpy array (the array must outlive its use)."""
    assert array.flags["C_CONTIGUOUS"]
    return array.ctypes.data_as(kind)
