"""The `kneecosim` command: build, validate, run, analyze, inspect, sweep."""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

from orchestrator.errors import KneecosimError
from orchestrator.interrupt import Interrupted, signals_raise


def _cmd_build(args: argparse.Namespace) -> int:
    from orchestrator.build import build

    for path in build(verbose=args.verbose):
        print(f"built {path}")
    return 0


def _cmd_validate(args: argparse.Namespace) -> int:
    from orchestrator.build import validate

    problems = validate()
    total = 0
    for name, found in problems.items():
        total += len(found)
        print(f"{name}.fmu: {len(found)} problem(s)")
        for problem in found:
            print(f"  - {problem}")
    print(f"{total} problem(s) in {len(problems)} FMU(s)")
    return 1 if total else 0


def _cmd_run(args: argparse.Namespace) -> int:
    from orchestrator.run import run_scenario
    from orchestrator.scenario import load_scenario

    scenario = load_scenario(args.scenario, overrides=args.set, output_dir=args.out, controller_dirs=args.controllers)
    outcome = run_scenario(scenario, wait=args.wait, progress=True)
    undefined = outcome.summary.get("metrics_undefined", {})
    for name, value in outcome.summary["metrics"].items():
        if isinstance(value, float):
            print(f"{name} = {value:.4f}")
        elif value is None:
            print(f"{name} = n/a ({undefined.get(name, 'undefined')})")
    print(f"results in {outcome.output_dir}")
    return 0


def _cmd_analyze(args: argparse.Namespace) -> int:
    from orchestrator.analyze import AnalysisOptions, analyze
    from orchestrator.scenario import load_scenario

    scenario = load_scenario(args.scenario, overrides=args.set, controller_dirs=args.controllers)
    options = AnalysisOptions(
        theta0_deg=args.theta0_deg,
        thigh_deg=args.thigh_deg,
        pm_deg=args.pm_deg,
        gm_db=args.gm_db,
        step_deg=args.step_deg,
        pwm_max=args.pwm_max,
        validation=args.validation,
        validate=not args.no_validation,
        controller_dirs=tuple(args.controllers or ()),
    )
    outcome = analyze(scenario, options, output_dir=args.out, wait=args.wait)
    s = outcome.summary
    op = s["operating_point"]
    print(
        f"operating point: knee {op['theta0_deg']:.2f} deg, thigh {op['thigh_deg']:.2f} deg; holds with "
        f"{op['holding_pwm']:.3f} PWM, {op['holding_current_a']:.3f} A"
    )
    print(
        f"{'':14}{'Kp':>9}{'Ki':>9}{'Kd':>7}{'GM dB':>8}{'PM deg':>8}{'fc Hz':>8}{'bw Hz':>8}{'rise ms':>9}{'OS %':>7}"
    )
    for label, key in (("scenario PID", "pid_scenario"), ("retuned PID", "pid_retuned")):
        r = s[key]
        print(
            f"{label:14}{r['Kp']:9.4g}{r['Ki']:9.4g}{r['Kd']:7.3g}{_num(r['gain_margin_db']):>8}"
            f"{_num(r['phase_margin_deg']):>8}{_num(r['crossover_hz']):>8}{_num(r['bandwidth_hz']):>8}"
            f"{_num(r['rise_time_s'], 1e3, 0):>9}{_num(r['overshoot_pct']):>7}"
        )
    v = s["validation"]
    if v is not None:
        p = v["plant"]
        print(
            f"validation ({v['scenario']}, {p['f_min_hz']:g}-{p['f_max_hz']:g} Hz, {p['lines']} lines): plant model "
            f"within {p['max_abs_error_db']:.3f} dB, {p['max_abs_error_deg']:.2f} deg; "
            f"min coherence {v['plant_min_coherence']:.4f}"
        )
    print(f"results in {outcome.output_dir}")
    return 0


def _num(value: object, scale: float = 1.0, digits: int = 1) -> str:
    return f"{float(value) * scale:.{digits}f}" if isinstance(value, int | float) else str(value)


def _cmd_sweep(args: argparse.Namespace) -> int:
    from orchestrator.sweep import load_sweep, run_sweep

    sweep = load_sweep(args.sweep, output_dir=args.out, controller_dirs=args.controllers)
    outcome = run_sweep(sweep, scheduler=args.scheduler, workers=args.workers, wait=args.wait)
    for r in outcome.results:
        shown = [f"{m} = {v:.4f}" for m, v in r.metrics.items() if m in sweep.metrics and isinstance(v, float)]
        detail = r.error if r.error else "  ".join(shown)
        print(f"{r.point_id}: {r.status}" + (f"  {detail}" if detail else ""))
    failed = len(outcome.failed)
    print(f"{len(outcome.results) - failed}/{len(outcome.results)} points ok; table and plot in {outcome.output_dir}")
    return 1 if failed else 0


def _cmd_inspect(args: argparse.Namespace) -> int:
    from orchestrator.inspect_run import describe_run

    print(describe_run(args.log))
    return 0


def _cmd_list(args: argparse.Namespace) -> int:
    from orchestrator.catalog import catalog, format_catalog

    print(format_catalog(catalog()))
    return 0


