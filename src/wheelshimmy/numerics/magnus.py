"""Floquet theory of periodic linear systems ``x' = A(t) x``: Gauss-Magnus
monodromy, ``expm`` and the Floquet exponents (Eq. 31 of the paper, but
nothing here knows the model).

The fundamental matrix ``W(t)`` (``W' = A W``, ``W(0) = I``) of a system with
coefficients of period ``P`` evaluated at ``P`` is the monodromy ``W(P)``;
its eigenvalues ``xi_i`` are the Floquet multipliers and ``E_i = ln|xi_i| /
P`` (1/s) the growth-decay rates; ``E_max = max E_i > 0`` means parametric
instability.  `monodromy` and `converged_monodromy` take any periodic ``A``
(a Python callable or a compiled ``A(t, *args, out)``), any dimension;
`batch_default_steps` and `batch_max_exponent` evaluate many parameter
rows in a compiled ``prange`` kernel.  The compiled helpers that receive
``A`` (`monodromy_compiled`, `default_steps_compiled`, `max_exponent_point`,
`periodic_trace_integral`) are ``inline="always"``: a caller that passes a
module-level compiled ``A`` from a module-level function is cached on disk
by numba (the model's bindings: ``derivation/templates/floquet_kernels.py.in``,
rendered per variant into ``generated/<variant>/``).  Textbook tests:
``tests/test_floquet_generic.py`` (``scipy.linalg.expm``, constant and
commuting A, the Mathieu stability chart, stiff test systems).

The method
----------
The 4th-order Magnus method with 2-point Gauss-Legendre nodes
``c = 1/2 -+ sqrt(3)/6`` (Iserles & Norsett 1999; Blanes, Casas, Oteo &
Ros, Phys. Rep. 470, 2009)::

    Omega_k = h/2 (A1 + A2) + sqrt(3) h^2 / 12 [A2, A1],
    W_{k+1} = expm(Omega_k) W_k

is exact for constant ``A`` and propagates the stiff decaying mode with
the exact exponential, so it is stable for every ``h``; its error comes
only from the time variation of ``A`` (the commutator terms), which is
what the step has to resolve.  ``det expm(Omega) = exp(tr Omega)`` with
``tr Omega = h/2 tr(A1 + A2)`` (commutators are traceless), so Liouville's
formula holds by construction up to the Gauss quadrature of ``tr A``.
``expm`` is the scaling-and-squaring algorithm of Higham (2005) (Pade
degree 3, 5, 7, 9 or 13 chosen from ||Omega||_1; in the shimmy maps ~55 %
of the steps need only degree 7), written for small dense matrices so that
the whole integration is compiled and runs inside ``prange`` loops.

Why the fast multipliers do not matter for ``E_max``, and how it stays accurate
-------------------------------------------------------------------------------
The stiff multiplier ``xi_f = exp(int lambda_f dt) ~ exp(-1e3)`` underflows
(or, in a non-normal basis, is swamped by round-off of order
``eps * ||W||``): its computed ``E_i`` is ``-inf`` or a round-off value at
or below ``FloquetResult.exponent_floor``, not the true rate.  That is
harmless: stability is decided by the largest multiplier, which is well
separated from the fast ones, so its eigenvalue is well conditioned, and
the fast mode, integrated by exact exponentials, is damped rather than
amplified and cannot contaminate it.  What remains is

* truncation: order ``h^4``; for the stiff problem the dominant term comes
  from the modulation of the fast eigenvalue and scales like
  ``(rho h^2 omega)^2 / P`` (``rho`` the spectral radius of A); the default
  step count (``default_steps``) is set from that for 1e-6 1/s, and
  ``monodromy`` with default steps (and ``converged_monodromy``) verifies
  it by step doubling, since no a-priori rule holds for every A: on the
  Mathieu equation at q = 10 the 64 steps of the rule miss E_max by 1.3e-5
  1/s, the doubling takes 256-1024 (tests/test_floquet_generic.py, against
  the stability chart of ``scipy.special.mathieu_a``/``mathieu_b`` and
  DOP853).  The batch kernel keeps the a-priori rule, calibrated on Eq. 24.  At the
  edge of an instability tongue two multipliers coalesce and ``E_max``
  has a square-root dependence on the parameters: the truncation error
  then shifts the edge by O(h^4), and the error of ``E_max`` at a fixed
  point grows like
  ``1/sqrt(distance to the edge)`` (2.5e-6 1/s at a relative distance of
  1e-5 in the test system).  On the edge itself E_max ~ sqrt(error of W) / P
  is ill-conditioned (Mathieu at q = 20: d tr W / da ~ 1e6 on a_0, so the
  rounding of a alone moves E_max by 1e-5): there the doubling may not
  converge, and ``monodromy`` raises naming the coalescing multipliers
  rather than returning an unverified E_max;
* round-off: the state mixes units (inches, radians, rad/s), so A's entries
  span many decades; the integration runs on the balanced system
  ``D^-1 A D`` (``balance``, powers of two, exact), which leaves the
  multipliers unchanged and removes the round-off floor (about 1e-7 1/s in
  ``E_max`` for the badly scaled stiff test system) that unbalanced
  eigenvectors impose.

The Liouville check
-------------------
Every monodromy is checked against Liouville's formula
``ln|det W(P)| = sum_i ln|xi_i| = int_0^P tr A(t) dt``.  Since
``ln det expm(Omega) = tr Omega`` is an identity of the exact exponential, a
check built on ``tr Omega`` would test nothing.  Instead ``log_det`` is the
sum over steps of ``ln|det Phi_k|`` of the *computed* step propagators
``Phi_k`` (LU with partial pivoting), and it is compared with an independent
quadrature of ``tr A``: adaptive ``scipy.integrate.quad`` in ``monodromy``,
the exponentially convergent periodic trapezoidal rule (node doubling, nodes
disjoint from the Gauss nodes) in the compiled batch kernel.  This tests the
Pade/squaring accuracy of every step propagator and the resolution of the
time variation by the Gauss nodes.  The error is reported
as ``|log_det - int tr A| / max(|int tr A|, 1)``: relative for large
integrals, absolute (that is, relative in ``det W``) near zero.
(``sum_i ln|xi_i|`` of the product is not usable for this: it is ``-inf`` or
round-off once a fast multiplier is unresolved.)  The check also fails when
a step is so long that ``Phi_k`` is numerically singular (``h |lambda_f|``
of a few tens): the default step count avoids that.
"""
from __future__ import annotations

