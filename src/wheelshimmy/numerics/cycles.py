"""Periodic orbits by single shooting, their Floquet multipliers, and branch
switching at a Hopf point.

The integrator is a callable ``flow(x0, p, T) -> (x(T), Phi(T))``: the state
after time ``T`` from ``x0`` and the fundamental matrix of the variational
equation ``Phi' = f_x(x(t), p) Phi``, ``Phi(0) = I``.  Any integrator with that
signature plugs in (a compiled Radau IIA one for stiff models).  It may also
offer ``flow.samples(x0, p, T, m) -> (m, n)``, the states at ``t = T j / m``,
``j = 0..m-1`` (for amplitudes; without it amplitudes are ``nan``), and
``flow.state(x0, p, T) -> x(T)`` without the variational equation (used for
the parameter derivative; without it ``flow(...)[0]`` is used).
``ScipyFlow`` is the default: SciPy's ``solve_ivp`` on the state and the
variational equation together.

Shooting (Seydel, *Practical Bifurcation and Stability Analysis*, 3rd ed.,
Ch. 7, shooting and the phase condition): the unknowns are the initial point ``x0`` and the period
``T``; the equations are ``x(T; x0) - x0 = 0`` and the Poincare phase
condition ``f(x_ref, p) . (x0 - x_ref) = 0`` (``x0`` on the hyperplane through a
reference point, normal to the flow there), whose Jacobian is::

    [[Phi(T) - I, f(x(T), p)],
     [f(x_ref)^T,          0]]

In continuation the parameter ``p_k`` is a further unknown; its column
``d x(T) / d p_k`` is a central difference of the flow (step ``1e-6 (1 +
|p_k|)``), which only affects the Newton rate and the tangent, not the
converged orbit.

Floquet multipliers are the eigenvalues of ``Phi(T)``; the trivial one
(the flow direction) must be 1, and ``trivial_error = |mu_trivial - 1|`` is
the accuracy check of the monodromy (1e-10 and below with ``ScipyFlow``'s
default tolerances on the textbook problems).

Forced responses (``forced_problem``): for a periodically forced system the
period is imposed, ``T = period(p)`` (e.g. ``2 pi / omega_c``), the user's flow
integrates the non-autonomous equations from ``t = 0``, there is no phase
condition and no trivial multiplier; the unknowns are ``(x0, p_k)`` and the
parameter column (through ``T(p)`` too) is a central difference of the flow.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Callable

import numpy as np
from scipy.integrate import solve_ivp

from .equilibria import HopfPoint, NoConvergence, equilibrium
from .system import System

Flow = Callable[[np.ndarray, np.ndarray, float], tuple[np.ndarray, np.ndarray]]


class ScipyFlow:
    """``flow(x0, p, T) -> (x(T), Phi(T))`` by ``scipy.integrate.solve_ivp``.

    Integrates the ``n + n^2`` system ``x' = f(x, p)``, ``Phi' = f_x Phi``.
    ``method`` "DOP853" (explicit, for non-stiff problems) or "Radau" (given
    the block-diagonal approximate Jacobian ``diag(f_x, I (x) f_x)``, which
    omits the second-derivative coupling; it only serves Radau's Newton
    iteration).  ``rtol = atol = 1e-12`` by default.
    """

    def __init__(self, system: System, method="DOP853", rtol=1e-12, atol=1e-12):
        self.system, self.method, self.rtol, self.atol = system, method, rtol, atol

    def _rhs(self, p, n):
        f, jac = self.system.f, self.system.jac

        def rhs(t, z):
            x = z[:n]
            return np.concatenate([f(x, p), (jac(x, p) @ z[n:].reshape(n, n)).ravel()])

        def rhs_jac(t, z):
            A = jac(z[:n], p)
            return np.block([[A, np.zeros((n, n * n))],
                             [np.zeros((n * n, n)), np.kron(A, np.eye(n))]])
        return rhs, rhs_jac

    def __call__(self, x0, p, T):
        n = len(x0)
        rhs, rhs_jac = self._rhs(p, n)
        kw = {"jac": rhs_jac} if self.method in ("Radau", "BDF", "LSODA") else {}
        z0 = np.concatenate([x0, np.eye(n).ravel()])
        sol = solve_ivp(rhs, (0.0, T), z0, method=self.method, rtol=self.rtol,
                        atol=self.atol, **kw)
        if not sol.success:
            raise NoConvergence(f"ScipyFlow: {sol.message}")
        z = sol.y[:, -1]
        return z[:n], z[n:].reshape(n, n)

    def _state(self, x0, p, T, t_eval=None):
        kw = ({"jac": lambda t, x: self.system.jac(x, p)}
              if self.method in ("Radau", "BDF", "LSODA") else {})
        sol = solve_ivp(lambda t, x: self.system.f(x, p), (0.0, T), np.asarray(x0, float),
                        method=self.method, t_eval=t_eval, rtol=self.rtol, atol=self.atol, **kw)
        if not sol.success:
            raise NoConvergence(f"ScipyFlow: {sol.message}")
        return sol.y

    def state(self, x0, p, T):
        return self._state(x0, p, T)[:, -1]

    def samples(self, x0, p, T, m):
        return self._state(x0, p, T, t_eval=T * np.arange(m) / m).T


def extremes(samples: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Per-component minimum and maximum of a periodic sampled orbit ``(m, n)``.

    Each extreme sample is refined by the parabola through it and its two
    (periodic) neighbours.  Measured with m = 400 samples per period: error
    1e-9 of the amplitude for a sinusoid, 3e-7 with a 30 % second harmonic
    (an asymmetric peak; the error falls as ``h^3`` in the sample spacing).
    """
    def refine(y, j):
        a, b, c = y[j - 1], y[j], y[(j + 1) % len(y)]
        den = a - 2 * b + c
        return b if den == 0 else b - (c - a) ** 2 / (8 * den)

    lo = np.array([refine(y, int(np.argmin(y))) for y in samples.T])
    hi = np.array([refine(y, int(np.argmax(y))) for y in samples.T])
    return lo, hi


