"""The ``wheelshimmy floquet`` command: Floquet exponents (Eq. 31) of the
shimmy equation (Eq. 24) with an oscillating normal load at one point, or
(``--full-model``) of the full model along the rolling orbit of a wheel with
the irregularities e1, e3 of the parameters (`orbit`)."""
from __future__ import annotations

import argparse
import math
import sys

from .cli import ANALYSIS, UsageError, command, model_kwargs, note_unused, number, print_json
from .floquet import CASE_DESCRIPTIONS, CASES, FloquetResult, LiouvilleError, shimmy_exponents
from .linear import shimmy_mode
from .loads import normal_load
from .params import FIELD_INFO, Parameters
from .validity import mu1_note

LOAD_SOURCES = {"imbalance": ("e1", "e2"), "out_of_round": ("e3",), "road": ("delta_p",)}
"""The sources of `loads.normal_load` and the fields that set their amplitude."""


def _floquet_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("--V0", type=float, metavar="IN_PER_S",
                        help="forward speed V0 (in/s, > 0; default: V0 of the parameters)")
    parser.add_argument("--T", type=float, metavar="IN",
                        help="trail T (in, Eq. 25; default: T of the parameters)")
    parser.add_argument("--full-model", action="store_true",
                        help="the full model instead of Eq. 24: Floquet exponents of its lateral "
                             "variational equation along the periodic rolling orbit of the wheel "
                             "with the imbalance e1 / out-of-round e3 of --params (no --delta-N, "
                             "--omega, --omega-ratio, --case)")
    parser.add_argument("--delta-N", type=float, default=None, metavar="LB",
                        help="amplitude delta_N of N(t) = N0 + delta_N cos(omega t) (lb, Eq. 30; "
                             "default 0: the reference case)")
    frequency = parser.add_mutually_exclusive_group()
    frequency.add_argument("--omega", type=float, metavar="RAD_PER_S",
                           help="frequency omega of the load oscillation (rad/s, > 0)")
    frequency.add_argument("--omega-ratio", type=float, metavar="R",
                           help="omega as a multiple of the shimmy frequency omega_s(V0, T) "
                                "(default 2: the parametric resonance)")
    parser.add_argument("--case", default=None, choices=tuple(CASES),
                        help="tire-constant assumptions of Fig. 14 (default A: Table 2)")
    parser.add_argument("--e-tol", type=float, default=1e-6, metavar="PER_S",
                        help="accuracy of E_max by step doubling (1/s, default 1e-6)")


def _format_rate(value: float) -> str:
    return "-inf (underflowed)" if value == -math.inf else f"{value:.6g}"


@command("floquet", "Floquet growth-decay rates E_i (Eq. 31) of Eq. 24 with the normal load "
         "N(t) = N0 + delta_N cos(omega t), and the verdict", _floquet_arguments, model=ANALYSIS,
         json=True)
def _floquet(args: argparse.Namespace, params: Parameters) -> int:
    V0 = params.V0 if args.V0 is None else args.V0
    T = params.T if args.T is None else args.T
    if not (args.e_tol > 0 and math.isfinite(args.e_tol)):
        raise UsageError(f"--e-tol = {number(args.e_tol)} is out of range: must be > 0 (1/s)")
    try:
        mode = shimmy_mode(params, V0, T, **model_kwargs(args.model))
    except ValueError as err:
        raise UsageError(str(err)) from None
    if args.full_model:
        return _full_model(args, params.replace(V0=V0, T=T), mode)
    if args.delta_N is not None and not math.isfinite(args.delta_N):
        raise UsageError(f"--delta-N = {number(args.delta_N)} is not finite (lb)")
    load = None if args.delta_N is not None else _load_of_irregularities(args, params, V0)
    if load is not None:
        delta_N, omega, described = load
        note_unused(params, "floquet", used=("e1", "e2", "e3", "delta_p"),
                    reason="uses Eq. 24 with the load of the irregularities")
    else:
        delta_N, omega = args.delta_N or 0.0, _omega(args, mode)
        note_unused(params, "floquet", reason="uses Eq. 24 with the load of --delta-N (default 0)")
    try:
        result = shimmy_exponents(params, V0, T, delta_N, omega, args.case or "A",
                                  e_tol=args.e_tol, **model_kwargs(args.model))
    except (LiouvilleError, RuntimeError, FloatingPointError) as err:
        return _failed(err)
    if args.json:
        print_json(args, params, {
            "system": "Eq. 24 with N(t) = N0 + delta_N cos(omega t)",
            "case": result.case, "case_description": CASE_DESCRIPTIONS[result.case],
            "load_from": "the irregularities of --params" if load is not None else "--delta-N",
            "irregularities": described if load is not None else None,
            "V0_in_per_s": result.V0, "T_in": result.T, "N0_lb": result.N0,
            "delta_N_lb": result.delta_N, "omega_rad_per_s": result.omega,
            "omega_over_omega_s": result.omega / mode.omega_s, "period_s": result.period,
            **_rates(result.floquet, result.e_change, mode),
            "mu1_sign_change_N_lb": result.mu1_zero},
            units=JSON_UNITS, reasons=_reasons(load is None))
        return 0
    print(params.header)
    if load is not None:
        print(f"load from the irregularities of --params: {described} -> delta_N = {delta_N:.6g} lb "
              f"at omega = {omega:.6g} rad/s (loads.normal_load, Eqs. 28-30; give --delta-N to set "
              f"the load yourself)")
    print(f"Eq. 24 with N(t) = N0 + delta_N cos(omega t), case {result.case} "
          f"({CASE_DESCRIPTIONS[result.case]})")
    print(f"V0 = {result.V0:g} in/s, T = {result.T:g} in, N0 = {result.N0:g} lb, "
          f"delta_N = {result.delta_N:g} lb (delta_N/N0 = {result.delta_N / result.N0:.4g})")
    print(f"omega = {result.omega:.6g} rad/s (omega/omega_s = {result.omega / mode.omega_s:.6g}), "
          f"period P = {result.period:.6g} s")
    _print_rates(result.floquet, result.e_change, "delta_N = 0", mode, params.perfect_case)
    _print_mu1_note(result.mu1_zero, result.N0 - abs(result.delta_N))
    return 0