import functools
import math
import warnings
from dataclasses import dataclass
from dataclasses import replace as _replace

import numba
import numpy as np
from numba.extending import is_jitted
from scipy import integrate

from .quartic import characteristic_polynomial, spectral_radius, two_real_and_pair

__all__ = [
    "FloquetResult",
    "LiouvilleError",
    "LiouvilleWarning",
    "monodromy",
    "exponents",
    "default_steps",
    "converged_monodromy",
    "batch_default_steps",
    "batch_max_exponent",
    "magnus_step_flops",
    "expm",
    "expm_degree",
    "magnus_step",
    "magnus_step_n",
    "balance",
    "monodromy_compiled",
    "periodic_trace_integral",
    "default_steps_compiled",
    "max_exponent_point",
    "rule_radius",
    "steps_rule",
    "GAUSS_C1",
    "GAUSS_C2",
    "BALANCE_SAMPLES",
    "MAX_H_RHO",
]

# 2-point Gauss-Legendre nodes on [0, 1] and the Magnus-4 commutator weight.
GAUSS_C1 = 0.5 - math.sqrt(3.0) / 6.0
GAUSS_C2 = 0.5 + math.sqrt(3.0) / 6.0
_COMMUTATOR_WEIGHT = math.sqrt(3.0) / 12.0
_LN2 = math.log(2.0)

# Degree-13 Pade coefficients and its scaling threshold (Higham 2005, Table 2.3).
_PADE13 = (
    64764752532480000.0, 32382376266240000.0, 7771770303897600.0,
    1187353796428800.0, 129060195264000.0, 10559470521600.0,
    670442572800.0, 33522128640.0, 1323241920.0, 40840800.0,
    960960.0, 16380.0, 182.0, 1.0,
)
_THETA13 = 5.371920351148152

# Lower-degree diagonal Pade approximants m = 3, 5, 7, 9 (coefficients b_0..b_m,
# zero-padded) and their thresholds theta_m on ||X||_1 (Higham 2005, Table 2.3).
_PADE_LOW = np.zeros((4, 10))
for _row, _coefficients in enumerate((
        (120.0, 60.0, 12.0, 1.0),
        (30240.0, 15120.0, 3360.0, 420.0, 30.0, 1.0),
        (17297280.0, 8648640.0, 1995840.0, 277200.0, 25200.0, 1512.0, 56.0, 1.0),
        (17643225600.0, 8821612800.0, 2075673600.0, 302702400.0, 30270240.0, 2162160.0,
         110880.0, 3960.0, 90.0, 1.0))):
    _PADE_LOW[_row, :len(_coefficients)] = _coefficients
_THETA_LOW = (1.495585217958292e-2, 2.539398330063230e-1, 9.504178996162932e-1,
              2.097847961257068e0)

# Balancing: samples of A per period and the sweep limit (see ``balance``).
BALANCE_SAMPLES = 8
_BALANCE_SWEEPS = 100

# Default step rule (see ``default_steps``).
_MIN_STEPS = 64
MAX_H_RHO = 8.0
_ERROR_CONSTANT = 4e-4
_RHO_SAMPLES = 8

# Periodic trapezoidal rule of the batch kernel: first and last node counts.
_TRAPEZOID_FIRST = 64
_TRAPEZOID_LAST = 1 << 16
_TRAPEZOID_RTOL = 1e-13


class LiouvilleError(ArithmeticError):
    """The monodromy violates Liouville's formula beyond the tolerance."""


class LiouvilleWarning(RuntimeWarning):
    """Warning form of ``LiouvilleError`` (``on_liouville_failure="warn"``)."""


# --------------------------------------------------------------------------
# Small dense kernels and the Magnus propagation (compiled)
# --------------------------------------------------------------------------

@numba.njit(cache=True)
def _matmul(a, b, out):
    """``out = a @ b`` for square matrices (``out`` distinct from a, b).

    n = 4 (the shimmy system, Eq. 24) has its own path with fixed trip
    counts, which the compiler unrolls: 25 % faster per product.
    """
    n = a.shape[0]
    if n == 4:
        for i in range(4):
            for j in range(4):
                out[i, j] = (a[i, 0] * b[0, j] + a[i, 1] * b[1, j]
                             + a[i, 2] * b[2, j] + a[i, 3] * b[3, j])
        return
    for i in range(n):
        for j in range(n):
            s = 0.0
            for k in range(n):
                s += a[i, k] * b[k, j]
            out[i, j] = s


