"""The ``wheelshimmy sweep`` command: a resumable grid sweep (`sweep.run_sweep`)
in this process, on local worker processes or on a Dask cluster."""
from __future__ import annotations

import argparse
import re
from contextlib import nullcontext

import numpy as np

from .cli import ANALYSIS, UsageError, command, model_kwargs, note_unused, output_file, print_json
from .params import Parameters
from .sweep import QUANTITIES, StaleStoreError, local_executor, run_sweep
from .validity import Status

_NUMBER = r"[-+]?(?:\d+\.?\d*|\.\d+)(?:[eE][-+]?\d+)?"


def grid(text: str) -> np.ndarray:
    """``"a:b:n"`` -> n evenly spaced values from a to b (linspace);
    ``"v1,v2,..."`` or ``"v"`` -> those values."""
    parts = text.split(":")
    if len(parts) == 3:
        a, b, n = parts
        if not (re.fullmatch(_NUMBER, a.strip()) and re.fullmatch(_NUMBER, b.strip())
                and re.fullmatch(r"\d+", n.strip())):
            raise argparse.ArgumentTypeError(f"{text!r} is not START:STOP:COUNT (COUNT an integer)")
        a, b, n = float(a), float(b), int(n)
        if n < 1 or (n == 1 and a != b):
            raise argparse.ArgumentTypeError(f"{text!r}: COUNT must be >= 2 (or 1 with START = STOP)")
        return np.linspace(a, b, n)
    values = [v.strip() for v in text.split(",")]
    if len(parts) != 1 or not all(re.fullmatch(_NUMBER, v) for v in values):
        raise argparse.ArgumentTypeError(f"{text!r} is neither START:STOP:COUNT nor a comma-separated "
                                         f"list of numbers")
    return np.array([float(v) for v in values])


def _setting(text: str) -> tuple[str, np.ndarray]:
    """``"FIELD=GRID"`` -> (FIELD, grid)."""
    name, sign, value = text.partition("=")
    if not sign or not name.strip():
        raise argparse.ArgumentTypeError(f"{text!r} is not FIELD=START:STOP:COUNT")
    return name.strip(), grid(value)


def _positive_int(text: str) -> int:
    if not re.fullmatch(r"\d+", text.strip()) or int(text) < 1:
        raise argparse.ArgumentTypeError(f"{text!r} is not an integer >= 1")
    return int(text)


def _positive_float(text: str) -> float:
    try:
        value = float(text)
    except ValueError:
        value = float("nan")
    if not value > 0 or value == float("inf"):
        raise argparse.ArgumentTypeError(f"{text!r} is not a number > 0")
    return value


def _sweep_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("quantity", choices=sorted(QUANTITIES),
                        help="shimmy: E_r, omega_s of [B] (Eq. 24); floquet: E_max (Eq. 31) with "
                             "N(t) = N0 + delta_N cos(omega t); orbit: E_max of the full model along "
                             "the rolling orbit of a wheel with e1 / e3 (set them with --params or "
                             "--set)")
    for name, units in (("V0", "in/s"), ("T", "in")):
        parser.add_argument(f"--{name}", type=grid, metavar="A:B:N",
                            help=f"{name} values ({units}): A:B:N (linspace) or v1,v2,... "
                                 f"(default: {name} of the parameters)")
    parser.add_argument("--delta-N", dest="delta_N", type=grid, metavar="A:B:N",
                        help="floquet: load amplitude delta_N values (lb)")
    parser.add_argument("--omega", type=grid, metavar="A:B:N",
                        help="floquet: load frequency omega values (rad/s)")
    parser.add_argument("--set", dest="settings", type=_setting, action="append", default=[],
                        metavar="FIELD=A:B:N", help="also sweep a Parameters field (repeatable)")
    parser.add_argument("--case", help="floquet: tire-constant case A-G (Fig. 14; default A)")
    parser.add_argument("--e-tol", dest="e_tol", type=_positive_float, metavar="PER_S",
                        help="floquet, orbit: E_max accuracy (1/s; default 1e-6)")
    parser.add_argument("--liouville-tol", dest="liouville_tol", type=_positive_float, metavar="TOL",
                        help="floquet: E_max is NaN where the Liouville error exceeds this "
                             "(default 1e-8)")
    parser.add_argument("--out", default=None, metavar="FILE.nc",
                        help="NetCDF output (default: sweep-QUANTITY.nc); chunks go to FILE.nc.chunks/")
    where = parser.add_mutually_exclusive_group()
    where.add_argument("--workers", type=_positive_int, metavar="N",
                       help="N local worker processes (a Dask LocalCluster if dask is installed, "
                            "else a process pool); default: this process")
    where.add_argument("--scheduler", metavar="tcp://HOST:PORT",
                       help="run on the Dask cluster of this scheduler")
    parser.add_argument("--chunk-points", dest="chunk_points", type=_positive_int, metavar="K",
                        help="points per chunk (task); default: " + ", ".join(
                            f"{q.default_chunk_points} for {n}" for n, q in QUANTITIES.items()))
    parser.add_argument("--restart", action="store_true",
                        help="discard the chunks of an earlier run instead of resuming it")
    parser.add_argument("--keep-chunks", dest="keep_chunks", action="store_true",
                        help="keep FILE.nc.chunks/ after writing FILE.nc")


