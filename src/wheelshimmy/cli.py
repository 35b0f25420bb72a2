"""The ``wheelshimmy`` command line.

Every command takes ``--params FILE.toml`` (default: `Parameters.paper`).
Bad input -- a parameter file, a value, an argument, an output path --
ends with exit status 2 and one line on stderr naming what is wrong, never
a traceback, and before anything is computed or written.

Commands are registered with the `command` decorator; a module that defines
more of them is listed in `COMMAND_MODULES` so it is imported before the
arguments are parsed.  The helpers the commands share live here too:

* `output_file` / `output_dir` check an output path before anything is
  computed (its parent directory must exist; at most the last component of
  an output directory is created);
* option values may start with a minus (``--T -5``, ``--speeds -100:3000``,
  ``--fractions -0.2,0.1``): `_Parser` reads them as values;
* `note` queues one line for stderr (a value a command does not use), and
  values far outside any real nose gear (`PLAUSIBLE`) get a warning line;
  both are printed after the command's own output, and dropped when the
  command ends in a usage error (whose one line is then all of stderr);
* while numba compiles kernels (a cold cache), one line says so and about
  how long it takes (`COMPILE_SECONDS`);
* the model variant (`wheelshimmy.models`): a command registered with
  ``model=ANALYSIS`` gets ``--model NAME`` (default: the ``[model]`` table
  of ``--params``, else the paper's; the option overrides the file), the
  resolved `Model` arrives as ``args.model`` and the analyses are called
  with ``**model_kwargs(args.model)``; a command registered with
  ``model=PAPER_ONLY`` refuses a file whose model is not the paper's;
* ``json=True`` gives a command ``--json``: `print_json` writes its
  results as one JSON document on stdout.
"""
from __future__ import annotations

import argparse
import dataclasses
import enum
import importlib
import json
import math
import os
import re
import sys
from contextlib import contextmanager
from dataclasses import dataclass
from pathlib import Path
from typing import Callable

from . import models
from .figures import FIGURES, make_figures
from .params import FIELD_INFO, MODEL_PARAMETERS, UNIT_SYSTEMS, Parameters, ParameterError

PROG = "wheelshimmy"

COMMAND_MODULES: tuple[str, ...] = (
    "wheelshimmy.linear_cli",
    "wheelshimmy.figures_linear",
    "wheelshimmy.simulate_cli",
    "wheelshimmy.forced",
    "wheelshimmy.sweep_cli",
    "wheelshimmy.floquet_cli",
    "wheelshimmy.figures_floquet",
    "wheelshimmy.longitudinal_cli",
    "wheelshimmy.figures_longitudinal",
    "wheelshimmy.report",
    "wheelshimmy.check",
    "wheelshimmy.tire_fit_cli",
    "wheelshimmy.continue_cli",
)
"""Modules that register further commands with `command` (or figures with
`figures.figure`)."""


class UsageError(Exception):
    """A command-line value found wrong after parsing (exit status 2)."""


ANALYSIS = "analysis"
"""`Command.model`: the command analyses a model, takes ``--model NAME``."""
KEEPS = "keeps"
"""`Command.model`: the command analyses no model and keeps the file's (fit-tire)."""
PAPER_ONLY = "paper only"
"""`Command.model`: the command computes the paper's model only (the paper's
figures and claims) and refuses a file whose ``[model]`` names another."""


@dataclass(frozen=True)
class Command:
    """A subcommand: ``run(args, params) -> int`` returns the exit status;
    ``model`` is `ANALYSIS`, `KEEPS` or `PAPER_ONLY`; ``json``: it takes ``--json``."""

    name: str
    help: str
    run: Callable[[argparse.Namespace, Parameters], int]
    add_arguments: Callable[[argparse.ArgumentParser], None]
    model: str = PAPER_ONLY
    json: bool = False


COMMANDS: dict[str, Command] = {}


def _no_arguments(parser: argparse.ArgumentParser) -> None:
    """The `add_arguments` of a command without options of its own."""


def command(name: str, help: str,
            add_arguments: Callable[[argparse.ArgumentParser], None] = _no_arguments, *,
            model: str = PAPER_ONLY, json: bool = False):
    """Decorator: register ``run(args, params) -> int`` as subcommand ``name``;
    ``model=ANALYSIS`` adds ``--model``, ``json=True`` adds ``--json``."""
    if model not in (ANALYSIS, KEEPS, PAPER_ONLY):
        raise ValueError(f"command {name!r}: model = {model!r} is not one of ANALYSIS, KEEPS, PAPER_ONLY")

    def register(run):
        if name in COMMANDS:
            raise ValueError(f"command {name!r} is registered twice")
        COMMANDS[name] = Command(name, help, run, add_arguments, model, json)
        return run
    return register


