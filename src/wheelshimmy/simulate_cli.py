"""The ``wheelshimmy simulate`` command: one run of the full model (Eq. 21),
written as a CSV of the trajectory (and optionally a plot).

Exit status (`EXIT_STATUS_HELP`): 0 the run reached ``--t-end``, or stopped
because the shimmy diverged (``|psi| > --max-psi``: a result, the trajectory
is written); 3 the motion left the model's validity domain (the normal load
N or a tire constant of Eq. 22 reached zero): one line says which quantity,
when and its value, and the trajectory up to that instant is written (CSV,
and the plot if asked); 1 the integration itself failed (the message says
why; what was computed is written); 2 bad input (nothing written).
A speed far above any aircraft's (`cli.PLAUSIBLE`) gets a one-line warning on stderr.
"""
from __future__ import annotations

import argparse
import math
from pathlib import Path

import numpy as np

from .cli import ANALYSIS, UsageError, command, model_kwargs, number, output_file, print_json
from .figures import write_atomically
from .params import Parameters
from .simulate import growth_rate, simulate, steady_rolling

EXIT_LEFT_DOMAIN = 3
"""Exit status of a run that stopped where the motion leaves the validity domain."""
EXIT_FAILED = 1
"""Exit status of a run whose integration failed."""
EXIT_STATUS_HELP = (
    "exit status: 0 reached --t-end, or the shimmy diverged (|psi| > --max-psi); "
    f"{EXIT_LEFT_DOMAIN} stopped where the motion leaves the model's validity domain (the "
    "normal load N or a tire constant C, C1, K1, C_L, mu1 of Eq. 22 reached zero: one line "
    "names it; the trajectory up to that instant is written); "
    f"{EXIT_FAILED} the integration failed (the trajectory computed so far is written); "
    "2 bad input (nothing written).")

UNITS = {"t_s": "s", "Delta": "in", "psi_t": "rad", "psi": "rad", "eta": "in", "theta": "rad",
         "psi_dot": "rad/s", "eta_dot": "in/s", "theta_dot": "rad/s", "N": "lb", "F_t": "lb",
         "M_t": "in lb", "gamma": "rad", "delta": "in", "road": "in", "F_x": "lb", "kappa": "1",
         "N_c": "lb"}
"""The units of the CSV's columns: the states and the generated outputs of every variant."""


def _arguments(parser: argparse.ArgumentParser) -> None:
    parser.epilog = EXIT_STATUS_HELP
    parser.add_argument("--t-end", type=float, required=True, metavar="S",
                        help="simulated time (s, > 0)")
    parser.add_argument("--V0", type=float, metavar="IN_PER_S",
                        help="forward speed V0 (in/s, > 0; default: V0 of the parameters)")
    parser.add_argument("--T", type=float, metavar="IN",
                        help="trail T (in, Eq. 25; default: T of the parameters)")
    parser.add_argument("--psi0", type=float, default=0.01, metavar="RAD",
                        help="initial steer angle psi (rad) from steady rolling (default 0.01)")
    parser.add_argument("--beta", type=float, metavar="RAD",
                        help="wheel wobble beta (rad; default: beta of the parameters)")
    parser.add_argument("--max-psi", type=float, default=0.5, metavar="RAD",
                        help="stop when |psi| exceeds this (rad, default 0.5: shimmy divergence)")
    parser.add_argument("--dt", type=float, default=1e-3, metavar="S",
                        help="spacing of the output samples (s, default 0.001)")
    parser.add_argument("--out", default="simulation.csv", metavar="FILE.csv",
                        help="trajectory CSV to write (default: simulation.csv)")
    parser.add_argument("--plot", metavar="FILE.png",
                        help="also plot psi(t), the cornering force and the normal load")


def _finite_positive(name: str, value: float) -> float:
    if not (math.isfinite(value) and value > 0):
        raise UsageError(f"{name} = {number(value)} is out of range: must be a finite number > 0")
    return value


@command("simulate", "simulate the full model (Eq. 21) from steady rolling with psi = psi0 "
         "and write the trajectory as CSV", _arguments, model=ANALYSIS, json=True)
