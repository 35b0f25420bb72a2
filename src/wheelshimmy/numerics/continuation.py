"""Pseudo-arclength continuation of periodic orbits in one parameter, with
detection and location of their codimension-one bifurcations.

The curve is ``G(x0, T, p_k) = 0`` of ``cycles.cycle_problem`` (shooting plus
the Poincare phase condition referred to the previous point), followed by
``arclength.trace`` (Keller's pseudo-arclength, adaptive step).  Between two
consecutive points a sign change of a test function is located by Brent's
method in the step length (``arclength.locate``) and the located point is
inserted into the branch (Seydel, *Practical Bifurcation and Stability
Analysis*, 3rd ed., Ch. 5 and 7; Kuznetsov, *Elements of Applied
Bifurcation Theory*, 3rd ed., Ch. 10 on test functions for cycles):

* ``fold`` (limit point of cycles, a second multiplier at +1): the ``p_k``
  component of the unit tangent.  Near the fold ``p_k(s) = p_F - c s^2``,
  so an error ``d`` in the tangent moves ``p_F`` by only ``O(d^2)``.
* ``period-doubling`` (a multiplier at -1): ``prod (1 + mu_i)`` over the
  non-trivial multipliers (real: complex pairs contribute ``|1 + mu|^2``).
* ``torus`` (Neimark-Sacker, a complex pair on the unit circle):
  ``prod_{i<j} (mu_i mu_j - 1)`` over the non-trivial multipliers; a zero
  with a real pair ``mu_i mu_j = 1`` (a neutral saddle) is not a
  bifurcation and is dropped.

Forced periodic responses (imposed period ``T(p)``, ``continue_forced``)
use the same machinery on ``cycles.forced_problem``; there all multipliers
count (no trivial one), and a fold is a jump of the response curve.

Each branch point records the parameter, period, amplitude (by the user's
``measure`` of the sampled orbit), initial point, multipliers, the trivial
multiplier's error, the number of unstable multipliers and a label; special
points are listed in ``CycleBranch.special``.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from itertools import combinations

import numpy as np

from . import arclength
from .cycles import (Flow, PeriodicOrbit, cycle_from_hopf, cycle_problem, forced_problem,
                     half_peak_to_peak, make_orbit)
from .equilibria import HopfPoint
from .system import System


@dataclass
class SpecialPoint:
    """A located point of a branch: ``kind`` ("fold", "period-doubling",
    "torus", or "value" for a requested parameter value), its ``index`` in
    the branch arrays, the free parameter's value and the orbit there."""

    kind: str
    index: int
    parameter: float
    orbit: PeriodicOrbit


@dataclass
class CycleBranch:
    """A branch of periodic orbits, one row per point (``m`` points, ``n`` states).

    ``parameter (m,)`` the free parameter, ``period (m,)``, ``amplitude (m,)``
    (the measure given to ``continue_cycles``), ``x0 (m, n)``, ``multipliers
    (m, n)`` complex (decreasing modulus), ``trivial_error (m,)``,
    ``unstable (m,)`` number of multipliers outside the unit circle,
    ``label (m,)`` "" or the kind of the special point, ``special`` the
    special points, ``stop_reason`` why the continuation ended.
    """

    name: str
    parameter: np.ndarray
    period: np.ndarray
    amplitude: np.ndarray
    x0: np.ndarray
    multipliers: np.ndarray
    trivial_error: np.ndarray
    unstable: np.ndarray
    label: np.ndarray
    special: list[SpecialPoint] = field(default_factory=list)
    stop_reason: str = ""

    @property
    def stable(self) -> np.ndarray:
        return self.unstable == 0

    def to_xarray(self):
        """The branch as an ``xarray.Dataset`` over ``point`` (and ``state``,
        ``multiplier``); complex multipliers are stored as real and imaginary
        parts so the dataset writes to NetCDF."""
        import xarray as xr

        return xr.Dataset(
            {self.name: ("point", self.parameter), "period": ("point", self.period),
             "amplitude": ("point", self.amplitude), "x0": (("point", "state"), self.x0),
             "multiplier_re": (("point", "multiplier"), self.multipliers.real),
             "multiplier_im": (("point", "multiplier"), self.multipliers.imag),
             "trivial_error": ("point", self.trivial_error),
             "unstable": ("point", self.unstable), "stable": ("point", self.stable),
             "label": ("point", self.label.astype(str))},
            attrs={"parameter": self.name, "stop_reason": self.stop_reason})


