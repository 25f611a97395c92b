"""`kneecosim freqresp SCENARIO --input C.P --output C.P ...`: its options and what it prints (the work is in
analysis.py, imported only when the command runs, so that the CLI starts without matplotlib)."""

from __future__ import annotations

import argparse
from pathlib import Path

from orchestrator.cli import controllers_option

HELP = "frequency response of any scenario: an excitation added at an input, FRF and coherence of outputs"


#: The options that describe the injected excitation, and their defaults (None: the band's own default).
#: With --excitation the scenario's multisine is the excitation, and none of them may be given.
INJECTION_DEFAULTS = {
    "signal": "multisine",
    "amplitude": None,
    "period_s": 10.0,
    "f_min_hz": None,
    "f_max_hz": None,
    "lines_per_decade": 10,
    "periods": 3,
    "realizations": 1,
}


def configure(a: argparse.ArgumentParser) -> None:
    """The command's arguments (SI units; the amplitude in the input's unit)."""
    a.add_argument("scenario", type=Path)
    a.add_argument(
        "--input",
        required=True,
        metavar="COMPONENT.PORT",
        help="the Real input the excitation is added to (with --excitation: the input whose signal is u)",
    )
    a.add_argument(
        "--output", action="append", required=True, metavar="COMPONENT.PORT", help="an output to measure; repeatable"
    )
    a.add_argument(
        "--excitation",
        default=None,
        metavar="COMPONENT.PORT",
        help="inject nothing: the scenario's own multisine output is the excitation d (its lines and phases), "
        "u the signal connected to --input; the run's length is the scenario's",
    )
    a.add_argument(
        "--loop",
        nargs="?",
        const="",
        default=None,
        metavar="COMPONENT.PORT",
        help="also the loop gain at the input, L = -S_d,c/S_d,u, c the signal returning there (default: what is "
        "connected to the input, e.g. the controller's output; with --excitation, name it)",
    )
    # the injection's options default to None, so that --excitation can tell which were given
    a.add_argument("--signal", choices=("multisine", "chirp"), default=None, help="excitation (multisine)")
    a.add_argument(
        "--amplitude",
        type=float,
        default=None,
        help="per line (multisine) or peak (chirp), in the input's unit; required unless --excitation",
    )
    a.add_argument("--period-s", type=float, default=None, help="period of the excitation, s (10)")
    a.add_argument("--f-min-hz", type=float, default=None, help="lowest line (default 1/period)")
    a.add_argument("--f-max-hz", type=float, default=None, help="highest line (default 1/(10 step_s))")
    a.add_argument("--lines-per-decade", type=int, default=None, help="lines per decade (10)")
    a.add_argument("--periods", type=int, default=None, help="periods estimated from, per realization (3)")
    a.add_argument("--settle-periods", type=int, default=1, help="periods left to the transient first (1)")
    a.add_argument("--realizations", type=int, default=None, help="multisine phase realizations (1)")
    a.add_argument(
        "--model",
        default=None,
        metavar="MODULE:FUNCTION|FILE",
        help="linear model to compare with (python-control "
        "system from pkg.module:function, or a .npz/.json state space A, B, C, D, dt)",
    )
    a.add_argument("--set", action="append", default=[], metavar="KEY=VALUE", help="scenario override, as for run")
    a.add_argument("--out", type=Path, default=None, help="folder (default results/<scenario name>_freqresp)")
    a.add_argument("--wait", action="store_true", help="if another run is writing the same folder, wait for it")
    controllers_option(a)


def _option(dest: str) -> str:
    return "--" + dest.replace("_", "-")


def run(args: argparse.Namespace) -> int:
    """Load, inject (or with --excitation use the scenario's multisine), measure, write; print each output's
    coherence and model errors and the folder."""
    from analyses.freqresp.analysis import Request, run_freqresp
    from analyses.freqresp.inject import ExcitationSettings, existing, inject, output_port, settings_of
    from analyses.freqresp.model import check_shape, load_model
    from orchestrator.errors import ScenarioError
    from orchestrator.scenario import load_scenario

    dirs = args.controllers
    base = load_scenario(args.scenario, overrides=args.set, controller_dirs=dirs)
    outputs = tuple(output_port(base, text) for text in args.output)
    given = {k: getattr(args, k) for k in INJECTION_DEFAULTS if getattr(args, k) is not None}
    if args.excitation is not None:
        if given:
            option = _option(next(iter(given)))
            problem = f"with --excitation the scenario's {args.excitation} is the excitation (its spec): drop {option}"
            raise ScenarioError(str(base.file), option, problem)
        if args.loop == "":
            problem = "with --excitation name the signal c that returns to the input (u = c + d), e.g. the controller's"
            raise ScenarioError(str(base.file), "--loop", problem + " output")
    elif "amplitude" not in given:
        raise ScenarioError(str(base.file), "--amplitude", "required: the excitation's amplitude, in the input's unit")
    model = None
    if args.model is not None:
        model = load_model(args.model, Path(args.scenario).parent, dirs)
        check_shape(model, len(outputs))
    if args.excitation is not None:
        injection = existing(base, args.set, args.excitation, args.input, args.settle_periods, dirs)
        settings = settings_of(injection.lines, args.settle_periods)
    else:
        defaults = {k: v for k, v in INJECTION_DEFAULTS.items() if v is not None}
        settings = ExcitationSettings(**(defaults | given), settle_periods=args.settle_periods)
        injection = inject(base, args.set, args.input, settings, dirs)
    loop = None
    if args.loop is not None:
        if args.loop:
            loop = output_port(base, args.loop, "--loop")
        elif injection.driver is None:
            problem = f"nothing is connected to {injection.input}: name the signal that returns to it"
            raise ScenarioError(str(base.file), "--loop", problem)
        else:
            loop = injection.driver
    out, result = run_freqresp(base, injection, settings, Request(outputs, loop, model), args.out, args.wait)
    est = result.estimate
    what = settings.signal if injection.adder is not None else f"{injection.excitation} (the scenario's multisine)"
    print(
        f"{what} at {injection.input}: {est.f_hz.size} lines, {est.f_hz.min():g}-{est.f_hz.max():g} Hz, "
        f"{est.periods} periods"
    )
    for name, r in est.outputs.items():
        line = f"  {name}: min coherence {r.coherence.min():.4f}"
        if name in result.errors:
            s = result.errors[name].summary()
            line += f"; model within {s['max_abs_error_db']:.3f} dB, {s['max_abs_error_deg']:.2f} deg"
        print(line)
    if est.coherence_loop is not None:
        print(f"  loop gain ({loop}): min coherence {est.coherence_loop.min():.4f}")
    print(f"results in {out}")
    return 0
