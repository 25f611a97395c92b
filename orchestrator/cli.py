"""The `kneecosim` command: build, validate, run, sweep, inspect, list, describe, and the subcommands plug-ins
register (orchestrator/plugins.py; `analyze` comes from the analyses package)."""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

from orchestrator.errors import KneecosimError
from orchestrator.interrupt import Interrupted, signals_raise
from orchestrator.plugins import registry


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


def controllers_option(p: argparse.ArgumentParser) -> None:
    """--controllers DIR: a folder of the user's controller modules (only these, the scenario's folder and the
    project's packages are searched for `class: module:Class`); public for plug-in commands that load scenarios."""
    p.add_argument(
        "--controllers",
        action="append",
        type=Path,
        default=None,
        metavar="DIR",
        help="also look up controller classes (class: module:Class) in DIR; repeatable",
    )


def parser() -> argparse.ArgumentParser:
    description = "Modelica-style co-simulation: C FMUs and Python controllers on one fixed-step master."
    p = argparse.ArgumentParser(prog="kneecosim", description=description)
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
    controllers_option(r)
    r.set_defaults(fn=_cmd_run)
    s = sub.add_parser("sweep", help="run a scenario at many points on Dask; one folder per point, sweep.csv/.png")
    s.add_argument("sweep", type=Path)
    s.add_argument("--out", type=Path, default=None, help="sweep folder (default: the sweep's output_dir)")
    s.add_argument("--wait", action="store_true", help="if another sweep is writing the same folder, wait for it")
    s.add_argument("--scheduler", default=None, metavar="ADDRESS", help="existing Dask scheduler, e.g. tcp://host:8786")
    s.add_argument("--workers", type=int, default=None, help="local cluster worker processes (default 2)")
    controllers_option(s)
    s.set_defaults(fn=_cmd_sweep)
    i = sub.add_parser("inspect", help="list the channels, signals, duration and metrics of a run log")
    i.add_argument("log", type=Path)
    i.set_defaults(fn=_cmd_inspect)
    ls = sub.add_parser("list", help="built FMUs, controllers, component kinds, signal types and metric kinds")
    ls.set_defaults(fn=_cmd_list)
    d = sub.add_parser("describe", help="ports and parameters (unit, range, source) of an FMU or a controller")
    d.add_argument("name", help="FMU name (Leg), path to a .fmu, or controller module:Class (or its class name)")
    controllers_option(d)
    d.set_defaults(fn=_cmd_describe)
    _plugin_commands(sub)
    return p


def _plugin_commands(sub: argparse._SubParsersAction[argparse.ArgumentParser]) -> None:
    """The subcommands plug-ins registered, after the built-in ones; a plug-in left out, or one naming a
    built-in command, is one line on stderr and the rest of the CLI works."""
    plugins = registry()
    problems = list(plugins.problems)
    for name in sorted(plugins.commands):
        command = plugins.commands[name]
        if name in sub.choices:
            problems.append(f"plug-in '{command.plugin}': command '{name}' is built in; the plug-in's is left out")
            continue
        c = sub.add_parser(name, help=command.help)
        command.configure(c)
        c.set_defaults(fn=command.run)
    for problem in problems:
        print(f"warning: {problem}", file=sys.stderr)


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