def half_peak_to_peak(samples: np.ndarray) -> float:
    """Default amplitude measure: the largest half peak-to-peak over the components."""
    lo, hi = extremes(samples)
    return float(np.max(hi - lo) / 2)


@dataclass
class PeriodicOrbit:
    """A periodic orbit through ``x0`` of period ``T`` at parameters ``p``.

    ``multipliers`` (n,) complex, sorted by decreasing modulus, with the
    trivial one (nearest to 1) at index ``trivial`` (``None`` for a forced
    response, which has none); ``trivial_error = |mu_trivial - 1|`` (0 if
    none); ``unstable`` is the number of non-trivial multipliers with modulus
    > 1; ``amplitude`` from the measure used (``nan`` if the flow gave no
    samples).
    """

    x0: np.ndarray
    T: float
    p: np.ndarray
    multipliers: np.ndarray
    trivial: int | None
    trivial_error: float
    amplitude: float = np.nan

    @property
    def nontrivial(self) -> np.ndarray:
        if self.trivial is None:
            return self.multipliers
        return np.delete(self.multipliers, self.trivial)

    @property
    def unstable(self) -> int:
        return int(np.sum(np.abs(self.nontrivial) > 1.0))

    @property
    def stable(self) -> bool:
        return self.unstable == 0


def floquet(Phi: np.ndarray, autonomous=True) -> tuple[np.ndarray, int | None, float]:
    """Multipliers of the monodromy ``Phi`` (sorted by decreasing modulus), the
    index of the trivial one and its distance from 1 (``None, 0.0`` unless
    ``autonomous``)."""
    mu = np.linalg.eigvals(Phi)
    mu = mu[np.argsort(-np.abs(mu), kind="stable")]
    if not autonomous:
        return mu, None, 0.0
    j = int(np.argmin(np.abs(mu - 1.0)))
    return mu, j, float(abs(mu[j] - 1.0))


def make_orbit(flow, x0, T, p, measure=half_peak_to_peak, m=400, Phi=None, autonomous=True):
    """A ``PeriodicOrbit`` with multipliers and amplitude ``measure(samples)``
    of ``m`` samples per period (``nan`` if ``measure`` is None or the flow
    has no ``samples``)."""
    if Phi is None:
        Phi = flow(x0, p, T)[1]
    mu, j, err = floquet(Phi, autonomous)
    amp = (measure(flow.samples(x0, p, T, m))
           if measure is not None and hasattr(flow, "samples") else np.nan)
    return PeriodicOrbit(np.array(x0, float), float(T), np.array(p, float), mu, j, err, amp)


