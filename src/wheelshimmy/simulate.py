"""Time simulation of the full 8-state model ``U(x) x' = f(x, t)`` (Eq. 21).

The model is evaluated only through the generated kernels
(``wheelshimmy.generated.full_model``): ``rhs`` (``x' = U^-1 f``) and its
analytic ``jacobian``.  `simulate` integrates one run, `simulate_batch` many
(a parameter sweep, in parallel), `growth_rate` measures the exponential
rate and the frequency of ``psi(t)``.

The integrator, and why it is our own
-------------------------------------
The model is stiff: the tire-lag eigenvalue is about
``-(1 + C C_L V0)/C1`` (B22 of Eq. 24; ``C1 ~ 1.1e-6 V0 s/rad``), near
``-1e4 1/s`` at 100 in/s and ``-1.4e3 1/s`` at 1000 in/s, while the shimmy
mode of interest has ``|E_r| ~ 1-10 1/s`` and ``omega_s ~ 80-110 rad/s``:
an explicit method would be held to ``h < ~3/|lambda|`` for seconds of
simulated time.

* SciPy's stiff solvers (``solve_ivp`` with Radau, BDF, LSODA) run their
  step loop in Python: per step tens of microseconds of interpreter work and
  several Python calls of the right-hand side, which is 100x the cost of the
  compiled ``rhs`` itself (0.4 us).  A sweep of 120 runs of several seconds
  each (Fig. 10) is then minutes.
* Compiled libraries callable from numba were checked: ``numbalsoda``
  (LSODA; last release 2022) ships no wheel for this platform (its sdist
  needs a Fortran compiler), takes no user Jacobian and has no event or
  stop test; ``numbakit-ode`` has had no release since 2022.  The SUNDIALS
  bindings (``sundials4py``, ``scikit-sundae``) take the right-hand side as
  a Python callable, so the per-call overhead stays.
* So this module has a compact port of the 5th-order Radau IIA method of
  Hairer & Wanner (Solving ODEs II, Sec. IV.8) exactly as SciPy's
  ``Radau`` implements it (same simplified Newton iteration with the
  real/complex eigen-decomposition of the stage matrix, same 3rd-order error
  estimate, step-size controller and dense output), written with numba so
  that the whole step loop, the analytic Jacobian and the 8x8 real and
  complex LU factorisations run compiled.  Radau IIA is L-stable (the
  tire-lag mode is damped at any step) and of order 5, efficient at the
  tight tolerances (``rtol = 1e-8``) that growth rates of ``0.05 1/s`` need.
  `simulate_batch` runs many integrations in a ``prange`` loop.
  ``method="scipy-Radau"`` (or ``-BDF``, ``-LSODA``) runs SciPy's solver on
  the same generated kernels, as a cross-check.

A run stops early when the state becomes non-finite or ``|psi| > max_psi``
(shimmy divergence); the trajectory up to that time is kept and the
result's message says when and why.

The validity domain, as events
------------------------------
The model holds while the normal load N > 0 and the tire constants C, C1,
K1, C_L, mu1 of Eq. 22 stay > 0 at the instantaneous load and speed
(design.md).  These six quantities (`DOMAIN_QUANTITIES`, `_domain_events`:
the generated ``outputs`` and ``tire_constants``) are terminal events of the
integrator: after each accepted step their values are compared with those
at the start of the step, and a zero crossing is located on the step's
collocation polynomial by Brent's method to `EVENT_XTOL` + `EVENT_RTOL` |t|.
Where the right-hand side is singular at the boundary (it divides by C1)
no step across it is ever accepted; the step size then collapses in front
of it, and the crossing is located on the last accepted step's polynomial
extrapolated over the failed trial step.  The run stops there
(`LEFT_DOMAIN`), keeps the trajectory up to and including that instant, and
`DomainExit` says which quantity, when, its value and the load at which
Eq. 22 makes it zero.  Checking costs one evaluation of the six quantities
per step and never changes the steps taken.

The integrator (`_radau_integrate`, with `_locate_event` and the other
helpers above the model's entry points) takes the right-hand side, the
Jacobian and the event functions as arguments and knows nothing of the
model; `_radau5` and `_radau5_batch` pass the full model's kernels.  (The
helpers that receive those functions are inlined: a compiled function
passed on as an argument through a call that is not inlined keeps a
run-time address in the code, and numba then refuses to cache it.)
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numba
import numpy as np

from .generated import full_model, reduced_model
from .params import Parameters

__all__ = [
    "STATE_NAMES",
    "SimulationResult",
    "DomainExit",
    "LeftDomainError",
    "DOMAIN_QUANTITIES",
    "domain_values",
    "Oscillation",
    "steady_rolling",
    "simulate",
    "simulate_batch",
    "growth_rate",
]

STATE_NAMES = full_model.STATE_NAMES
_PSI = STATE_NAMES.index("psi")
_N_STATES = len(STATE_NAMES)

DEFAULT_RTOL = 1e-8
DEFAULT_ATOL = 1e-10
DEFAULT_DT_OUT = 1e-3
"""Spacing (s) of the output samples when neither ``t_eval`` nor ``n_out`` is given."""

# ---------------------------------------------------------------------------
# The generic integrator: Radau IIA with event location.  It knows no model:
# the right-hand side ``rhs(t, x, p, out)``, its Jacobian
# ``jacobian(t, x, p, out)`` and the event functions ``events(t, x, p, q, out)``
# are compiled functions passed in (numba specialises on them; a module-level
# entry point that passes module-level kernels is cached on disk, see
# `_radau5`).
# ---------------------------------------------------------------------------

# Status codes of the generic integrator (`_radau_integrate`).
SUCCESS = 0
BOUND_EXCEEDED = 1
NONFINITE = 2
EVENT = 3
STEP_TOO_SMALL = -1
MAX_STEPS = -2
RHS_NOT_FINITE = -3

# Why the last trial step failed (for STEP_TOO_SMALL).
_NEWTON_DIVERGED = 1
_NEWTON_NONFINITE = 2
_SINGULAR = 3

# Counters returned by the integrator.
_STEPS, _REJECTED, _RHS, _JAC, _LU, _REASON, _EVENTS = range(7)
_N_COUNTS = 7

# Radau IIA (order 5) constants: Hairer & Wanner, Sec. IV.8, as in SciPy.
_S6 = 6.0 ** 0.5
_C = np.array([(4 - _S6) / 10, (4 + _S6) / 10, 1.0])
_E = np.array([-13 - 7 * _S6, -13 + 7 * _S6, -1.0]) / 3
_MU_REAL = 3 + 3 ** (2 / 3) - 3 ** (1 / 3)
_MU_COMPLEX = complex(3 + 0.5 * (3 ** (1 / 3) - 3 ** (2 / 3)),
                      -0.5 * (3 ** (5 / 6) + 3 ** (7 / 6)))
_T = np.array([
    [0.09443876248897524, -0.14125529502095421, 0.03002919410514742],
    [0.25021312296533332, 0.20412935229379994, -0.38294211275726192],
    [1.0, 1.0, 0.0]])
_TI = np.array([
    [4.17871859155190428, 0.32768282076106237, 0.52337644549944951],
    [-4.17871859155190428, -0.32768282076106237, 0.47662355450055044],
    [0.50287263494578682, -2.57192694985560522, 0.59603920482822492]])
_TI_COMPLEX = _TI[1] + 1j * _TI[2]
_P = np.array([
    [13 / 3 + 7 * _S6 / 3, -23 / 3 - 22 * _S6 / 3, 10 / 3 + 5 * _S6],
    [13 / 3 - 7 * _S6 / 3, -23 / 3 + 22 * _S6 / 3, 10 / 3 - 5 * _S6],
    [1 / 3, -8 / 3, 10 / 3]])
_NEWTON_MAXITER = 6
_MIN_FACTOR = 0.2
_MAX_FACTOR = 10.0
_EPS = np.finfo(float).eps

EVENT_XTOL = 1e-13
"""Absolute tolerance (s) of an event's time: the located time is within
``EVENT_XTOL + EVENT_RTOL |t|`` of the zero of the event function along the
step's collocation polynomial (Brent's method)."""
EVENT_RTOL = 4.0 * _EPS
"""Relative tolerance of an event's time (see `EVENT_XTOL`)."""
_EVENT_MAXITER = 100


