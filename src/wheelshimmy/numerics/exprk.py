"""Exponential Runge-Kutta steps for linear systems ``x' = A(t) x`` whose
stiffness sits in one diagonal entry (nothing here knows the model).

With ``L = a e_s e_s^T`` (``a = A_ss`` at the step's midpoint, frozen over
the step) and ``G(t, x) = (A(t) - L) x``, the 5-stage method of Hochbruck &
Ostermann (SIAM J. Numer. Anal. 43, 2005, Eq. 5.19; nodes c = 0, 1/2, 1/2,
1, 1/2)::

    U_i     = exp(c_i h L) x_n + h sum_j a_ij(h L) G(t_n + c_j h, U_j)
    x_{n+1} = exp(h L) x_n + h sum_i b_i(h L) G(t_n + c_i h, U_i)

    a21 = phi1(z/2)/2;  a31 = phi1(z/2)/2 - phi2(z/2),  a32 = phi2(z/2)
    a41 = phi1(z) - 2 phi2(z),  a42 = a43 = phi2(z)
    a52 = a53 = phi2(z/2)/2 - phi3(z) + phi2(z)/4 - phi3(z/2)/2,
    a54 = phi2(z/2)/4 - a52,  a51 = phi1(z/2)/2 - 2 a52 - a54
    b1 = phi1 - 3 phi2 + 4 phi3,  b2 = b3 = 0,  b4 = 4 phi3 - phi2,
    b5 = 4 phi2 - 8 phi3        (z = a h; phi_k(0) = 1/k! in the other rows)

has stiff order 4: its error constants do not grow with ``|a| h`` as long
as G is non-stiff, and it is exact in the stiff mode's linear part, so the
step is not bounded by stability (explicit RK4 needs ``h |a| < 2.785``).
Only the row ``s`` sees the phi functions of ``z``; the other rows are the
classical non-stiff tableau (order 4).  The Cox-Matthews ETDRK4 (4 stages,
stiff order 2) was measured on Eq. 24 and lost two orders there (E_max
error ~ n^-2 at 50 in/s), see ``wheelshimmy.floquet``.

``G`` must be non-stiff: if off-diagonal entries of the stiff row and
column are as large as ``a`` (a slaved variable with a large gain), the
system has first to be decoupled (the Eq. 24 kernel does this with a
periodic Lyapunov transformation, ``floquet``).  ``det`` of the propagator
is not ``exp(int tr A)`` here, so there is no Liouville check; the callers
check E_max by step doubling.  Written by hand because SciPy has no
exponential integrators; textbook tests in ``tests/test_floquet_generic.py``
(constant coefficients against ``scipy.linalg.expm``, the order, a stiff
periodic system beyond RK4's stability limit, the Mathieu equation).
"""
from __future__ import annotations

import math

import numba
import numpy as np

_SERIES_BELOW = 1.0      # |z| below this: Taylor series of phi_3 (no cancellation)
_SERIES_TERMS = 16       # 1/(16 + 3)! < 1e-17


@numba.njit(cache=True)
def phi_functions(z):
    """(exp(z), phi1(z), phi2(z), phi3(z)), ``phi_k(z) = sum_j z^j / (j + k)!``.

    For |z| < 1 the series of phi3 (16 terms) and phi_{k-1} = 1/(k-1)! +
    z phi_k; else exp and the recurrence phi_k = (phi_{k-1} - 1/(k-1)!) / z
    (its cancellation costs at most a factor ~10 in relative error at |z| = 1).
    """
    if abs(z) < _SERIES_BELOW:
        coefficient = 1.0 / 6.0
        for j in range(1, _SERIES_TERMS):
            coefficient /= j + 3.0
        p3 = 0.0
        for j in range(_SERIES_TERMS - 1, -1, -1):
            p3 = p3 * z + coefficient
            coefficient *= j + 3.0
        p2 = 0.5 + z * p3
        p1 = 1.0 + z * p2
        return 1.0 + z * p1, p1, p2, p3
    e = math.exp(z)
    p1 = (e - 1.0) / z
    p2 = (p1 - 1.0) / z
    return e, p1, p2, (p2 - 0.5) / z


@numba.njit(inline="always")
def dense_product(b, w, out):
    """``out = b @ w`` (square, any size): the ``product`` of a dense system."""
    n = b.shape[0]
    for i in range(n):
        for j in range(w.shape[1]):
            acc = 0.0
            for k in range(n):
                acc += b[i, k] * w[k, j]
            out[i, j] = acc


