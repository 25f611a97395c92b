"""Golden files of co-simulation runs: a run's chosen metrics and signals, kept next to the test that pins them.

Format: JSON (`"format": "kneecosim-golden/1"`), small, diff-friendly and exact where asked.

- `status`, `error`: how the run ended (compared); `scenario`, `set`: its name and overrides (for the reader).
- `metrics`: the chosen metrics as summary.json has them (floats as their repr: exact).
- `time`: the recorded ticks once — their number, first and last time, the sha256 of their float64 bytes and
  the sample times.
- `signals`: per 'component.port' its unit, the sha256 of its exact float64 bytes (little-endian, every
  recorded tick), summary statistics (min, max, mean, rms) and its values at no more than `max_samples` (100)
  evenly spaced ticks, first and last included, one number per line.

A golden stays a few hundred lines however long the run, a change shows in `git diff` as the samples that
moved, and the hash still pins every tick. With rtol = atol = 0 (the default) a signal matches only when
its bytes and those of the time grid are the golden's: what a deterministic run gives for the same scenario,
seed, FMU binaries and platform. With a tolerance, the stored samples (the new run interpolated at their
times, exact when the grids agree) and the statistics must agree within atol + rtol·|expected|; the
statistics catch a change between samples. CSV would lose the units and the hashes; npz would be exact but
opaque in review and diff. pytest-regressions' convention for where goldens live: `goldens/<test module>/<test
name>.json` beside the test (`name=` adds `-<name>` for a second golden in one test).
"""

from __future__ import annotations

import hashlib
import json
import math
import os
import re
import shlex
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Protocol

import numpy as np
import pytest

from orchestrator.errors import did_you_mean
from orchestrator.testing.runs import ScenarioRun

FORMAT = "kneecosim-golden/1"
#: Samples per signal a golden stores unless told otherwise.
MAX_SAMPLES = 100
#: Signals drawn in one mismatch plot at most.
PLOT_SIGNALS = 8
_NAME = re.compile(r"^[A-Za-z0-9_.-]+$")


class GoldenError(Exception):
    """A golden comparison that cannot be made as asked (unknown signal or metric, unreadable file)."""


def sha256_f64(values: np.ndarray) -> str:
    """Hash of the exact float64 bytes (little-endian): equal hashes, equal values at every tick."""
    return hashlib.sha256(np.ascontiguousarray(values, dtype="<f8").tobytes()).hexdigest()


def sample_indices(n: int, max_samples: int) -> np.ndarray:
    """At most max_samples (>= 2) evenly spaced indices of n ticks, the first and the last included."""
    if n <= max_samples:
        return np.arange(n)
    every = math.ceil((n - 1) / (max_samples - 2))
    idx = np.arange(0, n, every)
    return idx if idx[-1] == n - 1 else np.append(idx, n - 1)


def _stats(values: np.ndarray) -> dict[str, float | None]:
    if values.size == 0:
        return {"min": None, "max": None, "mean": None, "rms": None}
    return {
        "min": float(values.min()),
        "max": float(values.max()),
        "mean": float(values.mean()),
        "rms": float(np.sqrt(np.mean(values * values))),
    }


def _chosen(kind: str, asked: Sequence[str] | None, available: Mapping[str, object], run: ScenarioRun) -> list[str]:
    names = list(available) if asked is None else ([asked] if isinstance(asked, str) else list(asked))
    for name in names:
        if name not in available:
            listed = ", ".join(available) or "none"
            raise GoldenError(
                f"run '{run.name}' has no {kind} '{name}'{did_you_mean(name, available)}; it has: {listed}"
            )
    return names


