"""The ``wheelshimmy longitudinal`` command: the results of the paper's
ref. [15] -- constant acceleration (full-model runs along paths through the
V0-T plane) and braking-traction forces (the change of E_r of [B]) -- as
the markdown section "Results of ref. [15] reproduced".

Exit status: 0 the report was printed (and written to ``--out``); 3 a run
stopped where the motion leaves the model's validity domain (one line on
stderr names the quantity, when and its value; no report); 2 bad input,
including a ``--window`` too short for the shimmy's period."""
from __future__ import annotations

import argparse
import math
import sys

from .cli import ANALYSIS, UsageError, command, model_kwargs, output_file, print_json
from .figures import write_atomically
from .longitudinal import (BRAKING_FRACTIONS, LANDING, REPORT_TITLE, TAKE_OFF, PlanePath,
                           WindowError, acceleration_report, acceleration_run,
                           acceleration_summary, braking_grid, braking_report, braking_summary)
from .params import Parameters
from .simulate import LeftDomainError
from .simulate_cli import EXIT_LEFT_DOMAIN

_PATH_OPTIONS = ("T", "V_start", "V_end", "a")


def _fractions(text: str) -> tuple[float, ...]:
    """``"-0.2,0.1"`` -> ``(-0.2, 0.1)``."""
    try:
        values = tuple(float(v) for v in text.split(","))
    except ValueError:
        raise argparse.ArgumentTypeError(f"{text!r} is not a comma-separated list of numbers") from None
    if not all(math.isfinite(v) and v != 0 for v in values):
        raise argparse.ArgumentTypeError(f"{text!r}: every F_x/N0 must be finite and nonzero")
    return values


def _arguments(parser: argparse.ArgumentParser) -> None:
    parser.epilog = (f"exit status: 0 report printed; {EXIT_LEFT_DOMAIN} a run left the model's "
                     "validity domain (N or a tire constant of Eq. 22 reached zero; no report); "
                     "2 bad input.")
    parser.add_argument("--only", choices=("acceleration", "braking"),
                        help="one part only (default: both)")
    parser.add_argument("--T", type=float, metavar="IN",
                        help="trail of a custom acceleration path (with --V-start, --V-end, --a; "
                             "default: the take-off and landing paths at T = 5 in)")
    parser.add_argument("--V-start", type=float, metavar="IN_PER_S", help="speed at the start of the path")
    parser.add_argument("--V-end", type=float, metavar="IN_PER_S", help="speed at the end of the path")
    parser.add_argument("--a", type=float, metavar="IN_PER_S2",
                        help="constant acceleration along the path (in/s^2; < 0 decelerates)")
    parser.add_argument("--psi0", type=float, default=1e-4, metavar="RAD",
                        help="initial shimmy amplitude of the runs (rad, default 1e-4; smaller for "
                             "long unstable paths, the model is linear there)")
    parser.add_argument("--window", type=float, default=0.2, metavar="S",
                        help="width of the windows over which the growth rate of psi is measured "
                             "(s, > 0, default 0.2: about three shimmy periods; "
                             "each window must hold at least two)")
    parser.add_argument("--fractions", type=_fractions, default=BRAKING_FRACTIONS, metavar="F,...",
                        help="F_x/N0 values, braking < 0 < traction (default: -0.2,-0.1,0.1,0.2)")
    parser.add_argument("--out", metavar="FILE.md", help="also write the report to this file")


@command("longitudinal", "results of ref. [15]: constant acceleration (full-model runs against the "
         "quasi-static E_r) and braking-traction forces (change of E_r over the V0-T plane)",
         _arguments, model=ANALYSIS, json=True)
