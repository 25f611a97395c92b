"""Typed handle on one FMI 2.0 co-simulation FMU, built on fmpy.

fmpy loads the binary and the model description; this class adds what a master needs every step:
value references resolved once, numpy-backed ctypes buffers so set/get cost one C call each, FMU
messages captured (not printed) so errors can name the FMU and say what it reported, and state
save/restore for rollback.
"""

from __future__ import annotations

import contextlib
import ctypes
import math
import os
import shutil
import tempfile
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import TypeVar

import numpy as np
from fmpy import extract
from fmpy.fmi1 import FMICallException
from fmpy.fmi2 import (
    FMU2Slave,
    fmi2CallbackAllocateMemoryTYPE,
    fmi2CallbackFreeMemoryTYPE,
    fmi2CallbackFunctions,
    fmi2CallbackLoggerTYPE,
)
from fmpy.logging import addLoggerProxy
from fmpy.model_description import ModelDescription, ScalarVariable

from plants.fmu_archive import FmuArchiveError, check_fmu_archive

_STATUS = ("OK", "Warning", "Discard", "Error", "Fatal", "Pending")
_LIBC = ctypes.CDLL(None)
_LIBC.calloc.restype = ctypes.c_void_p
_LIBC.calloc.argtypes = [ctypes.c_size_t, ctypes.c_size_t]
_LIBC.free.argtypes = [ctypes.c_void_p]


_T = TypeVar("_T")


class FmuError(RuntimeError):
    """An FMU call failed; the message names the FMU, the call and what the FMU logged."""


class FMU2SlaveUnloading(FMU2Slave):
    """fmpy's FMU2Slave, but unloading the library when its FMI entry points cannot be resolved.

    (fmpy keeps the library mapped after a failed symbol look-up; the name must start with FMU2,
    fmpy picks the fmi2 prefix of the entry points from the class name.)
    """

    def _loadFunctions(self) -> None:
        try:
            super()._loadFunctions()
        except BaseException:
            self.freeLibrary()
            raise


def _cwd() -> str | None:
    """The working directory, or None when it no longer exists."""
    try:
        return os.getcwd()
    except OSError:
        return None


def _one_line(exc: BaseException) -> str:
    """An exception's text on one line (fmpy and the loader may report over several)."""
    return "; ".join(part.strip() for part in str(exc).splitlines() if part.strip()) or type(exc).__name__


@dataclass(frozen=True)
class VariableInfo:
    """What a scenario may know about one FMU variable: type, causality, unit and range."""

    name: str
    value_reference: int
    type: str
    causality: str
    variability: str
    unit: str | None
    start: float | int | bool | str | None
    min: float | None
    max: float | None
    enum_items: tuple[tuple[str, int], ...]
    description: str


def _float_or_none(value: object) -> float | None:
    return None if value is None else float(value)  # type: ignore[arg-type]


def describe(md: ModelDescription) -> dict[str, VariableInfo]:
    """Map every variable name of a model description to its VariableInfo."""
    out: dict[str, VariableInfo] = {}
    for sv in md.modelVariables:
        sv: ScalarVariable
        items: tuple[tuple[str, int], ...] = ()
        if sv.type == "Enumeration" and sv.declaredType is not None:
            items = tuple((it.name, int(it.value)) for it in sv.declaredType.items)
        out[sv.name] = VariableInfo(
            name=sv.name,
            value_reference=int(sv.valueReference),
            type=sv.type,
            causality=sv.causality,
            variability=sv.variability,
            unit=sv.unit,
            start=sv.start,
            min=_float_or_none(sv.min),
            max=_float_or_none(sv.max),
            enum_items=items,
            description=sv.description or "",
        )
    return out


class RealBuffer:
    """Value references and float64 values of a fixed list of Real variables, with C pointers."""

    def __init__(self, vrs: np.ndarray, names: tuple[str, ...]) -> None:
        self.names = names
        self.vrs = np.ascontiguousarray(vrs, dtype=np.uint32)
        self.values = np.zeros(self.vrs.size, dtype=np.float64)
        self.size = int(self.vrs.size)
        self.vr_ptr = self.vrs.ctypes.data_as(ctypes.POINTER(ctypes.c_uint32))
        self.value_ptr = self.values.ctypes.data_as(ctypes.POINTER(ctypes.c_double))