def _simulate(args: argparse.Namespace, params: Parameters) -> int:
    out = output_file("--out", args.out)
    plot = None if args.plot is None else output_file("--plot", args.plot)
    if plot is not None:
        _require_matplotlib()
    t_end = _finite_positive("--t-end", args.t_end)
    dt = _finite_positive("--dt", args.dt)
    max_psi = _finite_positive("--max-psi", args.max_psi)
    if not math.isfinite(args.psi0):
        raise UsageError(f"--psi0 = {number(args.psi0)} is not finite")
    changes = {name: value for name, value in
               (("V0", args.V0), ("T", args.T), ("beta", args.beta)) if value is not None}
    params = params.replace(**changes)
    n_out = max(2, int(round(t_end / dt)) + 1)
    full_model = args.model.full_model
    try:
        result = simulate(params, t_end, steady_rolling(params, args.psi0), max_psi=max_psi,
                          n_out=n_out, progress=True, **model_kwargs(args.model))
    except ValueError as err:
        raise UsageError(str(err)) from None
    outputs = result.all_outputs()
    columns = ["t_s", *full_model.STATE_NAMES, *full_model.OUTPUT_NAMES]
    header = (f"wheelshimmy simulate: {params.header}; full model (Eq. 21), model {args.model.name}, "
              f"V0 = {params.V0!r} in/s, "
              f"T = {params.T!r} in, N0 = {params.N0!r} lb, beta = {params.beta!r} rad, "
              f"psi0 = {args.psi0!r} rad\n{result.message}\n"
              f"units: {'; '.join(f'{name} {UNITS[name]}' for name in columns)}\n")
    data = np.column_stack([result.t, result.x, outputs])
    comments = "".join(f"# {line}\n" for line in header.splitlines())
    write_atomically(out, lambda tmp: np.savetxt(
        tmp, data, delimiter=",", fmt="%.12g", header=comments + ",".join(columns), comments=""))
    fit, no_fit = None, "the run did not reach --t-end"
    if result.success:
        try:
            fit = growth_rate(result)
        except ValueError as err:
            no_fit = str(err)
    if plot is not None:
        _plot(result, outputs, plot, full_model.OUTPUT_NAMES)
    if args.json:
        _print_json(args, params, result, fit, no_fit, out, plot)
    else:
        print(params.header)
        print(result.message)
        if fit is not None:
            print(f"psi after t = {fit.t_skip:.4g} s: rate {fit.rate:.6g} 1/s, "
                  f"frequency {fit.frequency:.6g} rad/s")
        elif result.success:
            print(f"psi: no growth rate fitted ({no_fit})")
        print(out)
        if plot is not None:
            print(plot)
    if result.left_domain:
        return EXIT_LEFT_DOMAIN
    return 0 if result.status >= 0 else EXIT_FAILED


def _print_json(args, params, result, fit, no_fit: str, out: Path, plot: Path | None) -> None:
    """``simulate --json``: the run's outcome, its last state, the growth
    rate of psi and the files written (`cli.print_json`)."""
    names = args.model.full_model.STATE_NAMES
    outcome = ("reached t_end" if result.success else "left the validity domain" if result.left_domain
               else "diverged" if result.diverged else "integration failed")
    growth = None if fit is None else {
        "rate_per_s": fit.rate, "frequency_rad_per_s": fit.frequency, "t_skip_s": fit.t_skip,
        "amplitude_rad": fit.amplitude, "relative_residual": fit.residual,
        "samples": fit.n_samples}
    print_json(args, params, {
        "V0_in_per_s": params.V0, "T_in": params.T, "N0_lb": params.N0, "beta_rad": params.beta,
        "psi0_rad": args.psi0, "t_end_s": result.t_end, "status": result.status,
        "outcome": outcome, "message": result.message, "t_last_s": result.t[-1],
        "samples": result.t.size, "final_state": dict(zip(names, result.x[-1])),
        "growth_of_psi": growth,
        "domain_exit": result.domain_exit, "integrator": result.stats,
        "files": {"csv": out, "plot": plot}},
        units={"final_state": ", ".join(f"{name} {UNITS[name]}" for name in names),
               "domain_exit": "t s, N lb, V in/s, N_limit lb, value in the quantity's units",
               "t_end_s": "s", "t_last_s": "s", "V0_in_per_s": "in/s", "T_in": "in",
               "N0_lb": "lb", "beta_rad": "rad", "psi0_rad": "rad", "rate_per_s": "1/s",
               "frequency_rad_per_s": "rad/s", "t_skip_s": "s", "amplitude_rad": "rad"},
        reasons={"final_state": "the state became non-finite (the run stopped there)",
                 "growth_of_psi": f"no growth rate fitted: {no_fit}",
                 "files.plot": "no --plot given", "domain_exit": "the run did not leave the "
                 "validity domain"})


def _require_matplotlib() -> None:
    try:
        import matplotlib  # noqa: F401
    except ImportError:
        raise UsageError("--plot needs matplotlib (pip install 'wheelshimmy[plots]')") from None


def _plot(result, outputs, path: Path, names: tuple) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(3, 1, figsize=(9.0, 7.0), sharex=True, layout="constrained")
    axes[0].plot(result.t, result.state("psi"), lw=1.0)
    axes[0].set_ylabel(r"steer angle $\psi$ (rad)")
    axes[1].plot(result.t, outputs[:, names.index("F_t")], lw=1.0, color="tab:orange")
    axes[1].set_ylabel("cornering force $F_t$ (lb)")
    axes[2].plot(result.t, outputs[:, names.index("N")], lw=1.0, color="tab:green")
    axes[2].set_ylabel("normal load $N$ (lb)")
    axes[2].ticklabel_format(axis="y", useOffset=False)
    axes[2].set_xlabel("time $t$ (s)")
    for ax in axes:
        ax.grid(alpha=0.3)
    p = result.params
    axes[0].set_title(f"full model: V0 = {p.V0:g} in/s, T = {p.T:g} in, beta = {p.beta:g} rad"
                      f" -- {result.message}", fontsize=9)
    try:
        write_atomically(path, lambda tmp: fig.savefig(tmp, format="png", dpi=130))
    finally:
        plt.close(fig)