# The other helpers of the Magnus step take the matrix size n as their last
# argument and are inlined at numba IR level (``inline="always"``) into the
# entry points ``magnus_step`` and ``expm``, which call them with the
# literal n = 4 for a 4 x 4 matrix (Eq. 24) and with n = x.shape[0]
# otherwise.  With a constant n every loop has a fixed trip count and the
# compiler unrolls and optimises the step as one function: 30 % less time
# per step than separately compiled helpers with runtime trip counts.  Both
# copies execute the same operations in the same order (bitwise equal
# results).  The entry points use ``error_model="numpy"`` for the LU (see
# ``_lu_inplace``).  ``_matmul`` stays a separate function: inlining its
# calls too would gain another 13 % but compile five times longer.

@numba.njit(inline="always")
def _lu_inplace(a, piv, n):
    """LU with partial pivoting in place (row swaps in piv); returns |det a|.

    The diagonal of U is replaced by its reciprocals (for ``_lu_solve_inplace``).
    A singular ``a`` (a step propagator whose fast mode underflowed to an
    exact zero) gives |det a| = 0 and inf/NaN factors instead of raising
    (the caller's ``error_model="numpy"``), so that the Liouville check
    reports it (also inside ``prange`` kernels).
    """
    abs_det = 1.0
    for k in range(n):
        p = k
        for i in range(k + 1, n):
            if abs(a[i, k]) > abs(a[p, k]):
                p = i
        piv[k] = p
        if p != k:
            for j in range(n):
                a[k, j], a[p, j] = a[p, j], a[k, j]
        abs_det *= abs(a[k, k])
        inverse = 1.0 / a[k, k]
        a[k, k] = inverse
        for i in range(k + 1, n):
            f = a[i, k] * inverse
            a[i, k] = f
            for j in range(k + 1, n):
                a[i, j] -= f * a[k, j]
    return abs_det


@numba.njit(inline="always")
def _lu_solve_inplace(lu, piv, b, n):
    """Overwrite ``b`` (n, n) with ``a^-1 b`` given ``_lu_inplace`` output of ``a``."""
    for k in range(n):
        p = piv[k]
        if p != k:
            for j in range(n):
                b[k, j], b[p, j] = b[p, j], b[k, j]
    for i in range(n):
        for k in range(i):
            f = lu[i, k]
            for j in range(n):
                b[i, j] -= f * b[k, j]
    for i in range(n - 1, -1, -1):
        for k in range(i + 1, n):
            f = lu[i, k]
            for j in range(n):
                b[i, j] -= f * b[k, j]
        inverse = lu[i, i]
        for j in range(n):
            b[i, j] *= inverse


@numba.njit(inline="always")
def _norm1(a, n):
    """Maximum absolute column sum."""
    best = 0.0
    for j in range(n):
        s = 0.0
        for i in range(n):
            s += abs(a[i, j])
        best = max(best, s)
    return best


@numba.njit(cache=True)
def expm_degree(x):
    """(Pade degree m, squarings s) that ``expm`` uses for ``x`` (Higham 2005):
    the lowest m in 3, 5, 7, 9 with ||x||_1 <= theta_m, else m = 13 with the
    least s for which ||x / 2^s||_1 <= theta_13."""
    return _expm_degree_n(x, x.shape[0])


@numba.njit(inline="always")
def _expm_degree_n(x, n):
    norm = _norm1(x, n)
    for k in range(4):
        if norm <= _THETA_LOW[k]:
            return 3 + 2 * k, 0
    if norm <= _THETA13:
        return 13, 0
    return 13, int(math.ceil(math.log2(norm / _THETA13)))


@numba.njit(inline="always")
def _pade_solve(u, v, out, work, piv, n):
    """``out = (V - U)^-1 (V + U)`` for ``u = U``, ``v = V``; ``work``: scratch."""
    for i in range(n):
        for j in range(n):
            work[i, j] = v[i, j] - u[i, j]
            out[i, j] = v[i, j] + u[i, j]
    _lu_inplace(work, piv, n)
    _lu_solve_inplace(work, piv, out, n)


@numba.njit(cache=True, error_model="numpy")
def expm(x, out, work, piv):
    """``out = expm(x)``: the scaling-and-squaring algorithm of Higham (2005)
    with diagonal Pade approximants of degree m = 3, 5, 7, 9 or 13 chosen
    from ||x||_1 (``expm_degree``), so each is accurate to unit roundoff.

    ``work`` is scratch of shape (6, n, n), ``piv`` int scratch of length n.
    """
    n = x.shape[0]
    if n == 4:
        _expm_n(x, out, work, piv, 4)
    else:
        _expm_n(x, out, work, piv, n)