def _executor(args: argparse.Namespace):
    """A context manager giving the executor of --workers / --scheduler."""
    if args.workers is not None:
        return local_executor(args.workers)
    if args.scheduler is None:
        return nullcontext(None)
    try:
        from distributed import Client
    except ImportError:
        raise UsageError("--scheduler needs Dask: pip install 'wheelshimmy[dask]'") from None
    try:
        return Client(args.scheduler, timeout="20s")
    except (OSError, TimeoutError, ValueError) as err:
        raise UsageError(f"--scheduler {args.scheduler}: cannot connect: {err}") from None


@command("sweep", "sweep a grid of V0, T (delta_N, omega) and Parameters fields; resumable; "
         "NetCDF out", _sweep_arguments, model=ANALYSIS, json=True)
def _sweep(args: argparse.Namespace, params: Parameters) -> int:
    out = output_file("--out", f"sweep-{args.quantity}.nc" if args.out is None else args.out)
    store = out.with_name(out.name + ".chunks")
    if store.exists() and not store.is_dir():
        raise UsageError(f"--out {out}: its chunk store {store} exists and is not a directory")
    axes = {}
    for name, values in args.settings:
        if name in axes:
            raise UsageError(f"--set {name} is given twice")
        axes[name] = values
    for name in ("V0", "T", "delta_N", "omega"):
        value = getattr(args, name)
        if value is not None:
            if name in axes:
                raise UsageError(f"{name} is a point axis: give it as --{name.replace('_', '-')}, "
                                 f"not --set")
            axes[name] = value
    options = {name: getattr(args, name) for name in ("case", "e_tol", "liouville_tol")
               if getattr(args, name) is not None}
    applies = {"case": ("floquet",), "e_tol": ("floquet", "orbit"), "liouville_tol": ("floquet",)}
    for name in options:
        if args.quantity not in applies[name]:
            raise UsageError(f"--{name.replace('_', '-')} applies to the "
                             f"{' and '.join(applies[name])} quantit"
                             f"{'ies' if len(applies[name]) > 1 else 'y'} only")
    try:
        with _executor(args) as executor:
            run = run_sweep(args.quantity, axes, params, executor=executor, out=out,
                            chunk_points=args.chunk_points, resume=not args.restart,
                            keep_chunks=args.keep_chunks, progress=None, **options,
                            **model_kwargs(args.model))
    except (StaleStoreError, ValueError) as err:
        raise UsageError(str(err)) from None
    if args.quantity in ("shimmy", "floquet"):
        note_unused(params, f"sweep {args.quantity}", swept=tuple(name for name, _ in args.settings))
    dataset = run.dataset
    if args.json:
        _print_json(args, params, run, out)
        return 0
    shape = " x ".join(f"{d}({n})" for d, n in dataset.sizes.items())
    if run.from_output:
        print(f"{out}: {args.quantity} on {shape}: already complete (read back)")
        return 0
    print(f"{out}: {args.quantity} on {shape} = {run.chunks} chunk{'s' * (run.chunks != 1)}; "
          f"{run.chunks_computed} computed, {run.chunks_reused} already done; "
          f"{run.points_computed} points in {run.seconds:.3g} s = {run.points_per_second:.4g} points/s")
    codes, counts = np.unique(dataset["status"].values, return_counts=True)
    failed = [f"{n} {Status(c).name.lower()}" for c, n in zip(codes, counts) if c != Status.OK]
    if failed:
        print(f"note: points not computed (NaN, see the status variable): {', '.join(failed)}")
    return 0


def _print_json(args: argparse.Namespace, params: Parameters, run, out) -> None:
    """``sweep --json``: the swept grid and every variable of the Dataset
    written to ``out`` (NaN where a point was not computed: its ``status``
    says why), and what this run did (`cli.print_json`)."""
    dataset = run.dataset
    variables = {name: {"dims": list(var.dims), "values": var.values,
                        **{key: var.attrs[key] for key in ("long_name", "description")
                           if key in var.attrs}}
                 for name, var in dataset.data_vars.items()}
    print_json(args, params, {
        "out_file": out, "quantity": args.quantity,
        "coords": {name: dataset[name].values for name in dataset.dims},
        "variables": variables,
        "status_codes": {int(code): Status(code).name.lower() for code in Status},
        "run": {"chunks": run.chunks, "chunks_computed": run.chunks_computed,
                "chunks_reused": run.chunks_reused, "points_computed": run.points_computed,
                "seconds": run.seconds, "from_output": run.from_output}},
        units={name: var.attrs["units"] for name, var in dataset.variables.items()
               if "units" in var.attrs} | {"run.seconds": "s"},
        reasons={"variables": "not computed at this point: see the variable status there "
                              "(status_codes)"})
