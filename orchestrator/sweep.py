"""Parameter sweeps: one base scenario run at many points on Dask, then one table and one plot.

Every point is loaded and validated before anything runs or is written. Each point writes the
same result folder `kneecosim run` would (`<out>/<point id>/`) plus `command.txt`, the exact
command that reproduces it. `sweep.csv` and `sweep.png` are written last, sorted by point id and
free of timestamps, so the output does not depend on worker count or scheduling order. With
`--scheduler`, the workers must see the same file system (they write the point folders).
"""

from __future__ import annotations

import csv
import json
import logging
import shlex
import shutil
import sys
import tempfile
import uuid
from collections.abc import Iterator
from contextlib import contextmanager
from dataclasses import dataclass, field, replace
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np
import yaml
from pydantic import ValidationError

from orchestrator import paths
from orchestrator.controller_loader import check_folders
from orchestrator.errors import KneecosimError, ScenarioError, did_you_mean
from orchestrator.result_folder import check_inside, check_output_folder, claim, write_marker
from orchestrator.run import run_scenario
from orchestrator.scenario import load_scenario
from orchestrator.sweep_schema import (
    RESERVED_KEYS,
    SweepFile,
    SweepLoader,
    SweepPoint,
    allowed_keys,
    display_text,
    expand,
    swept_keys,
    value_text,
)
from orchestrator.yaml_lines import line_of, load_with_lines, read_text_file

if TYPE_CHECKING:
    from distributed import Client

DEFAULT_WORKERS = 2
COPY = "sweep.yaml"  # copy of the sweep file in its result folder


@dataclass
class Sweep:
    """A validated sweep: base scenario found, every point loaded once, metrics and folder known."""

    file: Path
    spec: SweepFile
    text: str
    base: Path
    fixed: list[str]  # `set` overrides, applied to every point before its own
    points: list[SweepPoint]
    keys: list[str]
    metrics: list[str]
    output_dir: Path
    origin: str = "--out"  # what chose output_dir, for messages
    controller_dirs: tuple[Path, ...] = ()  # --controllers folders, absolute: every load of a point gets them

    def folder(self, point: SweepPoint) -> Path:
        """Result folder of one point."""
        return self.output_dir / point.point_id

    def overrides(self, point: SweepPoint) -> list[str]:
        """`--set` strings of one point: the fixed ones, then the swept ones."""
        return [*self.fixed, *point.overrides()]

    def command(self, point: SweepPoint) -> str:
        """The `kneecosim run` command that reproduces one point's folder on its own."""
        words = ["kneecosim", "run", str(self.base)]
        for text in self.overrides(point):
            words += ["--set", text]
        for folder in self.controller_dirs:
            words += ["--controllers", str(folder)]
        words += ["--out", str(self.folder(point))]
        return " ".join(shlex.quote(w) for w in words)


@dataclass(frozen=True)
class PointJob:
    """What a worker needs to run one point: plain paths and strings, cheap to send."""

    point_id: str
    base: Path
    overrides: tuple[str, ...]
    folder: Path
    columns: tuple[tuple[str, str], ...] = ()  # (name, dotted path into summary.json)
    controller_dirs: tuple[Path, ...] = ()  # --controllers folders the point's scenario needs


@dataclass(frozen=True)
class PointResult:
    """How one point ended, as the table shows it; metrics are the summary's (empty on error)."""

    point_id: str
    status: str  # "ok" or "error"
    error: str
    metrics: dict[str, Any]
    columns: dict[str, Any] = field(default_factory=dict)


@dataclass
class SweepOutcome:
    """Where the sweep wrote and every point's result, sorted by point id."""

    output_dir: Path
    results: list[PointResult]

    @property
    def failed(self) -> list[PointResult]:
        return [r for r in self.results if r.status != "ok"]


# ---- loading and validation


def _field(path: tuple[object, ...]) -> str:
    """Key path as text: grid.leg.K_h[1], points[2].leg.B_h (sweep keys contain dots themselves)."""
    text = ""
    for part in path:
        if part == "[key]":
            continue
        text += f"[{part}]" if isinstance(part, int) else (f".{part}" if text else str(part))
    return text or "(top level)"


class _Checker:
    def __init__(self, file: Path, lines: dict[tuple[str, ...], int]) -> None:
        self.file = file
        self.lines = lines

    def fail(self, path: tuple[object, ...], problem: str) -> ScenarioError:
        return ScenarioError(str(self.file), _field(path), problem, line_of(self.lines, path))


