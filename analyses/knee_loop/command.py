"""`kneecosim analyze SCENARIO`: its options and the table it prints (the work is in analyze.py, imported only
when the command runs, so that the CLI starts without python-control and matplotlib)."""

from __future__ import annotations

import argparse
from pathlib import Path

from orchestrator.cli import controllers_option

HELP = "linear knee loop of a scenario: margins, bandwidth, retuned PID, frequency-response check"


def configure(a: argparse.ArgumentParser) -> None:
    """The command's arguments; degrees at this edge only."""
    a.add_argument("scenario", type=Path)
    a.add_argument("--out", type=Path, default=None, help="folder (default results/<scenario name>_analysis)")
    a.add_argument("--wait", action="store_true", help="if another run is writing the same folder, wait for it")
    a.add_argument("--set", action="append", default=[], metavar="KEY=VALUE", help="scenario override, as for run")
    a.add_argument("--theta0-deg", type=float, default=None, help="knee angle of the operating point")
    a.add_argument("--thigh-deg", type=float, default=None, help="thigh angle from vertical of the operating point")
    a.add_argument("--pm-deg", type=float, default=60.0, help="phase-margin target of the retuned PID (60)")
    a.add_argument("--gm-db", type=float, default=10.0, help="gain-margin target of the retuned PID (10)")
    a.add_argument("--step-deg", type=float, default=5.0, help="typical reference step (5)")
    a.add_argument(
        "--pwm-max", type=float, default=None, help="PWM a typical step may ask for (default: Actuator pwm_full_scale)"
    )
    a.add_argument("--validation", type=Path, default=None, help="frequency-response scenario to validate with")
    a.add_argument("--no-validation", action="store_true", help="skip the frequency-response co-simulation")
    controllers_option(a)


def run(args: argparse.Namespace) -> int:
    """Analyze the scenario, write its folder and print the operating point, both PIDs and the validation."""
    from analyses.knee_loop.analyze import AnalysisOptions, analyze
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
    """A figure of the table, or the text a non-finite one was stored as ('inf', None)."""
    return f"{float(value) * scale:.{digits}f}" if isinstance(value, int | float) else str(value)