# -- model variants -----------------------------------------------------------

def _model_option(text: str) -> models.Model:
    """``--model NAME``: the registered variant (`models.get`)."""
    try:
        return models.get(text)
    except models.UnknownModelError as err:
        raise argparse.ArgumentTypeError(str(err)) from None


MODEL_HELP = ("model variant, one of " + ", ".join(models.names()) + " (wheelshimmy models "
              "describes them); default: the [model] table of --params, else the paper's; "
              "overrides the file's [model] table")

JSON_HELP = ("print the results as one JSON document on stdout (numbers as numbers, NaN and "
             "infinities as null with the reason under \"nulls\", units in \"units\"); notes "
             "and warnings stay on stderr, output files are written as without it")


def model_kwargs(model: models.Model | None) -> dict:
    """The keyword arguments that pass ``model`` to an analysis: ``{}`` for
    the paper's model (or None), else ``{"model": model}``."""
    if model is None or model.name == models.DEFAULT:
        return {}
    return {"model": model}


def _resolve_model(cmd: Command, args: argparse.Namespace, params: Parameters) -> Parameters:
    """``params`` with the model of ``--model`` (or the file's), which is
    set as ``args.model`` (a `Model`); `UsageError` for a command that
    computes the paper's model only and a file naming another."""
    if cmd.model == ANALYSIS and args.model is not None:
        params = params.replace(model=args.model.name)
    if cmd.model == PAPER_ONLY and params.model != models.DEFAULT:
        raise UsageError(f"{cmd.name} computes the paper's model only (the paper's figures and "
                         f"claims), but --params {args.params} names the model {params.model!r} "
                         "([model] table): give a file without it")
    args.model = models.get(params.model)
    if cmd.model == ANALYSIS:
        _note_model_parameters(params, args.model)
    return params


def _note_model_parameters(params: Parameters, model: models.Model) -> None:
    """`note` the values of the model options' parameters (`MODEL_PARAMETERS`)
    that differ from their defaults and that ``model`` does not read."""
    defaults = Parameters()
    unread = [name for name in MODEL_PARAMETERS if getattr(params, name) != getattr(defaults, name)
              and name not in model.full_model.PARAM_NAMES]
    if unread:
        given = ", ".join(f"{name} = {getattr(params, name):g}" for name in unread)
        laws = " and ".join(dict.fromkeys(" = ".join(MODEL_PARAMETERS[name]) for name in unread))
        note(f"{given} {'is' if len(unread) == 1 else 'are'} not used: the model {model.name!r} "
             f"does not read {'it' if len(unread) == 1 else 'them'} (the law {laws} does)")


# -- JSON ---------------------------------------------------------------------------

def print_json(args: argparse.Namespace, params: Parameters, results: dict, *,
               units: dict[str, str], reasons: dict[str, str] | None = None) -> None:
    """Print ``results`` (a dict) as one JSON document on stdout, with the
    command, the model (name, options) and the parameter set (name, tire,
    file) beside them, and ``units`` (key -> units of the quantities).

    numpy numbers and arrays, tuples, dataclasses, enums (their name),
    complex numbers (``{"real", "imag"}``) and paths become JSON; a NaN or an
    infinity becomes null and its path (``"E_i[3]"``) is listed under
    ``"nulls"`` with the reason: ``reasons[path]`` (paths without their list
    indices: ``"E_i"``, ``"runs.rate"``), else the reason of the nearest
    enclosing key given, else the value it stood for; a None whose path is
    in ``reasons`` is listed there too (a result that does not exist, and
    why)."""
    meta = {"command": " ".join(filter(None, (args.command, getattr(args, "quantity", None)))),
            "model": {"name": args.model.name, "options": dict(args.model.options),
                      "description": args.model.description},
            "parameters": {"name": params.label, "tire": params.tire_label,
                           "file": None if args.params is None else str(args.params)},
            "units": dict(units)}
    clash = sorted(set(meta) & set(results) | ({"nulls"} & set(results)))
    if clash:
        raise ValueError(f"results may not use the keys {clash} of print_json")
    nulls: dict[str, str] = {}
    body = _jsonable(results, "", nulls, reasons or {})
    document = {**meta, **body, "nulls": nulls}
    print(json.dumps(document, indent=2, allow_nan=False))