@numba.njit(cache=True)
def _lu_factor(a, piv):
    """LU with partial pivoting in place (``P a = L U``, full-row swaps in
    ``piv``); False if ``a`` is singular.  Real or complex ``a``."""
    n = a.shape[0]
    for k in range(n):
        p = k
        big = abs(a[k, k])
        for i in range(k + 1, n):
            if abs(a[i, k]) > big:
                big = abs(a[i, k])
                p = i
        piv[k] = p
        if big == 0.0:
            return False
        if p != k:
            for j in range(n):
                a[k, j], a[p, j] = a[p, j], a[k, j]
        inv = 1.0 / a[k, k]
        for i in range(k + 1, n):
            a[i, k] *= inv
            factor = a[i, k]
            for j in range(k + 1, n):
                a[i, j] -= factor * a[k, j]
    return True


@numba.njit(cache=True)
def _lu_solve(a, piv, b):
    """Solve ``A x = b`` in place with the factors of `_lu_factor`."""
    n = a.shape[0]
    for k in range(n):
        p = piv[k]
        if p != k:
            b[k], b[p] = b[p], b[k]
    for i in range(n):
        s = b[i]
        for j in range(i):
            s -= a[i, j] * b[j]
        b[i] = s
    for i in range(n - 1, -1, -1):
        s = b[i]
        for j in range(i + 1, n):
            s -= a[i, j] * b[j]
        b[i] = s / a[i, i]


@numba.njit(cache=True)
def _all_finite(v):
    for value in v.ravel():
        if not math.isfinite(value):
            return False
    return True


@numba.njit(cache=True)
def _rms_scaled(v, scale):
    """RMS of ``v / scale`` (``v`` of shape (n,) or (3, n), scale (n,))."""
    n = scale.size
    total = 0.0
    rows = v.size // n
    flat = v.ravel()
    for i in range(rows):
        for j in range(n):
            q = flat[i * n + j] / scale[j]
            total += q * q
    return math.sqrt(total / v.size)


@numba.njit(cache=True)
def _predict_factor(h_abs, h_abs_old, error_norm, error_norm_old):
    """Step-size factor of Hairer & Wanner's predictive controller (as SciPy)."""
    if error_norm_old < 0.0 or h_abs_old < 0.0 or error_norm == 0.0:
        multiplier = 1.0
    else:
        multiplier = h_abs / h_abs_old * (error_norm_old / error_norm) ** 0.25
    if error_norm == 0.0:
        return np.inf
    return min(1.0, multiplier) * error_norm ** -0.25


@numba.njit(cache=True, inline="always")
def _newton(rhs, p, t, y, h, Z0, scale, tol, LUr, pivr, LUc, pivc, Z, W, F, dW, tmp,
            f_real, f_complex, counts):
    """Simplified Newton iteration of the Radau collocation system.

    Returns (converged, iterations, rate, non_finite); ``Z`` holds the stage
    increments ``x(t + c_i h) - y``."""
    n = y.size
    m_real = _MU_REAL / h
    m_complex = _MU_COMPLEX / h
    for i in range(3):
        for j in range(n):
            W[i, j] = _TI[i, 0] * Z0[0, j] + _TI[i, 1] * Z0[1, j] + _TI[i, 2] * Z0[2, j]
            Z[i, j] = Z0[i, j]
    dW_norm_old = -1.0
    rate = -1.0
    converged = False
    non_finite = False
    k = 0
    for k in range(_NEWTON_MAXITER):
        for i in range(3):
            for j in range(n):
                tmp[j] = y[j] + Z[i, j]
            rhs(t + _C[i] * h, tmp, p, F[i])
        counts[_RHS] += 3
        if not _all_finite(F):
            non_finite = True
            break
        for j in range(n):
            f_real[j] = (_TI[0, 0] * F[0, j] + _TI[0, 1] * F[1, j] + _TI[0, 2] * F[2, j]
                         - m_real * W[0, j])
            f_complex[j] = (_TI_COMPLEX[0] * F[0, j] + _TI_COMPLEX[1] * F[1, j]
                            + _TI_COMPLEX[2] * F[2, j]
                            - m_complex * (W[1, j] + 1j * W[2, j]))
        _lu_solve(LUr, pivr, f_real)
        _lu_solve(LUc, pivc, f_complex)
        for j in range(n):
            dW[0, j] = f_real[j]
            dW[1, j] = f_complex[j].real
            dW[2, j] = f_complex[j].imag
        dW_norm = _rms_scaled(dW, scale)
        if dW_norm_old >= 0.0:
            rate = dW_norm / dW_norm_old
        if rate >= 0.0 and (rate >= 1.0 or
                            rate ** (_NEWTON_MAXITER - k) / (1.0 - rate) * dW_norm > tol):
            break
        for i in range(3):
            for j in range(n):
                W[i, j] += dW[i, j]
        for i in range(3):
            for j in range(n):
                Z[i, j] = _T[i, 0] * W[0, j] + _T[i, 1] * W[1, j] + _T[i, 2] * W[2, j]
        if dW_norm == 0.0 or (rate >= 0.0 and rate / (1.0 - rate) * dW_norm < tol):
            converged = True
            break
        dW_norm_old = dW_norm
    return converged, k + 1, rate, non_finite


@numba.njit(cache=True, inline="always")
def _initial_step(rhs, p, t0, y0, f0, t_end, h_max, rtol, atol):
    """Initial step of Hairer, Norsett & Wanner (Sec. II.4), as SciPy, order 3."""
    n = y0.size
    scale = atol + np.abs(y0) * rtol
    d0 = _rms_scaled(y0, scale)
    d1 = _rms_scaled(f0, scale)
    if d0 < 1e-5 or d1 < 1e-5:
        h0 = 1e-6
    else:
        h0 = 0.01 * d0 / d1
    h0 = min(h0, t_end - t0)
    y1 = y0 + h0 * f0
    f1 = np.empty(n)
    rhs(t0 + h0, y1, p, f1)
    d2 = _rms_scaled(f1 - f0, scale) / h0
    if d1 <= 1e-15 and d2 <= 1e-15:
        h1 = max(1e-6, h0 * 1e-3)
    else:
        h1 = (0.01 / max(d1, d2)) ** 0.25
    return min(100.0 * h0, h1, t_end - t0, h_max)


@numba.njit(cache=True)
def _dense(t, t_old, h, y_old, Q, out):
    """The collocation polynomial of the step from ``t_old`` (length ``h``)
    at time ``t``: ``y_old + Q (s, s^2, s^3)``, ``s = (t - t_old)/h``."""
    s = (t - t_old) / h
    for j in range(y_old.size):
        out[j] = y_old[j] + s * (Q[j, 0] + s * (Q[j, 1] + s * Q[j, 2]))


@numba.njit(cache=True)
def _crossed(g0, g1, direction):
    """True when an event value goes from ``g0`` to ``g1`` across zero in
    ``direction`` (> 0 upward, < 0 downward, 0 either); a value that lands
    exactly on zero counts as crossed then, not again when it leaves."""
    up = g0 < 0.0 <= g1
    down = g0 > 0.0 >= g1
    return (up and direction >= 0) or (down and direction <= 0)


@numba.njit(cache=True, inline="always")
def _event_value(events, p, q, i, t, t_old, h, y_old, Q, state, g, counts):
    _dense(t, t_old, h, y_old, Q, state)
    events(t, state, p, q, g)
    counts[_EVENTS] += 1
    return g[i]