def _omega(args: argparse.Namespace, mode) -> float:
    """omega of --omega, or --omega-ratio (default 2) times omega_s."""
    if args.omega is not None:
        if not (math.isfinite(args.omega) and args.omega > 0):
            raise UsageError(f"--omega = {number(args.omega)} is out of range: must be a finite "
                             "frequency > 0 (rad/s)")
        return args.omega
    omega = (2.0 if args.omega_ratio is None else args.omega_ratio) * mode.omega_s
    if not omega > 0:
        raise UsageError(f"--omega-ratio = {number(args.omega_ratio)} is out of range: must be > 0")
    return omega


def _load_of_irregularities(args: argparse.Namespace, params: Parameters, V0: float):
    """``(delta_N, omega, words)`` of the normal-load oscillation that the
    irregularities of ``params`` cause at V0 (`loads.normal_load`), or None
    for a perfect wheel on a flat road.  The wheel's sources (e1, e2, e3)
    share the frequency omega_c = V0/R_e and their phases are measured from
    the same wheel angle, so they add as phasors; a road wave together with
    them has no single frequency and is refused."""
    present = [source for source, names in LOAD_SOURCES.items()
               if any(getattr(params, name) != 0.0 for name in names)]
    if not present:
        return None
    given = [f"--{flag}" for flag, value in (("omega", args.omega), ("omega-ratio", args.omega_ratio))
             if value is not None]
    words = ", ".join(f"{name} = {getattr(params, name):g} {FIELD_INFO[name].units}"
                      for source in present for name in LOAD_SOURCES[source]
                      if getattr(params, name) != 0.0)
    if given:
        raise UsageError(f"{given[0]}: the load's frequency follows from the irregularities of "
                         f"--params ({words}); give --delta-N too to set the load yourself")
    if "road" in present and len(present) > 1:
        raise UsageError(f"--params: the road wave and the wheel's irregularities ({words}) load the "
                         "tire at different frequencies, but N(t) of Eq. 31 has one: give --delta-N "
                         "and --omega, or keep one source")
    wheel = params.replace(V0=V0)
    loads = [normal_load(wheel, source, **model_kwargs(args.model)) for source in present]
    phasor = sum(load.delta_N * complex(math.cos(load.phase), math.sin(load.phase)) for load in loads)
    return abs(phasor), loads[0].omega, words


def _failed(err: Exception) -> int:
    """One line on stderr for a computation that failed; status 1.  The
    library's advice to raise n_steps becomes the option this command has."""
    message = " ".join(str(err).split()).replace(
        "; increase n_steps", "; a smaller --e-tol takes more Magnus steps per period")
    print(f"wheelshimmy: error: {message}", file=sys.stderr)
    return 1


def _print_mu1_note(mu1_zero: float, N_min: float) -> None:
    """Say so when mu1 (Eq. 22) changes sign on the load cycle (allowed)."""
    note = mu1_note(mu1_zero, N_min)
    if note:
        print(note)


JSON_UNITS = {"V0_in_per_s": "in/s", "T_in": "in", "N0_lb": "lb", "delta_N_lb": "lb",
              "omega_rad_per_s": "rad/s", "omega_over_omega_s": "1", "period_s": "s",
              "E_max_per_s": "1/s", "E_i_per_s": "1/s", "exponent_floor_per_s": "1/s",
              "liouville_error": "1 (relative)", "E_max_change_per_s": "1/s",
              "E_r_per_s": "1/s", "omega_s_rad_per_s": "rad/s", "mu1_sign_change_N_lb": "lb",
              "orbit.N_min_lb": "lb", "orbit.N_max_lb": "lb", "orbit.F_x_lb": "lb",
              "orbit.omega_c_rad_per_s": "rad/s", "orbit.period_s": "s", "e1_in": "in", "e3_in": "in"}
"""The units of the keys of ``floquet --json`` (dotted: a key inside a key)."""