def _reason(path: str, reasons: dict[str, str], *, enclosing: bool) -> str | None:
    """The reason for a null at ``path``: ``reasons`` of the path with its
    list indices left out (``"runs.rate"`` for ``"runs[2].rate"``), or with
    ``enclosing`` of the nearest enclosing key given; None if none is."""
    here = re.sub(r"\[\d+\]", "", path)
    while here:
        if here in reasons:
            return reasons[here]
        if not enclosing:
            return None
        here = here.rpartition(".")[0]
    return None


def _jsonable(value, path: str, nulls: dict, reasons: dict):
    """``value`` as JSON-ready Python (see `print_json`)."""
    import numpy as np

    def child(key):
        return f"{path}.{key}" if path else str(key)

    if dataclasses.is_dataclass(value) and not isinstance(value, type):
        value = {f.name: getattr(value, f.name) for f in dataclasses.fields(value)}
    if isinstance(value, dict) or hasattr(value, "keys") and hasattr(value, "items"):
        return {str(k): _jsonable(v, child(k), nulls, reasons) for k, v in value.items()}
    if isinstance(value, np.ndarray):
        value = value.tolist()
    if isinstance(value, (list, tuple)):
        return [_jsonable(v, f"{path}[{i}]", nulls, reasons) for i, v in enumerate(value)]
    if isinstance(value, enum.Enum):
        return value.name.lower()
    if isinstance(value, (bool, np.bool_)):
        return bool(value)
    if isinstance(value, (int, np.integer)):
        return int(value)
    if isinstance(value, (complex, np.complexfloating)):
        return {"real": _jsonable(value.real, child("real"), nulls, reasons),
                "imag": _jsonable(value.imag, child("imag"), nulls, reasons)}
    if isinstance(value, (float, np.floating)):
        value = float(value)
        if not math.isfinite(value):
            nulls[path] = _reason(path, reasons, enclosing=True) or f"{value} (not a JSON number)"
            return None
        return value
    if isinstance(value, os.PathLike):
        return os.fspath(value)
    if value is None:
        reason = _reason(path, reasons, enclosing=False)
        if reason is not None:
            nulls[path] = reason
        return None
    if isinstance(value, str):
        return value
    raise TypeError(f"{path}: {type(value).__name__} has no JSON form")


# -- parsing: one-line errors, values that start with a minus ------------------

_VALUE_WITH_MINUS = re.compile(r"-(?:\.?\d|inf|nan)", re.IGNORECASE)
"""An argument that starts like a negative number (``-5``, ``-1e3``, ``-.5``,
``-100:3000``, ``-5,4``, ``-inf``) is a value, never an option: no option of
the command line starts with a minus and a digit."""


class _Parser(argparse.ArgumentParser):
    """An ArgumentParser whose usage errors are one line on stderr and which
    reads arguments that start like a negative number as values."""

    def __init__(self, *args, **kwargs):
        super().__init__(*args, **kwargs)
        self._negative_number_matcher = _VALUE_WITH_MINUS

    def error(self, message: str):
        missing = re.fullmatch(r"argument (\S+): expected one argument", message)
        if missing:
            option = missing.group(1).split("/")[-1]
            message += f" (a value that starts with '-' can be written {option}=VALUE)"
        self.exit(2, f"{self.prog}: error: {message} (see --help)\n")


def build_parser() -> argparse.ArgumentParser:
    """The parser with every registered command."""
    for module in COMMAND_MODULES:
        importlib.import_module(module)
    common = argparse.ArgumentParser(add_help=False)
    common.add_argument("--params", metavar="FILE.toml", type=Path,
                        help="parameter file (default: the paper's reference case)")
    parser = _Parser(prog=PROG, description="Aircraft nose-wheel shimmy (paper units: in, lb, s, rad).")
    subparsers = parser.add_subparsers(dest="command", metavar="COMMAND", required=True)
    for cmd in COMMANDS.values():
        sub = subparsers.add_parser(cmd.name, help=cmd.help, description=cmd.help, parents=[common])
        if cmd.model == ANALYSIS:
            sub.add_argument("--model", metavar="NAME", type=_model_option, help=MODEL_HELP)
        if cmd.json:
            sub.add_argument("--json", action="store_true", help=JSON_HELP)
        cmd.add_arguments(sub)
        sub.set_defaults(run=cmd.run)
    return parser