@numba.njit(cache=True, inline="always")
def _locate_event(events, p, q, i, ta, tb, ga, gb, t_old, h, y_old, Q, state, g, counts):
    """Time of the zero of event ``i`` between ``ta`` (value ``ga``) and ``tb``
    (``gb``, of the other sign or zero) along the collocation polynomial of
    the step (`_dense`): Brent's method, as SciPy's ``brentq``, to
    ``EVENT_XTOL + EVENT_RTOL |t|``."""
    xpre, xcur, fpre, fcur = ta, tb, ga, gb
    if fpre == 0.0:
        return xpre
    if fcur == 0.0:
        return xcur
    xblk, fblk, spre, scur = 0.0, 0.0, 0.0, 0.0
    for _ in range(_EVENT_MAXITER):
        if fpre != 0.0 and fcur != 0.0 and (fpre < 0.0) != (fcur < 0.0):
            xblk, fblk = xpre, fpre
            spre = scur = xcur - xpre
        if abs(fblk) < abs(fcur):
            xpre, xcur, xblk = xcur, xblk, xcur
            fpre, fcur, fblk = fcur, fblk, fcur
        delta = 0.5 * (EVENT_XTOL + EVENT_RTOL * abs(xcur))
        sbis = 0.5 * (xblk - xcur)
        if fcur == 0.0 or abs(sbis) < delta:
            return xcur
        if abs(spre) > delta and abs(fcur) < abs(fpre):
            if xpre == xblk:
                stry = -fcur * (xcur - xpre) / (fcur - fpre)
            else:
                dpre = (fpre - fcur) / (xpre - xcur)
                dblk = (fblk - fcur) / (xblk - xcur)
                stry = -fcur * (fblk * dblk - fpre * dpre) / (dblk * dpre * (fblk - fpre))
            if 2.0 * abs(stry) < min(abs(spre), 3.0 * abs(sbis) - delta):
                spre, scur = scur, stry
            else:
                spre, scur = sbis, sbis
        else:
            spre, scur = sbis, sbis
        xpre, fpre = xcur, fcur
        if abs(scur) > delta:
            xcur += scur
        else:
            xcur += delta if sbis > 0.0 else -delta
        fcur = _event_value(events, p, q, i, xcur, t_old, h, y_old, Q, state, g, counts)
    return xcur


@numba.njit(cache=True, inline="always")
def _step_events(events, p, q, ev_direction, ev_terminal, ta, tb, g_a, g_b, t_old, h,
                 y_old, Q, state, g, cand_t, cand_i, ev_t, ev_x, ev_which, n_found, counts):
    """Locate the events whose values cross zero between ``g_a`` (at
    ``ta``) and ``g_b`` (at ``tb``) on the collocation polynomial of the
    step from ``t_old`` (length ``h``), record them in time order (``ev_t``, ``ev_x``, ``ev_which``,
    as far as they hold) up to and including the first terminal one.
    Returns (events found so far, index of the terminal event or -1, its time)."""
    n_cand = 0
    for i in range(ev_direction.size):
        if _crossed(g_a[i], g_b[i], ev_direction[i]):
            t_i = _locate_event(events, p, q, i, ta, tb, g_a[i], g_b[i], t_old, h,
                                y_old, Q, state, g, counts)
            k = n_cand                               # insertion: cand_t stays sorted
            while k > 0 and cand_t[k - 1] > t_i:
                cand_t[k] = cand_t[k - 1]
                cand_i[k] = cand_i[k - 1]
                k -= 1
            cand_t[k] = t_i
            cand_i[k] = i
            n_cand += 1
    for k in range(n_cand):
        i = cand_i[k]
        if n_found < ev_t.size:
            ev_t[n_found] = cand_t[k]
            ev_which[n_found] = i
            _dense(cand_t[k], t_old, h, y_old, Q, ev_x[n_found])
        n_found += 1
        if ev_terminal[i]:
            return n_found, i, cand_t[k]
    return n_found, -1, 0.0