def cycle_problem(system: System, flow: Flow, p, k: int, u_ref, h_rel=1e-6, memo=None):
    """``(G, DG)`` of the shooting equations in ``u = (x0, T, p_k)`` with the
    phase condition referred to ``u_ref`` (module docstring).

    ``memo`` (a dict, optional) keeps the last four flow evaluations as
    ``{u.tobytes(): [p, x(T), Phi(T) or None, top rows of DG or None]}`` so
    the caller can reuse the monodromy of the converged point, and a problem
    referred to a new point reuses the flows there (only the phase row of
    ``DG`` depends on the reference).  ``G`` alone integrates the state only
    (``flow.state``, if the flow has it), ``DG`` the variational equation too.
    """
    n = len(u_ref) - 2
    x_ref = u_ref[:n]
    p_ref = np.array(p, float)
    p_ref[k] = u_ref[-1]
    f_ref = np.asarray(system.f(x_ref, p_ref))
    memo = {} if memo is None else memo
    state = getattr(flow, "state", lambda x0, p, T: flow(x0, p, T)[0])

    def evaluate(u, full):
        key = u.tobytes()
        entry = memo.get(key)
        if entry is None or (full and entry[2] is None):
            pp = np.array(p, float)
            pp[k] = u[-1]
            if full or not hasattr(flow, "state"):
                entry = [pp, *flow(u[:n], pp, u[n]), None]
            else:
                entry = [pp, flow.state(u[:n], pp, u[n]), None, None]
            memo[key] = entry
            while len(memo) > 4:
                memo.pop(next(iter(memo)))
        return entry

    def G(u):
        _, xT, _, _ = evaluate(u, False)
        return np.concatenate([xT - u[:n], [f_ref @ (u[:n] - x_ref)]])

    def DG(u):
        entry = evaluate(u, True)
        pp, xT, Phi, top = entry
        if top is None:
            h = h_rel * (1.0 + abs(u[-1]))
            pp1, pp2 = pp.copy(), pp.copy()
            pp1[k] += h
            pp2[k] -= h
            dxdp = (state(u[:n], pp1, u[n]) - state(u[:n], pp2, u[n])) / (2 * h)
            entry[3] = top = np.hstack([Phi - np.eye(n), system.f(xT, pp)[:, None],
                                        dxdp[:, None]])
        return np.vstack([top, np.concatenate([f_ref, [0.0, 0.0]])])

    return G, DG


def forced_problem(flow: Flow, p, k: int, period: Callable[[np.ndarray], float], h_rel=1e-6,
                   memo=None):
    """``(G, DG)`` of the forced-response equations ``x(T(p); x0, p) - x0 = 0``
    in ``u = (x0, p_k)`` with the imposed period ``T = period(p)``; ``memo`` as
    in ``cycle_problem`` (entries ``[p, x(T), Phi(T), DG or None]``)."""
    memo = {} if memo is None else memo
    state = getattr(flow, "state", lambda x0, p, T: flow(x0, p, T)[0])

    def params(u):
        pp = np.array(p, float)
        pp[k] = u[-1]
        return pp

    def evaluate(u):
        key = u.tobytes()
        if key not in memo:
            pp = params(u)
            memo.clear()
            memo[key] = [pp, *flow(u[:-1], pp, period(pp)), None]
        return memo[key]

    def G(u):
        return evaluate(u)[1] - u[:-1]

    def DG(u):
        entry = evaluate(u)
        if entry[3] is None:
            n = len(u) - 1
            h = h_rel * (1.0 + abs(u[-1]))
            p1, p2 = params(u), params(u)
            p1[k] += h
            p2[k] -= h
            dxdp = (state(u[:-1], p1, period(p1)) - state(u[:-1], p2, period(p2))) / (2 * h)
            entry[3] = np.hstack([entry[2] - np.eye(n), dxdp[:, None]])
        return entry[3]

    return G, DG


