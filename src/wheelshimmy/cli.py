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
  how long it takes (`COMPILE_SECONDS`).
"""
from __future__ import annotations

import argparse
import importlib
import math
import os
import re
import sys
from contextlib import contextmanager
from dataclasses import dataclass
from pathlib import Path
from typing import Callable

from .figures import FIGURES, make_figures
from .params import FIELD_INFO, UNIT_SYSTEMS, Parameters, ParameterError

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


@dataclass(frozen=True)
class Command:
    """A subcommand: ``run(args, params)`` returns the exit status."""

    name: str
    help: str
    run: Callable[[argparse.Namespace, Parameters], int]
    add_arguments: Callable[[argparse.ArgumentParser], None]


COMMANDS: dict[str, Command] = {}


def _no_arguments(parser: argparse.ArgumentParser) -> None:
    """The `add_arguments` of a command without options of its own."""


def command(name: str, help: str,
            add_arguments: Callable[[argparse.ArgumentParser], None] = _no_arguments):
    """Decorator: register ``run(args, params) -> int`` as subcommand ``name``."""
    def register(run):
        if name in COMMANDS:
            raise ValueError(f"command {name!r} is registered twice")
        COMMANDS[name] = Command(name, help, run, add_arguments)
        return run
    return register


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
"""Fields that the perfect wheel's [B] (Eq. 24, `generated.reduced_model`)
does not read: the irregularities and the acceleration (checked against
its PARAM_NAMES in `note_unused`)."""


def note_unused(params: Parameters, what: str, swept: tuple[str, ...] = (), used: tuple[str, ...] = (),
                reason: str = "uses the perfect wheel's [B] (Eq. 24)") -> None:
    """`note` the nonzero values of ``params`` (and the ``swept`` fields) that
    [B] of Eq. 24 does not read, for a command ``what`` ("stability",
    "check", ...) that evaluates only [B]; ``used`` are fields the command
    reads elsewhere (e.g. e1 for the load of ``floquet``)."""
    from .generated import reduced_model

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


@command("params", "print the resolved parameters (TOML) and the derived quantities",
         _params_arguments)
def _params(args: argparse.Namespace, params: Parameters) -> int:
    from .glossary import explain_text, params_text
    print(explain_text(params) if args.explain else params_text(params, args.units), end="")
    return 0