def _params_only() -> argparse.ArgumentParser:
    early = _Parser(prog=PROG, add_help=False)
    early.add_argument("--params", type=Path)
    return early


def load_parameters(path: Path | None) -> Parameters:
    """The parameters of ``--params``, or the paper's reference case."""
    return Parameters.paper() if path is None else Parameters.from_toml(path)


# -- messages -------------------------------------------------------------------

def number(value) -> str:
    """A number for a message as the user would write it (``-100.0``,
    ``1e+09``), never a numpy repr such as ``np.float64(-100.0)``."""
    try:
        return repr(float(value))
    except (TypeError, ValueError):
        return str(value)


_NOTES: list[str] = []
"""Lines `note` queued for stderr during the current command."""


def note(message: str) -> None:
    """Queue ``message`` as one ``wheelshimmy: note:`` line on stderr, printed
    after the command's output (dropped if it ends in a usage error)."""
    _NOTES.append(f"{PROG}: note: {' '.join(message.split())}")


PERFECT_WHEEL_UNUSED: tuple[str, ...] = ("beta", "e1", "e2", "e3", "delta_p", "a")
"""Fields that the perfect wheel's [B] (Eq. 24, the ``reduced_model`` of the
model of the parameters) does not read: the irregularities and the
acceleration (checked against its PARAM_NAMES in `note_unused`)."""


def note_unused(params: Parameters, what: str, swept: tuple[str, ...] = (), used: tuple[str, ...] = (),
                reason: str = "uses the perfect wheel's [B] (Eq. 24)") -> None:
    """`note` the nonzero values of ``params`` (and the ``swept`` fields) that
    [B] of Eq. 24 does not read, for a command ``what`` ("stability",
    "check", ...) that evaluates only [B]; ``used`` are fields the command
    reads elsewhere (e.g. e1 for the load of ``floquet``)."""
    reduced_model = models.get(params.model).reduced_model
    unused = [name for name in PERFECT_WHEEL_UNUSED
              if name not in reduced_model.PARAM_NAMES and name not in used]
    given = [f"{name} = {getattr(params, name):g} {FIELD_INFO[name].units}"
             for name in unused if getattr(params, name) != 0.0 and name not in swept]
    given += [f"--set {name}" for name in swept if name in unused]
    if given:
        note(f"{what} {reason}, so {', '.join(given)} "
             f"{'is' if len(given) == 1 else 'are'} not used "
             f"(the full model does: simulate, floquet --full-model)")


PLAUSIBLE: dict[str, tuple[float, float, str]] = {
    "V0": (0.0, 4000.0, "0-4000 in/s, about 0-100 m/s: nose-gear ground runs"),
    "N0": (100.0, 100000.0, "100-100000 lb: static nose-gear loads, light aircraft to wide-bodies"),
    "T": (0.0, 20.0, "0-20 in: the trail of castoring nose wheels"),
    "e1": (-1.0, 1.0, "|e1| <= 1 in: wheel imbalance offsets"),
    "e2": (-1.0, 1.0, "|e2| <= 1 in: wheel imbalance offsets"),
    "e3": (-0.5, 0.5, "|e3| <= 0.5 in: tire out-of-roundness"),
    "delta_p": (-3.0, 3.0, "|delta_p| <= 3 in: road waves a gear rolls over"),
}
"""Plausible ranges of a few key fields for real nose gears: field ->
(low, high, words).  A value outside is accepted by the model but warned
about.  (Kept here in the command-line layer; the parameter metadata of
`params.FIELD_INFO` may carry such "typical ranges" later, and this table
would then read them from there.)"""

_OPTION_FIELDS = {"V0": "V0", "T": "T", "trail": "T", "V_start": "V0", "V_end": "V0",
                  "speeds": "V0"}
"""Option destinations whose values are those of a `PLAUSIBLE` field."""


def _option_values(args: argparse.Namespace):
    """``(option, field, values)`` for the options that set a `PLAUSIBLE` field."""
    import numpy as np

    for dest, field in _OPTION_FIELDS.items():
        value = getattr(args, dest, None)
        if value is None:
            continue
        if dest == "speeds":
            value = value[:2]
        yield f"--{dest.replace('_', '-')}", field, np.atleast_1d(np.asarray(value, dtype=float))
    for name, values in getattr(args, "settings", None) or ():
        if name in PLAUSIBLE:
            yield f"--set {name}", name, np.atleast_1d(np.asarray(values, dtype=float))