@numba.njit(cache=True, inline="always")
def _radau_integrate(rhs, jacobian, events, p, q, x0, t0, t_end, t_out, rtol, atol,
                     bound_index, bound, h_max, h_first, max_steps, ev_direction, ev_terminal,
                     x_out, x_stop, ev_t, ev_x, ev_which, counts):
    """Integrate ``x' = rhs(t, x, p)`` from (t0, x0) to t_end with Radau IIA
    (order 5, as SciPy's ``Radau``); fill ``x_out[k]`` at ``t_out[k]``.

    Events (as SciPy's ``solve_ivp`` events): ``events(t, x, p, q, out)``
    writes the values of ``ev_direction.size`` event functions; after every
    accepted step each value is compared with its value at the start of the
    step, and a crossing of zero in ``ev_direction[i]`` (> 0 upward, < 0
    downward, 0 either) is located on the step's collocation polynomial
    (`_locate_event`, to ``EVENT_XTOL + EVENT_RTOL |t|``).  Events are
    recorded in time order in ``ev_t``, ``ev_x`` (state), ``ev_which``
    (index) as far as these hold; the first one with ``ev_terminal[i]``
    ends the run there (status `EVENT`, the index in ``counts[_REASON]``).
    A crossing inside a step that is then never accepted -- a boundary where
    ``rhs`` is singular, so the step size collapses in front of it -- is
    found when the step collapses: the events are extrapolated on the last
    accepted step's polynomial over the failed trial step (or the event
    tolerance, if longer) and, if one crosses there, located on it.  Two crossings of one event within a step
    are not seen (as in SciPy).  Events cost nothing when none is given and
    never change the steps taken.

    The run also stops when ``|x[bound_index]| > bound`` after a step
    (`BOUND_EXCEEDED`) or the state becomes non-finite.

    Returns (status, samples filled, time of the last state, last step size,
    events found); ``x_stop`` receives the last state (at that time)."""
    n = x0.size
    m = t_out.size
    n_ev = ev_direction.size
    for i in range(counts.size):
        counts[i] = 0
    newton_tol = max(10.0 * _EPS / rtol, min(0.03, math.sqrt(rtol)))

    y = x0.copy()
    f = np.empty(n)
    rhs(t0, y, p, f)
    counts[_RHS] += 1
    x_stop[:] = y
    k_out = 0
    n_found = 0
    while k_out < m and t_out[k_out] <= t0:
        x_out[k_out, :] = y
        k_out += 1
    if not (_all_finite(y) and _all_finite(f)):
        return RHS_NOT_FINITE, k_out, t0, 0.0, n_found
    g_old = np.empty(n_ev)
    g_new = np.empty(n_ev)
    g = np.empty(n_ev)
    cand_t = np.empty(n_ev)
    cand_i = np.empty(n_ev, dtype=np.int64)
    state = np.empty(n)
    if n_ev > 0:
        events(t0, y, p, q, g_old)
        counts[_EVENTS] += 1

    J = np.empty((n, n))
    jacobian(t0, y, p, J)
    counts[_JAC] += 1
    current_jac = True
    if h_first > 0.0:
        h_abs = h_first
    else:
        h_abs = _initial_step(rhs, p, t0, y, f, t_end, h_max, rtol, atol)
        counts[_RHS] += 1
    h_abs_old = -1.0
    error_norm_old = -1.0

    LUr = np.empty((n, n))
    LUc = np.empty((n, n), dtype=np.complex128)
    pivr = np.empty(n, dtype=np.int64)
    pivc = np.empty(n, dtype=np.int64)
    h_lu = -1.0
    Z = np.zeros((3, n))
    Z0 = np.zeros((3, n))
    W = np.empty((3, n))
    F = np.empty((3, n))
    dW = np.empty((3, n))
    tmp = np.empty(n)
    f_real = np.empty(n)
    f_complex = np.empty(n, dtype=np.complex128)
    ZE = np.empty(n)
    err = np.empty(n)
    scale = np.empty(n)
    y_new = np.empty(n)
    f_new = np.empty(n)
    y_old = y.copy()
    Q = np.zeros((n, 3))
    have_dense = False
    t_old = t0
    h_dense = 1.0
    t = t0
    n_iter = 0
    rate = -1.0

    while t < t_end:
        if counts[_STEPS] >= max_steps:
            x_stop[:] = y
            return MAX_STEPS, k_out, t, h_abs, n_found
        min_step = 10.0 * abs(np.nextafter(t, np.inf) - t)
        if h_abs > h_max:
            h_abs = h_max
            h_abs_old = -1.0
            error_norm_old = -1.0
        elif h_abs < min_step:
            h_abs = min_step
            h_abs_old = -1.0
            error_norm_old = -1.0

        rejected = False
        accepted = False
        error_norm = 0.0
        safety = 0.9
        t_new = t
        h = h_abs
        while not accepted:
            if h_abs < min_step:
                if n_ev > 0 and have_dense:
                    # the step collapsed: does an event cross just ahead -- within
                    # the last trial step or the event tolerance -- on the last
                    # accepted step's polynomial?
                    t_probe = t + max(h, EVENT_XTOL + EVENT_RTOL * abs(t))
                    _dense(t_probe, t_old, h_dense, y_old, Q, state)
                    events(t_probe, state, p, q, g_new)
                    counts[_EVENTS] += 1
                    n_found, which, t_event = _step_events(
                        events, p, q, ev_direction, ev_terminal, t, t_probe, g_old, g_new,
                        t_old, h_dense, y_old, Q, state, g, cand_t, cand_i, ev_t, ev_x, ev_which,
                        n_found, counts)
                    if which >= 0:
                        _dense(t_event, t_old, h_dense, y_old, Q, x_stop)
                        counts[_REASON] = which
                        return EVENT, k_out, t_event, h_abs, n_found
                x_stop[:] = y
                return STEP_TOO_SMALL, k_out, t, h_abs, n_found
            t_new = t + h_abs
            if t_new > t_end:
                t_new = t_end
            h = t_new - t
            h_abs = h
            if have_dense:
                for i in range(3):
                    s = (t + _C[i] * h - t_old) / h_dense
                    for j in range(n):
                        Z0[i, j] = (y_old[j] + s * (Q[j, 0] + s * (Q[j, 1] + s * Q[j, 2]))
                                    - y[j])
            else:
                Z0[:, :] = 0.0
            for j in range(n):
                scale[j] = atol[j] + abs(y[j]) * rtol

            converged = False
            while not converged:
                if h_lu != h:
                    for i in range(n):
                        for j in range(n):
                            LUr[i, j] = -J[i, j]
                            LUc[i, j] = -J[i, j]
                        LUr[i, i] += _MU_REAL / h
                        LUc[i, i] += _MU_COMPLEX / h
                    counts[_LU] += 1
                    if not (_lu_factor(LUr, pivr) and _lu_factor(LUc, pivc)):
                        h_lu = -1.0
                        counts[_REASON] = _SINGULAR
                        break
                    h_lu = h
                converged, n_iter, rate, non_finite = _newton(
                    rhs, p, t, y, h, Z0, scale, newton_tol, LUr, pivr, LUc, pivc, Z, W, F, dW,
                    tmp, f_real, f_complex, counts)
                if not converged:
                    counts[_REASON] = _NEWTON_NONFINITE if non_finite else _NEWTON_DIVERGED
                    if current_jac:
                        break
                    jacobian(t, y, p, J)
                    counts[_JAC] += 1
                    current_jac = True
                    h_lu = -1.0
            if not converged:
                h_abs *= 0.5
                h_lu = -1.0
                continue

            for j in range(n):
                y_new[j] = y[j] + Z[2, j]
                ZE[j] = (Z[0, j] * _E[0] + Z[1, j] * _E[1] + Z[2, j] * _E[2]) / h
                err[j] = f[j] + ZE[j]
                scale[j] = atol[j] + max(abs(y[j]), abs(y_new[j])) * rtol
            _lu_solve(LUr, pivr, err)
            error_norm = _rms_scaled(err, scale)
            safety = 0.9 * (2 * _NEWTON_MAXITER + 1) / (2 * _NEWTON_MAXITER + n_iter)
            if rejected and error_norm > 1.0:
                for j in range(n):
                    tmp[j] = y[j] + err[j]
                rhs(t, tmp, p, err)
                counts[_RHS] += 1
                for j in range(n):
                    err[j] += ZE[j]
                _lu_solve(LUr, pivr, err)
                error_norm = _rms_scaled(err, scale)
            if not math.isfinite(error_norm):
                error_norm = 1e300
            if error_norm > 1.0:
                factor = _predict_factor(h_abs, h_abs_old, error_norm, error_norm_old)
                h_abs *= max(_MIN_FACTOR, safety * factor)
                h_lu = -1.0
                rejected = True
                counts[_REJECTED] += 1
            else:
                accepted = True

        recompute_jac = n_iter > 2 and rate > 1e-3
        factor = _predict_factor(h_abs, h_abs_old, error_norm, error_norm_old)
        factor = min(_MAX_FACTOR, safety * factor)
        if not recompute_jac and factor < 1.2:
            factor = 1.0
        rhs(t_new, y_new, p, f_new)
        counts[_RHS] += 1
        if recompute_jac:
            jacobian(t_new, y_new, p, J)
            counts[_JAC] += 1
            current_jac = True
            h_lu = -1.0
        else:
            current_jac = False
        h_abs_old = h_abs
        error_norm_old = error_norm
        h_abs = h_abs * factor
        counts[_STEPS] += 1

        if not (_all_finite(y_new) and _all_finite(f_new)):
            x_stop[:] = y
            return NONFINITE, k_out, t, h_abs, n_found

        # dense output: y(t + s h) = y + Q (s, s^2, s^3)^T  (collocation polynomial)
        for j in range(n):
            for c in range(3):
                Q[j, c] = Z[0, j] * _P[0, c] + Z[1, j] * _P[1, c] + Z[2, j] * _P[2, c]
        have_dense = True
        t_old = t
        h_dense = h
        y_old[:] = y
        y[:] = y_new
        f[:] = f_new
        t = t_new
        which = -1
        t_event = t
        if n_ev > 0:
            events(t, y, p, q, g_new)
            counts[_EVENTS] += 1
            crossed = False
            for i in range(n_ev):
                crossed = crossed or _crossed(g_old[i], g_new[i], ev_direction[i])
            if crossed:
                n_found, which, t_event = _step_events(
                    events, p, q, ev_direction, ev_terminal, t_old, t, g_old, g_new, t_old,
                    h_dense, y_old, Q, state, g, cand_t, cand_i, ev_t, ev_x, ev_which, n_found,
                    counts)
            for i in range(n_ev):
                g_old[i] = g_new[i]
        t_filled = t if which < 0 else t_event
        while k_out < m and t_out[k_out] <= t_filled:
            _dense(t_out[k_out], t_old, h_dense, y_old, Q, x_out[k_out])
            k_out += 1
        if which >= 0:
            _dense(t_event, t_old, h_dense, y_old, Q, x_stop)
            counts[_REASON] = which
            return EVENT, k_out, t_event, h_abs, n_found
        if abs(y[bound_index]) > bound:
            x_stop[:] = y
            return BOUND_EXCEEDED, k_out, t, h_abs, n_found

    x_stop[:] = y
    return SUCCESS, k_out, t, h_abs, n_found


# ---------------------------------------------------------------------------
# The model's entry points: the full model's kernels and the validity domain
# as terminal events (module-level, so that numba caches them on disk).
# ---------------------------------------------------------------------------

# Status codes of `SimulationResult`: those of `_radau_integrate`, read for the model.
DIVERGED_PSI = BOUND_EXCEEDED
DIVERGED_NONFINITE = NONFINITE
LEFT_DOMAIN = EVENT

# The validity domain (design.md): these must stay > 0 along the motion.
DOMAIN_QUANTITIES = ("N", "C", "C1", "K1", "C_L", "mu1")
"""The normal load N (Eq. 4) and the tire constants of Eq. 22 that must stay
positive, in the order of the domain events."""
DOMAIN_UNITS = {"N": "lb", "C": "rad/lb", "C1": "s/rad", "K1": "lb/in", "C_L": "lb s/in",
                "mu1": "in lb/rad"}