@numba.njit(inline="always")
def hochbruck_ostermann_step(w, a0, am, a1, h, s, product, g, y):
    """One step of the 5-stage exponential RK method (module docstring) on
    ``W' = A(t) W``, in place on ``w`` (n x m).

    a0, am, a1 : A at t, t + h/2, t + h (distinct arrays; their entry
        [s, s] is shifted during the step and restored on return);
    s : the stiff diagonal entry, L = am[s, s] e_s e_s^T;
    product(b, x, out) : out = b @ x (``dense_product`` or a structured one);
    g : (5, n, m), y : (n, m) work arrays.
    """
    n = w.shape[0]
    cols = w.shape[1]
    a = am[s, s]
    z = a * h
    e, p1, p2, p3 = phi_functions(z)
    eh, q1, q2, q3 = phi_functions(0.5 * z)
    a21 = 0.5 * q1
    a31 = 0.5 * q1 - q2
    a52 = 0.5 * q2 - p3 + 0.25 * p2 - 0.5 * q3
    a54 = 0.25 * q2 - a52
    a51 = 0.5 * q1 - 2.0 * a52 - a54
    b1, b4, b5 = p1 - 3.0 * p2 + 4.0 * p3, 4.0 * p3 - p2, 4.0 * p2 - 8.0 * p3
    # G = (A - L) x: shift the stiff entry of the three node matrices in place
    d0, d1 = a0[s, s], a1[s, s]
    a0[s, s] = d0 - a
    a1[s, s] = d1 - a
    am[s, s] = 0.0
    half = 0.5 * h
    product(a0, w, g[0])
    for i in range(n):
        for j in range(cols):
            y[i, j] = w[i, j] + half * g[0, i, j]
    for j in range(cols):
        y[s, j] = eh * w[s, j] + h * a21 * g[0, s, j]
    product(am, y, g[1])
    for i in range(n):
        for j in range(cols):
            y[i, j] = w[i, j] + half * g[1, i, j]
    for j in range(cols):
        y[s, j] = eh * w[s, j] + h * (a31 * g[0, s, j] + q2 * g[1, s, j])
    product(am, y, g[2])
    for i in range(n):
        for j in range(cols):
            y[i, j] = w[i, j] + half * (g[1, i, j] + g[2, i, j])
    for j in range(cols):
        y[s, j] = e * w[s, j] + h * ((p1 - 2.0 * p2) * g[0, s, j] + p2 * (g[1, s, j] + g[2, s, j]))
    product(a1, y, g[3])
    for i in range(n):
        for j in range(cols):
            y[i, j] = w[i, j] + h * (0.25 * g[0, i, j] + 0.125 * (g[1, i, j] + g[2, i, j]))
    for j in range(cols):
        y[s, j] = eh * w[s, j] + h * (a51 * g[0, s, j] + a52 * (g[1, s, j] + g[2, s, j])
                                      + a54 * g[3, s, j])
    product(am, y, g[4])
    sixth = h / 6.0
    for i in range(n):
        if i == s:
            for j in range(cols):
                w[i, j] = e * w[i, j] + h * (b1 * g[0, i, j] + b4 * g[3, i, j] + b5 * g[4, i, j])
        else:
            for j in range(cols):
                w[i, j] += sixth * (g[0, i, j] + g[3, i, j] + 4.0 * g[4, i, j])
    a0[s, s], am[s, s], a1[s, s] = d0, a, d1


@numba.njit(inline="always")
def exprk_monodromy(A, args, period, n_steps, dim, s):
    """W(P) of ``W' = A(t) W``, W(0) = I, with ``n_steps`` Hochbruck-Ostermann
    steps (dense products); ``A(t, *args, out)`` compiled, entry ``s`` stiff."""
    h = period / n_steps
    w = np.eye(dim)
    a0 = np.empty((dim, dim))
    am = np.empty((dim, dim))
    a1 = np.empty((dim, dim))
    g = np.empty((5, dim, dim))
    y = np.empty((dim, dim))
    A(0.0, *args, a0)
    for k in range(n_steps):
        t = k * h
        A(t + 0.5 * h, *args, am)
        A(t + h, *args, a1)
        hochbruck_ostermann_step(w, a0, am, a1, h, s, dense_product, g, y)
        a0[:, :] = a1
    return w