def make_golden(
    run: ScenarioRun,
    signals: Sequence[str] | None = None,
    metrics: Sequence[str] | None = None,
    max_samples: int = MAX_SAMPLES,
) -> dict[str, Any]:
    """The golden of a run: the named signals and metrics (None: every recorded signal, every metric)."""
    if max_samples < 2:
        raise GoldenError(f"max_samples = {max_samples}: a golden keeps at least the first and the last tick")
    idx = sample_indices(run.times_s.size, max_samples)
    golden: dict[str, Any] = {
        "format": FORMAT,
        "scenario": run.name,
        "set": list(run.overrides),
        "status": run.status,
        "error": run.error,
        "metrics": {m: run.metrics[m] for m in _chosen("metric", metrics, run.metrics, run)},
        "time": {
            "n": int(run.times_s.size),
            "first_s": float(run.times_s[0]) if run.times_s.size else None,
            "last_s": float(run.times_s[-1]) if run.times_s.size else None,
            "sha256": sha256_f64(run.times_s),
            "samples_s": run.times_s[idx].tolist(),
        },
        "signals": {},
    }
    for name in _chosen("recorded signal", signals, run.signals, run):
        values = run.signals[name]
        golden["signals"][name] = {
            "unit": run.units[name],
            "sha256": sha256_f64(values),
            **_stats(values),
            "samples": values[idx].tolist(),
        }
    return golden


def dumps(golden: Mapping[str, Any]) -> str:
    """The file's text: sorted keys, one value per line, floats as their repr (they read back exactly)."""
    return json.dumps(golden, indent=2, sort_keys=True, allow_nan=False) + "\n"


@dataclass(frozen=True)
class Tolerance:
    """|got - expected| <= atol + rtol·|expected|; both zero: bit for bit."""

    rtol: float = 0.0
    atol: float = 0.0

    def __post_init__(self) -> None:
        if not (self.rtol >= 0 and self.atol >= 0 and math.isfinite(self.rtol) and math.isfinite(self.atol)):
            raise GoldenError(f"tolerance rtol = {self.rtol}, atol = {self.atol}: both must be finite and >= 0")

    @property
    def exact(self) -> bool:
        return self.rtol == 0 and self.atol == 0

    def allowed(self, expected: np.ndarray) -> np.ndarray:
        return self.atol + self.rtol * np.abs(expected)

    def __str__(self) -> str:
        return "exact (rtol = atol = 0)" if self.exact else f"rtol {self.rtol:g}, atol {self.atol:g}"


@dataclass
class Finding:
    """One entry of the golden that the run does not match, in one readable line."""

    entry: str
    message: str
    signal: str | None = None  # a signal to plot

    def __str__(self) -> str:
        return f"{self.entry}: {self.message}"


def _num(value: object) -> bool:
    return isinstance(value, int | float) and not isinstance(value, bool)


def _compare_metric(name: str, expected: object, got: object, tol: Tolerance) -> Finding | None:
    if _num(expected) and _num(got):
        e, g = float(expected), float(got)  # type: ignore[arg-type]
        allowed = float(tol.allowed(np.array(e)))
        if (e == g) if tol.exact else abs(g - e) <= allowed:
            return None
        return Finding(f"metric {name}", f"expected {e!r}, got {g!r}, |diff| {abs(g - e):.3g} > {allowed:.3g} ({tol})")
    if expected == got:
        return None
    return Finding(f"metric {name}", f"expected {expected!r}, got {got!r}")


def _compare_time(expected: Mapping[str, Any], run: ScenarioRun, tol: Tolerance) -> Finding | None:
    t = run.times_s
    got = f"{t.size} ticks" + (f", {t[0]:.6g} to {t[-1]:.6g} s" if t.size else "")
    want = f"{expected['n']} ticks" + (
        f", {expected['first_s']:.6g} to {expected['last_s']:.6g} s" if expected["n"] else ""
    )
    if tol.exact:
        if sha256_f64(t) == expected["sha256"]:
            return None
        return Finding("time", f"recorded ticks differ: expected {want}, got {got}")
    samples = np.asarray(expected["samples_s"], dtype=float)
    slack = 1e-9 * max(1.0, float(np.abs(samples).max(initial=0.0)))
    if samples.size and (t.size == 0 or t[0] > samples[0] + slack or t[-1] < samples[-1] - slack):
        return Finding("time", f"the run does not cover the golden's ticks: expected {want}, got {got}")
    return None