def _parse(file: Path) -> tuple[SweepFile, str, _Checker]:
    text = read_text_file(file, "sweep")
    try:
        _, lines = load_with_lines(text)
        raw = yaml.load(text, Loader=SweepLoader)  # SweepLoader is a SafeLoader
    except yaml.YAMLError as exc:
        mark = getattr(exc, "problem_mark", None)
        line = mark.line + 1 if mark is not None else None
        raise ScenarioError(str(file), "(yaml)", f"not valid YAML: {getattr(exc, 'problem', exc)}", line) from None
    except RecursionError:
        raise ScenarioError(str(file), "(yaml)", "not valid YAML: nested too deeply or a recursive alias") from None
    except (ValueError, KeyError, AttributeError, TypeError, OverflowError) as exc:
        raise ScenarioError(str(file), "(yaml)", f"not valid YAML: a value cannot be read ({exc})") from None
    chk = _Checker(file, lines)
    if not isinstance(raw, dict):
        raise chk.fail((), "must be a mapping of sweep keys")
    try:
        spec = SweepFile.model_validate(raw)
    except ValidationError as exc:
        err = exc.errors()[0]
        problem = err["msg"].removeprefix("Value error, ")
        if err["type"] == "extra_forbidden":
            hint = did_you_mean(str(err["loc"][-1]), allowed_keys()) if err["loc"] else ""
            problem = f"unknown key{hint}; allowed: {', '.join(allowed_keys())}"
        raise chk.fail(tuple(err["loc"]), problem) from None
    return spec, text, chk


def _loads(base: Path, overrides: list[str], dirs: tuple[Path, ...] = ()) -> bool:
    try:
        load_scenario(base, overrides, controller_dirs=list(dirs))
    except KneecosimError:
        return False
    return True


def _first_failure(base: Path, good: list[str], added: list[str], dirs: tuple[Path, ...] = ()) -> int:
    """Index in `added` of the first override whose addition stops the scenario from loading."""
    for n in range(1, len(added) + 1):
        if not _loads(base, [*good, *added[:n]], dirs):
            return n - 1
    return len(added) - 1


def _output_dir(spec: SweepFile, file: Path, output_dir: Path | None, chk: _Checker) -> tuple[Path, str]:
    """The sweep folder and who chose it: `--out`, else the sweep's output_dir (inside results/ or the
    sweep file's folder), else results/<name>; checked like a run's (orchestrator.result_folder)."""
    if output_dir is not None:
        out, origin = Path(output_dir), "--out"
    elif spec.output_dir is not None:
        out = file.parent / spec.output_dir
        if not check_inside(out, (paths.RESULTS, file.parent)):
            raise chk.fail(
                ("output_dir",),
                f"'{spec.output_dir}' leads outside the project's results/ and the sweep's folder; a sweep file "
                "writes only there (pass --out to write elsewhere)",
            )
        line = line_of(chk.lines, ("output_dir",))
        origin = f"{file}:{line}: output_dir" if line is not None else f"{file}: output_dir"
    else:
        out, origin = paths.RESULTS / spec.name, f"{file}: name (results/<name>)"
    return check_output_folder(out, origin, [file]), origin


def _check_keys(spec: SweepFile, points: list[SweepPoint], chk: _Checker) -> None:
    """No reserved key, and no key both fixed (set) and swept."""
    for key in spec.fixed:
        if key in RESERVED_KEYS:
            raise chk.fail(("set", key), RESERVED_KEYS[key])
    for point in points:
        for key, where in point.locations.items():
            if key in RESERVED_KEYS:
                raise chk.fail(where, RESERVED_KEYS[key])
            if key in spec.fixed:
                raise chk.fail(where, "is also in set; a key is either fixed (set) or swept")


def _check_base(base: Path, spec: SweepFile, fixed: list[str], chk: _Checker, dirs: tuple[Path, ...] = ()) -> None:
    """The base scenario loads, alone and with the fixed overrides (the culprit is named)."""
    try:
        load_scenario(base, fixed, controller_dirs=list(dirs))
    except KneecosimError as exc:
        if not fixed or not _loads(base, [], dirs):
            raise chk.fail(("base",), f"scenario does not load: {exc}") from None
        key = list(spec.fixed)[_first_failure(base, [], fixed, dirs)]
        raise chk.fail(("set", key), f"the base scenario does not load with it: {exc}") from None