def plausibility_warnings(args: argparse.Namespace, params: Parameters) -> list[str]:
    """One warning line for each option value or parameter-file value far
    outside any real nose gear (`PLAUSIBLE`)."""
    import numpy as np

    sources = list(_option_values(args))
    set_by_option = {field for _, field, _ in sources}
    if getattr(args, "params", None) is not None:
        sources += [(f"{name} of {args.params}", name, np.array([getattr(params, name)]))
                    for name in PLAUSIBLE if name not in set_by_option]
    lines = []
    for where, field, values in sources:
        low, high, words = PLAUSIBLE[field]
        values = values[np.isfinite(values)]
        if values.size == 0:
            continue
        worst = values.max() if values.max() > high else values.min()
        if low <= worst <= high:
            continue
        lines.append(f"{PROG}: warning: {where} = {float(worst):g} {FIELD_INFO[field].units} is far "
                     f"outside any real nose gear (plausible: {words}); the model accepts it")
    return lines


# -- output paths -----------------------------------------------------------------

def _check_parent(option: str, text: str, path: Path) -> None:
    parent = path.parent
    shown = os.path.dirname(text.rstrip(os.sep)) or "."
    if not parent.exists():
        raise UsageError(f"{option} {text}: the directory {shown} does not exist (create it first)")
    if not parent.is_dir():
        raise UsageError(f"{option} {text}: {shown} is not a directory")
    if not os.access(parent, os.W_OK | os.X_OK):
        raise UsageError(f"{option} {text}: the directory {shown} is not writable")


def output_file(option: str, path: str | os.PathLike) -> Path:
    """``path`` as a `Path` if a file can be written there, checked before
    anything is computed; else `UsageError` naming ``option`` and the path
    as given: its directory must exist (nothing is created) and be
    writable, and the path must not be a directory."""
    text = os.fspath(path)
    target = Path(text)
    if text.endswith(os.sep) or target.is_dir():
        raise UsageError(f"{option} {text}: is a directory, expected a file name")
    _check_parent(option, text, target)
    return target


def output_dir(option: str, path: str | os.PathLike) -> Path:
    """``path`` as a `Path` if it is a writable directory or can be created
    as one by making its last component only; else `UsageError` naming
    ``option`` and the path as given (nothing is created here)."""
    text = os.fspath(path)
    target = Path(text)
    if target.exists():
        if not target.is_dir():
            raise UsageError(f"{option} {text}: exists and is not a directory")
        if not os.access(target, os.W_OK | os.X_OK):
            raise UsageError(f"{option} {text}: the directory is not writable")
        return target
    _check_parent(option, text, target)
    return target


# -- numba's first compilation --------------------------------------------------

COMPILE_SECONDS: dict[str, int] = {
    "stability": 5, "check": 10, "simulate": 15, "floquet": 20, "floquet --full-model": 45,
    "longitudinal": 25, "sweep shimmy": 10, "sweep floquet": 20, "sweep orbit": 45,
    "figures": 60, "reproduce": 60,
}
"""About how long a command compiles its numba kernels on a cold cache (s,
on the project's 2-core machine when it is lightly loaded: measured for
stability, simulate and floquet, the others from the kernels they share
with those; several times longer when the machine is busy).  Later runs
load the cached kernels from disk; kernels that take a compiled function
as an argument are compiled again in every process."""


def _compile_key(args: argparse.Namespace) -> str:
    """The `COMPILE_SECONDS` key of a parsed command line."""
    key = " ".join(filter(None, (args.command, getattr(args, "quantity", None))))
    return f"{key} --full-model" if getattr(args, "full_model", False) else key


@contextmanager
def compile_notice(name: str):
    """While active, the first compilation numba really does (numba's
    ``numba:compile`` event, which a kernel loaded from the on-disk cache
    does not fire) prints one line on stderr saying so and about how long
    it may take (``COMPILE_SECONDS[name]``)."""
    from numba.core import event

    seconds = COMPILE_SECONDS.get(name)

    class Notice(event.Listener):
        shown = False

        def on_start(self, ev):
            if not self.shown:
                self.shown = True
                about = f"up to about {seconds} s" if seconds else "up to a minute"
                print(f"{PROG}: note: numba is compiling kernels ({about} on two cores; the "
                      f"kernels it caches load from disk on later runs)", file=sys.stderr, flush=True)

        def on_end(self, ev):
            pass

    with event.install_listener("numba:compile", Notice()):
        yield