_N_DOMAIN = len(DOMAIN_QUANTITIES)
_N_OUTPUTS = len(full_model.OUTPUT_NAMES)
_OUT_N = full_model.OUTPUT_NAMES.index("N")
_TC_C, _TC_C1, _TC_MU1, _TC_K1, _TC_CL = (reduced_model.TIRE_CONSTANT_NAMES.index(name)
                                          for name in ("C", "C1", "mu1", "K1", "C_L"))
assert _N_OUTPUTS == len(reduced_model.TIRE_CONSTANT_NAMES) == _N_DOMAIN   # out is their scratch
_P_V0 = full_model.PARAM_NAMES.index("V0")
_P_A = full_model.PARAM_NAMES.index("a")
_DOMAIN_DIRECTION = np.full(_N_DOMAIN, -1.0)


@numba.njit(cache=True)
def _domain_events(t, x, p, q, out):
    """The quantities that must stay > 0 for the model to hold
    (`DOMAIN_QUANTITIES`): the normal load N (lb, Eq. 4, from the generated
    ``outputs``) and the tire constants C, C1, K1, C_L, mu1 of Eq. 22 at that
    load and the speed ``V0 + a t`` (the generated ``tire_constants``, which
    takes ``q``, the reduced model's parameter vector).  ``out`` (6,) serves
    as the scratch space of both (no allocation: this runs once per step)."""
    full_model.outputs(t, x, p, out)
    N = out[_OUT_N]
    reduced_model.tire_constants(p[_P_V0] + p[_P_A] * t, N, q, out)
    C, C1, mu1, K1, C_L = out[_TC_C], out[_TC_C1], out[_TC_MU1], out[_TC_K1], out[_TC_CL]
    out[0], out[1], out[2], out[3], out[4], out[5] = N, C, C1, K1, C_L, mu1


@numba.njit(cache=True)
def _radau5(p, q, x0, t0, t_end, t_out, rtol, atol, max_psi, h_max, h_first, max_steps,
            ev_direction, x_out, x_stop, counts):
    """`_radau_integrate` on the full model (Eq. 21) with the validity
    domain's terminal events (``ev_direction``: all -1, or empty for none).
    Returns (status, samples filled, time of the last state, last step size);
    a start outside the domain returns `EVENT` at ``t0`` at once."""
    n_ev = ev_direction.size
    ev_terminal = np.ones(n_ev, dtype=np.bool_)
    ev_t = np.empty(n_ev)
    ev_x = np.empty((n_ev, x0.size))
    ev_which = np.empty(n_ev, dtype=np.int64)
    if n_ev > 0:
        g = np.empty(n_ev)
        _domain_events(t0, x0, p, q, g)
        for i in range(n_ev):
            if not g[i] > 0.0:
                for c in range(counts.size):
                    counts[c] = 0
                counts[_REASON] = i
                x_stop[:] = x0
                return EVENT, 0, t0, 0.0
    status, k, t, h, _ = _radau_integrate(
        full_model.rhs, full_model.jacobian, _domain_events, p, q, x0, t0, t_end, t_out, rtol,
        atol, _PSI, max_psi, h_max, h_first, max_steps, ev_direction, ev_terminal, x_out,
        x_stop, ev_t, ev_x, ev_which, counts)
    return status, k, t, h


@numba.njit(cache=True, parallel=True)
def _radau5_batch(P, Q, X0, t_end, T_out, rtol, atol, max_psi, h_max, max_steps, ev_direction,
                  X_out, X_stop, status, filled, t_stop, counts):
    """`_radau5` for every row of P (parameter vectors), in parallel."""
    for i in numba.prange(P.shape[0]):
        s, k, ts, _ = _radau5(P[i], Q[i], X0[i], 0.0, t_end[i], T_out[i], rtol, atol, max_psi,
                              h_max, 0.0, max_steps, ev_direction, X_out[i], X_stop[i],
                              counts[i])
        status[i] = s
        filled[i] = k
        t_stop[i] = ts


@numba.njit(cache=True)
def _outputs_along(t, x, p, out):
    row = np.empty(out.shape[1])
    for k in range(t.size):
        full_model.outputs(t[k], x[k], p, row)
        out[k, :] = row


# ---------------------------------------------------------------------------
# Results
# ---------------------------------------------------------------------------

@dataclass(frozen=True, eq=False)
class SimulationResult:
    """A simulated trajectory of the full model.

    ``t`` (n,) in s and ``x`` (n, 8) in the order `STATE_NAMES`; when the
    run stopped early (``status != 0``) the last row is the state at the
    stopping time.  ``status``: 0 reached ``t_end``; 1 diverged
    (``|psi| > max_psi``); 2 the state became non-finite; negative: the
    integration failed (-1 step size too small, -2 too many steps, -3 the
    right-hand side is not finite at ``x0``); 3 (`LEFT_DOMAIN`) the motion
    left the model's validity domain: ``domain_exit`` says which quantity,
    when, and its value.  ``message`` says which, when and why.  ``stats``:
    accepted and rejected steps, right-hand-side, Jacobian and event-function
    evaluations, LU factorisations.
    """

    t: np.ndarray
    x: np.ndarray
    params: Parameters
    status: int
    message: str
    t_end: float
    stats: dict
    domain_exit: DomainExit | None = None

    @property
    def success(self) -> bool:
        """True when the run reached ``t_end``."""
        return self.status == SUCCESS

    @property
    def diverged(self) -> bool:
        """True when the run stopped because the shimmy diverged."""
        return self.status in (DIVERGED_PSI, DIVERGED_NONFINITE)

    @property
    def left_domain(self) -> bool:
        """True when the run stopped where the motion leaves the model's
        validity domain (`domain_exit`)."""
        return self.status == LEFT_DOMAIN

    def state(self, name: str) -> np.ndarray:
        """The samples of state ``name`` (one of `STATE_NAMES`)."""
        if name not in STATE_NAMES:
            raise ValueError(f"state {name!r} is not one of {', '.join(STATE_NAMES)}")
        return self.x[:, STATE_NAMES.index(name)]

    def outputs(self, name: str) -> np.ndarray:
        """The samples of auxiliary quantity ``name`` (`full_model.OUTPUT_NAMES`:
        N, F_t, M_t, gamma, delta, road), from the generated ``outputs``."""
        if name not in full_model.OUTPUT_NAMES:
            raise ValueError(
                f"output {name!r} is not one of {', '.join(full_model.OUTPUT_NAMES)}")
        return self.all_outputs()[:, full_model.OUTPUT_NAMES.index(name)]

    def all_outputs(self) -> np.ndarray:
        """Every auxiliary quantity at every sample, shape (n, 6)."""
        out = np.empty((self.t.size, len(full_model.OUTPUT_NAMES)))
        _outputs_along(self.t, np.ascontiguousarray(self.x),
                       self.params.vector(full_model.PARAM_NAMES), out)
        return out


class LeftDomainError(ArithmeticError):
    """An analysis that needs a whole simulated run got one that stopped
    where the motion leaves the model's validity domain; ``result`` is that
    run (its ``domain_exit`` says which quantity, when, and its value)."""

    def __init__(self, message: str, result: SimulationResult):
        super().__init__(message)
        self.result = result