def _at(run: ScenarioRun, name: str, times: np.ndarray) -> np.ndarray:
    """The run's signal at the golden's sample times (the very values where the grids agree)."""
    return np.interp(times, run.times_s, run.signals[name]) if run.times_s.size else np.full(times.shape, np.nan)


def _compare_signal(
    name: str, expected: Mapping[str, Any], times: np.ndarray, run: ScenarioRun, tol: Tolerance
) -> list[Finding]:
    entry = f"signal {name} [{expected['unit']}]"
    if name not in run.signals:
        return [Finding(entry, f"not recorded by this run{did_you_mean(name, run.signals)}")]
    if run.units[name] != expected["unit"]:
        return [Finding(entry, f"unit changed: the golden has '{expected['unit']}', the run '{run.units[name]}'", name)]
    values = run.signals[name]
    if tol.exact and sha256_f64(values) == expected["sha256"]:
        return []
    want = np.asarray(expected["samples"], dtype=float)
    got = _at(run, name, times)
    diff = got - want
    allowed = tol.allowed(want)
    bad = ~(np.abs(diff) <= allowed) if not tol.exact else ~(diff == 0)
    findings = []
    if bad.any():
        k = int(np.argmax(np.where(bad, np.abs(diff) - allowed, -np.inf)))
        findings.append(
            Finding(
                entry,
                f"{int(bad.sum())} of {want.size} stored samples off; worst at t = {times[k]:.6g} s: expected "
                f"{float(want[k])!r}, got {float(got[k])!r}, |diff| {abs(diff[k]):.3g} > {allowed[k]:.3g} ({tol})",
                name,
            )
        )
    stats = _stats(values)
    off = []
    for key in ("min", "max", "mean", "rms"):
        e, g = expected[key], stats[key]
        if e is not None and g is not None and not (g == e if tol.exact else abs(g - e) <= tol.allowed(np.array(e))):
            off.append(f"{key} {e!r} -> {g!r}")
    if off:
        findings.append(Finding(entry, f"statistics off ({tol}): {'; '.join(off)}", name))
    if tol.exact and not findings:
        findings.append(
            Finding(
                entry,
                f"its bytes differ from the golden's (sha256 {sha256_f64(values)[:12]}… vs {expected['sha256'][:12]}…) "
                "although every stored sample and statistic agrees: a change between samples",
                name,
            )
        )
    return findings


def compare_golden(
    expected: Mapping[str, Any], run: ScenarioRun, tolerance: Callable[[str], Tolerance]
) -> list[Finding]:
    """Every entry of the golden the run does not match (empty: it matches); tolerance(name) for each."""
    if expected.get("format") != FORMAT:
        raise GoldenError(f"not a {FORMAT} file (format: {expected.get('format')!r})")
    findings: list[Finding] = []
    if (expected["status"], expected["error"]) != (run.status, run.error):
        findings.append(
            Finding("status", f"expected {expected['status']} ({expected['error']}), got {run.status} ({run.error})")
        )
    if expected["signals"]:  # the ticks matter to signals only, and as much as to the strictest of them
        strictest = min((tolerance(n) for n in expected["signals"]), key=lambda t: (t.rtol, t.atol))
        time = _compare_time(expected["time"], run, strictest)
        if time is not None:
            findings.append(time)
    times = np.asarray(expected["time"]["samples_s"], dtype=float)
    for name in sorted(expected["metrics"]):
        if name not in run.metrics:
            findings.append(Finding(f"metric {name}", f"not computed by this run{did_you_mean(name, run.metrics)}"))
            continue
        found = _compare_metric(name, expected["metrics"][name], run.metrics[name], tolerance(name))
        if found is not None:
            findings.append(found)
    for name in sorted(expected["signals"]):
        findings += _compare_signal(name, expected["signals"][name], times, run, tolerance(name))
    return findings


