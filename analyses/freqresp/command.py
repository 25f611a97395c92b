"""`kneecosim freqresp SCENARIO --input C.P --output C.P ...`: its options and what it prints (the work is in
analysis.py, imported only when the command runs, so that the CLI starts without matplotlib)."""

from __future__ import annotations

import argparse
from pathlib import Path

from orchestrator.cli import controllers_option

HELP = "frequency response of any scenario: an excitation added at an input, FRF and coherence of outputs"


def configure(a: argparse.ArgumentParser) -> None:
    """The command's arguments (SI units; the amplitude in the input's unit)."""
    a.add_argument("scenario", type=Path)
    a.add_argument("--input", required=True, metavar="COMPONENT.PORT", help="the Real input the excitation is added to")
    a.add_argument(
        "--output", action="append", required=True, metavar="COMPONENT.PORT", help="an output to measure; repeatable"
    )
    a.add_argument(
        "--loop",
        nargs="?",
        const="",
        default=None,
        metavar="COMPONENT.PORT",
        help="also the loop gain at the input, L = -S_d,c/S_d,u, c the signal returning there (default: what is "
        "connected to the input, e.g. the controller's output)",
    )
    a.add_argument("--signal", choices=("multisine", "chirp"), default="multisine", help="excitation (multisine)")
    a.add_argument(
        "--amplitude", type=float, required=True, help="per line (multisine) or peak (chirp), in the input's unit"
    )
    a.add_argument("--period-s", type=float, default=10.0, help="period of the excitation, s (10)")
    a.add_argument("--f-min-hz", type=float, default=None, help="lowest line (default 1/period)")
    a.add_argument("--f-max-hz", type=float, default=None, help="highest line (default 1/(10 step_s))")
    a.add_argument("--lines-per-decade", type=int, default=10, help="lines per decade (10)")
    a.add_argument("--periods", type=int, default=3, help="periods estimated from, per realization (3)")
    a.add_argument("--settle-periods", type=int, default=1, help="periods left to the transient first (1)")
    a.add_argument("--realizations", type=int, default=1, help="multisine phase realizations (1)")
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


def run(args: argparse.Namespace) -> int:
    """Load, inject, measure, write; print each output's coherence and model errors and the folder."""
    from analyses.freqresp.analysis import Request, run_freqresp
    from analyses.freqresp.inject import ExcitationSettings, inject, output_port
    from analyses.freqresp.model import check_shape, load_model
    from orchestrator.errors import ScenarioError
    from orchestrator.scenario import load_scenario

    dirs = args.controllers
    base = load_scenario(args.scenario, overrides=args.set, controller_dirs=dirs)
    outputs = tuple(output_port(base, text) for text in args.output)
    settings = ExcitationSettings(
        signal=args.signal,
        amplitude=args.amplitude,
        period_s=args.period_s,
        f_min_hz=args.f_min_hz,
        f_max_hz=args.f_max_hz,
        lines_per_decade=args.lines_per_decade,
        periods=args.periods,
        settle_periods=args.settle_periods,
        realizations=args.realizations,
    )
    model = None
    if args.model is not None:
        model = load_model(args.model, Path(args.scenario).parent, dirs)
        check_shape(model, len(outputs))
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
    print(
        f"{settings.signal} at {injection.input}: {est.f_hz.size} lines, {est.f_hz.min():g}-{est.f_hz.max():g} Hz, "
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