def _cmd_describe(args: argparse.Namespace) -> int:
    from orchestrator.catalog import describe_name, format_description
    from orchestrator.controller_loader import check_folders

    print(format_description(describe_name(args.name, check_folders(args.controllers))))
    return 0


def _controllers_option(p: argparse.ArgumentParser) -> None:
    """--controllers DIR: a folder of the user's controller modules (only these, the scenario's folder and the
    project's packages are searched for `class: module:Class`)."""
    p.add_argument(
        "--controllers",
        action="append",
        type=Path,
        default=None,
        metavar="DIR",
        help="also look up controller classes (class: module:Class) in DIR; repeatable",
    )


def parser() -> argparse.ArgumentParser:
    p = argparse.ArgumentParser(prog="kneecosim", description="Co-simulation of knee assistive devices.")
    sub = p.add_subparsers(dest="command", required=True)
    b = sub.add_parser("build", help="compile every FMU into fmus/dist/ (skips what is up to date)")
    b.add_argument("-v", "--verbose", action="store_true", help="show the compiler output")
    b.set_defaults(fn=_cmd_build)
    v = sub.add_parser("validate", help="check every built FMU with fmpy's validator")
    v.set_defaults(fn=_cmd_validate)
    r = sub.add_parser("run", help="run a scenario and write its result folder")
    r.add_argument("scenario", type=Path)
    r.add_argument("--out", type=Path, default=None, help="result folder (default results/<scenario name>)")
    r.add_argument("--wait", action="store_true", help="if another run is writing the same folder, wait for it")
    r.add_argument(
        "--set", action="append", default=[], metavar="KEY=VALUE", help="override, e.g. leg.K_h=50 or step_s=5e-4"
    )
    _controllers_option(r)
    r.set_defaults(fn=_cmd_run)
    s = sub.add_parser("sweep", help="run a scenario at many points on Dask; one folder per point, sweep.csv/.png")
    s.add_argument("sweep", type=Path)
    s.add_argument("--out", type=Path, default=None, help="sweep folder (default: the sweep's output_dir)")
    s.add_argument("--wait", action="store_true", help="if another sweep is writing the same folder, wait for it")
    s.add_argument("--scheduler", default=None, metavar="ADDRESS", help="existing Dask scheduler, e.g. tcp://host:8786")
    s.add_argument("--workers", type=int, default=None, help="local cluster worker processes (default 2)")
    _controllers_option(s)
    s.set_defaults(fn=_cmd_sweep)
    a = sub.add_parser(
        "analyze", help="linear knee loop of a scenario: margins, bandwidth, retuned PID, frequency-response check"
    )
    a.add_argument("scenario", type=Path)
    a.add_argument("--out", type=Path, default=None, help="folder (default results/<scenario name>_analysis)")
    a.add_argument("--wait", action="store_true", help="if another run is writing the same folder, wait for it")
    a.add_argument("--set", action="append", default=[], metavar="KEY=VALUE", help="scenario override, as for run")
    a.add_argument("--theta0-deg", type=float, default=None, help="knee angle of the operating point")
    a.add_argument("--thigh-deg", type=float, default=None, help="thigh angle from vertical of the operating point")
    a.add_argument("--pm-deg", type=float, default=60.0, help="phase-margin target of the retuned PID (60)")
    a.add_argument("--gm-db", type=float, default=10.0, help="gain-margin target of the retuned PID (10)")
    a.add_argument("--step-deg", type=float, default=5.0, help="typical reference step (5)")
    a.add_argument("--pwm-max", type=float, default=255.0, help="PWM the typical step may ask for (255)")
    a.add_argument("--validation", type=Path, default=None, help="frequency-response scenario to validate with")
    a.add_argument("--no-validation", action="store_true", help="skip the frequency-response co-simulation")
    _controllers_option(a)
    a.set_defaults(fn=_cmd_analyze)
    i = sub.add_parser("inspect", help="list the channels, signals, duration and metrics of a run log")
    i.add_argument("log", type=Path)
    i.set_defaults(fn=_cmd_inspect)
    ls = sub.add_parser("list", help="built FMUs, controllers, component kinds, signal types and metric kinds")
    ls.set_defaults(fn=_cmd_list)
    d = sub.add_parser("describe", help="ports and parameters (unit, range, source) of an FMU or a controller")
    d.add_argument("name", help="FMU name (Leg), path to a .fmu, or controller module:Class (or its class name)")
    _controllers_option(d)
    d.set_defaults(fn=_cmd_describe)
    return p


def main(argv: list[str] | None = None) -> int:
    args = parser().parse_args(argv)
    try:
        with signals_raise():  # Ctrl-C and SIGTERM unwind: every command cleans up what it made
            return int(args.fn(args))
    except KneecosimError as exc:
        print(f"error: {exc}", file=sys.stderr)
        return 2
    except Interrupted as exc:
        print(exc.message(), file=sys.stderr)
        return exc.exit_code
    except KeyboardInterrupt:  # Ctrl-C outside the handler's reach (before it was installed)
        print("interrupted; nothing written", file=sys.stderr)
        return 130
    except BrokenPipeError:  # output piped into `head` and the like
        sys.stderr.close()
        return 0


if __name__ == "__main__":
    sys.exit(main())