def _check_points(
    base: Path, fixed: list[str], points: list[SweepPoint], out: Path, chk: _Checker, dirs: tuple[Path, ...] = ()
) -> list[Any]:
    """Load every point's scenario; the first that fails names the swept value that broke it.
    Returns each point's metric specs."""
    specs: list[Any] = []
    for point in points:
        swept = point.overrides()
        try:
            scenario = load_scenario(base, [*fixed, *swept], out / point.point_id, controller_dirs=list(dirs))
        except KneecosimError as exc:
            key = list(point.values)[_first_failure(base, fixed, swept, dirs)]
            raise chk.fail(point.locations[key], f"point {point.point_id} does not load: {exc}") from None
        specs.append(list(scenario.spec.metrics))
    return specs


def _metrics(spec: SweepFile, point_metrics: list[list[Any]], chk: _Checker) -> list[str]:
    """Metrics to tabulate: the sweep's list, checked against what the summaries will hold, or
    every float metric (list entries, such as one value per window, only when asked for)."""
    floats = list(dict.fromkeys(name for specs in point_metrics for m in specs for name in m.entries()))
    lists = [name for specs in point_metrics for m in specs for name in m.list_entries()]
    available = list(dict.fromkeys(floats + lists))
    if spec.metrics is None:
        return floats
    for k, name in enumerate(spec.metrics):
        if name not in available:
            hint = did_you_mean(name, available)
            raise chk.fail(("metrics", k), f"unknown metric '{name}'{hint}; allowed: {', '.join(available)}")
    return list(spec.metrics)


def load_sweep(file: Path | str, output_dir: Path | None = None, controller_dirs: list[Path] | None = None) -> Sweep:
    """Read and validate a sweep file and load every point's scenario (controller classes also from
    controller_dirs); raises ScenarioError."""
    file = Path(file)
    dirs = check_folders(controller_dirs)
    spec, text, chk = _parse(file)
    base = (file.parent / spec.base).resolve()
    if not base.is_file():
        raise chk.fail(("base",), f"scenario '{base}' does not exist")
    points = expand(spec)
    _check_keys(spec, points, chk)
    fixed = [f"{k}={value_text(v)}" for k, v in spec.fixed.items()]
    _check_base(base, spec, fixed, chk, dirs)
    out, origin = _output_dir(spec, file, output_dir, chk)
    metrics = _metrics(spec, _check_points(base, fixed, points, out, chk, dirs), chk)
    return Sweep(file, spec, text, base, fixed, points, swept_keys(points), metrics, out, origin, dirs)


# ---- running


def run_point(job: PointJob) -> PointResult:
    """Run one point into its folder (on a worker); a failure becomes the result, never an exception."""
    try:
        scenario = load_scenario(job.base, list(job.overrides), job.folder, controller_dirs=list(job.controller_dirs))
        outcome = run_scenario(scenario)
    except KneecosimError as exc:
        return PointResult(job.point_id, "error", str(exc), {})
    except Exception as exc:
        return PointResult(job.point_id, "error", f"{type(exc).__name__}: {exc}", {})
    columns = {name: summary_value(outcome.summary, path) for name, path in job.columns}
    return PointResult(job.point_id, "ok", "", dict(outcome.summary["metrics"]), columns)


def summary_value(summary: dict[str, Any], path: str) -> Any:
    """The value at a dotted path of a summary (None where the path does not exist)."""
    node: Any = summary
    for part in path.split("."):
        if not isinstance(node, dict) or part not in node:
            return None
        node = node[part]
    return node


@contextmanager
def _client(scheduler: str | None, workers: int) -> Iterator[Client]:
    """A Dask client: on an existing scheduler, or on a local cluster of single-threaded processes
    (the FMUs are native code, so points run in separate processes, never as threads)."""
    from distributed import Client, LocalCluster

    if scheduler is not None:
        try:
            client = Client(scheduler, timeout=10)
        except (OSError, TimeoutError, ValueError) as exc:
            raise KneecosimError(f"--scheduler: cannot reach '{scheduler}': {exc}") from None
        with client:
            yield client
        return
    # The workers' scratch space in a folder of this sweep's own, removed with it (Dask's default,
    # <tmp>/dask-scratch-space, would outlive the sweep).
    import dask

    scratch = Path(tempfile.mkdtemp(prefix="kneecosim-dask-"))
    try:
        with dask.config.set({"temporary-directory": str(scratch)}):
            cluster = LocalCluster(
                n_workers=workers,
                threads_per_worker=1,
                processes=True,
                dashboard_address=None,
                scheduler_kwargs={"dashboard_address": "127.0.0.1:0"},  # health routes only, any free local port
                silence_logs=logging.ERROR,
                local_directory=str(scratch),
            )
            with cluster, Client(cluster) as client:
                yield client
    finally:
        shutil.rmtree(scratch, ignore_errors=True)


