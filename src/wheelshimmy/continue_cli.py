"""The ``wheelshimmy continue`` command: continuation of steady rolling and
of the shimmy's limit cycles (issue 13; `wheelshimmy.hopf`).

What to continue (the first argument):

* ``equilibrium``: steady rolling along ``--parameter`` over ``--range A:B:N``:
  the largest real part of the eigenvalues of the full model's Jacobian at
  each grid value, and the Hopf points found between them (value, omega,
  l1, criticality, the normal-form amplitude law);
* ``hopf-curve``: the Hopf curve in (V0, T), the full model's exact
  stability boundary (`hopf.stability_boundary`; ``--range`` is the V0
  range, ``--T-range`` the trail range);
* ``cycles``: the branch of limit cycles born at a Hopf point in
  ``--parameter`` (the ``--hopf``-th found over ``--range``, default the
  first), by branch switching and pseudo-arclength continuation of
  shooting with the compiled flow (`hopf.cycle_branch`, ``flow="radau"``),
  stopped at ``--max-psi`` (rad, default 0.8 = 46 degrees, beyond any
  steer angle a nose gear's shimmy can physically reach; on the reference
  gear at T = 4 in the friction variant's branches leave the validity
  domain anyway near 0.87-0.88 rad, where the load cycle's minimum reaches
  mu1 = 0 of Eq. 22), at the end of ``--range`` or after ``--max-points``;
  per cycle the
  quantities of `hopf.branch_dataset`, with the folds (the bistable
  ranges), period doublings and tori, the cycles at the ``--at`` values,
  and ``--simulate`` stable cycles checked by long simulations of the free
  8-state model (``simulated_max_psi``, ``simulated_period``; the summary's
  ``simulation_worst_relative_error``).

``--model NAME`` chooses the variant (`wheelshimmy.models`; default the
paper's); ``--set NAME=VALUE`` changes fields of the parameters (e.g.
``--set C_D=20``).  Output: ``--out FILE.nc`` (NetCDF, xarray; default
``continue-WHAT.nc``) and the same table as CSV beside it (``FILE.csv``);
``--json`` prints a summary on stdout; ``--plot FILE.png`` (cycles) the
bifurcation diagram (`figures_cycles.bifurcation_diagram`).

Exit status: 0 done; 2 bad input (one line on stderr, nothing written); 1
the computation failed (shooting or the continuation did not converge: one
line naming why); 3 the first cycle already leaves the validity domain.
"""
from __future__ import annotations

import argparse
import math
import sys

import numpy as np

from . import hopf, validity
from .cli import ANALYSIS, UsageError, command, output_file, print_json
from .numerics.arclength import ContinuationError
from .numerics.equilibria import NoConvergence
from .params import FIELD_INFO, Parameters, ParameterError
from .simulate_cli import EXIT_FAILED, EXIT_LEFT_DOMAIN

WHAT = ("equilibrium", "hopf-curve", "cycles")


def _range(text: str, option: str, points: bool = True):
    parts = text.split(":")
    try:
        values = [float(v) for v in parts]
    except ValueError:
        raise UsageError(f"{option} {text}: expected A:B{':N' if points else ''} (numbers)") from None
    if len(values) not in ((2, 3) if points else (2,)) or not all(map(math.isfinite, values)):
        raise UsageError(f"{option} {text}: expected A:B{':N' if points else ''} (finite numbers)")
    if values[1] <= values[0]:
        raise UsageError(f"{option} {text}: B must be greater than A")
    n = 60 if len(values) == 2 else values[2]
    if n != int(n) or n < 2:
        raise UsageError(f"{option} {text}: N must be an integer >= 2")
    return values[0], values[1], int(n)


def _values(text: str, option: str) -> list[float]:
    try:
        values = [float(v) for v in text.split(",")]
    except ValueError:
        raise UsageError(f"{option} {text}: expected numbers separated by commas") from None
    if not all(map(math.isfinite, values)):
        raise UsageError(f"{option} {text}: expected finite numbers")
    return values


def _arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("what", choices=WHAT, help="what to continue")
    parser.add_argument("--parameter", dest="param", default="V0", metavar="NAME",
                        help="the free field (a Parameters field: V0, T, C_D, K_psi, N0, mu ...; "
                             "default V0)")
    parser.add_argument("--range", metavar="A:B[:N]", default=None,
                        help="range of the free field (its units) and the number of scan "
                             "points (default 60); default V0 50:3000, T 0.5:8")
    parser.add_argument("--T-range", metavar="A:B", default="0:8",
                        help="hopf-curve: the trail range (in; default 0:8)")
    parser.add_argument("--set", action="append", default=[], metavar="NAME=VALUE",
                        help="change a field of the parameters (repeatable)")
    parser.add_argument("--hopf", type=int, default=1, metavar="K",
                        help="cycles: start at the K-th Hopf point found over --range (default 1)")
    parser.add_argument("--distance", type=float, default=0.01, metavar="REL",
                        help="cycles: the first cycle's relative distance from the Hopf value "
                             "(normal form, default 0.01; smaller where l1 is near 0)")
    parser.add_argument("--max-psi", type=float, default=hopf.MAX_PSI, metavar="RAD",
                        help=f"cycles: stop at this steer amplitude (rad, default {hopf.MAX_PSI})")
    parser.add_argument("--max-points", type=int, default=200, metavar="N",
                        help="cycles: at most N branch points (default 200)")
    parser.add_argument("--at", default=None, metavar="V1,V2,...",
                        help="cycles: also locate the cycles at these values of the free field "
                             "(label 'value')")
    parser.add_argument("--simulate", type=int, default=5, metavar="K",
                        help="cycles: check K stable cycles (evenly spread) by long simulations "
                             "of the free 8-state model (default 5; 0: none)")
    parser.add_argument("--out", default=None, metavar="FILE.nc",
                        help="NetCDF output (default continue-WHAT.nc); the CSV goes beside it")
    parser.add_argument("--plot", default=None, metavar="FILE.png",
                        help="cycles: the bifurcation diagram")