def _near_fold(orbit: PeriodicOrbit, gap=1e-2) -> bool:
    """A second multiplier within ``gap`` of 1 (near a fold of cycles)."""
    return bool(np.any(np.abs(orbit.nontrivial - 1.0) < gap))


def _flow_residual(system: System, orbit: PeriodicOrbit, entry) -> float:
    """``|Phi f(x0) - f(x0)| / |f(x0)|``: the flow direction is the trivial
    multiplier's eigenvector, exactly.  Near a fold a second multiplier
    approaches 1 and the pair's eigenvalues lose half their digits (a
    near-double eigenvalue), so ``|mu_trivial - 1|`` then measures that
    conditioning, not the monodromy; this residual stays a sharp check."""
    if entry is None or entry[2] is None:
        return np.inf
    f0 = np.asarray(system.f(orbit.x0, orbit.p))
    return float(np.linalg.norm(entry[2] @ f0 - f0) / np.linalg.norm(f0))


def _pd_test(orbit: PeriodicOrbit) -> float:
    return float(np.prod(1.0 + orbit.nontrivial).real)


def _ns_test(orbit: PeriodicOrbit) -> float:
    mu = orbit.nontrivial
    return float(np.prod([a * b - 1.0 for a, b in combinations(mu, 2)]).real)


def _is_torus(orbit: PeriodicOrbit, tol=1e-6) -> bool:
    mu = orbit.nontrivial
    return bool(np.any((np.abs(np.abs(mu) - 1.0) < tol) & (np.abs(mu.imag) > tol)))


