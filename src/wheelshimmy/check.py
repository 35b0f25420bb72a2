"""``wheelshimmy check``: a design check of a gear over its operating speeds.

For the reference case (perfect wheel, flat road, [B] of Eq. 24 at the mean
load N0) at the operating trail T, over a speed range V0 in [low, high]:

* the resonance speeds: omega_c = omega_s (Eq. 27, wobble of an out-of-true
  wheel), omega_c = 2 omega_s (parametric resonance of an unbalanced wheel
  or an out-of-round tire, Fig. 15), both `linear.resonance_speed` with
  omega_c = V0/R_e (Eq. 26), and, for a road of wavelength lam,
  omega_r = 2 pi V0/lam = 2 omega_s (the road's parametric resonance);
* the smallest stability margin: the largest E_max over the range (1/s,
  E_max the largest real part of all eigenvalues of [B]; > 0 means a mode
  grows somewhere) and where, and the unstable speed intervals with the
  unstable mode (shimmy oscillation or static divergence);
* the smallest steering damper C_D (in lb s) that makes the reference case
  stable over the whole range with the margin max E_max <= -margin.

The speed grid is ``points`` equally spaced speeds from low to high; V0 = 0
itself is left out, because [B] is singular there (C1 of Eq. 22 vanishes
with the speed at N0 = N_ref and Eq. 20 divides by it): a range starting at
0 is evaluated from its second grid point.  Maxima found on the grid are
refined by a bounded scalar search between the neighbouring grid points,
sign changes by Brent's method, both on `linear.eigenstability`.  Every
speed must lie in the validity domain (C1 of Eq. 22 > 0 there:
`validity.check_speeds`).  [B] is that of the model variant ``model``
(`wheelshimmy.models`; None: ``params.model``, the paper's by default) in every function below.

The damper is found by doubling C_D from 1 in lb s until the margin holds,
then by bisection (relative tolerance 1e-5); the value reported is rounded
up to four significant digits and checked again.  Bisection assumes max
E_max falls as C_D grows, which holds for the paper's gear between 0 and the
damping that makes a real eigenvalue the rightmost; beyond it more damping
slows that mode towards 0 and no damper gives the margin.
"""
from __future__ import annotations

import argparse
import json
import math
from dataclasses import asdict, dataclass

import numpy as np
from scipy.optimize import brentq, minimize_scalar

from .cli import ANALYSIS, UsageError, command, model_kwargs, note_unused, number, print_json
from .linear import (EigenstructureError, Instability, NoResonanceError, eigenstability,
                     resonance_speed, shimmy_mode, stability_map)
from . import models
from .params import Parameters
from .validity import check_speeds

DEFAULT_MARGIN = 0.5
"""Required stability margin (1/s): max E_max <= -DEFAULT_MARGIN over the range."""
DEFAULT_POINTS = 601
"""Speeds in the grid (601 over 0-3000 in/s: a step of 5 in/s)."""
_C_D_LIMIT = 1e6
_C_D_RTOL = 1e-5


@dataclass(frozen=True)
class Resonance:
    """A resonance speed: the ``source``, its ``condition``, ``V0`` (in/s;
    None when the range has none) and E_r (1/s) of the reference case there."""

    source: str
    condition: str
    V0: float | None
    E_r: float | None


@dataclass(frozen=True)
class Margin:
    """The smallest stability margin over the range: ``max_E_max`` (1/s),
    the largest E_max, at ``V0`` (in/s); ``unstable`` lists the (from, to,
    modes) speed intervals (in/s) with E_max > 0 and the unstable modes in
    them ("shimmy oscillation", "static divergence")."""

    max_E_max: float
    V0: float
    stable: bool
    unstable: list


@dataclass(frozen=True)
class Damper:
    """The smallest steering damper with max E_max <= -margin over the range:
    ``C_D`` (in lb s; None if there is none up to 1e6), and max E_max (1/s)
    with that damper and where (in/s); ``note`` explains a missing value."""

    margin: float
    C_D: float | None
    max_E_max: float | None
    V0: float | None
    note: str = ""