class FmuHandle:
    """One instance of a co-simulation FMU, stepped by a master at communication points."""

    def __init__(self, fmu_path: Path, instance_name: str, *, unzip_dir: Path | None = None) -> None:
        self.path = Path(fmu_path)
        self.instance_name = instance_name
        self.messages: list[str] = []
        self._owns_dir = unzip_dir is None
        self._dir: Path | None = unzip_dir
        self._slave: FMU2Slave | None = None
        self._alive = False
        cwd = _cwd()
        try:
            self._open()
        except BaseException:
            # Whatever failed (a broken FMU, Ctrl-C, SIGTERM raised as an exception), nothing stays
            # behind: fmpy leaves the process in binaries/<platform> when the library does not load.
            if cwd is not None:
                with contextlib.suppress(OSError):
                    os.chdir(cwd)
            self._release()
            raise

    def _open(self) -> None:
        """Check the archive, unpack it, load the binary and instantiate (the failable part of __init__)."""
        try:
            info = check_fmu_archive(self.path)
        except FmuArchiveError as exc:
            raise FmuError(str(exc)) from exc
        self.model_description: ModelDescription = info.model_description
        self.variables = describe(self.model_description)
        if self._dir is None:
            self._dir = Path(tempfile.mkdtemp(prefix=f"kneecosim-{self.instance_name}-"))
        try:
            extract(str(self.path), unzipdir=str(self._dir))
        except Exception as exc:  # disk full, a member damaged after the check
            raise FmuError(f"'{self.path}': cannot be unpacked into {self._dir}: {_one_line(exc)}") from exc
        self._callbacks = fmi2CallbackFunctions()
        self._logger_ref = fmi2CallbackLoggerTYPE(self._log)
        self._callbacks.logger = self._logger_ref
        self._callbacks.allocateMemory = fmi2CallbackAllocateMemoryTYPE(_LIBC.calloc)
        self._callbacks.freeMemory = fmi2CallbackFreeMemoryTYPE(_LIBC.free)
        addLoggerProxy(ctypes.byref(self._callbacks))
        try:
            slave = FMU2SlaveUnloading(
                guid=self.model_description.guid,
                unzipDirectory=str(self._dir),
                modelIdentifier=info.model_identifier,
                instanceName=self.instance_name,
            )
        except Exception as exc:  # not a loadable library, or FMI entry points missing
            raise FmuError(
                f"{self.instance_name} ({self.path.name}): cannot load {info.binary}: {_one_line(exc)}"
            ) from exc
        self._slave = slave
        self._call("instantiate", lambda: slave.instantiate(callbacks=self._callbacks))
        self._alive = True
        self._component = slave.component
        self._do_step = slave.dll.fmi2DoStep
        self._set_real = slave.dll.fmi2SetReal
        self._get_real = slave.dll.fmi2GetReal
        # fmpy declared argtypes/restype of these entry points; calling them directly skips the
        # per-call list conversions of FMU2Slave.setReal/getReal.

    def _release(self) -> None:
        """Free the instance and unload the library (whichever exist), then delete an unpack folder we made."""
        slave, self._slave = self._slave, None
        alive, self._alive = self._alive, False
        try:
            if slave is not None:
                if alive:
                    with contextlib.suppress(Exception):
                        slave.terminate()
                if slave.component is not None:
                    slave.freeInstance()  # also unloads the library
                else:
                    slave.freeLibrary()
        finally:
            if self._owns_dir and self._dir is not None:
                shutil.rmtree(self._dir, ignore_errors=True)

    @property
    def _fmu(self) -> FMU2Slave:
        """The loaded FMU; after close() a clear FmuError instead of a call into an unloaded library."""
        if self._slave is None:
            raise FmuError(f"{self.instance_name} ({self.path.name}): the FMU is closed")
        return self._slave

    # ---- logging and errors

    def _log(self, env: object, instance: bytes, status: int, category: bytes, message: bytes) -> None:
        text = message.decode("utf-8", "replace") if message else ""
        self.messages.append(f"[{_STATUS[status] if 0 <= status < 6 else status}] {text}")

    def last_message(self) -> str:
        """The FMU's most recent log message (what it said when a call failed)."""
        return self._last()

    def _last(self) -> str:
        return self.messages[-1].split("] ", 1)[-1] if self.messages else "no message"

    def _call(self, what: str, fn: Callable[..., _T], *args: object) -> _T:
        try:
            return fn(*args)
        except FMICallException as exc:
            raise FmuError(f"{self.instance_name} ({self.path.name}): {what} failed: {self.last_message()}") from exc
        except Exception as exc:  # fmpy raises a bare Exception when instantiation returns NULL
            raise FmuError(f"{self.instance_name} ({self.path.name}): {what} failed: {self.last_message()}") from exc

    # ---- value references and start values

    def value_references(self, names: Sequence[str]) -> np.ndarray:
        """Value references of Real variables, as the uint32 array the fast get/set take."""
        vrs = []
        for name in names:
            info = self.variables.get(name)
            if info is None or info.type != "Real":
                raise FmuError(f"{self.instance_name}: no Real variable '{name}'")
            vrs.append(info.value_reference)
        return np.asarray(vrs, dtype=np.uint32)

    def set_values(self, values: Mapping[str, float | int | bool | str]) -> None:
        """Set variables by name with the FMU's own checks (enumerations accept item names)."""
        for name, value in values.items():
            info = self.variables[name]
            vr = [info.value_reference]
            what = f"setting {name}"
            if info.type == "Real":
                self._call(what, self._fmu.setReal, vr, [float(value)])
            elif info.type == "Boolean":
                self._call(what, self._fmu.setBoolean, vr, [bool(value)])
            elif info.type == "Enumeration" and isinstance(value, str):
                self._call(what, self._fmu.setInteger, vr, [dict(info.enum_items)[value]])
            else:
                self._call(what, self._fmu.setInteger, vr, [int(value)])

    def get_value(self, name: str) -> float:
        info = self.variables[name]
        vr = [info.value_reference]
        what = f"getting {name}"
        if info.type == "Real":
            return float(self._call(what, self._fmu.getReal, vr)[0])
        if info.type == "Boolean":
            return float(self._call(what, self._fmu.getBoolean, vr)[0])
        return float(self._call(what, self._fmu.getInteger, vr)[0])

    # ---- lifecycle

    def initialize(self, start_time: float, stop_time: float | None = None) -> None:
        """setupExperiment, enter and exit initialization mode (inputs/parameters set before)."""
        self.enter_initialization(start_time, stop_time)
        self.exit_initialization()

    def enter_initialization(self, start_time: float, stop_time: float | None = None) -> None:
        """setupExperiment and enter initialization mode: inputs may still change, outputs follow."""
        self._call("fmi2SetupExperiment", lambda: self._fmu.setupExperiment(startTime=start_time, stopTime=stop_time))
        self._call("fmi2EnterInitializationMode", self._fmu.enterInitializationMode)

    def exit_initialization(self) -> None:
        self._call("fmi2ExitInitializationMode", self._fmu.exitInitializationMode)

    def buffer(self, names: Sequence[str]) -> RealBuffer:
        """A fixed set of Real variables with preallocated values, for push/pull every step."""
        return RealBuffer(self.value_references(names), tuple(names))

    def push(self, buf: RealBuffer) -> None:
        """Fast path: one fmi2SetReal of a buffer's values."""
        status = self._set_real(self._component, buf.vr_ptr, buf.size, buf.value_ptr)
        if status > 1:
            raise FmuError(f"{self.instance_name}: fmi2SetReal failed: {self.last_message()}")

    def pull(self, buf: RealBuffer) -> np.ndarray:
        """Fast path: one fmi2GetReal into a buffer's values (returned)."""
        status = self._get_real(self._component, buf.vr_ptr, buf.size, buf.value_ptr)
        if status > 1:
            raise FmuError(f"{self.instance_name}: fmi2GetReal failed: {self.last_message()}")
        return buf.values

    def entry_points(self) -> tuple[int, int, int, int]:
        """Addresses of the instance, fmi2SetReal, fmi2GetReal and fmi2DoStep, for a compiled master loop."""

        def address(fn: object) -> int:
            return int(ctypes.cast(fn, ctypes.c_void_p).value or 0)

        return int(self._component), address(self._set_real), address(self._get_real), address(self._do_step)

    def do_step(self, t: float, h: float) -> int:
        """fmi2DoStep; returns the FMI status (0 OK, 1 Warning, 2 Discard) and raises on Error/Fatal."""
        status = int(self._do_step(self._component, t, h, 1))
        if status > 2:
            raise FmuError(
                f"{self.instance_name}: fmi2DoStep at t = {t:.6f} s failed ({_STATUS[status]}): {self.last_message()}"
            )
        return status

    def get_state(self) -> object:
        return self._call("fmi2GetFMUstate", self._fmu.getFMUState)

    def set_state(self, state: object) -> None:
        self._call("fmi2SetFMUstate", self._fmu.setFMUState, state)

    def free_state(self, state: object) -> None:
        self._call("fmi2FreeFMUstate", self._fmu.freeFMUState, state)

    def serialize_state(self, state: object) -> bytes:
        return bytes(self._call("fmi2SerializeFMUstate", self._fmu.serializeFMUState, state))

    def deserialize_state(self, blob: bytes) -> object:
        return self._call("fmi2DeSerializeFMUstate", self._fmu.deserializeFMUState, blob)

    def close(self) -> None:
        """Terminate (when possible), free the instance and delete the unpacked FMU; a second call is harmless."""
        self._release()

    def __enter__(self) -> FmuHandle:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()


def check_range(info: VariableInfo, value: float) -> str | None:
    """Why a value is not allowed for a variable, or None when it is."""
    if not math.isfinite(value):
        return "must be finite"
    lo = -math.inf if info.min is None else info.min
    hi = math.inf if info.max is None else info.max
    if not lo <= value <= hi:
        return f"must lie in [{lo:g}, {hi:g}] {info.unit or ''}".rstrip()
    return None


def calculated_parameter_values(fmu_path: Path, values: Mapping[str, float | int | bool | str]) -> dict[str, float]:
    """Every calculated parameter of an FMU with `values` set (parameters, constant inputs): one instance,
    initialized at t = 0, read and freed. FmuError when the FMU refuses a value or its initialization."""
    with FmuHandle(fmu_path, "calculated_parameters") as h:
        h.set_values(values)
        h.initialize(0.0)
        return {n: h.get_value(n) for n, v in h.variables.items() if v.causality == "calculatedParameter"}
