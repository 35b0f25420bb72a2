"""Radau IIA (order 5) with event location, compiled with numba; model-free.

A compact port of the 5th-order Radau IIA method of Hairer & Wanner
(Solving ODEs II, Sec. IV.8) exactly as SciPy's ``Radau`` implements it:
the same simplified Newton iteration with the real/complex eigen-decomposition
of the stage matrix, the same 3rd-order error estimate, step-size controller
and dense output.  It is written with numba so that the whole step loop, the
user's Jacobian and the real and complex LU factorisations run compiled.
Why our own and not a library: see ``wheelshimmy.simulate``'s docstring
(SciPy's step loop runs in Python; the compiled ODE libraries callable from
numba are unmaintained or take no Jacobian and no events).

`integrate` takes the right-hand side ``rhs(t, y, p, out)``, its Jacobian
``jacobian(t, y, p, out)`` and the event functions ``events(t, y, p, q,
out)`` as compiled functions and knows nothing of any model.  Events are
checked after every accepted step (their values against those at the start
of the step); a crossing in the requested direction is located on the step's
collocation polynomial by Brent's method to `EVENT_XTOL` + `EVENT_RTOL` |t|.
Where the right-hand side is singular at an event's boundary no step across
it is accepted; the step size then collapses in front of it, and the
crossing is located on the last accepted step's polynomial extrapolated over
the failed trial step.

`integrate` and the helpers that receive the compiled functions are
``inline="always"``: numba caches a function on disk only if the compiled
functions it calls are resolved at compile time, and a compiled function
passed on as an argument through a call that is not inlined keeps a
run-time address in the code.  A caller binds a model by calling
`integrate` from a module-level function that passes module-level kernels
(``derivation/templates/``, rendered per model variant into
``generated/<variant>/``).
"""
from __future__ import annotations

import math

import numba
import numpy as np

# Status codes of the generic integrator (`integrate`).
SUCCESS = 0
BOUND_EXCEEDED = 1
NONFINITE = 2
EVENT = 3
STEP_TOO_SMALL = -1
MAX_STEPS = -2
RHS_NOT_FINITE = -3

# Why the last trial step failed (for STEP_TOO_SMALL).
NEWTON_DIVERGED = 1
NEWTON_NONFINITE = 2
SINGULAR = 3

# Counters returned by the integrator.
STEPS, REJECTED, RHS_CALLS, JAC_CALLS, LU_CALLS, REASON, EVENTS = range(7)
N_COUNTS = 7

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
        counts[RHS_CALLS] += 3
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
    counts[EVENTS] += 1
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
def integrate(rhs, jacobian, events, p, q, x0, t0, t_end, t_out, rtol, atol,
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
    ends the run there (status `EVENT`, the index in ``counts[REASON]``).
    A crossing inside a step that is then never accepted -- a boundary where
    ``rhs`` is singular, so the step size collapses in front of it -- is
    found when the step collapses: the events are extrapolated on the last
    accepted step's polynomial over the failed trial step (or the event
    tolerance, if longer) and, if one crosses there, located on it.  Two
    crossings of one event within a step are not seen (as in SciPy).  Events cost nothing when none is given and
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
    counts[RHS_CALLS] += 1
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
        counts[EVENTS] += 1

    J = np.empty((n, n))
    jacobian(t0, y, p, J)
    counts[JAC_CALLS] += 1
    current_jac = True
    if h_first > 0.0:
        h_abs = h_first
    else:
        h_abs = _initial_step(rhs, p, t0, y, f, t_end, h_max, rtol, atol)
        counts[RHS_CALLS] += 1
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
        if counts[STEPS] >= max_steps:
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
                    counts[EVENTS] += 1
                    n_found, which, t_event = _step_events(
                        events, p, q, ev_direction, ev_terminal, t, t_probe, g_old, g_new,
                        t_old, h_dense, y_old, Q, state, g, cand_t, cand_i, ev_t, ev_x, ev_which,
                        n_found, counts)
                    if which >= 0:
                        _dense(t_event, t_old, h_dense, y_old, Q, x_stop)
                        counts[REASON] = which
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
                    counts[LU_CALLS] += 1
                    if not (_lu_factor(LUr, pivr) and _lu_factor(LUc, pivc)):
                        h_lu = -1.0
                        counts[REASON] = SINGULAR
                        break
                    h_lu = h
                converged, n_iter, rate, non_finite = _newton(
                    rhs, p, t, y, h, Z0, scale, newton_tol, LUr, pivr, LUc, pivc, Z, W, F, dW,
                    tmp, f_real, f_complex, counts)
                if not converged:
                    counts[REASON] = NEWTON_NONFINITE if non_finite else NEWTON_DIVERGED
                    if current_jac:
                        break
                    jacobian(t, y, p, J)
                    counts[JAC_CALLS] += 1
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
                counts[RHS_CALLS] += 1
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
                counts[REJECTED] += 1
            else:
                accepted = True

        recompute_jac = n_iter > 2 and rate > 1e-3
        factor = _predict_factor(h_abs, h_abs_old, error_norm, error_norm_old)
        factor = min(_MAX_FACTOR, safety * factor)
        if not recompute_jac and factor < 1.2:
            factor = 1.0
        rhs(t_new, y_new, p, f_new)
        counts[RHS_CALLS] += 1
        if recompute_jac:
            jacobian(t_new, y_new, p, J)
            counts[JAC_CALLS] += 1
            current_jac = True
            h_lu = -1.0
        else:
            current_jac = False
        h_abs_old = h_abs
        error_norm_old = error_norm
        h_abs = h_abs * factor
        counts[STEPS] += 1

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
            counts[EVENTS] += 1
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
            counts[REASON] = which
            return EVENT, k_out, t_event, h_abs, n_found
        if abs(y[bound_index]) > bound:
            x_stop[:] = y
            return BOUND_EXCEEDED, k_out, t, h_abs, n_found

    x_stop[:] = y
    return SUCCESS, k_out, t, h_abs, n_found
