"""The ``wheelshimmy`` command line.

Every command takes ``--params FILE.toml`` (default: `Parameters.paper`).
Bad input -- a parameter file, a value, an argument -- ends with exit
status 2 and one line on stderr naming what is wrong, never a traceback.

Commands are registered with the `command` decorator; a module that defines
more of them is listed in `COMMAND_MODULES` so it is imported before the
arguments are parsed.
"""
from __future__ import annotations

import argparse
import importlib
import sys
from dataclasses import dataclass
from pathlib import Path
from typing import Callable

from .figures import FIGURES, make_figures
from .params import UNIT_SYSTEMS, Parameters, ParameterError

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


class _Parser(argparse.ArgumentParser):
    """An ArgumentParser whose usage errors are one line on stderr."""

    def error(self, message: str):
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
    early = argparse.ArgumentParser(add_help=False)
    early.add_argument("--params", type=Path)
    return early


def load_parameters(path: Path | None) -> Parameters:
    """The parameters of ``--params``, or the paper's reference case."""
    return Parameters.paper() if path is None else Parameters.from_toml(path)


def main(argv: list[str] | None = None) -> int:
    """Run the command line; the exit status."""
    parser = build_parser()
    # A bad --params file is reported first, even when other arguments of
    # the command are missing too.
    early, _ = _params_only().parse_known_args(argv)
    try:
        params = load_parameters(early.params)
    except ParameterError as err:
        return _fail(str(err))
    args = parser.parse_args(argv)
    try:
        return args.run(args, params)
    except (ParameterError, UsageError) as err:
        return _fail(str(err))
    except OSError as err:
        return _fail(f"{err.filename}: {err.strerror}" if err.filename else str(err))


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
