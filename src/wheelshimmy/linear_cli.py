"""The ``wheelshimmy stability`` command: the shimmy mode of [B] (Eq. 24)
at one operating point."""
from __future__ import annotations

import argparse

from .cli import UsageError, command
from .linear import shimmy_mode
from .params import Parameters


def _stability_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("--V0", type=float, metavar="IN_PER_S",
                        help="forward speed V0 (in/s, > 0; default: V0 of the parameters)")
    parser.add_argument("--T", type=float, metavar="IN",
                        help="trail T (in, Eq. 25; default: T of the parameters)")


@command("stability", "the shimmy mode E_r +- i omega_s of [B] (Eq. 24) at one speed and trail, "
         "and the verdict", _stability_arguments)
def _stability(args: argparse.Namespace, params: Parameters) -> int:
    V0 = params.V0 if args.V0 is None else args.V0
    T = params.T if args.T is None else args.T
    try:
        mode = shimmy_mode(params, V0, T)
    except ValueError as err:
        raise UsageError(str(err)) from None
    print(params.header)
    print(f"{params.perfect_case} at V0 = {mode.V0:g} in/s, T = {mode.T:g} in, N0 = {params.N0:g} lb")
    print(f"E_r     = {mode.E_r:.6g} 1/s")
    print(f"omega_s = {mode.omega_s:.6g} rad/s")
    print("eigenvalues of [B] (1/s):")
    for z in mode.eigenvalues:
        sign = "-" if z.imag < 0 else "+"
        print(f"  {z.real:.6g}" if z.imag == 0 else f"  {z.real:.6g} {sign} {abs(z.imag):.6g}j")
    verdict = "stable (E_r < 0: the shimmy decays)" if mode.stable else "unstable (E_r >= 0: the shimmy grows)"
    print(f"verdict: {verdict}")
    return 0