@dataclass(frozen=True)
class DesignCheck:
    """The result of `design_check` (units: in, lb, s)."""

    T: float
    N0: float
    R_e: float
    speed_range: tuple
    speeds_evaluated: tuple
    C_D: float
    resonances: list
    margin: Margin
    damper: Damper
    parameter_set: str = ""      # `Parameters.header`: the set's name and its tire
    case: str = "reference case"  # `Parameters.perfect_case`: the words for the perfect wheel
    model: str = models.DEFAULT  # the model variant's name (`wheelshimmy.models`)

    def to_json(self) -> str:
        """The check as a JSON document."""
        return json.dumps(asdict(self), indent=2) + "\n"


def speed_grid(low: float, high: float, points: int = DEFAULT_POINTS) -> np.ndarray:
    """``points`` equally spaced speeds from ``low`` to ``high`` (in/s),
    without V0 = 0 (see the module docstring).  ValueError for a bad range."""
    low, high = float(low), float(high)
    if not (math.isfinite(low) and math.isfinite(high)):
        raise ValueError(f"the speed range {low!r}:{high!r} in/s is not finite")
    if low < 0:
        raise ValueError(f"the speed range starts at {low!r} in/s: must be >= 0")
    if not low < high:
        raise ValueError(f"the speed range {low!r}:{high!r} in/s is empty: must have LOW < HIGH")
    if points < 2:
        raise ValueError(f"{points} speeds: need at least 2")
    if low == 0 and points < 3:
        raise ValueError(f"{points} speeds from V0 = 0 leave one speed once V0 = 0 is left out "
                         f"([B] is singular there): give N >= 3")
    grid = np.linspace(low, high, points)
    return grid[1:] if low == 0 else grid


def road_resonance_speed(params: Parameters, T: float, lam: float,
                         V0_range: tuple[float, float] = (50.0, 3000.0), points: int = 256, *,
                         model=None) -> float:
    """The lowest speed V0 (in/s) in ``V0_range`` at which a road of
    wavelength ``lam`` (in) oscillates the load at twice the shimmy
    frequency: omega_r = 2 pi V0/lam = 2 omega_s(V0, T) (Section 3, after
    Fig. 17), at trail T (in) and the mean load ``params.N0``.

    Scanned at ``points`` speeds for the first sign change, refined by
    Brent's method on `linear.shimmy_mode`; `linear.NoResonanceError` when
    the range has no root.
    """
    lam = float(lam)
    if not (math.isfinite(lam) and lam > 0):
        raise ValueError(f"lam = {lam!r} in is out of range: the road wavelength must be > 0")
    low, high = V0_range
    speeds = np.linspace(low, high, points)
    omega_s = stability_map(params, speeds, [T], model=model)["omega_s"].values[0]
    mismatch = 2 * math.pi * speeds / lam - 2 * omega_s
    crossings = np.nonzero(np.sign(mismatch[:-1]) * np.sign(mismatch[1:]) <= 0)[0]
    if crossings.size == 0:
        raise NoResonanceError(
            f"T = {T!r} in, lam = {lam!r} in: 2 pi V0/lam = 2 omega_s has no root for V0 in "
            f"[{low!r}, {high!r}] in/s")
    k = crossings[0]
    if mismatch[k] == 0:
        return float(speeds[k])
    return float(brentq(
        lambda V0: 2 * math.pi * V0 / lam - 2 * shimmy_mode(params, V0, T, model=model).omega_s,
        speeds[k], speeds[k + 1], xtol=1e-10, rtol=1e-14))


def _E_max(params: Parameters, V0: float, T: float, model) -> float:
    return eigenstability(params, V0, T, model=model).E_max


def largest_growth_rate(params: Parameters, speeds: np.ndarray, T: float, *,
                        model=None) -> tuple[float, float, np.ndarray]:
    """The largest E_max (1/s, the largest real part of all eigenvalues of
    [B]) of the reference case over ``speeds`` (in/s) at trail T (in) and
    the speed (in/s) where it is, refined between the grid neighbours of the
    grid maximum; and E_max on the grid."""
    E_max = stability_map(params, speeds, [T], model=model)["E_max"].values[0]
    k = int(np.argmax(E_max))
    best_V, best_E = float(speeds[k]), float(E_max[k])
    low, high = speeds[max(k - 1, 0)], speeds[min(k + 1, speeds.size - 1)]
    if high > low:
        found = minimize_scalar(lambda V0: -_E_max(params, V0, T, model), bounds=(low, high),
                                method="bounded", options={"xatol": 1e-6 * high})
        if -found.fun > best_E:
            best_V, best_E = float(found.x), float(-found.fun)
    return best_E, best_V, E_max