def periodic_orbit(system: System, flow: Flow, x0, T0, p, tol=1e-11, maxiter=40,
                   measure=half_peak_to_peak) -> PeriodicOrbit:
    """Newton-shooting for a periodic orbit at fixed ``p`` from the guess ``(x0, T0)``.

    The phase condition refers to the initial guess ``x0``.  Each Newton step
    is halved (up to 8 times) until the residual decreases: near a Hopf point
    ``Phi(T) - I`` is nearly singular and full steps overshoot.  Converged when
    the full Newton step is below ``tol * (1 + |x0| + T)``.
    """
    x_ref = np.asarray(x0, float)
    f_ref = np.asarray(system.f(x_ref, p))
    n = len(x_ref)

    def residual(x, T):
        xT, Phi = flow(x, p, T)
        return np.concatenate([xT - x, [f_ref @ (x - x_ref)]]), xT, Phi

    x, T = x_ref.copy(), float(T0)
    r, xT, Phi = residual(x, T)
    for _ in range(maxiter):
        J = np.block([[Phi - np.eye(n), system.f(xT, p)[:, None]],
                      [f_ref[None, :], np.zeros((1, 1))]])
        try:
            d = np.linalg.solve(J, -r)
        except np.linalg.LinAlgError:
            raise NoConvergence("periodic_orbit: singular shooting Jacobian: a second "
                                "multiplier at 1 (a neutral direction or a fold of cycles)"
                                ) from None
        if np.linalg.norm(d) <= tol * (1.0 + np.linalg.norm(x) + abs(T)):
            return make_orbit(flow, x + d[:n], T + d[n], p, measure)
        lam = 1.0
        for _ in range(8):
            rn, xTn, Phin = residual(x + lam * d[:n], T + lam * d[n])
            if np.linalg.norm(rn) < np.linalg.norm(r):
                break
            lam *= 0.5
        x, T = x + lam * d[:n], T + lam * d[n]
        r, xT, Phi = rn, xTn, Phin
    raise NoConvergence(f"periodic_orbit: shooting did not converge (|r| = "
                        f"{np.linalg.norm(r):.3g}, T = {T:.6g})")


def forced_orbit(flow: Flow, x0, p, T, tol=1e-11, maxiter=30,
                 measure=half_peak_to_peak) -> PeriodicOrbit:
    """Newton for the forced response of imposed period ``T`` at fixed ``p``:
    ``x(T; x0) = x0`` with Jacobian ``Phi(T) - I`` (regular unless a
    multiplier is 1, i.e. at a fold of the response curve)."""
    x = np.array(x0, dtype=float)
    for _ in range(maxiter):
        xT, Phi = flow(x, p, T)
        try:
            d = np.linalg.solve(Phi - np.eye(len(x)), x - xT)
        except np.linalg.LinAlgError:
            raise NoConvergence("forced_orbit: a multiplier at 1 (fold of the response)") from None
        x += d
        if np.linalg.norm(d) <= tol * (1.0 + np.linalg.norm(x)):
            return make_orbit(flow, x, T, p, measure, autonomous=False)
    raise NoConvergence(f"forced_orbit: Newton did not converge (|x(T) - x0| = "
                        f"{np.linalg.norm(xT - x + d):.3g})")


def cycle_from_hopf(system: System, flow: Flow, hopf: HopfPoint, rho: float,
                    measure=half_peak_to_peak) -> PeriodicOrbit:
    """Branch switching: the small cycle born at ``hopf``, from the normal form.

    At ``p_k = p_H - omega l1 rho^2 / dmu`` (``HopfPoint.parameter_for``) the
    guess is ``x_eq(p) + 2 rho Re(q)`` with period ``2 pi / omega``, then
    corrected by shooting at that fixed parameter.  ``rho`` is the normal-form
    amplitude ``|z|``; the component amplitudes are ``2 rho |q_j|``.
    """
    p = hopf.p.copy()
    p[hopf.k] = hopf.parameter_for(rho)
    xe = equilibrium(system, hopf.x, p)
    return periodic_orbit(system, flow, xe + 2 * rho * hopf.q.real, 2 * np.pi / hopf.omega,
                          p, measure=measure)