def _execute(client: Client, jobs: list[PointJob], progress: bool) -> dict[str, PointResult]:
    from distributed import as_completed
    from tqdm import tqdm

    token = uuid.uuid4().hex[:8]
    futures = [client.submit(run_point, job, key=f"{job.point_id}-{token}", pure=False) for job in jobs]
    by_key = dict(zip((f.key for f in futures), jobs, strict=True))
    results: dict[str, PointResult] = {}
    with tqdm(total=len(jobs), unit="point", file=sys.stderr, disable=not progress) as bar:
        for future in as_completed(futures):
            job = by_key[future.key]
            if future.status == "finished":
                results[job.point_id] = future.result()
            else:  # the worker died (crash in native code) or was lost
                name = type(future.exception()).__name__
                results[job.point_id] = PointResult(job.point_id, "error", f"worker lost while running ({name})", {})
            bar.update(1)
    return results


def run_sweep(
    sweep: Sweep, scheduler: str | None = None, workers: int | None = None, progress: bool = True, wait: bool = False
) -> SweepOutcome:
    """Run every point on Dask, then write command.txt per point, sweep.csv and sweep.png."""
    if scheduler is not None and workers is not None:
        raise KneecosimError("--workers: only for the local cluster; an existing --scheduler has its own workers")
    n_workers = DEFAULT_WORKERS if workers is None else workers
    if n_workers < 1:
        raise KneecosimError(f"--workers: {n_workers} is not allowed; give 1 or more")
    columns = tuple(sweep.spec.columns.items())
    protected = [sweep.file, sweep.base]
    with claim(sweep.output_dir, sweep.origin, "sweep", protected, wait=wait) as claimed:
        # Points write into the claimed partial folder, which replaces the old sweep only when complete.
        partial = claimed.partial
        jobs = [
            PointJob(
                p.point_id, sweep.base, tuple(sweep.overrides(p)), partial / p.point_id, columns, sweep.controller_dirs
            )
            for p in sweep.points
        ]
        (partial / COPY).write_text(sweep.text, encoding="utf-8")
        with _client(scheduler, n_workers) as client:
            results = _execute(client, jobs, progress)
        for point in sweep.points:
            folder = partial / point.point_id
            folder.mkdir(exist_ok=True)
            (folder / "command.txt").write_text(sweep.command(point) + "\n", encoding="utf-8")
            write_marker(folder, "run")  # command.txt is kneecosim's too: the command may replace this folder
        # Messages name the folders where the points will be, not the partial folder they were made in.
        final = str(sweep.output_dir)
        ordered = [replace(r, error=r.error.replace(str(partial), final)) for _, r in sorted(results.items())]
        write_table(sweep, ordered, partial / "sweep.csv")
        plot_sweep(sweep, ordered, partial / "sweep.png")
        written = claimed.commit()
    return SweepOutcome(written, ordered)


# ---- table and plot


def _cell(value: object) -> str:
    if value is None:
        return ""
    if isinstance(value, float):
        return repr(value)
    if isinstance(value, list | dict):
        return json.dumps(value)
    return str(value)


def write_table(sweep: Sweep, results: list[PointResult], path: Path) -> None:
    """One row per point: id, swept values, status, metrics, error message (empty when ok)."""
    points = {p.point_id: p for p in sweep.points}
    with path.open("w", encoding="utf-8", newline="") as fh:
        writer = csv.writer(fh, lineterminator="\n")
        columns = list(sweep.spec.columns)
        writer.writerow(["point", *sweep.keys, *columns, "status", *sweep.metrics, "error"])
        for r in results:
            values = points[r.point_id].values
            row = [display_text(values[k]) if k in values else "" for k in sweep.keys]
            row += [_cell(r.columns.get(c)) for c in columns]
            writer.writerow([r.point_id, *row, r.status, *(_cell(r.metrics.get(m)) for m in sweep.metrics), r.error])