def stability_margin(params: Parameters, speeds: np.ndarray, T: float, *, model=None) -> Margin:
    """The smallest stability margin over ``speeds`` (in/s) at trail T (in):
    `largest_growth_rate` and the unstable intervals (ends by Brent's method
    on E_max), each with the unstable modes on its grid points."""
    max_E, V_max, E_max = largest_growth_rate(params, speeds, T, model=model)
    modes = stability_map(params, speeds, [T], model=model)["instability"].values[0]
    edges = []
    for k in np.nonzero(np.sign(E_max[:-1]) != np.sign(E_max[1:]))[0]:
        if E_max[k] == 0 or E_max[k + 1] == 0:
            edges.append(float(speeds[k] if E_max[k] == 0 else speeds[k + 1]))
        else:
            edges.append(float(brentq(lambda V0: _E_max(params, V0, T, model), speeds[k],
                                      speeds[k + 1], xtol=1e-8)))
    intervals, start = [], float(speeds[0]) if E_max[0] > 0 else None
    for edge in edges:
        if start is None:
            start = edge
        else:
            intervals.append((start, edge))
            start = None
    if start is not None:
        intervals.append((start, float(speeds[-1])))
    unstable = []
    for a, b in intervals:
        inside = modes[(speeds >= a) & (speeds <= b)]
        names = [m.description.split(" (")[0] for m in (Instability.SHIMMY, Instability.DIVERGENCE)
                 if (inside == m).any()]
        unstable.append((a, b, ", ".join(names) or "shimmy oscillation"))
    return Margin(max_E_max=max_E, V0=V_max, stable=max_E < 0, unstable=unstable)


def _round_up(value: float, digits: int = 4) -> float:
    """``value`` rounded up to ``digits`` significant digits."""
    if value <= 0:
        return 0.0
    rounded = float(f"{value:.{digits}g}")
    if rounded < value:
        step = 10.0 ** (math.floor(math.log10(value)) - digits + 1)
        rounded = float(f"{rounded + step:.{digits}g}")
    return rounded


def smallest_damper(params: Parameters, speeds: np.ndarray, T: float,
                    margin: float = DEFAULT_MARGIN, *, model=None) -> Damper:
    """The smallest steering damper C_D (in lb s) for which the reference
    case has max E_r <= -margin (1/s) over ``speeds`` (in/s) at trail T (in)
    (see the module docstring for the search), E_max from all eigenvalues."""
    def excess(C_D: float) -> float:
        return largest_growth_rate(params.replace(C_D=C_D), speeds, T, model=model)[0] + margin

    def result(C_D: float) -> Damper:
        max_E, V0, _ = largest_growth_rate(params.replace(C_D=C_D), speeds, T, model=model)
        return Damper(margin, C_D, max_E, V0)

    if excess(0.0) <= 0:
        return result(0.0)
    low, high = 0.0, 1.0
    while excess(high) > 0:
        low, high = high, 2.0 * high
        if high > _C_D_LIMIT:
            return Damper(margin, None, None, None,
                          f"no C_D up to {_C_D_LIMIT:g} in lb s gives the margin")
    while high - low > _C_D_RTOL * high:
        middle = 0.5 * (low + high)
        low, high = (low, middle) if excess(middle) <= 0 else (middle, high)
    rounded = _round_up(high)
    return result(rounded if excess(rounded) <= 0 else high)