# -- main -------------------------------------------------------------------------

EXIT_BROKEN_PIPE = 141
"""Exit status when the reader of stdout closed it (128 + SIGPIPE, as the shell's tools)."""


def main(argv: list[str] | None = None) -> int:
    """Run the command line; the exit status."""
    _NOTES.clear()
    parser = build_parser()
    # A bad --params file is reported first, even when other arguments of
    # the command are missing too.
    early, _ = _params_only().parse_known_args(argv)
    try:
        params = load_parameters(early.params)
    except ParameterError as err:
        return _fail(str(err))
    args = parser.parse_args(argv)
    warnings = plausibility_warnings(args, params)
    try:
        params = _resolve_model(COMMANDS[args.command], args, params)
        with compile_notice(_compile_key(args)):
            status = args.run(args, params)
        sys.stdout.flush()
    except BrokenPipeError:
        # The reader of stdout stopped (``wheelshimmy ... | head``): no error
        # message; stdout goes to devnull so that Python's own flush at exit
        # cannot fail again; the shell's status for SIGPIPE.
        os.dup2(os.open(os.devnull, os.O_WRONLY), sys.stdout.fileno())
        return EXIT_BROKEN_PIPE
    except (ParameterError, UsageError) as err:
        return _fail(str(err))
    except OSError as err:
        return _fail(f"{err.filename}: {err.strerror}" if err.filename else str(err))
    for line in warnings + _NOTES:
        print(line, file=sys.stderr)
    return status


def _fail(message: str) -> int:
    print(f"{PROG}: error: {' '.join(message.split())}", file=sys.stderr)
    return 2


# -- figures ------------------------------------------------------------------

def _out_argument(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("--out", metavar="DIR", type=Path, default=Path("figures"),
                        help="output directory (default: figures)")


def _figure_keys(text: str) -> list[str]:
    """``"9,10"`` -> ``["9", "10"]``."""
    keys = [key.strip() for key in text.split(",")]
    if not all(keys):
        raise argparse.ArgumentTypeError(f"{text!r} is not a comma-separated list of figure numbers")
    return keys


def _figures_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("--only", metavar="9,10,...", type=_figure_keys,
                        help="comma-separated figure numbers (default: all)")
    _out_argument(parser)


def _run_figures(keys: list[str], params: Parameters, out_dir: Path) -> int:
    out_dir = output_dir("--out", out_dir)
    if not FIGURES:
        print("no figures are registered yet: nothing to make")
        return 0
    unknown = [key for key in keys if key not in FIGURES]
    if unknown:
        raise UsageError(f"--only: unknown figure {unknown[0]!r} (known: {', '.join(FIGURES)})")
    for path in make_figures(keys, params, out_dir):
        print(path)
    return 0


@command("figures", "make some of the paper's figures", _figures_arguments)
def _figures(args: argparse.Namespace, params: Parameters) -> int:
    return _run_figures(args.only or list(FIGURES), params, args.out)


# -- params -------------------------------------------------------------------

def _params_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("--explain", action="store_true",
                        help="print every parameter's meaning, place in the paper, sign, units "
                             "(paper and SI), allowed and typical range, source")
    parser.add_argument("--units", choices=UNIT_SYSTEMS, default="paper",
                        help="units of the printed parameter file (default: paper; SI writes "
                             "units = \"SI\")")


@command("params", "print the resolved parameters (TOML, with the [model] table of a model "
         "other than the paper's) and the derived quantities", _params_arguments, model=ANALYSIS)
def _params(args: argparse.Namespace, params: Parameters) -> int:
    from .glossary import explain_text, params_text
    print(explain_text(params) if args.explain else params_text(params, args.units), end="")
    return 0


# -- models -------------------------------------------------------------------

@command("models", "list the registered model variants, one line each: the name and each "
         "option with its meaning", model=KEEPS, json=True)
def _models(args: argparse.Namespace, params: Parameters) -> int:
    variants = models.list()
    if args.json:
        print(json.dumps([{"name": m.name, "options": dict(m.options), "description": m.description}
                          for m in variants], indent=2))
    else:
        for model in variants:
            print(model.describe())
    return 0