@dataclass(frozen=True)
class DomainExit:
    """Where a simulated motion leaves the model's validity domain.

    ``quantity``: which of `DOMAIN_QUANTITIES` reached zero -- the normal
    load ``"N"`` (lift-off: the tire leaves the ground, which the model's
    contact does not allow) or a tire constant of Eq. 22; ``t`` (s) the
    located crossing (within `EVENT_XTOL` + `EVENT_RTOL` |t| of the zero
    along the integrator's collocation polynomial); ``value`` the quantity
    there (in `DOMAIN_UNITS`, zero up to that tolerance); ``N`` (lb) and
    ``V`` (in/s) the normal load and the speed ``V0 + a t`` there;
    ``N_limit`` (lb) the load at which the quantity is zero at speed ``V``
    (0 for N; Eq. 22 is linear in N), and ``above`` whether the model
    needs ``N > N_limit`` (else ``N < N_limit``); None when the quantity
    does not depend on N.
    """

    quantity: str
    t: float
    value: float
    N: float
    V: float
    N_limit: float | None
    above: bool

    def describe(self) -> str:
        """One sentence: which quantity, when, its value, and the valid range."""
        unit = DOMAIN_UNITS[self.quantity]
        if self.quantity == "N":
            return (f"the normal load N fell to {self.value:.3g} lb at t = {self.t:.9g} s "
                    "(lift-off: the tire leaves the ground, which the model's contact does "
                    "not allow)")
        where = (f"; Eq. 22 keeps {self.quantity} > 0 only for N {'>' if self.above else '<'} "
                 f"{self.N_limit:.6g} lb at this speed" if self.N_limit is not None else "")
        return (f"the tire constant {self.quantity} of Eq. 22 fell to {self.value:.3g} {unit} "
                f"at t = {self.t:.9g} s, where N = {self.N:.6g} lb and V = {self.V:.6g} in/s"
                f"{where}")


@dataclass(frozen=True)
class Oscillation:
    """``psi(t) ~ c + A exp(rate t) cos(frequency t + phase)`` fitted after ``t_skip``.

    ``rate`` in 1/s (growth > 0 > decay), ``frequency`` in rad/s,
    ``amplitude`` the fitted ``A`` at ``t_skip``, ``residual`` the RMS of the
    fit's residual relative to the RMS of the signal (small: a clean single
    mode), ``n_samples`` the samples used.
    """

    rate: float
    frequency: float
    amplitude: float
    t_skip: float
    residual: float
    n_samples: int


# ---------------------------------------------------------------------------
# Public functions
# ---------------------------------------------------------------------------

def steady_rolling(params: Parameters, psi: float = 0.0) -> np.ndarray:
    """The state of steady rolling of the perfect wheel on a flat road,
    ``[0, 0, psi, eta0, 0, 0, 0, -V0/R_e]`` (Eq. 23); with ``psi = 0`` an
    exact equilibrium of the full model (except ``theta' = -V0/R_e``)."""
    x = np.zeros(_N_STATES)
    x[_PSI] = psi
    x[STATE_NAMES.index("eta")] = params.eta0
    x[STATE_NAMES.index("theta_dot")] = -params.V0 / params.R_e
    return x


METHODS = ("radau5", "scipy-Radau", "scipy-BDF", "scipy-LSODA")


def simulate(params: Parameters, t_end: float, x0=None, *, rtol: float = DEFAULT_RTOL,
             atol=DEFAULT_ATOL, max_psi: float = 0.5, method: str = "radau5",
             t_eval=None, n_out: int | None = None, max_step: float = math.inf,
             max_steps: int = 10_000_000, progress: bool = False) -> SimulationResult:
    """Integrate the full model (Eq. 21) from ``t = 0`` to ``t_end`` (s).

    ``x0`` (8,) defaults to steady rolling with ``psi = 0.01 rad``
    (`steady_rolling`).  Output samples: ``t_eval`` (increasing, within
    [0, t_end]) or ``n_out`` equally spaced samples, by default one per
    millisecond.  ``rtol``/``atol`` (scalar or (8,)) are the usual
    mixed error tolerances.  The run stops with ``status`` 1 when
    ``|psi| > max_psi`` (rad) and 2 when the state becomes non-finite,
    keeping the trajectory up to that time.  It stops with ``status`` 3
    (`LEFT_DOMAIN`) at the first instant the motion leaves the model's
    validity domain -- the normal load N or one of the tire constants C, C1,
    K1, C_L, mu1 of Eq. 22 (at the instantaneous load and speed) reaches
    zero -- located within the step (`EVENT_XTOL`); the trajectory is kept
    up to and including that instant and ``domain_exit`` says which
    quantity, when, and its value.  A start outside the domain stops at
    ``t = 0``.  ``method``: ``"radau5"``
    (compiled Radau IIA, see the module docstring) or ``"scipy-Radau"``,
    ``"scipy-BDF"``, ``"scipy-LSODA"`` (SciPy's ``solve_ivp`` on the same
    generated kernels).  ``progress=True`` shows a progress bar (the run is
    done in pieces; radau5 only).
    """
    x0 = steady_rolling(params, 0.01) if x0 is None else _checked_x0(x0)
    t_end = _checked_t_end(t_end)
    t_eval = _output_times(t_end, t_eval, n_out)
    rtol, atol = _checked_tolerances(rtol, atol)
    max_psi = _checked_positive("max_psi", max_psi)
    max_step = _checked_positive("max_step", max_step, allow_inf=True)
    if method not in METHODS:
        raise ValueError(f"method = {method!r} is not one of {', '.join(METHODS)}")
    p = params.vector(full_model.PARAM_NAMES)
    q = params.vector(reduced_model.PARAM_NAMES)
    if method != "radau5":
        return _simulate_scipy(params, p, q, x0, t_end, t_eval, rtol, atol, max_psi, max_step,
                               method.removeprefix("scipy-"))
    pieces = _progress_pieces(t_end, t_eval) if progress else [(t_end, t_eval.size)]
    x_out = np.empty((t_eval.size, _N_STATES))
    counts = np.zeros(_N_COUNTS, dtype=np.int64)
    totals = np.zeros(_N_COUNTS, dtype=np.int64)
    x_stop = np.empty(_N_STATES)
    t_start, y, h, filled, status = 0.0, x0, 0.0, 0, SUCCESS
    bar = _progress_bar(t_end) if progress else None
    for t_piece, k_piece in pieces:
        status, k, t_last, h = _radau5(p, q, y, t_start, t_piece, t_eval[filled:k_piece],
                                       rtol, atol, max_psi, max_step, h, max_steps,
                                       _DOMAIN_DIRECTION, x_out[filled:k_piece], x_stop, counts)
        filled += k
        totals += counts
        if bar is not None:
            bar.update(t_last - t_start)
        t_start, y = t_last, x_stop.copy()
        if status != SUCCESS:
            break
    if bar is not None:
        bar.close()
    totals[_REASON] = counts[_REASON]
    return _result(params, t_eval, x_out, filled, status, t_start, x_stop, t_end,
                   max_psi, max_steps, totals)


def simulate_batch(params_list, t_end, x0=None, *, t_eval, rtol: float = DEFAULT_RTOL,
                   atol=DEFAULT_ATOL, max_psi: float = 0.5, max_step: float = math.inf,
                   max_steps: int = 10_000_000) -> list[SimulationResult]:
    """`simulate` (method radau5) for each of ``params_list``, in parallel
    (numba ``prange`` over the runs).

    ``t_end``: scalar or one per run; ``x0``: None (steady rolling with
    ``psi = 0.01``), (8,) or (n, 8); ``t_eval``: (m,) shared or (n, m), one
    row of output times per run, each within [0, t_end of that run].  Each
    run stops where it leaves the validity domain, as in `simulate`.
    """
    params_list = list(params_list)
    n = len(params_list)
    if n == 0:
        raise ValueError("params_list is empty: nothing to simulate")
    t_end = np.broadcast_to(np.asarray(t_end, dtype=float), (n,)).copy()
    for value in t_end:
        _checked_t_end(value)
    if x0 is None:
        X0 = np.array([steady_rolling(par, 0.01) for par in params_list])
    else:
        x0 = np.asarray(x0, dtype=float)
        rows = [x0] * n if x0.ndim == 1 else list(x0)
        if len(rows) != n:
            raise ValueError(f"x0 has {len(rows)} rows, expected one per run ({n})")
        X0 = np.array([_checked_x0(row) for row in rows])
    T_out = np.asarray(t_eval, dtype=float)
    T_out = np.broadcast_to(T_out, (n, T_out.shape[-1])).copy() if T_out.ndim == 1 else T_out.copy()
    if T_out.shape[0] != n:
        raise ValueError(f"t_eval has {T_out.shape[0]} rows, expected one per run ({n})")
    for i in range(n):
        _output_times(t_end[i], T_out[i], None)
    rtol, atol = _checked_tolerances(rtol, atol)
    max_psi = _checked_positive("max_psi", max_psi)
    max_step = _checked_positive("max_step", max_step, allow_inf=True)
    P = np.array([par.vector(full_model.PARAM_NAMES) for par in params_list])
    Q = np.array([par.vector(reduced_model.PARAM_NAMES) for par in params_list])
    X_out = np.empty((n, T_out.shape[1], _N_STATES))
    X_stop = np.empty((n, _N_STATES))
    status = np.empty(n, dtype=np.int64)
    filled = np.empty(n, dtype=np.int64)
    t_stop = np.empty(n)
    counts = np.zeros((n, _N_COUNTS), dtype=np.int64)
    _radau5_batch(P, Q, X0, t_end, T_out, rtol, atol, max_psi, max_step, max_steps,
                  _DOMAIN_DIRECTION, X_out, X_stop, status, filled, t_stop, counts)
    return [_result(params_list[i], T_out[i], X_out[i], filled[i], status[i], t_stop[i],
                    X_stop[i], t_end[i], max_psi, max_steps, counts[i]) for i in range(n)]