def plot_mismatch(
    expected: Mapping[str, Any],
    run: ScenarioRun,
    names: Sequence[str],
    tolerance: Callable[[str], Tolerance],
    path: Path,
) -> Path:
    """Per signal: the run's trace over the golden's samples, and their difference with the allowed band."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    names = list(names)[:PLOT_SIGNALS]
    times = np.asarray(expected["time"]["samples_s"], dtype=float)
    fig, axes = plt.subplots(2 * len(names), 1, figsize=(9, 3.2 * len(names)), sharex=True, squeeze=False)
    for j, name in enumerate(names):
        unit = expected["signals"][name]["unit"]
        want = np.asarray(expected["signals"][name]["samples"], dtype=float)
        top, bottom = axes[2 * j, 0], axes[2 * j + 1, 0]
        top.plot(run.times_s, run.signals[name], lw=1.2, label="this run")
        top.plot(times, want, "o", ms=3, mfc="none", label="golden samples")
        top.set_ylabel(f"{name} [{unit}]")
        top.legend(loc="best", fontsize=8)
        diff = _at(run, name, times) - want
        bottom.plot(times, diff, ".-", lw=0.8, color="C3", label="run - golden")
        tol = tolerance(name)
        excess = np.where(np.isfinite(diff), np.abs(diff) - tol.allowed(want), np.inf)
        if excess.size:
            k = int(np.argmax(excess))
            bottom.plot(times[k], diff[k] if np.isfinite(diff[k]) else 0.0, "kx", ms=9, label="worst")
        if not tol.exact:
            band = tol.allowed(want)
            bottom.fill_between(times, -band, band, color="0.85", label=f"allowed ({tol})")
        bottom.axhline(0.0, color="0.4", lw=0.6)
        bottom.set_ylabel(f"difference [{unit}]")
        bottom.legend(loc="best", fontsize=8)
    axes[-1, 0].set_xlabel("t [s]")
    fig.suptitle(f"{run.name}: run against golden", fontsize=10)
    fig.tight_layout()
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path, dpi=90)
    plt.close(fig)
    return path


class MatchGolden(Protocol):
    """What the `assert_matches_golden` fixture returns."""

    def __call__(
        self,
        run: ScenarioRun,
        signals: Sequence[str] | None = None,
        metrics: Sequence[str] | None = None,
        rtol: float = 0.0,
        atol: float = 0.0,
        *,
        tolerances: Mapping[str, tuple[float, float]] | None = None,
        name: str | None = None,
        max_samples: int = MAX_SAMPLES,
    ) -> None: ...


@dataclass
class GoldenChecker:
    """The `assert_matches_golden` callable of one test: goldens in <test folder>/goldens/<module>/<test>.json."""

    folder: Path  # goldens/<test module> beside the test
    test: str  # the test's name, made a file name
    command: str  # what writes this test's goldens
    out_dir: Path  # where mismatch plots and obtained goldens go (the test's tmp_path)
    shown_from: Path  # paths in messages are relative to this folder (where pytest was started)
    update: bool
    record: Callable[[Path, str], None]  # (golden, "created" | "refreshed" | "unchanged") in update mode
    used: set[str] = field(default_factory=set)

    def _show(self, path: Path) -> str:
        rel = os.path.relpath(path, self.shown_from)
        return path.as_posix() if rel.startswith("..") else rel

    def __call__(
        self,
        run: ScenarioRun,
        signals: Sequence[str] | None = None,
        metrics: Sequence[str] | None = None,
        rtol: float = 0.0,
        atol: float = 0.0,
        *,
        tolerances: Mapping[str, tuple[float, float]] | None = None,
        name: str | None = None,
        max_samples: int = MAX_SAMPLES,
    ) -> None:
        """Compare the run with its golden (or, with --kneecosim-update, write it); fails the test with a report."""
        __tracebackhide__ = True
        stem = self.test if name is None else f"{self.test}-{name}"
        if name is not None and not _NAME.match(name):
            pytest.fail(f"assert_matches_golden: name '{name}' must be letters, digits, '_', '.' or '-'", pytrace=False)
        if stem in self.used:
            pytest.fail(
                f"assert_matches_golden: golden '{stem}' used twice in this test; give each call a name=", pytrace=False
            )
        self.used.add(stem)
        path = self.folder / f"{stem}.json"
        try:
            default = Tolerance(rtol, atol)
            per_name = {k: Tolerance(*v) for k, v in (tolerances or {}).items()}
            golden = make_golden(run, signals, metrics, max_samples)
            for key in per_name:
                if key not in golden["signals"] and key not in golden["metrics"]:
                    raise GoldenError(f"tolerances names '{key}', which is neither a chosen signal nor a chosen metric")
        except GoldenError as exc:
            pytest.fail(f"assert_matches_golden: {exc}", pytrace=False)
        text = dumps(golden)
        if self.update:
            old = path.read_text(encoding="utf-8") if path.is_file() else None
            if old != text:
                path.parent.mkdir(parents=True, exist_ok=True)
                path.write_text(text, encoding="utf-8")
            self.record(path, "unchanged" if old == text else "created" if old is None else "refreshed")
            return
        obtained = self.out_dir / "kneecosim-golden" / f"{stem}.obtained.json"
        obtained.parent.mkdir(parents=True, exist_ok=True)
        obtained.write_text(text, encoding="utf-8")
        if not path.is_file():
            pytest.fail(
                f"golden {self._show(path)} does not exist; create it with:\n    {self.command}\n"
                f"(what it would hold: {obtained})",
                pytrace=False,
            )
        try:
            expected = json.loads(path.read_text(encoding="utf-8"))
            findings = compare_golden(expected, run, lambda key: per_name.get(key, default))
        except (GoldenError, ValueError, KeyError, TypeError) as exc:
            pytest.fail(
                f"golden {self._show(path)} cannot be read: {exc!r}; rewrite it with:\n    {self.command}",
                pytrace=False,
            )
        findings += _asked_differently(expected, golden)
        if not findings:
            return
        lines = [f"run '{run.name}' does not match golden {self._show(path)} ({len(findings)} difference(s)):"]
        lines += [f"  {f}" for f in findings]
        plotted = list(dict.fromkeys(f.signal for f in findings if f.signal is not None and f.signal in run.signals))
        if plotted:
            png = plot_mismatch(
                expected, run, plotted, lambda key: per_name.get(key, default), obtained.parent / f"{stem}.mismatch.png"
            )
            lines.append(f"plot: {png}")
        lines.append(f"obtained golden: {obtained}")
        lines.append(f"run folder: {run.folder}")
        lines.append(f"if the change is intended, refresh the golden with:\n    {self.command}")
        pytest.fail("\n".join(lines), pytrace=False)


def _asked_differently(expected: Mapping[str, Any], obtained: Mapping[str, Any]) -> list[Finding]:
    """Signals or metrics the call asks for that the golden lacks, or the golden holds and the call leaves out."""
    findings = []
    for kind in ("signals", "metrics"):
        missing = sorted(set(obtained[kind]) - set(expected[kind]))
        extra = sorted(set(expected[kind]) - set(obtained[kind]))
        if missing:
            findings.append(Finding(kind, f"the golden has none of {', '.join(missing)}, which this call asks for"))
        if extra:
            findings.append(
                Finding(kind, f"the golden also holds {', '.join(extra)}, which this call does not ask for")
            )
    if (
        len(obtained["time"]["samples_s"]) != len(expected["time"]["samples_s"])
        and obtained["time"]["n"] == expected["time"]["n"]
    ):
        findings.append(Finding("samples", "the golden was written with another max_samples"))
    return findings


def update_command(nodeid: str, test_file: Path, invocation_dir: Path) -> str:
    """`pytest --kneecosim-update <test>` as typed where pytest was started."""
    rest = nodeid.split("::", 1)[1] if "::" in nodeid else ""
    where = os.path.relpath(test_file, invocation_dir)
    target = f"{where}::{rest}" if rest else where
    return f"pytest --kneecosim-update {shlex.quote(target)}"