def plot_sweep(sweep: Sweep, results: list[PointResult], path: Path) -> None:
    """Each metric against `x` (a table column or swept key; default the first swept key), one line
    per value of the other keys (after the first, for a column), or one bar per point when not every
    point has an x; list metrics (one value per window) as grouped bars, one
    group per list entry. Failed points are left out."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    points = {p.point_id: p for p in sweep.points}
    ok = [r for r in results if r.status == "ok"]
    n = max(1, len(sweep.metrics))
    fig, axes = plt.subplots(n, 1, figsize=(8, 3.2 * n), squeeze=False)
    x_key = sweep.spec.x or (sweep.keys[0] if sweep.keys else None)
    from_column = x_key in sweep.spec.columns
    others = sweep.keys[1:] if from_column or x_key is None else [k for k in sweep.keys if k != x_key]
    for ax, metric in zip(axes[:, 0], sweep.metrics, strict=False):
        done = [r for r in ok if r.metrics.get(metric) is not None]  # an undefined metric (null) is not drawn
        rows = [(points[r.point_id], r.metrics[metric]) for r in done]
        xs = [r.columns.get(x_key) if from_column else points[r.point_id].values.get(x_key) for r in done]
        if any(isinstance(v, list) for _, v in rows):
            _bars(ax, rows, sweep.keys)
        elif x_key is not None and all(x is not None for x in xs):
            _lines(ax, rows, xs, x_key, others)
        else:
            _per_point(ax, rows)
        ax.set_ylabel(metric)
        ax.grid(True, alpha=0.3)
    if not sweep.metrics or not ok:
        axes[0, 0].text(0.5, 0.5, "no metrics" if not sweep.metrics else "no point succeeded", ha="center")
    axes[0, 0].set_title(f"sweep {sweep.spec.name}: {len(ok)}/{len(results)} points ok")
    fig.tight_layout()
    fig.savefig(path, dpi=110, metadata={"Software": None})
    plt.close(fig)


def _label(point: SweepPoint, keys: list[str]) -> str:
    return ", ".join(f"{k}={display_text(point.values[k])}" for k in keys if k in point.values) or point.point_id


def _lines(ax: Any, rows: list[tuple[SweepPoint, Any]], xs: list[Any], x_key: str, others: list[str]) -> None:
    numeric = all(isinstance(x, int | float) and not isinstance(x, bool) for x in xs)
    categories = list(dict.fromkeys(display_text(x) for x in xs))
    series: dict[str, list[tuple[float, float]]] = {}
    for (point, value), x in zip(rows, xs, strict=True):
        pos = float(x) if numeric else float(categories.index(display_text(x)))
        series.setdefault(_label(point, others) if others else "", []).append((pos, float(value)))
    for label, pairs in series.items():
        pairs.sort()
        ax.plot([p for p, _ in pairs], [v for _, v in pairs], "o-", label=label or None)
    if not numeric:
        ax.set_xticks(range(len(categories)), categories)
    ax.set_xlabel(x_key)
    if others and series:
        ax.legend(fontsize=7)


def _per_point(ax: Any, rows: list[tuple[SweepPoint, Any]]) -> None:
    ax.bar(range(len(rows)), [float(v) for _, v in rows])
    ax.set_xticks(range(len(rows)), [p.point_id for p, _ in rows], rotation=20, ha="right", fontsize=7)
    ax.set_xlabel("point")


def _bars(ax: Any, rows: list[tuple[SweepPoint, Any]], keys: list[str]) -> None:
    import matplotlib

    width = 0.8 / max(1, len(rows))
    colors = matplotlib.colormaps["viridis"]
    longest = 0
    for k, (point, values) in enumerate(rows):
        xs = [j + 1 + (k - (len(rows) - 1) / 2) * width for j in range(len(values))]
        color = colors(k / max(1, len(rows) - 1))
        heights = [np.nan if v is None else v for v in values]  # an entry without a value: no bar
        ax.bar(xs, heights, width=width, color=color, label=_label(point, keys))
        longest = max(longest, len(values))
    ax.set_xticks(range(1, longest + 1))
    ax.set_xlabel("list entry")
    ax.legend(fontsize=7)