def _parameters(params: Parameters, settings) -> Parameters:
    changes = {}
    for item in settings:
        name, sep, value = item.partition("=")
        if not sep or name not in FIELD_INFO:
            raise UsageError(f"--set {item}: expected NAME=VALUE with NAME a field of Parameters")
        try:
            changes[name] = float(value)
        except ValueError:
            raise UsageError(f"--set {item}: {value!r} is not a number") from None
    try:
        return params.replace(**changes)
    except (ParameterError, ValueError) as err:
        raise UsageError(f"--set: {err}") from None


def _hopf_table(points):
    import xarray as xr

    return xr.Dataset(
        {"omega": ("hopf", [h.omega for h in points], {"units": "rad/s"}),
         "l1": ("hopf", [h.l1 for h in points], {"long_name": "first Lyapunov coefficient"}),
         "dE_r": ("hopf", [h.dE_r for h in points], {"long_name": "d Re(lambda)/d parameter"}),
         "psi_coefficient": ("hopf", [h.psi_coefficient for h in points],
                             {"units": "rad/sqrt(unit)", "long_name": "max |psi| per sqrt|p - p_H|"}),
         "cycle_side": ("hopf", [h.cycle_side for h in points]),
         "criticality": ("hopf", ["supercritical" if h.supercritical else "subcritical"
                                  for h in points])},
        coords={"hopf_value": ("hopf", [h.value for h in points])})


@command("continue", "continuation: steady rolling and its Hopf points along a parameter, the "
         "Hopf curve in (V0, T), the branch of shimmy cycles from a Hopf point; NetCDF + CSV out",
         _arguments, model=ANALYSIS, json=True)