@numba.njit(inline="always")
def _expm_n(x, out, work, piv, n):
    m, s = _expm_degree_n(x, n)
    a, a2, a4, a6, t1, t2 = work[0], work[1], work[2], work[3], work[4], work[5]
    if m < 13:
        # U = x (b_1 I + b_3 x^2 + ...), V = b_0 I + b_2 x^2 + ..., powers up to x^(m-1)
        b = _PADE_LOW[(m - 3) // 2]
        _matmul(x, x, a2)
        if m >= 5:
            _matmul(a2, a2, a4)
        if m >= 7:
            _matmul(a4, a2, a6)
        if m >= 9:
            _matmul(a6, a2, a)                      # x^8
        for i in range(n):
            for j in range(n):
                u = b[3] * a2[i, j]
                v = b[2] * a2[i, j]
                if m >= 5:
                    u += b[5] * a4[i, j]
                    v += b[4] * a4[i, j]
                if m >= 7:
                    u += b[7] * a6[i, j]
                    v += b[6] * a6[i, j]
                if m >= 9:
                    u += b[9] * a[i, j]
                    v += b[8] * a[i, j]
                t2[i, j] = u
                t1[i, j] = v
            t2[i, i] += b[1]
            t1[i, i] += b[0]
        _matmul(x, t2, a4)                          # U
        _pade_solve(a4, t1, out, a2, piv, n)
        return
    b = _PADE13
    scale = 2.0 ** (-s)
    for i in range(n):
        for j in range(n):
            a[i, j] = x[i, j] * scale
    _matmul(a, a, a2)
    _matmul(a2, a2, a4)
    _matmul(a4, a2, a6)
    # U = a [a6 (b13 a6 + b11 a4 + b9 a2) + b7 a6 + b5 a4 + b3 a2 + b1 I]
    for i in range(n):
        for j in range(n):
            t1[i, j] = b[13] * a6[i, j] + b[11] * a4[i, j] + b[9] * a2[i, j]
    _matmul(a6, t1, out)
    for i in range(n):
        for j in range(n):
            out[i, j] += b[7] * a6[i, j] + b[5] * a4[i, j] + b[3] * a2[i, j]
        out[i, i] += b[1]
    _matmul(a, out, t1)
    # V = a6 (b12 a6 + b10 a4 + b8 a2) + b6 a6 + b4 a4 + b2 a2 + b0 I
    for i in range(n):
        for j in range(n):
            t2[i, j] = b[12] * a6[i, j] + b[10] * a4[i, j] + b[8] * a2[i, j]
    _matmul(a6, t2, out)
    for i in range(n):
        for j in range(n):
            out[i, j] += b[6] * a6[i, j] + b[4] * a4[i, j] + b[2] * a2[i, j]
        out[i, i] += b[0]
    # r = (V - U)^-1 (V + U), then square s times.
    _pade_solve(t1, out, a4, a2, piv, n)
    for _ in range(s):
        _matmul(a4, a4, a6)
        a4, a6 = a6, a4
    for i in range(n):
        for j in range(n):
            out[i, j] = a4[i, j]


@numba.njit(cache=True, error_model="numpy")
def magnus_step(a1, a2, h, ratio, w, work, piv):
    """One 4th-order Magnus step on the balanced system: ``w <- expm(Omega) w``.

    ``a1, a2`` are A at the Gauss nodes ``t + c1 h``, ``t + c2 h`` (1/s),
    ``h`` the step (s), ``ratio[i, j] = d_j / d_i`` the balancing of A
    (``balance``).  ``work``: scratch (9, n, n).  Returns
    ``|det expm(Omega)|`` of the computed propagator (LU), for Liouville.
    """
    n = w.shape[0]
    if n == 4:
        return magnus_step_n(a1, a2, h, ratio, w, work, piv, 4)
    return magnus_step_n(a1, a2, h, ratio, w, work, piv, n)


@numba.njit(inline="always")
def magnus_step_n(a1, a2, h, ratio, w, work, piv, n):
    omega, phi, tmp = work[0], work[1], work[2]
    _matmul(a2, a1, omega)
    _matmul(a1, a2, tmp)
    half_h = 0.5 * h
    c = _COMMUTATOR_WEIGHT * h * h
    for i in range(n):
        for j in range(n):
            omega[i, j] = ratio[i, j] * (half_h * (a1[i, j] + a2[i, j])
                                         + c * (omega[i, j] - tmp[i, j]))
    _expm_n(omega, phi, work[3:], piv, n)
    _matmul(phi, w, tmp)
    for i in range(n):
        for j in range(n):
            w[i, j] = tmp[i, j]
            tmp[i, j] = phi[i, j]
    return _lu_inplace(tmp, piv, n)


@numba.njit(cache=True)
def balance(samples):
    """Balancing ``ratio[i, j] = d_j / d_i`` of A from samples (k, n, n).

    Parlett-Reinsch balancing (radix 2, so exact in floating point) of
    ``sum_k |A(t_k)|``: ``D^-1 A D`` has comparable row and column norms.
    A constant diagonal similarity leaves the multipliers and ``det W``
    unchanged; see the module docstring for why it is applied.
    """
    n = samples.shape[1]
    b = np.zeros((n, n))
    for k in range(samples.shape[0]):
        for i in range(n):
            for j in range(n):
                b[i, j] += abs(samples[k, i, j])
    d = np.ones(n)
    for _ in range(_BALANCE_SWEEPS):
        done = True
        for i in range(n):
            c = 0.0
            r = 0.0
            for j in range(n):
                if j != i:
                    c += b[j, i]
                    r += b[i, j]
            if c == 0.0 or r == 0.0:
                continue
            s = c + r
            f = 1.0
            while c < r / 2.0:
                f *= 2.0
                c *= 4.0
            while c > 2.0 * r:
                f /= 2.0
                c /= 4.0
            if (c + r) / f < 0.95 * s:
                done = False
                d[i] *= f
                for j in range(n):
                    b[i, j] /= f
                    b[j, i] *= f
        if done:
            break
    ratio = np.empty((n, n))
    for i in range(n):
        for j in range(n):
            ratio[i, j] = d[j] / d[i]
    return ratio


@numba.njit(inline="always")
def monodromy_compiled(A, args, period, n_steps, dim):
    """Balanced monodromy for a compiled ``A(t, *args, out)``.

    Returns ``(w, log_det, ratio)``: ``w = D^-1 W(P) D`` (same multipliers
    as W), ``log_det = sum_k ln|det Phi_k|`` and the balancing ``ratio``
    (``W = w / ratio``).
    """
    samples = np.empty((BALANCE_SAMPLES, dim, dim))
    for k in range(BALANCE_SAMPLES):
        A(k * period / BALANCE_SAMPLES, *args, samples[k])
    ratio = balance(samples)
    h = period / n_steps
    w = np.eye(dim)
    work = np.empty((9, dim, dim))
    piv = np.empty(dim, dtype=np.int64)
    a1 = np.empty((dim, dim))
    a2 = np.empty((dim, dim))
    mantissa, exponent = 1.0, 0
    for k in range(n_steps):
        t = k * h
        A(t + GAUSS_C1 * h, *args, a1)
        A(t + GAUSS_C2 * h, *args, a2)
        mantissa, e = math.frexp(mantissa * magnus_step(a1, a2, h, ratio, w, work, piv))
        exponent += e
    return w, math.log(mantissa) + exponent * _LN2, ratio


@numba.njit(cache=True)
def _monodromy_sampled(nodes, h):
    """As ``monodromy_compiled``, from A sampled at the Gauss nodes.

    ``nodes[k, 0]``, ``nodes[k, 1]`` are A at ``(k + c1) h`` and ``(k + c2) h``.
    """
    n_steps, dim = nodes.shape[0], nodes.shape[2]
    ratio = balance(nodes[:, 0])
    w = np.eye(dim)
    work = np.empty((9, dim, dim))
    piv = np.empty(dim, dtype=np.int64)
    mantissa, exponent = 1.0, 0
    for k in range(n_steps):
        step_det = magnus_step(nodes[k, 0], nodes[k, 1], h, ratio, w, work, piv)
        mantissa, e = math.frexp(mantissa * step_det)
        exponent += e
    return w, math.log(mantissa) + exponent * _LN2, ratio


# --------------------------------------------------------------------------
# Batch kernel for stability maps
# --------------------------------------------------------------------------

@numba.njit(inline="always")
def periodic_trace_integral(A, args, period, dim):
    """int_0^P tr A dt by the periodic trapezoidal rule, doubling the nodes.

    Exponentially convergent for smooth periodic ``A``; the nodes ``j P / M``
    differ from the Gauss nodes of the Magnus steps.  Stops when two
    successive estimates agree to 1e-13 * max(|I|, 1).
    """
    out = np.empty((dim, dim))
    m = _TRAPEZOID_FIRST
    total = 0.0
    for j in range(m):
        A(j * period / m, *args, out)
        for i in range(dim):
            total += out[i, i]
    estimate = total * period / m
    while m < _TRAPEZOID_LAST:
        for j in range(m):
            A((2 * j + 1) * period / (2 * m), *args, out)
            for i in range(dim):
                total += out[i, i]
        m *= 2
        refined = total * period / m
        if abs(refined - estimate) <= _TRAPEZOID_RTOL * max(abs(refined), 1.0):
            return refined
        estimate = refined
    return estimate


@numba.njit(cache=True)
def steps_rule(rho, period, e_tol):
    """Steps per period for spectral radius ``rho`` (1/s), P (s), E_max accuracy (1/s).

    The largest of: 64; ``P rho / 8`` (``h rho <= 8``, so no step propagator
    is numerically singular, which the Liouville check needs); and the count
    for which the error model ``E_err = K (rho h^2 omega)^2 / P``, with
    ``omega = 2 pi / P`` and K = 4e-4, equals ``e_tol``.  That model is the
    observed h^4 rho^2 behaviour of the E_max error when a stiff mode is
    modulated at the forcing frequency (the dominant Magnus error for
    Eq. 24 at low speed); K is 10 times the value fitted on the shimmy-like
    stiff system of ``tests/test_floquet_generic.py``.
    """
    omega = 2.0 * math.pi / period
    n_conditioning = period * rho / MAX_H_RHO
    n_accuracy = period * math.sqrt(rho * omega) * (_ERROR_CONSTANT / (e_tol * period)) ** 0.25
    return max(_MIN_STEPS, int(math.ceil(max(n_conditioning, n_accuracy))))


@numba.njit(cache=True)
def rule_radius(a):
    """max_i |lambda_i| (1/s) of a real square A(t) for the step rule.

    For a finite 4 x 4 A with two real eigenvalues and a complex pair (Eq. 24
    at every point) the roots of its characteristic polynomial
    (``quartic.two_real_and_pair``, polished by Newton steps on the
    quartic), 25 times cheaper than LAPACK; any other size or eigenvalue
    structure, or a non-finite A, goes to ``spectral_radius``.  The largest
    root, the fast tire mode, is well conditioned in the coefficients (its
    sensitivity to c0, c1 is damped by lambda_f^-3, lambda_f^-2), so both
    give rho to round-off and the step counts are the same.
    """
    if a.shape[0] == 4 and np.all(np.isfinite(a)):
        c3, c2, c1, c0 = characteristic_polynomial(a)
        ok, r1, r2, e_r, omega_s = two_real_and_pair(c3, c2, c1, c0)
        if ok:
            return max(abs(r1), abs(r2), math.hypot(e_r, omega_s))
    return spectral_radius(a)


@numba.njit(inline="always")
def default_steps_compiled(A, args, period, dim, e_tol):
    """``steps_rule`` with rho sampled at 8 equispaced times (compiled A)."""
    out = np.empty((dim, dim))
    rho = 0.0
    for k in range(_RHO_SAMPLES):
        A(k * period / _RHO_SAMPLES, *args, out)
        rho = max(rho, rule_radius(out))
    return steps_rule(rho, period, e_tol)


@numba.njit(parallel=True)
def batch_default_steps(A, args, periods, dim, e_tol=1e-6):
    """``default_steps`` for each row of ``args`` (compiled ``A(t, row, out)``).

    Not cacheable (A is a function argument, compiled again per process);
    the cached form for Eq. 24 is a variant's
    ``floquet_kernels.batch_default_steps`` (``generated/<variant>/``).
    """
    m = args.shape[0]
    n_steps = np.empty(m, dtype=np.int64)
    for i in numba.prange(m):
        n_steps[i] = default_steps_compiled(A, (args[i],), periods[i], dim, e_tol)
    return n_steps


@numba.njit(inline="always")
def max_exponent_point(A, args, period, n_steps, dim):
    """``(e_max, liouville_error)`` of one point: the body of ``batch_max_exponent``."""
    w, log_det, _ = monodromy_compiled(A, args, period, n_steps, dim)
    trace_integral = periodic_trace_integral(A, args, period, dim)
    e_max = math.log(spectral_radius(w)) / period
    return e_max, abs(log_det - trace_integral) / max(abs(trace_integral), 1.0)


@numba.njit(parallel=True)
def batch_max_exponent(A, args, periods, n_steps, dim):
    """E_max (Eq. 31) and the Liouville error for many parameter points.

    A : compiled ``A(t, row, out)`` writing the (dim, dim) matrix (1/s) at
        time t (s) for the parameter row ``row = args[i]``; the periodic
        forcing (e.g. ``N(t) = N0 + delta_N cos(omega t)``) is computed
        inside A from the row.
    args : (m, k) float array, one row per point.
    periods : (m,) periods P (s).
    n_steps : (m,) int steps per period (>= 1), e.g. ``batch_default_steps``.
    dim : matrix size n.

    Returns ``(e_max, liouville_error)``, each (m,): ``e_max = ln(max|xi|)/P``
    (1/s; ``-inf`` if W underflowed entirely, NaN if A was not finite) and
    the Liouville error (module docstring) with the integral of tr A by the
    periodic trapezoidal rule.  The caller must check
    ``liouville_error <= tol`` (the kernel cannot raise per point).
    Callable from njit code; points run in parallel (``numba.prange``).
    Not cacheable (A is a function argument, compiled again per process);
    the cached form for Eq. 24 is a variant's
    ``floquet_kernels.batch_max_exponent`` (``generated/<variant>/``).
    """
    m = args.shape[0]
    e_max = np.empty(m)
    liouville_error = np.empty(m)
    for i in numba.prange(m):
        e_max[i], liouville_error[i] = max_exponent_point(A, (args[i],), periods[i],
                                                           n_steps[i], dim)
    return e_max, liouville_error


def magnus_step_flops(n=4, squarings=0, degree=13):
    """Floating-point operations of one Magnus step, A evaluations excluded.

    Counts +, -, *, / (abs, comparisons, pivot search and the per-step
    ``frexp`` excluded) in ``magnus_step`` and its caller's Liouville
    accumulation, for an n x n system whose ``expm`` uses the Pade
    ``degree`` m (3, 5, 7, 9, 13) and ``squarings`` s (m = 13 only), as
    ``expm_degree(Omega)`` returns them.  Matrix products are counted at
    their minimum 2n^3 - n^2.  Add ``2 * (flops of one A evaluation)`` for a
    full step.  For n = 4: 1724 + 112 s (m = 13), 1465 (m = 9), 1289 (m = 7),
    1113 (m = 5), 937 (m = 3).
    """
    if degree not in (3, 5, 7, 9, 13):
        raise ValueError(f"degree must be 3, 5, 7, 9 or 13, got {degree!r}")
    matmul = 2 * n**3 - n**2
    lu = 2 * n + n * (n - 1) // 2 + (n - 1) * n * (2 * n - 1) // 3
    solve = 2 * n * n * (n - 1) + n * n              # forward + backward, n columns
    omega = 2 * matmul + 6 * n**2                    # [A2, A1], combination, balancing
    norm = n * (n - 1)                               # ||Omega||_1
    if degree == 13:
        scaling = norm + 3 + n**2                    # s, Omega / 2^s
        pade = 6 * matmul + 24 * n**2 + 2 * n + lu + solve + squarings * matmul
    else:
        powers = (degree - 1) // 2                   # x^2 .. x^(m-1), then x (...) for U
        scaling = norm
        pade = ((powers + 1) * matmul + (2 + 4 * (powers - 1)) * n**2 + 2 * n + 2 * n**2
                + lu + solve)
    update = matmul                                  # Phi @ W
    liouville = lu + 1                               # |det Phi| by LU, accumulated
    return omega + scaling + pade + update + liouville


# --------------------------------------------------------------------------
# Python API
# --------------------------------------------------------------------------

@dataclass(frozen=True)
class FloquetResult:
    """Monodromy of ``x' = A(t) x`` over one period and its Floquet data.

    W : (n, n) monodromy W(P), W(0) = I.
    multipliers : (n,) complex eigenvalues xi_i of W, by |xi| descending.
    exponents : (n,) E_i = ln|xi_i| / P (Eq. 31), 1/s, descending; -inf for
        an underflowed multiplier.
    exponent_floor : ln(n_steps * eps * ||D^-1 W D||_2) / P (1/s), D the
        balancing: exponents near or below it are round-off (unresolved
        fast modes), not their true values.
    period : P (s).  n_steps : Magnus steps per period.
    log_det : sum over steps of ln|det Phi_k| of the computed propagators.
    trace_integral : int_0^P tr A dt by adaptive quadrature.
    liouville_error : |log_det - trace_integral| / max(|trace_integral|, 1).
    e_change : |E_max(n_steps) - E_max(n_steps / 2)| (1/s) of the step
        doubling that verified E_max, or None when n_steps was given.
    """

    W: np.ndarray
    multipliers: np.ndarray
    exponents: np.ndarray
    exponent_floor: float
    period: float
    n_steps: int
    log_det: float
    trace_integral: float
    liouville_error: float
    e_change: float | None = None

    @property
    def e_max(self) -> float:
        """Largest growth-decay rate E_max (1/s); > 0 means unstable."""
        return float(self.exponents[0])


def exponents(W, period):
    """Floquet exponents E_i = ln|xi_i| / P (Eq. 31), 1/s, sorted descending.

    ``xi_i`` are the eigenvalues of the monodromy ``W`` (shape (n, n)),
    ``period`` is P in s.  A multiplier that underflowed to 0 (a fast decaying
    mode) gives ``-inf``, never NaN.  Raises ``ValueError`` if ``W`` is not
    finite.
    """
    return _floquet_data(np.asarray(W, dtype=float), period)[1]


def _floquet_data(W, period):
    """Multipliers (by |xi| descending) and exponents of a monodromy."""
    if not np.all(np.isfinite(W)):
        raise ValueError("monodromy W is not finite; cannot form Floquet exponents")
    xi = np.linalg.eigvals(W)
    xi = xi[np.argsort(-np.abs(xi), kind="stable")]
    with np.errstate(divide="ignore"):
        e = np.log(np.abs(xi)) / period
    return xi, e


def _as_sampler(A, args, dim):
    """(evaluate(t) -> (n, n) array, n) for a compiled or a Python A."""
    if is_jitted(A):
        if dim is None:
            raise TypeError("a compiled A(t, *args, out) needs dim= (the matrix size)")

        def evaluate(t):
            out = np.empty((dim, dim))
            A(t, *args, out)
            return out

        return evaluate, dim

    def evaluate(t):
        return np.asarray(A(t, *args), dtype=float)

    first = evaluate(0.0)
    if first.ndim != 2 or first.shape[0] != first.shape[1]:
        raise ValueError(f"A(t) must return a square matrix, got shape {first.shape}")
    return evaluate, first.shape[0]


def default_steps(A, period, args=(), dim=None, e_tol=1e-6, *, compiled=None):
    """Default Magnus steps per period for an E_max accuracy ``e_tol`` (1/s).

    ``rho`` (1/s) is the largest spectral radius of A(t) over 8 equispaced
    times in one period P (s); the rule is ``steps_rule``.  It is an a-priori
    estimate: ``converged_monodromy`` verifies it by step doubling.
    ``compiled``: see `monodromy`.
    """
    if compiled is not None:
        return int(compiled[1](*args, float(period), e_tol))
    evaluate, dim = _as_sampler(A, args, dim)
    if is_jitted(A):
        return int(default_steps_compiled(A, tuple(args), float(period), dim, e_tol))
    times = np.arange(_RHO_SAMPLES) * (period / _RHO_SAMPLES)
    rho = max(np.max(np.abs(np.linalg.eigvals(evaluate(t)))) for t in times)
    return int(steps_rule(rho, float(period), e_tol))


def _trace_integral(evaluate, period):
    """int_0^P tr A dt by adaptive Gauss-Kronrod (scipy.integrate.quad)."""
    value, _ = integrate.quad(
        lambda t: float(np.trace(evaluate(t))), 0.0, period,
        epsabs=1e-14, epsrel=1e-13, limit=1000,
    )
    return value


def monodromy(A, period, n_steps=None, args=(), *, dim=None, e_tol=1e-6,
              max_steps=1 << 16, liouville_tol=1e-8, on_liouville_failure="raise",
              compiled=None):
    """Monodromy W(P) of ``x' = A(t) x`` by 4th-order Gauss-Magnus steps.

    A : periodic coefficient matrix (1/s) at time t (s), either a Python
        callable ``A(t, *args) -> (n, n) array`` or a numba-compiled
        ``A(t, *args, out)`` writing into ``out`` (then give ``dim=n``; the
        integration then runs compiled end to end).
    period : P (s).
    n_steps : steps per period.  ``None`` (default): E_max is verified by
        step doubling -- from ``default_steps`` the count is doubled until
        two successive E_max differ by at most ``e_tol`` (1/s), and the finer
        result is returned (its error is about ``e_change / 15`` at 4th
        order), so the accuracy holds for any A, also where the a-priori rule
        is too optimistic (the Mathieu equation at large q needs 4-16 times
        its 64 steps).  ``RuntimeError`` if that needs more than
        ``max_steps``.  An integer fixes the count (no verification,
        ``e_change`` None).
    liouville_tol : tolerance of the Liouville check (module docstring) of
        the returned monodromy; on failure raise ``LiouvilleError``
        (``on_liouville_failure="raise"``) or warn with ``LiouvilleWarning``
        (``"warn"``).
    compiled : for a compiled A, optionally the pair ``(propagate, steps)``
        of module-level compiled functions bound to it --
        ``propagate(*args, period, n_steps)`` = ``monodromy_compiled(A, args,
        period, n_steps, dim)`` and ``steps(*args, period, e_tol)`` =
        ``default_steps_compiled(A, args, period, dim, e_tol)`` -- which numba
        caches on disk (e.g. a model variant's ``floquet_kernels.monodromy``
        and ``default_steps``): the same numbers, without compiling the
        integration for A in every process.

    Returns a ``FloquetResult``.  Raises ``FloatingPointError`` if W is not
    finite (A returned inf/NaN or the solution overflowed).
    """
    if on_liouville_failure not in ("raise", "warn"):
        raise ValueError("on_liouville_failure must be 'raise' or 'warn', "
                         f"got {on_liouville_failure!r}")
    if not period > 0.0:
        raise ValueError(f"period must be positive, got {period!r}")
    evaluate, dim = _as_sampler(A, args, dim)
    trace_integral = functools.cache(lambda: _trace_integral(evaluate, period))
    if n_steps is None:
        n = default_steps(A, period, args, dim, e_tol, compiled=compiled)
        coarse = _fixed_monodromy(A, evaluate, args, dim, period, n, trace_integral, compiled)
        change = math.inf
        while True:
            if 2 * n > max_steps:
                xi = coarse.multipliers
                raise RuntimeError(
                    f"E_max not converged to {e_tol:g} 1/s within {max_steps} steps per "
                    f"period (last change {change:.3g} 1/s;"
                    f" leading multipliers {', '.join(f'{complex(x):.10g}' for x in xi[:2])}"
                    ": two that coalesce mark a tongue edge, where E_max ~ sqrt(error of W) / P "
                    "is ill-conditioned); give n_steps or a larger e_tol")
            n *= 2
            result = _fixed_monodromy(A, evaluate, args, dim, period, n, trace_integral, compiled)
            change = abs(result.e_max - coarse.e_max)
            if change <= e_tol:
                break
            coarse = result
        result = _replace(result, e_change=float(change))
    else:
        if n_steps < 1:
            raise ValueError(f"n_steps must be at least 1, got {n_steps!r}")
        result = _fixed_monodromy(A, evaluate, args, dim, period, int(n_steps),
                                  trace_integral, compiled)
    _check_liouville(result.liouville_error, liouville_tol, on_liouville_failure,
                     result.log_det, result.trace_integral, result.n_steps)
    return result


def _fixed_monodromy(A, evaluate, args, dim, period, n_steps, trace_integral, compiled):
    """``FloquetResult`` with ``n_steps`` Magnus steps (Liouville not yet checked);
    ``trace_integral()`` returns int_0^P tr A dt (computed once, after W is
    known to be finite); ``compiled`` as for `monodromy`."""
    if compiled is not None:
        w, log_det, ratio = compiled[0](*args, float(period), n_steps)
    elif is_jitted(A):
        w, log_det, ratio = monodromy_compiled(A, tuple(args), float(period), n_steps, dim)
    else:
        h = period / n_steps
        starts = np.arange(n_steps) * h
        nodes = np.array([[evaluate(t + GAUSS_C1 * h), evaluate(t + GAUSS_C2 * h)] for t in starts])
        w, log_det, ratio = _monodromy_sampled(nodes, h)
    if not np.all(np.isfinite(w)):
        raise FloatingPointError("monodromy is not finite: A(t) returned inf/NaN "
                                 "or the solution overflowed")
    multipliers, exps = _floquet_data(w, period)
    trace_integral = trace_integral()
    error = abs(log_det - trace_integral) / max(abs(trace_integral), 1.0)
    floor = math.log(n_steps * np.finfo(float).eps * np.linalg.norm(w, 2)) / period
    return FloquetResult(W=w / ratio, multipliers=multipliers, exponents=exps,
                         exponent_floor=floor, period=float(period),
                         n_steps=int(n_steps), log_det=float(log_det),
                         trace_integral=float(trace_integral),
                         liouville_error=float(error))


def _check_liouville(error, tol, on_failure, log_det, trace_integral, n_steps):
    """Raise or warn when the Liouville error exceeds the tolerance."""
    if error <= tol:
        return
    message = (f"Liouville check failed: sum ln|det Phi_k| = {log_det:.12g} but "
               f"int tr A dt = {trace_integral:.12g} (error {error:.3g} > {tol:.3g}) "
               f"with {n_steps} steps per period; increase n_steps")
    if on_failure == "raise":
        raise LiouvilleError(message)
    warnings.warn(message, LiouvilleWarning, stacklevel=3)


def converged_monodromy(A, period, e_tol=1e-6, args=(), *, dim=None,
                        max_steps=1 << 16, **check):
    """Monodromy with E_max converged to ``e_tol`` (1/s) by step doubling.

    ``monodromy`` with ``n_steps=None``: from ``default_steps``, n_steps is
    doubled until two successive E_max differ by at most ``e_tol``.  Returns
    ``(result, change)``: the finer result and that last change (a
    conservative error estimate; for the 4th-order method the error is
    about change / 15).  ``check`` goes to ``monodromy``
    (``liouville_tol``, ``on_liouville_failure``, ``compiled``).  Raises ``RuntimeError``
    if ``max_steps`` is reached first.
    """
    result = monodromy(A, period, None, args, dim=dim, e_tol=e_tol, max_steps=max_steps,
                       **check)
    return result, result.e_change