def _longitudinal(args: argparse.Namespace, params: Parameters) -> int:
    out = None if args.out is None else output_file("--out", args.out)
    given = [getattr(args, name) is not None for name in _PATH_OPTIONS]
    if any(given) and not all(given):
        missing = [f"--{n.replace('_', '-')}" for n, g in zip(_PATH_OPTIONS, given) if not g]
        raise UsageError(f"a custom path needs --T, --V-start, --V-end and --a: missing {', '.join(missing)}")
    for name in ("V_start", "V_end"):
        value = getattr(args, name)
        if value is not None and not (math.isfinite(value) and value > 0):
            raise UsageError(f"--{name.replace('_', '-')} = {value:g} is out of range: must be a finite "
                             f"speed > 0 in/s (C1 of Eq. 22 vanishes at V0 = 0)")
    if not (math.isfinite(args.window) and args.window > 0):
        raise UsageError(f"--window = {args.window!r} is out of range: must be a finite time > 0 s")
    sections = [REPORT_TITLE, params.header, ""]
    model = model_kwargs(args.model)
    runs = grid = None
    try:
        if args.only != "braking":
            if all(given):
                paths = [PlanePath("custom path", args.T, args.V_start, args.V_end, args.a)]
            else:
                paths = [TAKE_OFF, LANDING]
            runs = [acceleration_run(params, path, psi0=args.psi0, window=args.window, **model)
                    for path in paths]
            sections += [acceleration_report(params, runs), ""]
        if args.only != "acceleration":
            grid = braking_grid(params, args.fractions, **model)
            sections += [braking_report(params, grid, **model), ""]
    except LeftDomainError as err:
        print(f"wheelshimmy: stopped: {err}; no report", file=sys.stderr)
        return EXIT_LEFT_DOMAIN
    except WindowError as err:
        raise UsageError(f"{err}: give a longer --window (now {args.window:g} s)") from None
    except (ValueError, ArithmeticError) as err:
        raise UsageError(str(err)) from None
    text = "\n".join(sections)
    if args.json:
        _print_json(args, params, runs, grid, out)
    else:
        print(text, end="")
    if out is not None:
        write_atomically(out, lambda tmp: tmp.write_text(text))
    return 0


def _print_json(args: argparse.Namespace, params: Parameters, runs, grid, out) -> None:
    """``longitudinal --json``: each acceleration run's summary and windowed
    rates, each braking fraction's summary on the grid (`cli.print_json`)."""
    acceleration = None if runs is None else [{
        "path": run.path, "psi0_rad": run.psi0,
        "summary": {**{k: v for k, v in vars(summary).items() if k != "path"},
                    "holds": summary.holds},
        "windows": {"t_s": run.windows.t, "V_in_per_s": run.path.V_start + run.path.a * run.windows.t,
                    "rate_per_s": run.windows.rate, "E_r_per_s": run.E_r_windows,
                    "tolerance_per_s": run.tolerance}}
        for run, summary in ((run, acceleration_summary(run)) for run in runs)]
    braking = None if grid is None else {
        "V0_in_per_s": grid["V0"].values, "T_in": grid["T"].values,
        "fractions": grid["fraction"].values, "summaries": braking_summary(grid)}
    print_json(args, params, {"acceleration": acceleration, "braking": braking,
                              "report_file": out}, units={
        "path": "T in, V_start in/s, V_end in/s, a in/s^2",
        "summary": "max_deviation, max_adiabatic, max_load_shift, E_r_swing 1/s; N_accelerated lb; "
                   "crossing_speed, simulated_crossing_speed in/s; envelope_error, log_growth 1",
        "summaries": "F_x lb; max_change, reversed_max 1/s; reversed_V0_max in/s; "
                     "relative_change 1", "psi0_rad": "rad", "t_s": "s", "V_in_per_s": "in/s",
        "rate_per_s": "1/s", "E_r_per_s": "1/s", "tolerance_per_s": "1/s",
        "V0_in_per_s": "in/s", "T_in": "in", "fractions": "F_x/N0"},
        reasons={"acceleration": "--only braking", "braking": "--only acceleration",
                 "report_file": "no --out given",
                 "acceleration.summary.crossing_speed": "E_r keeps its sign along the path",
                 "acceleration.summary.simulated_crossing_speed": "the simulated rate keeps its sign"})