def _continue(args: argparse.Namespace, params: Parameters) -> int:
    from . import hopf

    model = args.model
    params = _parameters(params, args.set)
    if args.param not in FIELD_INFO:
        raise UsageError(f"--parameter {args.param}: not a field of Parameters")
    if args.max_psi is None or not args.max_psi > 0 or not math.isfinite(args.max_psi):
        raise UsageError(f"--max-psi {args.max_psi}: must be a finite number > 0 (rad)")
    if not 0 < args.distance < 0.5:
        raise UsageError(f"--distance {args.distance}: must be > 0 and < 0.5")
    if args.simulate < 0:
        raise UsageError(f"--simulate {args.simulate}: must be >= 0")
    if args.max_points < 2:
        raise UsageError(f"--max-points {args.max_points}: must be >= 2")
    if args.hopf < 1:
        raise UsageError(f"--hopf {args.hopf}: must be >= 1")
    default_range = {"V0": "50:3000", "T": "0.5:8"}.get(args.param)
    if args.range is None and default_range is None:
        raise UsageError(f"--range: required for --parameter {args.param}")
    lo, hi, n = _range(args.range or default_range, "--range")
    out = output_file("--out", args.out or f"continue-{args.what}.nc")
    if out.suffix != ".nc":
        raise UsageError(f"--out {args.out}: expected a .nc file name")
    csv = out.with_suffix(".csv")
    plot = output_file("--plot", args.plot) if args.plot else None
    if plot is not None and args.what != "cycles":
        raise UsageError("--plot: applies to cycles only")
    at = _values(args.at, "--at") if args.at else []
    grid = np.linspace(lo, hi, n)
    summary = {"what": args.what, "parameter": args.param, "out": str(out), "csv": str(csv)}
    try:
        if args.what == "hopf-curve":
            if args.param != "V0":
                raise UsageError("--parameter: the Hopf curve is continued in (V0, T): use --parameter V0")
            t_lo, t_hi, _ = _range(args.T_range, "--T-range", points=False)
            data = hopf.stability_boundary(params, (lo, hi), (t_lo, t_hi), model=model)
            summary.update(points=int(data.sizes["point"]), T_max=float(data["T"].max()),
                           bautin_V0_T=data.attrs["bautin_V0_T"])
        else:
            points = hopf.hopf_points(params, args.param, grid, model)
            summary["hopf"] = [{"value": h.value, "omega": h.omega, "l1": h.l1,
                                "criticality": "supercritical" if h.supercritical else "subcritical"}
                               for h in points]
            if args.what == "equilibrium":
                data = _hopf_table(points).merge(hopf.rolling_stability(params, args.param, grid, model))
            else:
                if len(points) < args.hopf:
                    raise UsageError(f"--hopf {args.hopf}: {len(points)} Hopf point(s) of "
                                     f"{args.param} in {lo:g}..{hi:g}")
                point = points[args.hopf - 1]
                flow = point.system.flow(rtol=1e-10)
                branch = hopf.cycle_branch(point, distance=args.distance,
                                           max_points=args.max_points, flow=flow,
                                           rtol=1e-10, ds=0.2, ds_max=1.0,
                                           max_amplitude=args.max_psi,
                                           p_range=(lo / point.system.scale[0],
                                                    hi / point.system.scale[0]),
                                           values=[v / point.system.scale[0] for v in at])
                data = hopf.branch_dataset(point, branch, flow)
                data = _with_simulations(point, data, args.simulate)
                summary.update(_cycle_summary(data))
                equilibrium = hopf.rolling_stability(params, args.param, grid, model)
    except ParameterError as err:
        raise UsageError(str(err)) from None
    except validity.LoadRangeError as err:
        return _failed(f"continue {args.what}: the first cycle left the validity domain: {err}",
                       EXIT_LEFT_DOMAIN)
    except ValueError as err:
        raise UsageError(f"{args.what}: {err}") from None
    except (NoConvergence, ContinuationError) as err:
        return _failed(f"continue {args.what}: {err}"
                       + (" (a smaller --distance starts nearer the Hopf point)"
                          if args.what == "cycles" else ""), EXIT_FAILED)
    _write(data, out, csv)
    if plot is not None:
        from .figures_cycles import bifurcation_diagram

        simulated = data[[args.param, "simulated_max_psi"]].dropna("point", how="any")
        bifurcation_diagram(data, plot, equilibrium=equilibrium,
                            simulated=np.column_stack([simulated[args.param].values,
                                                       simulated.simulated_max_psi.values]))
    if args.json:
        unit = FIELD_INFO[args.param].units
        print_json(args, params, summary, units={
            "hopf.value": unit, "hopf.omega": "rad/s",
            "hopf.l1": "1 (first Lyapunov coefficient of the scaled system; its sign matters)",
            "T_max": "in", "bautin_V0_T": "[in/s, in]", "max_psi_stable": "rad",
            "max_damper_torque": "in lb", "max_F_t": "lb", "simulation_worst_relative_error": "1"})
    else:
        for key, value in summary.items():
            print(f"{key}: {value}")
    return 0


def _failed(message: str, status: int) -> int:
    """One line on stderr, nothing written, the exit status."""
    print(f"wheelshimmy: error: {' '.join(message.split())}", file=sys.stderr)
    return status


def _with_simulations(point, data, count):
    """``data`` with ``simulated_max_psi`` and ``simulated_period`` (NaN where
    not simulated): long simulations of ``count`` stable cycles, evenly
    spread along the branch (`hopf.simulate_cycles`)."""
    from . import hopf

    stable = np.flatnonzero(data.stable.values & (data.label.values == ""))
    pick = stable[np.unique(np.linspace(0, len(stable) - 1, count).round().astype(int))] \
        if count > 0 and len(stable) else np.array([], int)
    amplitude, period = np.full(data.sizes["point"], np.nan), np.full(data.sizes["point"], np.nan)
    if len(pick):
        rows = hopf.simulate_cycles(point, data, pick)
        amplitude[pick], period[pick] = rows[:, 1], rows[:, 2]
    return data.assign(
        simulated_max_psi=("point", amplitude, {"units": "rad", "long_name":
                           "max |psi| of a long simulation of the free 8-state model"}),
        simulated_period=("point", period, {"units": "s", "long_name":
                          "period of that simulation"}))


def _cycle_summary(data) -> dict:
    stable = data.stable.values
    return {"points": int(data.sizes["point"]), "stop_reason": data.attrs["stop_reason"],
            "special_points": data.attrs["special_points"],
            "max_psi_stable": float(data.max_psi.values[stable].max()) if stable.any() else None,
            "max_damper_torque": float(data.damper_torque.values.max()),
            "max_F_t": float(data.max_F_t.values.max()),
            "simulation_worst_relative_error": _worst(data)}


def _worst(data):
    sim = np.isfinite(data.simulated_max_psi.values)
    if not sim.any():
        return None
    return float(max(np.abs(data.simulated_max_psi.values[sim] / data.max_psi.values[sim] - 1).max(),
                     np.abs(data.simulated_period.values[sim] / data.period.values[sim] - 1).max()))


def _write(data, out, csv):
    """NetCDF and CSV, each written to a temporary name and moved into place."""
    import os

    tmp = out.with_name(out.name + ".tmp")
    data.to_netcdf(tmp)
    os.replace(tmp, out)
    table = data.drop_vars([v for v in data.data_vars if data[v].ndim > 1]).to_dataframe()
    tmp = csv.with_name(csv.name + ".tmp")
    table.to_csv(tmp)
    os.replace(tmp, csv)