def continue_cycles(system: System, flow: Flow, start: PeriodicOrbit, k: int, *, ds=0.02,
                    ds_min=1e-7, ds_max=0.2, direction=1.0, p_range=(-np.inf, np.inf),
                    max_amplitude=np.inf, min_amplitude=0.0, max_period=np.inf,
                    max_points=100, measure=half_peak_to_peak, detect=True, tol=1e-10,
                    trivial_tol=1e-8, values=(), name="p", period=None,
                    chord=False, unit=1.0) -> CycleBranch:
    """Continue the periodic orbit ``start`` in ``p[k]``.

    With ``period`` (a callable ``p -> T``) the orbit is a forced response of
    imposed period (``cycles.forced_problem``; ``system`` is not used and may
    be None; no phase condition, no trivial multiplier); see
    ``continue_forced``.

    ``direction`` (+1 / -1): initial sense of ``p_k``.  Stops (``stop_reason``)
    after ``max_points`` points (located special points included), when
    ``p_k`` leaves ``p_range``, when the amplitude exceeds ``max_amplitude``
    or falls below ``min_amplitude`` (the branch returns to a Hopf point),
    when the period exceeds ``max_period`` (approach to a homoclinic orbit),
    when the corrector fails at ``ds_min``, or when the trivial multiplier of
    a new point is further than ``trivial_tol`` from 1 (the monodromy is not
    accurate enough to judge stability: tighten the integrator; that point is
    not kept) -- except near a fold of cycles (a second multiplier within
    1e-2 of 1), where the pair is a near-double eigenvalue and the check is
    ``|Phi f(x0) - f(x0)| / |f(x0)| <= trivial_tol`` instead (the flow
    direction is the trivial eigenvector exactly).  The point that crosses a parameter, amplitude or period limit
    is kept as the last one, so special points just inside the limit are
    still located.
    ``detect`` locates folds, period doublings and tori; ``values`` are
    parameter values at which the branch points are located too (label
    "value", e.g. to compare with simulations there).  ``chord``: the chord
    corrector (`arclength.correct`): one monodromy per point instead of one
    per Newton iteration.  Special points found
    in one step are inserted in the order of the arclength.  ``unit``: the
    stop reason gives the parameter as ``p[k] * unit`` (a caller that
    continues in a scaled parameter passes its scale, so the message is in
    the parameter's own units; the returned arrays stay in ``p[k]``).
    """
    n = len(start.x0)
    p = start.p.copy()
    memo: dict = {}
    forced = period is not None

    def problem_at(u_ref):
        if forced:
            return forced_problem(flow, p, k, period, memo=memo)
        return cycle_problem(system, flow, p, k, u_ref, memo=memo)

    def orbit_of(u, amplitude=True):
        """The orbit at ``u`` (monodromy from the memo of its last correction)."""
        pp = p.copy()
        pp[k] = u[-1]
        last = memo.get(u.tobytes())
        return make_orbit(flow, u[:n], period(pp) if forced else u[n], pp,
                          measure if amplitude else None,
                          Phi=None if last is None else last[2], autonomous=not forced)

    # (kind, test(step, orbit) -> float changing sign at the point, confirm(orbit))
    tests = [("value", lambda s, o, v=v: s.u[-1] - v, None) for v in values]
    if detect:
        tests += [("fold", lambda s, o: s.t[-1], None),
                  ("period-doubling", lambda s, o: _pd_test(o), None),
                  ("torus", lambda s, o: _ns_test(o), _is_torus)]

    u0 = np.concatenate([start.x0, [start.p[k]] if forced else [start.T, start.p[k]]])
    t0 = arclength.tangent(problem_at(u0)[1](u0))
    if t0[-1] * direction < 0:
        t0 = -t0
    rows: list[tuple[PeriodicOrbit, str]] = [(start, "")]
    special: list[SpecialPoint] = []
    prev = arclength.Step(u0, t0, 0.0, 0)
    prev_orbit = start
    reason = f"max_points = {max_points}"
    try:
        for st in arclength.trace(problem_at, u0, t0, ds, ds_min, ds_max, tol=tol, chord=chord):
            orb = orbit_of(st.u)
            if orb.trivial_error > trivial_tol and not (
                    not forced and _near_fold(orb)
                    and _flow_residual(system, orb, memo.get(st.u.tobytes())) <= trivial_tol):
                reason = (f"trivial multiplier off by {orb.trivial_error:.2g} > {trivial_tol:g} "
                          f"at {name} = {st.u[-1] * unit:.10g}: monodromy too inaccurate")
                break
            located = []
            for kind, test, confirm in tests:
                if test(prev, prev_orbit) * test(st, orb) < 0:
                    at = arclength.locate(problem_at, prev, st.ds,
                                          lambda s, test=test: test(s, orbit_of(s.u, False)),
                                          chord=chord)
                    o = orbit_of(at.u)
                    if confirm is None or confirm(o):
                        located.append((at.ds, kind, o))
            for _, kind, o in sorted(located, key=lambda r: r[0]):
                rows.append((o, kind))
                special.append(SpecialPoint(kind, len(rows) - 1, float(o.p[k]), o))
            rows.append((orb, ""))
            prev, prev_orbit = st, orb
            pk = st.u[-1]
            if not p_range[0] <= pk <= p_range[1]:
                reason = (f"{name} = {pk * unit:.10g} left "
                          f"[{p_range[0] * unit:.10g}, {p_range[1] * unit:.10g}]")
                break
            if orb.amplitude > max_amplitude:
                reason = f"amplitude > {max_amplitude:g}"
                break
            if orb.amplitude < min_amplitude:
                reason = f"amplitude < {min_amplitude:g}"
                break
            if orb.T > max_period:
                reason = f"period > {max_period:g}"
                break
            if len(rows) >= max_points:
                break
    except arclength.ContinuationError as exc:
        reason = str(exc)
    orbits = [r[0] for r in rows]
    return CycleBranch(
        name=name,
        parameter=np.array([o.p[k] for o in orbits]),
        period=np.array([o.T for o in orbits]),
        amplitude=np.array([o.amplitude for o in orbits]),
        x0=np.array([o.x0 for o in orbits]),
        multipliers=np.array([o.multipliers for o in orbits]),
        trivial_error=np.array([o.trivial_error for o in orbits]),
        unstable=np.array([o.unstable for o in orbits]),
        label=np.array([r[1] for r in rows], dtype=object),
        special=special, stop_reason=reason)


def cycles_from_hopf(system: System, flow: Flow, hopf: HopfPoint, rho=1e-2, **kw) -> CycleBranch:
    """The branch of cycles born at ``hopf``: branch switching with the
    normal-form amplitude ``rho`` (``cycles.cycle_from_hopf``), then
    ``continue_cycles`` away from the Hopf point (keywords passed on)."""
    start = cycle_from_hopf(system, flow, hopf, rho, measure=kw.get("measure", half_peak_to_peak))
    kw.setdefault("direction", np.sign(start.p[hopf.k] - hopf.parameter) or 1.0)
    return continue_cycles(system, flow, start, hopf.k, **kw)


def continue_forced(flow: Flow, start: PeriodicOrbit, k: int, period, **kw) -> CycleBranch:
    """Continue the forced periodic response ``start`` (``cycles.forced_orbit``)
    in ``p[k]`` with the imposed period ``period(p)``; keywords as for
    ``continue_cycles`` (folds are the jumps of the response curve)."""
    return continue_cycles(None, flow, start, k, period=period, **kw)