def growth_rate(result: SimulationResult, t_skip: float | None = None, *,
                state: str = "psi") -> Oscillation:
    """Exponential rate (1/s) and frequency (rad/s) of ``psi(t)`` (or another
    state) after the transients, from the samples with ``t >= t_skip``
    (default: after the first quarter of the record).

    Method: linear prediction (Prony's method for one damped sinusoid).  A
    sum ``y_k = c + Re(a z^k)`` with ``z = exp((rate + i frequency) dt)``
    satisfies exactly ``y_{k+2m} = a1 y_{k+m} + a2 y_k + b`` with
    ``z^m`` and its conjugate the roots of ``w^2 - a1 w - a2``.  The three
    coefficients are fitted by linear least squares over every sample after
    ``t_skip``; ``rate = ln|z^m| / (m dt)``, ``frequency = arg(z^m) / (m dt)``.
    The lag ``m`` is chosen (from a zero-crossing estimate of the frequency)
    so that ``z^m`` turns by about 60 degrees, which keeps the fit well
    conditioned.  Faster modes that have decayed by ``t_skip`` do not bias
    it; a constant offset ``c`` is allowed.  The samples must be equally
    spaced (the final sample of an early-stopped run is dropped).
    ``Oscillation.residual`` measures how well one damped sinusoid explains
    the data.
    """
    t, y = result.t, result.state(state)
    if not result.success and t.size > 2:
        t, y = t[:-1], y[:-1]
    if t_skip is None:
        t_skip = t[0] + 0.25 * (t[-1] - t[0])
    keep = t >= t_skip
    t, y = t[keep], y[keep]
    if t.size < 16:
        raise ValueError(f"t_skip = {t_skip!r} s leaves {t.size} samples: need at least 16")
    dt = np.diff(t)
    if np.ptp(dt) > 1e-6 * dt.mean():
        raise ValueError("growth_rate needs equally spaced samples (simulate with n_out or a "
                         "uniform t_eval)")
    dt = (t[-1] - t[0]) / (t.size - 1)
    centred = y - y.mean()
    crossings = np.count_nonzero(np.signbit(centred[1:]) != np.signbit(centred[:-1]))
    if crossings < 4:
        raise ValueError(f"{state} does not oscillate after t_skip = {t_skip:.6g} s "
                         f"({crossings} zero crossings): no frequency to fit")
    omega_rough = math.pi * crossings / (t[-1] - t[0])
    lag = max(1, int(round((math.pi / 3) / (omega_rough * dt))))
    if 2 * lag + 3 > y.size:
        raise ValueError(f"too few samples after t_skip = {t_skip:.6g} s for one period")
    A = np.column_stack([y[lag:-lag], y[:-2 * lag], np.ones(y.size - 2 * lag)])
    (a1, a2, _), *_ = np.linalg.lstsq(A, y[2 * lag:], rcond=None)
    roots = np.roots([1.0, -a1, -a2])
    if abs(roots[0].imag) == 0.0:
        raise ValueError(f"{state} after t_skip = {t_skip:.6g} s is not a damped sinusoid "
                         "(the prediction polynomial has real roots)")
    w = roots[np.argmax(roots.imag)]
    rate = math.log(abs(w)) / (lag * dt)
    frequency = math.atan2(w.imag, w.real) / (lag * dt)
    tau = t - t[0]
    envelope = np.exp(rate * tau)
    basis = np.column_stack([envelope * np.cos(frequency * tau),
                             envelope * np.sin(frequency * tau), np.ones_like(tau)])
    coef, *_ = np.linalg.lstsq(basis, y, rcond=None)
    resid = y - basis @ coef
    rms = math.sqrt(np.mean(centred ** 2))
    return Oscillation(rate=rate, frequency=frequency, amplitude=float(np.hypot(*coef[:2])),
                       t_skip=float(t_skip),
                       residual=float(math.sqrt(np.mean(resid ** 2)) / rms) if rms else 0.0,
                       n_samples=int(t.size))


# ---------------------------------------------------------------------------
# Helpers
# ---------------------------------------------------------------------------

def _checked_t_end(t_end) -> float:
    try:
        value = float(t_end)
    except (TypeError, ValueError):
        raise ValueError(f"t_end = {t_end!r} is not a number (s)") from None
    if not (math.isfinite(value) and value > 0):
        raise ValueError(f"t_end = {t_end!r} must be a finite time > 0 s")
    return value


def _checked_x0(x0) -> np.ndarray:
    x = np.asarray(x0, dtype=float)
    if x.shape != (_N_STATES,):
        raise ValueError(f"x0 must have shape ({_N_STATES},) (states {', '.join(STATE_NAMES)}), "
                         f"got shape {x.shape}")
    if not np.all(np.isfinite(x)):
        bad = STATE_NAMES[int(np.argmin(np.isfinite(x)))]
        raise ValueError(f"x0 is not finite: x0[{bad}] = {x[STATE_NAMES.index(bad)]!r}")
    return x.copy()


def _checked_positive(name: str, value, *, allow_inf: bool = False) -> float:
    value = float(value)
    if not (value > 0 and (allow_inf or math.isfinite(value))):
        raise ValueError(f"{name} = {value!r} must be > 0")
    return value


def _checked_tolerances(rtol, atol):
    rtol = _checked_positive("rtol", rtol)
    atol = np.broadcast_to(np.asarray(atol, dtype=float), (_N_STATES,)).copy() \
        if np.ndim(atol) == 0 else np.asarray(atol, dtype=float)
    if atol.shape != (_N_STATES,) or not np.all((atol > 0) & np.isfinite(atol)):
        raise ValueError(f"atol must be > 0, a scalar or one per state ({_N_STATES}), got {atol!r}")
    return rtol, atol


def _output_times(t_end: float, t_eval, n_out) -> np.ndarray:
    if t_eval is not None and n_out is not None:
        raise ValueError("give t_eval or n_out, not both")
    if t_eval is None:
        if n_out is None:
            n_out = int(round(t_end / DEFAULT_DT_OUT)) + 1
        if int(n_out) != n_out or n_out < 2:
            raise ValueError(f"n_out = {n_out!r} must be an integer >= 2")
        return np.linspace(0.0, t_end, int(n_out))
    t_eval = np.asarray(t_eval, dtype=float)
    if t_eval.ndim != 1 or t_eval.size == 0:
        raise ValueError(f"t_eval must be a non-empty 1-D array, got shape {t_eval.shape}")
    if not np.all(np.isfinite(t_eval)) or np.any(np.diff(t_eval) < 0):
        raise ValueError("t_eval must be finite and increasing")
    if t_eval[0] < 0 or t_eval[-1] > t_end:
        raise ValueError(f"t_eval must lie within [0, t_end = {t_end!r}] s, "
                         f"got [{t_eval[0]!r}, {t_eval[-1]!r}]")
    return np.ascontiguousarray(t_eval)