def _reasons(by_hand: bool) -> dict[str, str]:
    """The reasons of the nulls ``floquet --json`` may hold."""
    reasons = {"E_i_per_s": "-inf: the multiplier underflowed (a fast, well-damped mode; rates "
                            "below exponent_floor_per_s are round-off anyway)",
               "mu1_sign_change_N_lb": "mu1 (Eq. 22) keeps its sign over the load cycle"}
    if by_hand:
        reasons["irregularities"] = "the load is that of --delta-N (default 0)"
    return reasons


def _rates(floquet: FloquetResult, change: float, mode) -> dict:
    """The rates, their checks, the perfect wheel's rates and the verdict (JSON)."""
    return {"E_max_per_s": floquet.e_max, "E_i_per_s": list(floquet.exponents),
            "exponent_floor_per_s": floquet.exponent_floor,
            "liouville_error": floquet.liouville_error,
            "magnus_steps_per_period": floquet.n_steps, "E_max_change_per_s": change,
            "perfect_wheel": {"E_r_per_s": mode.E_r, "omega_s_rad_per_s": mode.omega_s,
                              "E_max_per_s": mode.E_max},
            "stable": bool(floquet.e_max < 0),
            "verdict": "stable (E_max < 0: the shimmy decays)" if floquet.e_max < 0
            else "unstable (E_max >= 0: the shimmy grows)"}


def _print_rates(floquet: FloquetResult, change: float, reference: str, mode, case: str) -> None:
    """The rates, their checks, the perfect wheel's rates (``case``: the
    words for it, `Parameters.perfect_case`) and the verdict."""
    print(f"E_max = {floquet.e_max:.6g} 1/s")
    print("E_i (1/s): " + ", ".join(_format_rate(e) for e in floquet.exponents))
    print(f"  (rates below {floquet.exponent_floor:.4g} 1/s are round-off of "
          f"fast, well-damped modes, not their true values)")
    print(f"Liouville error = {floquet.liouville_error:.3g} (relative; tolerance 1e-8)")
    print(f"Magnus steps per period = {floquet.n_steps} "
          f"(E_max changed by {change:.2g} 1/s on the last doubling)")
    print(f"{case} ({reference}): E_r = {mode.E_r:.6g} 1/s, "
          f"omega_s = {mode.omega_s:.6g} rad/s, E_max = {mode.E_max:.6g} 1/s")
    verdict = ("stable (E_max < 0: the shimmy decays)" if floquet.e_max < 0
               else "unstable (E_max >= 0: the shimmy grows)")
    print(f"verdict: {verdict}")


def _full_model(args: argparse.Namespace, wheel: Parameters, mode) -> int:
    """``--full-model``: `orbit.orbit_exponents` at (V0, T) of ``wheel``."""
    from .orbit import orbit_exponents

    given = [flag for flag, value in (("--delta-N", args.delta_N), ("--omega", args.omega),
                                      ("--omega-ratio", args.omega_ratio), ("--case", args.case))
             if value is not None]
    if given:
        raise UsageError(f"{', '.join(given)} cannot be combined with --full-model (the load "
                         "follows from the irregularities e1, e3 of --params)")
    try:
        result = orbit_exponents(wheel, e_tol=args.e_tol, **model_kwargs(args.model))
    except (LiouvilleError, RuntimeError, FloatingPointError) as err:
        return _failed(err)
    orbit, floquet = result.orbit, result.floquet
    N = orbit.N[:-1]
    if args.json:
        print_json(args, wheel, {
            "system": "full model (Eq. 21) along its rolling orbit",
            "V0_in_per_s": wheel.V0, "T_in": wheel.T, "N0_lb": wheel.N0,
            "e1_in": wheel.e1, "e3_in": wheel.e3,
            "orbit": {"period_s": orbit.period, "omega_c_rad_per_s": 2.0 * math.pi / orbit.period,
                      "omega_c_over_omega_s": 2.0 * math.pi / orbit.period / mode.omega_s,
                      "N_min_lb": N.min(), "N_max_lb": N.max(), "F_x_lb": orbit.F_x},
            **_rates(floquet, result.change, mode),
            "mu1_sign_change_N_lb": orbit.mu1_zero},
            units=JSON_UNITS, reasons=_reasons(False))
        return 0
    print(wheel.header)
    print(f"full model (Eq. 21) along its rolling orbit: e1 = {wheel.e1:g} in, "
          f"e3 = {wheel.e3:g} in")
    print(f"V0 = {wheel.V0:g} in/s, T = {wheel.T:g} in, period P = {orbit.period:.6g} s "
          f"(one wheel revolution, omega_c = {2.0 * math.pi / orbit.period:.6g} rad/s = "
          f"{2.0 * math.pi / orbit.period / mode.omega_s:.6g} omega_s)")
    print(f"normal load on the orbit: {N.min():.6g} to {N.max():.6g} lb "
          f"(N0 = {wheel.N0:g} lb); F_x holding the spin = {orbit.F_x:.6g} lb")
    _print_rates(floquet, result.change, "Eq. 24, perfect wheel", mode, wheel.perfect_case)
    _print_mu1_note(orbit.mu1_zero, float(N.min()))
    return 0