def design_check(params: Parameters, speed_range: tuple[float, float] = (0.0, 3000.0), *,
                 points: int = DEFAULT_POINTS, trail: float | None = None,
                 road_wavelength: float | None = None,
                 margin: float = DEFAULT_MARGIN, model=None) -> DesignCheck:
    """The design check of the gear ``params`` over ``speed_range`` (in/s) at
    trail ``trail`` (in, default ``params.T``): resonance speeds, the
    smallest stability margin and the smallest damper (module docstring).
    The road resonance is included when ``road_wavelength`` (in) is given,
    or when ``params.delta_p`` is not zero (then with ``params.lam``).
    ``model``: the variant whose [B] is checked (None: ``params.model``, the paper's by default)."""
    model = models.resolve(model, params)
    T = params.T if trail is None else float(trail)
    if not math.isfinite(T):
        raise ValueError(f"trail T = {T!r} in is not finite")
    margin = float(margin)
    if not (math.isfinite(margin) and margin >= 0):
        raise ValueError(f"margin = {margin!r} 1/s is out of range: must be a finite number >= 0")
    speeds = speed_grid(*speed_range, points)
    window = (float(speeds[0]), float(speeds[-1]))
    check_speeds(params, *window, "speed_range")

    def at(V0):
        return None if V0 is None else shimmy_mode(params, V0, T, model=model).E_r

    def wheel(harmonic):
        try:
            return resonance_speed(params, T, harmonic, window, model=model)
        except (NoResonanceError, EigenstructureError):
            return None

    first, second = wheel(1), wheel(2)
    resonances = [Resonance("wobble (out-of-true wheel)", "omega_c = omega_s", first, at(first)),
                  Resonance("imbalance", "omega_c = 2 omega_s", second, at(second)),
                  Resonance("out-of-round tire", "omega_c = 2 omega_s", second, at(second))]
    lam = road_wavelength if road_wavelength is not None else (params.lam if params.delta_p else None)
    if lam is not None:
        try:
            road = road_resonance_speed(params, T, lam, window, model=model)
        except (NoResonanceError, EigenstructureError):
            road = None
        resonances.append(Resonance(f"road (lam = {lam:g} in)", "2 pi V0/lam = 2 omega_s", road, at(road)))
    return DesignCheck(T=T, N0=params.N0, R_e=params.R_e, speed_range=tuple(map(float, speed_range)),
                       speeds_evaluated=(window[0], window[1], int(speeds.size)), C_D=params.C_D,
                       resonances=resonances, margin=stability_margin(params, speeds, T, model=model),
                       damper=smallest_damper(params, speeds, T, margin, model=model),
                       parameter_set=params.header, case=params.perfect_case, model=model.name)


def format_check(result: DesignCheck) -> str:
    """The check as a table for the terminal."""
    low, high, n = result.speeds_evaluated
    case = ("reference case (perfect wheel, flat road, [B] of Eq. 24)" if result.case == "reference case"
            else "perfect wheel, flat road ([B] of Eq. 24)")
    lines = [f"design check, {result.parameter_set}",
             f"{case}, "
             f"N0 = {result.N0:g} lb, trail T = {result.T:g} in, C_D = {result.C_D:g} in lb s",
             f"speeds {result.speed_range[0]:g}-{result.speed_range[1]:g} in/s: {n} points from "
             f"{low:g} to {high:g} in/s" + (" (V0 = 0 excluded: [B] is singular there)"
                                             if result.speed_range[0] == 0 else ""),
             "", f"{'resonance':<28} {'condition':<26} {'V0 (in/s)':>10} {'E_r (1/s)':>10}"]
    for r in result.resonances:
        V0 = f"{r.V0:10.2f}" if r.V0 is not None else f"{'none':>10}"
        E_r = f"{r.E_r:10.3f}" if r.E_r is not None else f"{'':>10}"
        lines.append(f"{r.source:<28} {r.condition:<26} {V0} {E_r}")
    lines.append(f"(omega_c = V0/R_e, R_e = {result.R_e:.4f} in)")
    m = result.margin
    lines += ["", f"smallest stability margin: max E_max = {m.max_E_max:.4f} 1/s at V0 = {m.V0:.1f} in/s "
                  f"({'stable over the whole range' if m.stable else 'UNSTABLE'}; E_max: the largest "
                  f"real part of all eigenvalues of [B])"]
    for a, b, modes in m.unstable:
        lines.append(f"  unstable (E_max > 0) from {a:.1f} to {b:.1f} in/s: {modes}")
    d = result.damper
    lines.append("")
    if d.C_D is None:
        lines.append(f"steering damper for max E_max <= -{d.margin:g} 1/s: none found: {d.note}")
    else:
        lines.append(f"smallest steering damper for max E_max <= -{d.margin:g} 1/s over the range: "
                     f"C_D = {d.C_D:.4g} in lb s (then max E_max = {d.max_E_max:.4f} 1/s at "
                     f"V0 = {d.V0:.1f} in/s)")
    return "\n".join(lines) + "\n"


