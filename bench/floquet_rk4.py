"""Strong baselines for the Floquet map: classical RK4 monodromies in numba.

What a numba user who knows the problem would write for E_max (Eq. 31) of
Eq. 24 with N(t) = N0 + delta_N cos(omega t): the 16-state variational
system W' = B(t) W, W(0) = I, over one period P with the classical
4th-order Runge-Kutta method (4 x 4 products, B from the generated
``reduced_model.matrix`` at t, t + h/2, t + h, the end value reused as the
next step's start), E_max = ln(max |eig W(P)|) / P, points in ``prange``.
Two step rules:

* ``rk4_rule_map`` -- one global a-priori rule (issue 15):
  ``n = max(16, ceil(P max|B22| / 2.5), ceil(44 P omega_s))``, max|B22|
  over the load cycle (B22 is monotone in N, so at N0 +- |delta_N|), omega_s
  of [B] at the mean load: RK4's stability limit h |lambda_f| < 2.78 on the
  fast tire mode (|lambda_f| ~ |B22|) with a margin, and 44 steps per
  shimmy oscillation for 1e-6 1/s.
* ``rk4_doubling_map`` -- per-point step doubling, nothing tuned: from 16
  steps, double until two successive finite E_max differ by at most 1e-6
  1/s, keep the finer (an unstable run, ``UNSTABLE``, never passes).

RK4 does not preserve det W (its stability polynomial is not exp at
h |lambda_f| ~ 2.5), so there is no Liouville check here: the accuracy of
these baselines is measured against the reference in the benchmark.
"""
from __future__ import annotations

import math

import numba
import numpy as np

from wheelshimmy.generated import reduced_model
from wheelshimmy.numerics.quartic import characteristic_polynomial, two_real_and_pair

ROW_HEAD = 5
"""Row of a point: [V0, T, N0, delta_N, omega, *p] (as ``floquet``'s rows)."""
UNSTABLE = 1e100
"""A monodromy with an entry above this is an RK4 instability (h |lambda_f|
beyond the stability interval), reported as E_max = inf: a physical
|E_max| P on these maps is below 100, so |W| < e^100 ~ 1e43.  Without it,
two successive overflowing runs (E ~ 709 / P) would pass the doubling test."""


@numba.njit(inline="always")
def _matrix(t, row, out):
    reduced_model.matrix(row[0], row[1], row[2] + row[3] * math.cos(row[4] * t),
                         row[ROW_HEAD:], out)


@numba.njit(inline="always")
def _mul(a, b, out):
    for i in range(4):
        for j in range(4):
            out[i, j] = a[i, 0] * b[0, j] + a[i, 1] * b[1, j] + a[i, 2] * b[2, j] + a[i, 3] * b[3, j]


@numba.njit(cache=True)
def rk4_emax(row, n_steps):
    """E_max (1/s) of one point with ``n_steps`` RK4 steps per period."""
    period = 2.0 * math.pi / row[4]
    h = period / n_steps
    w = np.eye(4)
    b0 = np.empty((4, 4))
    bm = np.empty((4, 4))
    b1 = np.empty((4, 4))
    k1 = np.empty((4, 4))
    k2 = np.empty((4, 4))
    k3 = np.empty((4, 4))
    k4 = np.empty((4, 4))
    y = np.empty((4, 4))
    _matrix(0.0, row, b0)
    for k in range(n_steps):
        t = k * h
        _matrix(t + 0.5 * h, row, bm)
        _matrix(t + h, row, b1)
        _mul(b0, w, k1)
        for i in range(4):
            for j in range(4):
                y[i, j] = w[i, j] + 0.5 * h * k1[i, j]
        _mul(bm, y, k2)
        for i in range(4):
            for j in range(4):
                y[i, j] = w[i, j] + 0.5 * h * k2[i, j]
        _mul(bm, y, k3)
        for i in range(4):
            for j in range(4):
                y[i, j] = w[i, j] + h * k3[i, j]
        _mul(b1, y, k4)
        for i in range(4):
            for j in range(4):
                w[i, j] += h / 6.0 * (k1[i, j] + 2.0 * (k2[i, j] + k3[i, j]) + k4[i, j])
        for i in range(4):
            for j in range(4):
                b0[i, j] = b1[i, j]
    if not np.all(np.isfinite(w)) or np.max(np.abs(w)) > UNSTABLE:
        return np.inf
    return math.log(np.max(np.abs(np.linalg.eigvals(w.astype(np.complex128))))) / period


@numba.njit(cache=True)
def rule_steps(row):
    """The global rule: max(16, ceil(P max|B22| / 2.5), ceil(44 P omega_s))."""
    period = 2.0 * math.pi / row[4]
    b = np.empty((4, 4))
    b22 = 0.0
    for s in (-1.0, 1.0):
        reduced_model.matrix(row[0], row[1], row[2] + s * abs(row[3]), row[ROW_HEAD:], b)
        b22 = max(b22, abs(b[1, 1]))
    reduced_model.matrix(row[0], row[1], row[2], row[ROW_HEAD:], b)
    c3, c2, c1, c0 = characteristic_polynomial(b)
    _, _, _, _, omega_s = two_real_and_pair(c3, c2, c1, c0)
    return max(16, int(math.ceil(period * b22 / 2.5)), int(math.ceil(44.0 * period * omega_s)))


@numba.njit(parallel=True, cache=True)
def rk4_rule_map(rows):
    """(E_max, steps) per row with the global rule."""
    m = rows.shape[0]
    e = np.empty(m)
    steps = np.empty(m, dtype=np.int64)
    for i in numba.prange(m):
        steps[i] = rule_steps(rows[i])
        e[i] = rk4_emax(rows[i], steps[i])
    return e, steps


@numba.njit(parallel=True, cache=True)
def rk4_fixed_map(rows, steps):
    """E_max per row with the given step counts."""
    m = rows.shape[0]
    e = np.empty(m)
    for i in numba.prange(m):
        e[i] = rk4_emax(rows[i], steps[i])
    return e


@numba.njit(cache=True)
def _doubling_point(row, e_tol, max_steps):
    n = 16
    coarse = rk4_emax(row, n)
    while 2 * n <= max_steps:
        n *= 2
        fine = rk4_emax(row, n)
        if abs(fine - coarse) <= e_tol:
            return fine, n
        coarse = fine
    return np.nan, n


@numba.njit(parallel=True, cache=True)
def rk4_doubling_map(rows, e_tol=1e-6, max_steps=1 << 20):
    """(E_max, steps of the accepted run) per row with per-point step doubling;
    the work is that of all the runs, 16 + 32 + ... + steps."""
    m = rows.shape[0]
    e = np.empty(m)
    steps = np.empty(m, dtype=np.int64)
    for i in numba.prange(m):
        e[i], steps[i] = _doubling_point(rows[i], e_tol, max_steps)
    return e, steps
