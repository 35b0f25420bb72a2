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

Shimmy cycles (``cycles=True``, ``check --cycles``; issue 13)
-------------------------------------------------------------
Opt-in, because continuation costs ~30-60 s per branch (shared 2-core
machine).  For the chosen model's full model (Eq. 21, perfect wheel, flat
road, the spin held at -V0/R_e: `hopf.RollingSystem`) at the trail T over
the speed window:

* the Hopf points of steady rolling along V0 (`hopf.hopf_points` on the
  check's speed grid, refined by Newton on the defining system), each with
  omega (rad/s) and the first Lyapunov coefficient l1: supercritical
  (l1 < 0, stable cycles where rolling is unstable) or subcritical (l1 > 0,
  unstable cycles where rolling is stable);
* the branch of cycles born at each of them (`hopf.cycle_branch`: branch
  switching at 1 % from the Hopf value, pseudo-arclength continuation of
  shooting with the compiled flow, rtol 1e-10), folds of cycles located,
  the cycles at the window's ends located too, stopped when V0 leaves the
  window, when max |psi| exceeds ``max_psi`` (rad, default
  `hopf.MAX_PSI`), when the load cycle leaves the validity domain
  (`validity.check_load_cycle`) or after ``MAX_BRANCH_POINTS`` points;
* the bistable speed intervals: where stable rolling (E_max < 0 of the full
  model's Jacobian) coexists with a stable cycle
  (`figures_cycles.bistable_ranges`): between a subcritical Hopf point and
  a fold of cycles (or the window's end), merged over the branches;
* the largest stable cycle amplitude max |psi| (rad) and the largest
  steering-damper torque C_D max |psi'| (in lb) over the stable cycles in
  the window and the folds that end them, with the speed where each occurs
  (the largest over the branch points, which include the folds and the
  window's ends).

Measured (friction variant, reference gear, T = 4 in, 5-3000 in/s, shared
2-core machine: 45 s): Hopf points 118.1728 (l1 < 0) and 2345.153 in/s
(l1 > 0), bistable 2345.153-2469.588 in/s, largest stable cycle 0.80 rad at
the fold of cycles near 1718.3 in/s (a lower bound: the branch from
118 in/s stops at 1015 in/s, 0.75 rad, where its trivial multiplier is off
by 1.2e-8); with C_D = 10 in lb s over 2190-2260 in/s (8 s): Hopf point
2201.258 in/s, bistable up to the fold at 2246.341 in/s, 0.263 rad and
198 in lb at 2190 in/s (tests/test_check_cycles.py).

Nothing is extrapolated: a branch that stops before V0 leaves the window
(the amplitude limit, the validity domain, the point limit, a failed
continuation) is reported with where and why it stopped; if a stable
branch stops so while stable (or any branch stops at the point limit or a
failed continuation), the largest amplitude is only the largest computed
and is marked ``complete = False``; the values are those up to ``max_psi``; without stable cycles in the window the largest
amplitude and torque are None, with the reason.  The paper's linear tire
gives no stable cycle: its Hopf points are subcritical and the unstable
cycles grow until the load cycle leaves the validity domain (`hopf`).
"""
from __future__ import annotations

import re
import argparse
import json
import math
import sys
from dataclasses import asdict, dataclass

import numpy as np
from scipy.optimize import brentq, minimize_scalar

from .cli import ANALYSIS, UsageError, command, model_kwargs, note_unused, number, print_json
from .linear import (EigenstructureError, Instability, NoResonanceError, eigenstability,
                     resonance_speed, shimmy_mode, stability_map)
from . import models
from .numerics.arclength import ContinuationError
from .numerics.equilibria import NoConvergence
from .params import Parameters
from .simulate_cli import EXIT_FAILED
from .validity import check_speeds

DEFAULT_MARGIN = 0.5
"""Required stability margin (1/s): max E_max <= -DEFAULT_MARGIN over the range."""
DEFAULT_POINTS = 601
"""Speeds in the grid (601 over 0-3000 in/s: a step of 5 in/s)."""
_C_D_LIMIT = 1e6
_C_D_RTOL = 1e-5
MAX_BRANCH_POINTS = 200
"""At most this many points per branch of cycles (``cycles=True``)."""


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
class HopfSummary:
    """A Hopf point of steady rolling at ``V0`` (in/s): the shimmy frequency
    ``omega`` (rad/s), the first Lyapunov coefficient ``l1`` (its sign
    matters: `hopf.ShimmyHopf`) and the ``criticality``."""

    V0: float
    omega: float
    l1: float
    criticality: str


@dataclass(frozen=True)
class BranchSummary:
    """The branch of cycles born at the Hopf point ``hopf_V0`` (in/s), as
    far as it was continued: ``points`` cycles, of which ``stable`` are
    orbitally stable, over V0 from ``V0_min`` to ``V0_max`` (in/s); the
    folds of cycles (V0 in/s); where it stopped: ``end_V0`` (in/s),
    ``end_max_psi`` (rad, the steer amplitude of its last cycle, half the
    peak-to-peak of psi: max |psi| by the mirror symmetry), ``end_stable``, and
    ``end``: "speed range" (V0 left the window: the branch is complete
    there), "amplitude limit", "validity domain", "point limit", "monodromy
    too inaccurate" (the trivial multiplier is off by more than 1e-8, so
    stability cannot be judged) or "continuation failed", with the
    continuation's ``stop_reason`` (its parameter values are scaled by the
    parameters' V0)."""

    hopf_V0: float
    points: int
    stable: int
    V0_min: float | None
    V0_max: float | None
    folds: list
    end: str
    end_V0: float | None
    end_max_psi: float | None
    end_stable: bool | None
    stop_reason: str


@dataclass(frozen=True)
class CycleExtreme:
    """The stable cycle where a quantity is largest: ``value`` (rad for the
    amplitude, in lb for the damper torque) at ``V0`` (in/s), the cycle's
    ``max_psi`` (rad), ``max_psi_dot`` (rad/s) and ``period`` (s), the Hopf
    point ``hopf_V0`` (in/s) of its branch, ``x0`` a point of the cycle
    (reduced states `hopf.RollingSystem.states`: in, rad, rad, in, rad/s,
    in/s); ``complete``: False when a branch stopped before the window's end
    while stable, or incomplete (module docstring): the value is then only
    the largest computed."""

    value: float
    V0: float
    max_psi: float
    max_psi_dot: float
    period: float
    hopf_V0: float
    x0: list
    complete: bool


@dataclass(frozen=True)
class CycleCheck:
    """The shimmy cycles of the check (module docstring): the Hopf points,
    the branches, the ``bistable`` (from, to) speed intervals (in/s), the
    largest stable amplitude ``max_psi`` and damper torque
    ``max_damper_torque`` (`CycleExtreme`, None without stable cycles) and
    ``note`` (why a value is missing or only a lower bound; "" if none)."""

    max_psi_limit: float
    hopf: list
    branches: list
    bistable: list
    max_psi: CycleExtreme | None
    max_damper_torque: CycleExtreme | None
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
    cycles: CycleCheck | None = None   # the shimmy cycles (``cycles=True``), None if not computed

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


_ENDS = ((re.compile(r"V0( = \S+)? left"), "speed range"), ("amplitude >", "amplitude limit"),
         ("left the validity domain", "validity domain"), ("max_points", "point limit"),
         ("trivial multiplier", "monodromy too inaccurate"))


def _end(stop_reason: str) -> str:
    """The kind of a branch's stop (`BranchSummary.end`) from its reason."""
    return next((kind for start, kind in _ENDS
                 if (start.match(stop_reason) if isinstance(start, re.Pattern)
                     else stop_reason.startswith(start))),
                "continuation failed")


def _extreme(data, i: int, value: float, hopf_V0: float, complete: bool) -> CycleExtreme:
    return CycleExtreme(value=float(value), V0=float(data.V0.values[i]),
                        max_psi=float(data.max_psi.values[i]),
                        max_psi_dot=float(data.max_psi_dot.values[i]),
                        period=float(data.period.values[i]), hopf_V0=hopf_V0,
                        x0=[float(v) for v in data.x0.values[i]], complete=complete)


def _merged(intervals) -> list:
    """The union of (from, to) intervals, sorted."""
    out: list = []
    for a, b in sorted(intervals):
        if out and a <= out[-1][1]:
            out[-1] = (out[-1][0], max(out[-1][1], b))
        else:
            out.append((a, b))
    return out


def cycle_check(params: Parameters, speeds: np.ndarray, T: float, *, model=None,
                max_psi: float | None = None, progress=None) -> CycleCheck:
    """The shimmy cycles of the full model of ``model`` (None:
    ``params.model``) at trail T (in) over the speed grid ``speeds`` (in/s):
    Hopf points, branches of cycles, bistable intervals, the largest stable
    amplitude and damper torque (module docstring; ``max_psi`` in rad,
    default `hopf.MAX_PSI`).  The perfect wheel on a flat road at
    constant speed: the fields of `hopf.AUTONOMY` are set to 0.  ``progress``:
    None or a callable given one line (str) when the continuation starts."""
    from . import hopf, validity
    from .figures_cycles import bistable_ranges

    limit = hopf.MAX_PSI if max_psi is None else float(max_psi)
    if not (math.isfinite(limit) and limit > 0):
        raise ValueError(f"max_psi = {limit!r} rad is out of range: must be a finite number > 0")
    base = params.replace(T=T, **{name: 0.0 for name in hopf.AUTONOMY})
    low, high = float(speeds[0]), float(speeds[-1])
    points = hopf.hopf_points(base, "V0", speeds, model)
    if progress is not None and points:
        progress(f"continuing the cycles born at {len(points)} Hopf point(s) of model "
                 f"{models.resolve(model, params).name} (~30-60 s per branch) ...")
    summaries, datasets, notes = [], [], []
    for point in points:
        scale = point.system.scale[0]
        flow = point.system.flow(rtol=1e-10)
        try:
            branch = hopf.cycle_branch(point, max_points=MAX_BRANCH_POINTS, flow=flow, rtol=1e-10,
                                       ds=0.2, ds_max=0.5, max_amplitude=limit,
                                       p_range=(low / scale, high / scale),
                                       values=[low / scale, high / scale])
        except validity.LoadRangeError as err:
            summaries.append(BranchSummary(point.value, 0, 0, None, None, [], "validity domain",
                                           None, None, None, f"the first cycle left the validity "
                                                             f"domain: {err}"))
            continue
        except (NoConvergence, ContinuationError) as err:
            summaries.append(BranchSummary(point.value, 0, 0, None, None, [],
                                           "continuation failed", None, None, None, str(err)))
            continue
        data = hopf.branch_dataset(point, branch, flow)
        inside = (data.V0.values >= low * (1 - 1e-12)) & (data.V0.values <= high * (1 + 1e-12))
        data = data.isel(point=np.flatnonzero(inside))
        datasets.append((point, data))
        V0 = data.V0.values
        summaries.append(BranchSummary(
            hopf_V0=point.value, points=int(V0.size), stable=int(data.stable.values.sum()),
            V0_min=float(V0.min()) if V0.size else None,
            V0_max=float(V0.max()) if V0.size else None,
            folds=[sp.parameter for sp in branch.special if sp.kind == "fold"],
            end=_end(branch.stop_reason), end_V0=float(branch.parameter[-1]),
            end_max_psi=float(branch.amplitude[-1]), end_stable=bool(branch.stable[-1]),
            stop_reason=(f"V0 left the speed range {low:g}-{high:g} in/s"
                         if _end(branch.stop_reason) == "speed range" else branch.stop_reason)))
    hopf_list = [HopfSummary(h.value, h.omega, h.l1,
                             "supercritical" if h.supercritical else "subcritical")
                 for h in points]
    for b in summaries:
        if b.end != "speed range":
            state = ("" if b.end_stable is None else
                     " (stable)" if b.end_stable else " (unstable)")
            where = (f" at V0 = {b.end_V0:.6g} in/s, max |psi| = {b.end_max_psi:.4g} rad{state}"
                     if b.end_V0 is not None else "")
            notes.append(f"the branch from the Hopf point at {b.hopf_V0:.7g} in/s stopped{where}: "
                         f"{b.end}: {b.stop_reason}")
    for point, data in datasets:
        if data.sizes["point"] and not data.stable.values.any():
            k = int(np.argmax(data.max_psi.values))
            notes.append(f"the {data.sizes['point']} cycles of the branch from the "
                         f"{'supercritical' if point.supercritical else 'subcritical'} Hopf point "
                         f"at {point.value:.7g} in/s in the range are all unstable (max |psi| up "
                         f"to {data.max_psi.values[k]:.4g} rad at V0 = {data.V0.values[k]:.6g} "
                         f"in/s): nothing there bounds a disturbance beyond them")
    bistable: list = []
    if datasets:
        equilibrium = hopf.rolling_stability(base, "V0", speeds, model)
        bistable = _merged(bistable_ranges([d for _, d in datasets], equilibrium))
    stable = [(point, data, i) for point, data in datasets           # a fold ends the stable cycles
              for i in np.flatnonzero(data.stable.values | (data.label.values == "fold"))]
    if not stable:
        notes.insert(0, "no stable cycle in the speed range" + (": no Hopf point" if not points else ""))
        return CycleCheck(limit, hopf_list, summaries, bistable, None, None, "; ".join(notes))
    complete = not any(b.end in ("point limit", "continuation failed", "monodromy too inaccurate")
                       or b.end in ("amplitude limit", "validity domain") and b.end_stable
                       for b in summaries)

    def largest(values):
        k = int(np.argmax([values(d, i) for _, d, i in stable]))
        point, data, i = stable[k]
        return point, data, i, values(data, i)

    point, data, i, value = largest(lambda d, i: d.max_psi.values[i])
    amplitude = _extreme(data, i, value, point.value, complete)
    point, data, i, value = largest(lambda d, i: d.max_psi_dot.values[i])
    torque = _extreme(data, i, base.C_D * value, point.value, complete)
    if not complete:
        notes.insert(0, "a branch stopped inside the speed range while stable or incomplete: "
                        "the largest values are those computed, a lower bound")
    return CycleCheck(limit, hopf_list, summaries, bistable, amplitude, torque, "; ".join(notes))


def design_check(params: Parameters, speed_range: tuple[float, float] = (0.0, 3000.0), *,
                 points: int = DEFAULT_POINTS, trail: float | None = None,
                 road_wavelength: float | None = None,
                 margin: float = DEFAULT_MARGIN, model=None, cycles: bool = False,
                 max_psi: float | None = None, progress=None) -> DesignCheck:
    """The design check of the gear ``params`` over ``speed_range`` (in/s) at
    trail ``trail`` (in, default ``params.T``): resonance speeds, the
    smallest stability margin and the smallest damper (module docstring);
    with ``cycles`` also the shimmy cycles of the model's full model
    (`cycle_check`, up to ``max_psi`` rad, ``progress`` a callable given a
    line when the continuation starts; slow: ~30-60 s per branch).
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
                       parameter_set=params.header, case=params.perfect_case, model=model.name,
                       cycles=cycle_check(params, speeds, T, model=model, max_psi=max_psi,
                                          progress=progress)
                       if cycles else None)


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
    if result.cycles is not None:
        lines += ["", *_cycle_lines(result.cycles, result.model, result.T)]
    return "\n".join(lines) + "\n"


def _cycle_lines(c: CycleCheck, model: str, T: float) -> list[str]:
    """The text section of the shimmy cycles."""
    lines = [f"shimmy cycles (full model {model}, T = {T:g} in, continued up to max |psi| = "
             f"{c.max_psi_limit:g} rad):"]
    if not c.hopf:
        lines.append("  no Hopf point of steady rolling in the speed range")
    for h in c.hopf:
        lines.append(f"  Hopf point V0 = {h.V0:.7g} in/s, omega = {h.omega:.4g} rad/s, "
                     f"l1 = {h.l1:+.3g} ({h.criticality})")
    for b in c.branches:
        span = (f", V0 {b.V0_min:.1f}-{b.V0_max:.1f} in/s" if b.V0_min is not None else "")
        folds = "".join(f", fold at {v:.7g} in/s" for v in b.folds)
        lines.append(f"  branch from {b.hopf_V0:.7g} in/s: {b.points} cycles in the range "
                     f"({b.stable} stable){span}{folds}; ends: {b.end}"
                     + ("" if b.end == "speed range" else f" ({b.stop_reason})"))
    ranges = ", ".join(f"{a:.7g}-{b:.7g} in/s" for a, b in c.bistable) or "none"
    lines.append(f"  bistable (stable rolling and a stable shimmy cycle): {ranges}")
    for label, x, unit in (("largest stable cycle: max |psi|", c.max_psi, "rad"),
                           ("largest damper torque: C_D max |psi'|", c.max_damper_torque, "in lb")):
        if x is None:
            lines.append(f"  {label}: none (no stable cycle)")
        else:
            lines.append(f"  {label} = {x.value:.4g} {unit} at V0 = {x.V0:.1f} in/s "
                         f"({1 / x.period:.3g} Hz)" + ("" if x.complete else " (a lower bound)"))
    if c.note:
        lines.append(f"  note: {c.note}")
    return lines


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
    "damper.C_D": "in lb s", "damper.max_E_max": "1/s", "damper.V0": "in/s",
    "cycles.max_psi_limit": "rad", "cycles.hopf.V0": "in/s", "cycles.hopf.omega": "rad/s",
    "cycles.hopf.l1": "1 (first Lyapunov coefficient of the scaled system; its sign matters)",
    "cycles.branches.hopf_V0": "in/s", "cycles.branches.V0_min": "in/s",
    "cycles.branches.V0_max": "in/s", "cycles.branches.folds": "in/s",
    "cycles.branches.end_V0": "in/s", "cycles.branches.end_max_psi": "rad",
    "cycles.bistable": "[from in/s, to in/s]",
    "cycles.max_psi.value": "rad", "cycles.max_damper_torque.value": "in lb",
    "cycles.max_psi.V0": "in/s", "cycles.max_damper_torque.V0": "in/s",
    "cycles.max_psi.max_psi": "rad", "cycles.max_damper_torque.max_psi": "rad",
    "cycles.max_psi.max_psi_dot": "rad/s", "cycles.max_damper_torque.max_psi_dot": "rad/s",
    "cycles.max_psi.period": "s", "cycles.max_damper_torque.period": "s",
    "cycles.max_psi.hopf_V0": "in/s", "cycles.max_damper_torque.hopf_V0": "in/s",
    "cycles.max_psi.x0": "[in, rad, rad, in, rad/s, in/s] (Delta, psi_t, psi, eta, psi', eta')",
    "cycles.max_damper_torque.x0": "[in, rad, rad, in, rad/s, in/s]"}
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
    parser.add_argument("--cycles", action="store_true",
                        help="also the shimmy cycles of the model's full model (slow: ~30-60 s "
                             "per branch): the Hopf points of steady rolling with l1, the "
                             "bistable speed intervals, the largest stable cycle amplitude "
                             "max |psi| (rad) and damper torque C_D max |psi'| (in lb)")
    parser.add_argument("--max-psi", type=float, default=None, metavar="RAD",
                        help="with --cycles: continue each branch up to this max |psi| (rad, "
                             "default 0.8)")


def _progress(message: str) -> None:
    """A progress line on stderr, printed at once (the continuation is slow)."""
    print(f"wheelshimmy: note: check --cycles: {message}", file=sys.stderr, flush=True)


@command("check", "design check over an operating speed range: resonance speeds, the smallest "
         "stability margin (E_max of all eigenvalues) and the smallest steering damper C_D; "
         "with --cycles the Hopf points, bistable ranges and largest shimmy cycle", _arguments,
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
                            ("--margin", args.margin, lambda v: v >= 0),
                            ("--max-psi", args.max_psi, lambda v: v > 0)):
        if value is not None and not (math.isfinite(value) and ok(value)):
            raise UsageError(f"{name} = {number(value)} is out of range: must be a finite number"
                             + {"--road-wavelength": " > 0 (in)", "--margin": " >= 0 (1/s)",
                                "--max-psi": " > 0 (rad)"}.get(name, " (in)"))
    if args.max_psi is not None and not args.cycles:
        raise UsageError("--max-psi: applies with --cycles only")
    try:
        result = design_check(params, (low, high), points=points, trail=args.trail,
                              road_wavelength=args.road_wavelength, margin=args.margin,
                              cycles=args.cycles, max_psi=args.max_psi, progress=_progress,
                              **model_kwargs(args.model))
    except ValueError as err:
        raise UsageError(str(err)) from None
    except (NoConvergence, ContinuationError) as err:
        print(f"wheelshimmy: error: check --cycles: {' '.join(str(err).split())}", file=sys.stderr)
        return EXIT_FAILED
    if args.json:
        results = asdict(result)
        del results["model"]            # the document's own "model" names it, with its options
        reasons = ({"cycles": "not computed: give --cycles"} if result.cycles is None else
                   {f"cycles.{key}": result.cycles.note
                    for key in ("max_psi", "max_damper_torque")})
        print_json(args, params, results, units=JSON_UNITS, reasons=reasons)
    else:
        print(format_check(result), end="")
    note_unused(params, "check", used=("delta_p",))   # the road-resonance row (with lam)
    return 0