# -- command line ----------------------------------------------------------------

def _speed_range(text: str) -> tuple[float, float, int]:
    """``"LOW:HIGH"`` or ``"LOW:HIGH:N"`` -> (low, high, n)."""
    parts = text.split(":")
    if len(parts) not in (2, 3):
        raise argparse.ArgumentTypeError(f"{text!r} is not LOW:HIGH or LOW:HIGH:N (in/s)")
    try:
        low, high = float(parts[0]), float(parts[1])
        points = int(parts[2]) if len(parts) == 3 else DEFAULT_POINTS
    except ValueError:
        raise argparse.ArgumentTypeError(f"{text!r} is not LOW:HIGH or LOW:HIGH:N (numbers, in/s)") from None
    return low, high, points


JSON_UNITS = {
    "T": "in", "N0": "lb", "R_e": "in", "speed_range": "in/s",
    "speeds_evaluated": "[first and last speed in/s, number of speeds]", "C_D": "in lb s",
    "resonances.V0": "in/s", "resonances.E_r": "1/s", "margin.max_E_max": "1/s",
    "margin.V0": "in/s", "margin.unstable": "[from in/s, to in/s, modes]", "damper.margin": "1/s",
    "damper.C_D": "in lb s", "damper.max_E_max": "1/s", "damper.V0": "in/s"}
"""The units of the keys of ``check --json`` (dotted: a key inside a key)."""


def _arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("--speeds", type=_speed_range, default=(0.0, 3000.0, DEFAULT_POINTS),
                        metavar="LOW:HIGH[:N]",
                        help=f"operating speed range (in/s; default 0:3000) and N grid points "
                             f"(default {DEFAULT_POINTS})")
    parser.add_argument("--road-wavelength", type=float, metavar="IN",
                        help="road wavelength lam (in): also the road's resonance speed")
    parser.add_argument("--trail", type=float, metavar="IN",
                        help="operating trail T (in, Eq. 25; default: T of the parameters)")
    parser.add_argument("--margin", type=float, default=DEFAULT_MARGIN, metavar="PER_S",
                        help=f"stability margin for the damper: max E_max <= -margin "
                             f"(1/s, default {DEFAULT_MARGIN:g})")


@command("check", "design check over an operating speed range: resonance speeds, the smallest "
         "stability margin (E_max of all eigenvalues) and the smallest steering damper C_D", _arguments,
         model=ANALYSIS, json=True)
def _check(args: argparse.Namespace, params: Parameters) -> int:
    low, high, points = args.speeds
    try:
        grid = speed_grid(low, high, points)
        check_speeds(params, float(grid[0]), float(grid[-1]), "--speeds",
                     label=f"--speeds {low:g}:{high:g} (evaluated from {grid[0]:g} in/s)")
    except ValueError as err:
        raise UsageError(f"--speeds: {err}" if not str(err).startswith("--speeds") else str(err)) from None
    for name, value, ok in (("--road-wavelength", args.road_wavelength, lambda v: v > 0),
                            ("--trail", args.trail, lambda v: True),
                            ("--margin", args.margin, lambda v: v >= 0)):
        if value is not None and not (math.isfinite(value) and ok(value)):
            raise UsageError(f"{name} = {number(value)} is out of range: must be a finite number"
                             + {"--road-wavelength": " > 0 (in)", "--margin": " >= 0 (1/s)"}.get(name, " (in)"))
    try:
        result = design_check(params, (low, high), points=points, trail=args.trail,
                              road_wavelength=args.road_wavelength, margin=args.margin,
                              **model_kwargs(args.model))
    except ValueError as err:
        raise UsageError(str(err)) from None
    if args.json:
        results = asdict(result)
        del results["model"]            # the document's own "model" names it, with its options
        print_json(args, params, results, units=JSON_UNITS)
    else:
        print(format_check(result), end="")
    note_unused(params, "check", used=("delta_p",))   # the road-resonance row (with lam)
    return 0
