"""The ``wheelshimmy stability`` command: the shimmy mode of [B] (Eq. 24)
at one operating point."""
from __future__ import annotations

import argparse

import numpy as np

from .cli import ANALYSIS, UsageError, command, model_kwargs, note_unused, print_json
from .linear import EigenstructureError, Instability, eigenstability, shimmy_mode
from .params import Parameters


def _stability_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("--V0", type=float, metavar="IN_PER_S",
                        help="forward speed V0 (in/s, > 0; default: V0 of the parameters)")
    parser.add_argument("--T", type=float, metavar="IN",
                        help="trail T (in, Eq. 25; default: T of the parameters)")


@command("stability", "the shimmy mode E_r +- i omega_s of [B] (Eq. 24) at one speed and trail, "
         "E_max of all its eigenvalues and the verdict", _stability_arguments, model=ANALYSIS,
         json=True)
def _stability(args: argparse.Namespace, params: Parameters) -> int:
    V0 = params.V0 if args.V0 is None else args.V0
    T = params.T if args.T is None else args.T
    model = model_kwargs(args.model)
    try:
        result = eigenstability(params, V0, T, **model)
        mode = shimmy_mode(params, V0, T, **model)
    except EigenstructureError:
        mode = None
    except ValueError as err:
        message = str(err)
        typed = [name for name in ("V0", "T") if getattr(args, name) is not None]
        if any(message.startswith(f"{name} = ") for name in typed):
            message = f"--{message}"              # the option the user typed
        raise UsageError(message) from None
    if args.json:
        eigenvalues = np.sort_complex(result.eigenvalues) if mode is None else mode.eigenvalues
        shimmy = None if mode is None else {"E_r_per_s": mode.E_r, "omega_s_rad_per_s": mode.omega_s}
        print_json(args, params, {
            "V0_in_per_s": result.V0, "T_in": result.T, "N0_lb": params.N0,
            "shimmy_mode": shimmy, "E_max_per_s": result.E_max,
            "eigenvalues_per_s": list(eigenvalues), "instability": result.instability,
            "stable": result.instability is Instability.NONE,
            "verdict": verdict(result.E_max, result.instability)},
            units={"V0_in_per_s": "in/s", "T_in": "in", "N0_lb": "lb", "E_r_per_s": "1/s",
                   "omega_s_rad_per_s": "rad/s", "E_max_per_s": "1/s", "eigenvalues_per_s": "1/s"},
            reasons={} if mode is not None else {
                "shimmy_mode": "[B] has not two real eigenvalues and one complex pair"})
        note_unused(params, "stability")
        return 0
    print(params.header)
    print(f"{params.perfect_case} at V0 = {result.V0:g} in/s, T = {result.T:g} in, N0 = {params.N0:g} lb")
    if mode is None:
        print("shimmy mode: none ([B] has not two real eigenvalues and one complex pair)")
        eigenvalues = np.sort_complex(result.eigenvalues)
    else:
        print(f"E_r     = {mode.E_r:.6g} 1/s")
        print(f"omega_s = {mode.omega_s:.6g} rad/s")
        eigenvalues = mode.eigenvalues
    print(f"E_max   = {result.E_max:.6g} 1/s (largest real part of all eigenvalues)")
    print("eigenvalues of [B] (1/s):")
    for z in eigenvalues:
        sign = "-" if z.imag < 0 else "+"
        print(f"  {z.real:.6g}" if z.imag == 0 else f"  {z.real:.6g} {sign} {abs(z.imag):.6g}j")
    print(f"verdict: {verdict(result.E_max, result.instability)}")
    note_unused(params, "stability")
    return 0


def verdict(E_max: float, instability: Instability) -> str:
    """The stability verdict from E_max (1/s) and the unstable mode."""
    if instability is Instability.NONE:
        return "stable (E_max < 0: every mode decays)"
    if instability is Instability.SHIMMY:
        return "unstable: shimmy oscillation (E_max >= 0 is the shimmy pair's: the shimmy grows)"
    return (f"unstable: static divergence (a real eigenvalue {E_max:.6g} 1/s >= 0: the wheel "
            "turns away without oscillating)")