def _progress_pieces(t_end: float, t_eval: np.ndarray, pieces: int = 50):
    """(end time, number of output samples up to it) of each piece of a run."""
    ends = np.linspace(0.0, t_end, pieces + 1)[1:]
    return [(float(end), int(np.searchsorted(t_eval, end, side="right"))) for end in ends]


def _progress_bar(t_end: float):
    from tqdm import tqdm
    return tqdm(total=t_end, unit="s", desc="simulate", disable=None,
                bar_format="{l_bar}{bar}| {n:.3g}/{total:.3g} s simulated [{elapsed}]")


def _result(params, t_eval, x_out, filled, status, t_stop, x_stop, t_end, max_psi,
            max_steps, counts) -> SimulationResult:
    filled = int(filled)
    t, x = t_eval[:filled].copy(), x_out[:filled].copy()
    if status != SUCCESS and (filled == 0 or t_stop > t[-1]):
        t = np.append(t, t_stop)
        x = np.vstack([x, x_stop])
    stats = {"steps": int(counts[_STEPS]), "rejected": int(counts[_REJECTED]),
             "rhs": int(counts[_RHS]), "jacobian": int(counts[_JAC]), "lu": int(counts[_LU]),
             "events": int(counts[_EVENTS])}
    exit_ = (domain_exit(params, float(t_stop), x_stop, DOMAIN_QUANTITIES[int(counts[_REASON])])
             if status == LEFT_DOMAIN else None)
    message = _message(int(status), float(t_stop), x_stop, t_end, max_psi, max_steps,
                       int(counts[_REASON]), stats["steps"], exit_)
    return SimulationResult(t=t, x=x, params=params, status=int(status), message=message,
                            t_end=float(t_end), stats=stats, domain_exit=exit_)


def domain_values(params: Parameters, t: float, x) -> dict[str, float]:
    """The quantities of `DOMAIN_QUANTITIES` at time ``t`` (s) and state
    ``x``: N (lb) from the generated ``outputs`` and the tire constants of
    Eq. 22 at that load and the speed ``V0 + a t`` (generated
    ``tire_constants``); the model holds while all are > 0."""
    g = np.empty(_N_DOMAIN)
    _domain_events(float(t), np.ascontiguousarray(x, dtype=float),
                   params.vector(full_model.PARAM_NAMES),
                   params.vector(reduced_model.PARAM_NAMES), g)
    return dict(zip(DOMAIN_QUANTITIES, (float(v) for v in g)))


def domain_exit(params: Parameters, t: float, x, quantity: str) -> DomainExit:
    """The `DomainExit` of ``quantity`` at (t, x): its value, the load and
    speed there and, for a tire constant, the load where it is zero."""
    values = domain_values(params, t, x)
    N, V = values["N"], params.V0 + params.a * t
    if quantity == "N":
        return DomainExit("N", t, values["N"], N, V, 0.0, True)
    # Eq. 22 is linear in N: the zero from the values at two loads
    k0 = getattr(params.tire_constants(N, V), quantity)
    k1 = getattr(params.tire_constants(N + 1.0, V), quantity)
    slope = k1 - k0
    limit = None if slope == 0 else N - k0 / slope
    return DomainExit(quantity, t, values[quantity], N, V, limit, slope > 0)


def _message(status, t_stop, x_stop, t_end, max_psi, max_steps, reason, steps,
             exit_=None) -> str:
    if status == LEFT_DOMAIN:
        return (f"stopped where the motion leaves the model's validity domain: "
                f"{exit_.describe()}; trajectory kept up to that time")
    if status == SUCCESS:
        return f"reached t_end = {t_end:.6g} s" + (f" in {steps} steps" if steps else "")
    if status == DIVERGED_PSI:
        return (f"diverged at t = {t_stop:.6g} s: |psi| = {abs(x_stop[_PSI]):.4g} rad exceeds "
                f"max_psi = {max_psi:.4g} rad (shimmy grows); trajectory kept up to that time")
    if status == DIVERGED_NONFINITE:
        return (f"diverged at t = {t_stop:.6g} s: the next state is not finite (NaN or inf); "
                f"trajectory kept up to the last finite state at t = {t_stop:.6g} s")
    if status == STEP_TOO_SMALL:
        why = {_NEWTON_NONFINITE: "the right-hand side is not finite at the trial stages "
                                  "(the state left the model's domain)",
               _SINGULAR: "the Newton matrix is singular",
               _NEWTON_DIVERGED: "the Newton iteration of the implicit stages does not "
                                 "converge"}.get(reason, "the error test keeps failing")
        return (f"failed to converge at t = {t_stop:.6g} s: the step size fell below the "
                f"smallest allowed at that time because {why}")
    if status == MAX_STEPS:
        return (f"failed to converge at t = {t_stop:.6g} s: max_steps = {max_steps} steps "
                f"used before t_end = {t_end:.6g} s (step size collapsed or tolerances too tight)")
    if status == RHS_NOT_FINITE:
        return "failed at t = 0 s: the right-hand side is not finite at x0"
    return f"failed at t = {t_stop:.6g} s (status {status})"


def _simulate_scipy(params, p, q, x0, t_end, t_eval, rtol, atol, max_psi, max_step, method):
    """SciPy's solve_ivp on the generated rhs and Jacobian (cross-check),
    with the same stops: ``|psi| > max_psi`` and the domain events (as
    solve_ivp events: crossings within accepted steps only)."""
    from scipy.integrate import solve_ivp

    def fun(t, x):
        out = np.empty(_N_STATES)
        full_model.rhs(t, np.ascontiguousarray(x), p, out)
        return out

    def jac(t, x):
        out = np.empty((_N_STATES, _N_STATES))
        full_model.jacobian(t, np.ascontiguousarray(x), p, out)
        return out

    def escape(t, x):
        return max_psi - abs(x[_PSI])
    escape.terminal = True

    def domain_event(i):
        def value(t, x):
            g = np.empty(_N_DOMAIN)
            _domain_events(t, np.ascontiguousarray(x), p, q, g)
            return g[i]
        value.terminal, value.direction = True, -1.0
        return value

    counts = np.zeros(_N_COUNTS, dtype=np.int64)
    start = domain_values(params, 0.0, x0)
    outside = [i for i, name in enumerate(DOMAIN_QUANTITIES) if not start[name] > 0]
    if outside:
        counts[_REASON] = outside[0]
        return _result(params, t_eval, np.empty((0, _N_STATES)), 0, LEFT_DOMAIN, 0.0, x0,
                       t_end, max_psi, 0, counts)
    sol = solve_ivp(fun, (0.0, t_end), x0, method=method, t_eval=t_eval, rtol=rtol, atol=atol,
                    jac=jac, events=[escape] + [domain_event(i) for i in range(_N_DOMAIN)],
                    max_step=max_step)
    t, x = sol.t, sol.y.T
    counts[_RHS], counts[_JAC], counts[_LU] = sol.nfev, sol.njev, sol.nlu
    if sol.status == 1:
        fired = min((times[0], k) for k, times in enumerate(sol.t_events) if times.size)[1]
        t_stop, x_stop = sol.t_events[fired][0], sol.y_events[fired][0]
        status = DIVERGED_PSI if fired == 0 else LEFT_DOMAIN
        counts[_REASON] = fired - 1
    elif sol.status == 0:
        t_stop, x_stop, status = t_end, (x[-1] if t.size else x0), SUCCESS
    else:
        t_stop = t[-1] if t.size else 0.0
        x_stop = x[-1] if t.size else x0
        result = _result(params, t, x, t.size, STEP_TOO_SMALL, t_stop, x_stop, t_end,
                         max_psi, 0, counts)
        return SimulationResult(t=result.t, x=result.x, params=params, status=STEP_TOO_SMALL,
                                message=f"failed to converge: scipy {method}: {sol.message}",
                                t_end=t_end, stats=result.stats)
    return _result(params, t, x, t.size, status, t_stop, x_stop, t_end, max_psi, 0, counts)
