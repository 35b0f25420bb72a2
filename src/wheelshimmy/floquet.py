"""Floquet exponents of periodic linear systems ``x' = A(t) x`` (Eq. 31).

With a normal load ``N(t) = N0 + delta_N cos(omega t)`` (Eq. 30) the shimmy
equation (Eq. 24) has coefficients of period ``P = 2 pi / omega``.  Its
fundamental matrix ``W(t)`` (``W' = A W``, ``W(0) = I``) evaluated at ``P``
is the monodromy ``W(P)``; its eigenvalues ``xi_i`` are the Floquet
multipliers and ``E_i = ln|xi_i| / P`` (Eq. 31, units 1/s) the growth-decay
rates.  ``E_max = max E_i > 0`` means parametric instability.

The generic layer takes any periodic ``A``, any dimension.  The
model-specific layer at the end of the module (``shimmy_exponents``,
``floquet_points``, ``floquet_map``; cases A-G of Fig. 14 in ``CASES``) puts
the generated ``reduced_model.matrix`` -- [B] of Eq. 24 with the load-dependent
tire constants of Eq. 22 and the direct N terms B41, B43 -- inside a compiled
A that forms N(t) itself from a parameter row.  The phase of Eq. 30 only moves
the time origin, which leaves the multipliers unchanged.

The shimmy equation with N(t): what the stiffness means for [B]
----------------------------------------------------------------
* [B] has two real eigenvalues and the shimmy pair E_r +- i omega_s.  The
  fast real one is the tire lag, ~ -(1 + C C_L V0) / C1 (B22): -1.9e4 1/s at
  50 in/s, -9.7e3 at 100, -1.4e3 at 1000, -770 at 3000 in/s; N(t) moves it
  by tens of percent, since C1 = C1v dN + (C1fv + C1vv dN) V0 changes by
  +-35 % over the cycle at delta_N/N0 = 0.1 and high speed.
* The period runs from 0.034 s (omega = 2 omega_s) to 1.6 s (omega =
  omega_c = V0/R_e at 50 in/s), so |lambda_f| P is 25 to 3e4: the fast
  multiplier exp(int lambda_f dt) is far below round-off and underflows
  outright (< 1e-308) once |lambda_f| P > 708.  Its computed E_i is then
  round-off or -inf (reported, flagged by ``exponent_floor``), never used:
  E_max belongs to the shimmy pair, separated from the fast multiplier by
  hundreds of orders of magnitude, hence well conditioned, and the Magnus
  steps propagate the fast mode by exact exponentials, so it decays instead
  of feeding round-off back into the dominant multipliers.
* Steps per period (``default_steps``): from 64 up to P rho / 8 at low speed
  (h |lambda_f| <= 8, which keeps every step propagator numerically
  non-singular for the Liouville check) -- 150-300 in the cruise range,
  ~1300 below 200 in/s, ~4000 at 50 in/s with omega = omega_c.
* Tire constants out of range: Eq. 22 is linear in N, so C, C1, K1, C_L
  are extreme at N0 +- |delta_N|; if N or one of them reaches zero or below
  there, ``LoadRangeError`` (``validity.check_shimmy_cycle``) names the
  constant, the load and the speed (C1 first: at 1500 in/s it vanishes at
  delta_N/N0 = 0.298).  mu1 of Table 2 changes sign at delta_N/N0 = 0.237
  (an aligning torque that turns the wheel away from the slip) without
  making Eq. 24 singular; it is not refused but reported
  (``ShimmyExponents.mu1_zero``, the load where it happens).

Which integrator, measured
--------------------------
The reduced shimmy matrix is stiff: at low speed one real eigenvalue is near
``-1e4 1/s`` (B22 = -(1 + C C_L V0) / C1 of Eq. 24 with C1 ~ 1e-6 V0) while
``P ~ 0.03-1.6 s``, so ``|lambda| P ~ 25-3e4``, and with ``N(t)`` in C1 that
eigenvalue itself oscillates by tens of percent over the period.

* Explicit Runge-Kutta on the 16-dimensional variational system
  ``W' = A W`` is stability-limited to ``h |lambda| < 2.785`` (RK4), and
  near that limit its stability polynomial ``R(h lambda)`` is nowhere near
  ``exp(h lambda)``, so ``det W`` (Liouville) is wrong by orders of
  magnitude.  The measurements (bench/bench_floquet_strong.py, issue 15)
  correct what this module used to conclude from that: E_max does not
  need the fast multiplier, and classical RK4 in numba (about a third of
  the cost of a Magnus step) is competitive over most of the plane.  On the
  100 x 100 map at omega = 2 omega_s, delta_N = 0.1 N0, RK4 needs 62-114
  steps per period above 200 in/s for E_max to 1e-6 1/s (Magnus 103-226)
  and is stability-bound only below ~200 in/s (445 steps at 50 in/s,
  Magnus 274); its a-priori global rule (``bench/floquet_rk4.py``) beats
  the Magnus kernel there by 4-5 times.  Where RK4 loses is a stiff
  column with a weak modulation: the unbalanced wheel at 50 in/s
  (omega = omega_c, P = 1.6 s) takes 12029 RK4 steps and 64 Magnus steps.
  Without a Liouville check, RK4 needs another a-posteriori check of E_max
  (the switched kernel below).
* LSODA/BDF/Radau are stable, but they control a local error of the state
  rather than the structure of the flow, need a 16x16 Newton factorisation
  per step, and cannot run inside a compiled ``prange`` map kernel.
* The 4th-order Magnus method with 2-point Gauss-Legendre nodes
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
  ``D^-1 A D`` (``_balance``, powers of two, exact), which leaves the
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

The switched kernel (``floquet_points(..., kernel="switched")``)
----------------------------------------------------------------
Per point, for Eq. 24 only:

* [B] is evaluated from ``_load_polynomial``: with N = N0 + delta_N u,
  u = cos(omega t), Eq. 22 is linear in N and Eq. 20 divides the psi_t row
  by C1(N), so [B] is a quadratic in u with that row over C1(u) -- fitted
  exactly from three generated matrices and checked against the generated
  matrix at two more loads (refused beyond 1e-12); products use the zero
  pattern of [B] (row psi: (0, 0, 0, 1); B[0, 0] = 0).
* RK4 with a nested check: the fine run takes n steps, the coarse run n/2
  steps on the same nodes (its t, t + h, t + 2h are fine nodes, no extra
  [B]); accepted when ``|E_h - E_2h| / 15 <= e_tol`` (the Richardson
  estimate of E_h's error), the returned value is ``E_h + (E_h - E_2h) /
  15``; otherwise n grows by the 4th-order law and the point is rerun.
  n starts at max(16, 24 omega_s P, 2 P rho / 2.6): the coarse step must be
  stable too, which doubles the steps in stiff columns.
* Magnus where RK4 is stability-bound (2 P rho / 2.6 above the accuracy
  count) and the tire mode's rate is weakly modulated (P times half its
  range over the cycle <= 50; Magnus's error comes from that modulation):
  Gauss-Magnus from 32 steps, doubled until ``|E_h - E_2h| / 15 <=
  e_tol`` (the Richardson value returned: on the 200 x 200 imbalance map
  the estimate tracks E_h's error to 1e-9 1/s), within half the RK4
  estimate's cost (else RK4); no h rho <= 8
  floor, so steps of h |lambda_f| ~ 700 occur (the unbalanced wheel at 50
  in/s: 64 steps against 12029 for RK4); the Liouville check is applied
  where h rho <= 8 (elsewhere the step propagators are numerically singular
  and step doubling is the check).

Measured (bench/bench_floquet_strong.py, 2 shared cores, load average
3-4, best of 3 side by side; 100 x 100 / 200 x 200): on the imbalance map
2.9 / 2.5 times faster than RK4 with the global rule (which misses 1e-6 by
2.8e-6 / 5.3e-6 1/s there: the rule is a-priori), 9.9 / 8.4 times faster
than RK4 with step doubling (off by up to 1.1e-5 / 2.7e-5 1/s: two
successive runs can agree before they are accurate) and 4.1 / 4.3 times
faster than the Magnus kernel; on the 2 omega_s map only 1.4 / 1.4 times
faster than the RK4 rule (there RK4 is as good as its a-priori rule says,
and the nested check costs 45 % per step and doubles the steps of the
columns below 200 in/s: 931 against 484 at 50 in/s), 4.1 / 4.5 times
faster than RK4 doubling and 5.4 / 6.4 times faster than the Magnus kernel.
Ours stays within 9.0e-7 (2 omega_s) and 1.5e-7 1/s (imbalance) of the
reference (Magnus at 8 times its steps) at every point.  What bounds it now: a fine step with its share of the
coarse one costs 135 ns against 168 ns for the baseline's RK4 step (one
thread, process time, loaded machine), and at h rho near RK4's stability
limit neither fewer steps nor a coarse check on the same nodes is
possible, so 2x over the RK4 rule on the 2 omega_s map would need a method
of higher order or a check that costs no second run.  The figures keep the
Magnus kernel.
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

from .generated import reduced_model as _reduced
from .linear import _characteristic_polynomial, _quartic_shimmy_roots
from .params import ParameterError, Parameters
from .validity import LoadRangeError, check_shimmy_cycle, warn_mu1_sign_change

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
    "CASES",
    "CASE_DESCRIPTIONS",
    "LoadRangeError",
    "ShimmyExponents",
    "case_parameters",
    "shimmy_exponents",
    "floquet_points",
    "switched_points",
    "floquet_map",
    "source_load",
]

# 2-point Gauss-Legendre nodes on [0, 1] and the Magnus-4 commutator weight.
_C1 = 0.5 - math.sqrt(3.0) / 6.0
_C2 = 0.5 + math.sqrt(3.0) / 6.0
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

# Balancing: samples of A per period and the sweep limit (see ``_balance``).
_BALANCE_SAMPLES = 8
_BALANCE_SWEEPS = 100

# Default step rule (see ``default_steps``).
_MIN_STEPS = 64
_MAX_H_RHO = 8.0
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
# entry points ``_magnus_step`` and ``_expm``, which call them with the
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
def _expm_degree(x):
    """(Pade degree m, squarings s) that ``_expm`` uses for ``x`` (Higham 2005):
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
def _expm(x, out, work, piv):
    """``out = expm(x)``: the scaling-and-squaring algorithm of Higham (2005)
    with diagonal Pade approximants of degree m = 3, 5, 7, 9 or 13 chosen
    from ||x||_1 (``_expm_degree``), so each is accurate to unit roundoff.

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
def _magnus_step(a1, a2, h, ratio, w, work, piv):
    """One 4th-order Magnus step on the balanced system: ``w <- expm(Omega) w``.

    ``a1, a2`` are A at the Gauss nodes ``t + c1 h``, ``t + c2 h`` (1/s),
    ``h`` the step (s), ``ratio[i, j] = d_j / d_i`` the balancing of A
    (``_balance``).  ``work``: scratch (9, n, n).  Returns
    ``|det expm(Omega)|`` of the computed propagator (LU), for Liouville.
    """
    n = w.shape[0]
    if n == 4:
        return _magnus_step_n(a1, a2, h, ratio, w, work, piv, 4)
    return _magnus_step_n(a1, a2, h, ratio, w, work, piv, n)


@numba.njit(inline="always")
def _magnus_step_n(a1, a2, h, ratio, w, work, piv, n):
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
def _balance(samples):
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
def _monodromy_compiled(A, args, period, n_steps, dim):
    """Balanced monodromy for a compiled ``A(t, *args, out)``.

    Returns ``(w, log_det, ratio)``: ``w = D^-1 W(P) D`` (same multipliers
    as W), ``log_det = sum_k ln|det Phi_k|`` and the balancing ``ratio``
    (``W = w / ratio``).
    """
    samples = np.empty((_BALANCE_SAMPLES, dim, dim))
    for k in range(_BALANCE_SAMPLES):
        A(k * period / _BALANCE_SAMPLES, *args, samples[k])
    ratio = _balance(samples)
    h = period / n_steps
    w = np.eye(dim)
    work = np.empty((9, dim, dim))
    piv = np.empty(dim, dtype=np.int64)
    a1 = np.empty((dim, dim))
    a2 = np.empty((dim, dim))
    mantissa, exponent = 1.0, 0
    for k in range(n_steps):
        t = k * h
        A(t + _C1 * h, *args, a1)
        A(t + _C2 * h, *args, a2)
        mantissa, e = math.frexp(mantissa * _magnus_step(a1, a2, h, ratio, w, work, piv))
        exponent += e
    return w, math.log(mantissa) + exponent * _LN2, ratio


@numba.njit(cache=True)
def _monodromy_sampled(nodes, h):
    """As ``_monodromy_compiled``, from A sampled at the Gauss nodes.

    ``nodes[k, 0]``, ``nodes[k, 1]`` are A at ``(k + c1) h`` and ``(k + c2) h``.
    """
    n_steps, dim = nodes.shape[0], nodes.shape[2]
    ratio = _balance(nodes[:, 0])
    w = np.eye(dim)
    work = np.empty((9, dim, dim))
    piv = np.empty(dim, dtype=np.int64)
    mantissa, exponent = 1.0, 0
    for k in range(n_steps):
        step_det = _magnus_step(nodes[k, 0], nodes[k, 1], h, ratio, w, work, piv)
        mantissa, e = math.frexp(mantissa * step_det)
        exponent += e
    return w, math.log(mantissa) + exponent * _LN2, ratio


# --------------------------------------------------------------------------
# Batch kernel for stability maps
# --------------------------------------------------------------------------

@numba.njit(inline="always")
def _periodic_trace_integral(A, args, period, dim):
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
def _spectral_radius(w):
    """max_i |xi_i| of a real square matrix (NaN if w is not finite)."""
    if not np.all(np.isfinite(w)):
        return np.nan
    return np.max(np.abs(np.linalg.eigvals(w.astype(np.complex128))))


@numba.njit(cache=True)
def _steps_rule(rho, period, e_tol):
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
    n_conditioning = period * rho / _MAX_H_RHO
    n_accuracy = period * math.sqrt(rho * omega) * (_ERROR_CONSTANT / (e_tol * period)) ** 0.25
    return max(_MIN_STEPS, int(math.ceil(max(n_conditioning, n_accuracy))))


@numba.njit(cache=True)
def _rule_radius(a):
    """max_i |lambda_i| (1/s) of a real square A(t) for the step rule.

    For a finite 4 x 4 A with two real eigenvalues and a complex pair (Eq. 24
    at every point) the roots of its characteristic polynomial
    (``linear._quartic_shimmy_roots``, polished by Newton steps on the
    quartic), 25 times cheaper than LAPACK; any other size or eigenvalue
    structure, or a non-finite A, goes to ``_spectral_radius``.  The largest
    root, the fast tire mode, is well conditioned in the coefficients (its
    sensitivity to c0, c1 is damped by lambda_f^-3, lambda_f^-2), so both
    give rho to round-off and the step counts are the same.
    """
    if a.shape[0] == 4 and np.all(np.isfinite(a)):
        c3, c2, c1, c0 = _characteristic_polynomial(a)
        ok, r1, r2, e_r, omega_s = _quartic_shimmy_roots(c3, c2, c1, c0)
        if ok:
            return max(abs(r1), abs(r2), math.hypot(e_r, omega_s))
    return _spectral_radius(a)


@numba.njit(inline="always")
def _default_steps_compiled(A, args, period, dim, e_tol):
    """``_steps_rule`` with rho sampled at 8 equispaced times (compiled A)."""
    out = np.empty((dim, dim))
    rho = 0.0
    for k in range(_RHO_SAMPLES):
        A(k * period / _RHO_SAMPLES, *args, out)
        rho = max(rho, _rule_radius(out))
    return _steps_rule(rho, period, e_tol)


@numba.njit(parallel=True)
def batch_default_steps(A, args, periods, dim, e_tol=1e-6):
    """``default_steps`` for each row of ``args`` (compiled ``A(t, row, out)``).

    Not cacheable (A is a function argument, compiled again per process);
    ``_shimmy_batch_default_steps`` is the cached form for Eq. 24.
    """
    m = args.shape[0]
    n_steps = np.empty(m, dtype=np.int64)
    for i in numba.prange(m):
        n_steps[i] = _default_steps_compiled(A, (args[i],), periods[i], dim, e_tol)
    return n_steps


@numba.njit(inline="always")
def _max_exponent_point(A, args, period, n_steps, dim):
    """``(e_max, liouville_error)`` of one point: the body of ``batch_max_exponent``."""
    w, log_det, _ = _monodromy_compiled(A, args, period, n_steps, dim)
    trace_integral = _periodic_trace_integral(A, args, period, dim)
    e_max = math.log(_spectral_radius(w)) / period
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
    ``_shimmy_batch_max_exponent`` is the cached form for Eq. 24.
    """
    m = args.shape[0]
    e_max = np.empty(m)
    liouville_error = np.empty(m)
    for i in numba.prange(m):
        e_max[i], liouville_error[i] = _max_exponent_point(A, (args[i],), periods[i],
                                                           n_steps[i], dim)
    return e_max, liouville_error


def magnus_step_flops(n=4, squarings=0, degree=13):
    """Floating-point operations of one Magnus step, A evaluations excluded.

    Counts +, -, *, / (abs, comparisons, pivot search and the per-step
    ``frexp`` excluded) in ``_magnus_step`` and its caller's Liouville
    accumulation, for an n x n system whose ``expm`` uses the Pade
    ``degree`` m (3, 5, 7, 9, 13) and ``squarings`` s (m = 13 only), as
    ``_expm_degree(Omega)`` returns them.  Matrix products are counted at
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


def default_steps(A, period, args=(), dim=None, e_tol=1e-6):
    """Default Magnus steps per period for an E_max accuracy ``e_tol`` (1/s).

    ``rho`` (1/s) is the largest spectral radius of A(t) over 8 equispaced
    times in one period P (s); the rule is ``_steps_rule``.  It is an a-priori
    estimate: ``converged_monodromy`` verifies it by step doubling.
    """
    evaluate, dim = _as_sampler(A, args, dim)
    if is_jitted(A):
        return int(_default_steps_compiled(A, tuple(args), float(period), dim, e_tol))
    times = np.arange(_RHO_SAMPLES) * (period / _RHO_SAMPLES)
    rho = max(np.max(np.abs(np.linalg.eigvals(evaluate(t)))) for t in times)
    return int(_steps_rule(rho, float(period), e_tol))


def _trace_integral(evaluate, period):
    """int_0^P tr A dt by adaptive Gauss-Kronrod (scipy.integrate.quad)."""
    value, _ = integrate.quad(
        lambda t: float(np.trace(evaluate(t))), 0.0, period,
        epsabs=1e-14, epsrel=1e-13, limit=1000,
    )
    return value


def monodromy(A, period, n_steps=None, args=(), *, dim=None, e_tol=1e-6,
              max_steps=1 << 16, liouville_tol=1e-8, on_liouville_failure="raise"):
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
        n = default_steps(A, period, args, dim, e_tol)
        coarse = _fixed_monodromy(A, evaluate, args, dim, period, n, trace_integral)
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
            result = _fixed_monodromy(A, evaluate, args, dim, period, n, trace_integral)
            change = abs(result.e_max - coarse.e_max)
            if change <= e_tol:
                break
            coarse = result
        result = _replace(result, e_change=float(change))
    else:
        if n_steps < 1:
            raise ValueError(f"n_steps must be at least 1, got {n_steps!r}")
        result = _fixed_monodromy(A, evaluate, args, dim, period, int(n_steps),
                                  trace_integral)
    _check_liouville(result.liouville_error, liouville_tol, on_liouville_failure,
                     result.log_det, result.trace_integral, result.n_steps)
    return result


def _fixed_monodromy(A, evaluate, args, dim, period, n_steps, trace_integral):
    """``FloquetResult`` with ``n_steps`` Magnus steps (Liouville not yet checked);
    ``trace_integral()`` returns int_0^P tr A dt (computed once, after W is
    known to be finite)."""
    if is_jitted(A):
        w, log_det, ratio = _monodromy_compiled(A, tuple(args), float(period), n_steps, dim)
    else:
        h = period / n_steps
        starts = np.arange(n_steps) * h
        nodes = np.array([[evaluate(t + _C1 * h), evaluate(t + _C2 * h)] for t in starts])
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
    (``liouville_tol``, ``on_liouville_failure``).  Raises ``RuntimeError``
    if ``max_steps`` is reached first.
    """
    result = monodromy(A, period, None, args, dim=dim, e_tol=e_tol, max_steps=max_steps,
                       **check)
    return result, result.e_change


# --------------------------------------------------------------------------
# Model-specific layer: Eq. 24 with N(t) = N0 + delta_N cos(omega t) (Eq. 30)
# --------------------------------------------------------------------------

CASES: dict[str, tuple[str, ...]] = {
    "A": (),
    "B": ("K1v", "CLv", "mu1v", "C1v", "C1vv", "C_v", "C2v"),
    "C": ("K1v", "CLv", "mu1v", "C1v", "C1vv", "C2v"),
    "D": ("K1v", "CLv", "mu1v", "C_v", "C2v"),
    "E": ("K1v", "CLv", "C1v", "C1vv", "C_v", "C2v"),
    "F": ("K1v", "mu1v", "C1v", "C1vv", "C_v", "C2v"),
    "G": ("CLv", "mu1v", "C1v", "C1vv", "C_v", "C2v"),
}
"""The paper's tire-constant cases (Fig. 14): case -> load coefficients of
Eq. 22 set to zero, copied from the paper's lists.  A: Table 2; B: no
constant depends on N (only the direct N terms B41, B43 oscillate); C: only
C; D: only C1; E: only mu1; F: only C_L; G: only K1.  (C2v is 0 in Table 2
already.)  The speed coefficient C1fv is not a load coefficient and is kept.
With N0 = N_ref (the paper's 3100 lb) the constants at the mean load are
those of Table 2 in every case; for another N0 the zeroed coefficients also
move the mean constants, exactly as the paper's lists imply."""

CASE_DESCRIPTIONS: dict[str, str] = {
    "A": "tire constants as given (Eq. 22)",
    "B": "tire constants independent of N",
    "C": "only C varies with N",
    "D": "only C1 varies with N",
    "E": "only mu1 varies with N",
    "F": "only C_L varies with N",
    "G": "only K1 varies with N",
}

# Row of the compiled shimmy matrix: [V0, T, N0, delta_N, omega, *p].
_ROW_HEAD = 5
_P_NAMES = _reduced.PARAM_NAMES


def case_parameters(params: Parameters, case: str = "A") -> Parameters:
    """``params`` with the load coefficients of ``case`` (``CASES``) set to 0."""
    try:
        zeroed = CASES[case]
    except (KeyError, TypeError):
        raise ParameterError(f"case = {case!r} is not one of {', '.join(CASES)}") from None
    return params.replace(**{name: 0.0 for name in zeroed})


@numba.njit(cache=True)
def _shimmy_matrix(t, row, out):
    """[B] of Eq. 24 at time t (s) with N(t) = N0 + delta_N cos(omega t).

    ``row = [V0, T, N0, delta_N, omega, *p]``, p in ``reduced_model.PARAM_NAMES``
    order.  The load enters through the tire constants (Eq. 22) and directly
    (B41, B43), both inside the generated ``reduced_model.matrix``.
    """
    _reduced.matrix(row[0], row[1], row[2] + row[3] * math.cos(row[4] * t),
                    row[_ROW_HEAD:], out)


# The batch kernels specialised to Eq. 24: ``_shimmy_matrix`` is a global of
# the compiled code, not a function argument, so numba caches them
# (``cache=True``) and processes after the first skip their compilation.  They
# run the same per-point helpers as ``batch_default_steps`` and
# ``batch_max_exponent`` with A = ``_shimmy_matrix``, dim = 4.  The
# per-point wrappers are separate (non-parallel) functions because a
# dispatcher referenced inside a ``prange`` body becomes an argument of the
# outlined parallel loop, which numba cannot cache; for the same reason the
# helpers taking A are inlined (``inline="always"``, numba IR level), so A is
# never passed on as a value (a dispatcher value is a process address).

@numba.njit(cache=True)
def _shimmy_default_steps(row, period, e_tol):
    return _default_steps_compiled(_shimmy_matrix, (row,), period, 4, e_tol)


@numba.njit(cache=True)
def _shimmy_max_exponent(row, period, n_steps):
    return _max_exponent_point(_shimmy_matrix, (row,), period, n_steps, 4)


@numba.njit(parallel=True, cache=True)
def _shimmy_batch_default_steps(rows, periods, e_tol):
    """``batch_default_steps(_shimmy_matrix, rows, periods, 4, e_tol)``, cached."""
    m = rows.shape[0]
    n_steps = np.empty(m, dtype=np.int64)
    for i in numba.prange(m):
        n_steps[i] = _shimmy_default_steps(rows[i], periods[i], e_tol)
    return n_steps


@numba.njit(parallel=True, cache=True)
def _shimmy_batch_max_exponent(rows, periods, n_steps):
    """``batch_max_exponent(_shimmy_matrix, rows, periods, n_steps, 4)``, cached."""
    m = rows.shape[0]
    e_max = np.empty(m)
    liouville_error = np.empty(m)
    for i in numba.prange(m):
        e_max[i], liouville_error[i] = _shimmy_max_exponent(rows[i], periods[i], n_steps[i])
    return e_max, liouville_error


# The switched kernel (``floquet_points(..., kernel="switched")``): per point
# classical RK4 with a nested Richardson check, or Gauss-Magnus steps checked
# by step doubling where the tire mode makes RK4 stability-bound and Magnus
# needs few steps.  See "The switched kernel" in the module docstring.

_C1_INDEX = _reduced.TIRE_CONSTANT_NAMES.index("C1")
_RK4_STABLE_H_RHO = 2.6          # coarse RK4 step 2h: 2 h rho <= 2.6 < 2.785
_RK4_STEPS_PER_RADIAN = 24.0     # a-priori fine steps per radian of omega_s P
_RK4_TARGET = 0.6                # a rerun aims at 0.6 e_tol for |E_h - E_2h| / 15
_MAGNUS_TRIAL_BUDGET = 0.5       # a Magnus trial may cost half the RK4 estimate
_MAGNUS_FIRST = 32              # first Magnus trial count (then 64, 128, ...)
_MAGNUS_MODULATION = 50.0       # Magnus trial only if P (rho_max - rho_min) / 2 <= 50
_MAGNUS_STEP_COST = 2.5          # a Magnus step / a nested RK4 fine step (measured)
_STRUCTURE_RTOL = 1e-12
_RADIUS_NEWTON = 40             # Newton iterations per root (``_quartic_radius``)
_RADIUS_RTOL = 1e-12            # its Vieta check

# Switched-kernel status codes (``switched_points`` raises for any but OK;
# SWITCHED_LIOUVILLE is set there, against ``liouville_tol``).
SWITCHED_OK = 0
SWITCHED_NOT_CONVERGED = 1
SWITCHED_STRUCTURE = 2
SWITCHED_NOT_FINITE = 3
SWITCHED_LIOUVILLE = 4


@numba.njit(cache=True)
def _quartic_radius(w):
    """max_i |xi_i| of a real 4 x 4 matrix from its characteristic polynomial
    (NaN if w is not finite), 10 times cheaper than LAPACK.

    The roots of the cubic s^3 + c3 s^2 + c2 s + c1 (Cardano; the quartic
    without c0 = det w, which a monodromy with a decayed tire mode makes
    negligible) and -c0 / c1 are the starting points of Newton iterations
    on the full quartic; the polished roots must reproduce c3, c2, c1
    (Vieta, 1e-12), else the result is LAPACK's.  The largest root of a
    monodromy is well separated from the fast one, so it is well
    conditioned in the coefficients.  ``_switched_point`` uses it for E_max;
    tests compare it with LAPACK.
    """
    if not np.all(np.isfinite(w)):
        return np.nan
    c3, c2, c1, c0 = _characteristic_polynomial(w)
    # cubic t^3 + p t + q with s = t - c3 / 3
    shift = c3 / 3.0
    p = c2 - c3 * shift
    q = 2.0 * shift ** 3 - c2 * shift + c1
    roots = np.empty(4, dtype=np.complex128)
    disc = (q / 2.0) ** 2 + (p / 3.0) ** 3
    if disc >= 0.0:
        sq = math.sqrt(disc)
        u = math.copysign(abs(-q / 2.0 + sq) ** (1.0 / 3.0), -q / 2.0 + sq)
        v = math.copysign(abs(-q / 2.0 - sq) ** (1.0 / 3.0), -q / 2.0 - sq)
        roots[0] = u + v - shift
        roots[1] = complex(-(u + v) / 2.0 - shift, (u - v) * math.sqrt(3.0) / 2.0)
        roots[2] = roots[1].conjugate()
    else:
        r = 2.0 * math.sqrt(-p / 3.0)
        phi = math.acos(max(-1.0, min(1.0, 3.0 * q / (p * r))))
        for k in range(3):
            roots[k] = r * math.cos((phi - 2.0 * math.pi * k) / 3.0) - shift
    roots[3] = -c0 / c1 if c1 != 0.0 else 0.0
    for k in range(4):
        z = roots[k]
        for _ in range(_RADIUS_NEWTON):
            f = (((z + c3) * z + c2) * z + c1) * z + c0
            df = ((4.0 * z + 3.0 * c3) * z + 2.0 * c2) * z + c1
            if df == 0.0:
                break
            step = f / df
            z -= step
            if abs(step) <= 1e-15 * abs(z):
                break
        roots[k] = z
    # Vieta: the four polished roots must be the four roots (no start lost
    # to a neighbour's root), else LAPACK
    e1 = roots[0] + roots[1] + roots[2] + roots[3]
    e2 = 0j
    e3 = 0j
    scale1, scale2, scale3 = 0.0, 0.0, 0.0
    for i in range(4):
        scale1 += abs(roots[i])
        for j in range(i + 1, 4):
            e2 += roots[i] * roots[j]
            scale2 += abs(roots[i] * roots[j])
            for k in range(j + 1, 4):
                e3 += roots[i] * roots[j] * roots[k]
                scale3 += abs(roots[i] * roots[j] * roots[k])
    if (abs(e1 + c3) > _RADIUS_RTOL * scale1 or abs(e2 - c2) > _RADIUS_RTOL * scale2
            or abs(e3 + c1) > _RADIUS_RTOL * scale3):
        return _spectral_radius(w)
    best = 0.0
    for k in range(4):
        best = max(best, abs(roots[k]))
    return best

@numba.njit(cache=True)
def _load_polynomial(row, m, d):
    """[B](N) of Eq. 24 over the load cycle as a polynomial in u = cos(omega t).

    With N = N0 + delta_N u, Eq. 22 makes the tire constants linear in N and
    Eq. 20 divides the psi_t row (row 1) by C1(N), so
    ``B(u) = (m0 + u m1 + u^2 m2)`` with row 1 divided by ``d0 + d1 u`` =
    C1(N(u)) -- exact, from the generated matrix at u = -1, 0, 1.  Returns
    the largest relative misfit of that form against the generated matrix
    at u = -1/2, 1/2 (round-off if the form holds; the caller refuses
    anything above ``_STRUCTURE_RTOL``).
    """
    V0, T, N0, dN = row[0], row[1], row[2], row[3]
    p = row[_ROW_HEAD:]
    s = np.empty((3, 4, 4))
    c1 = np.empty(3)
    constants = np.empty(len(_reduced.TIRE_CONSTANT_NAMES))
    for k in range(3):
        N = N0 + dN * (k - 1.0)
        _reduced.matrix(V0, T, N, p, s[k])
        _reduced.tire_constants(V0, N, p, constants)
        c1[k] = constants[_C1_INDEX]
        for j in range(4):
            s[k, 1, j] *= c1[k]
    for i in range(4):
        for j in range(4):
            m[0, i, j] = s[1, i, j]
            m[1, i, j] = 0.5 * (s[2, i, j] - s[0, i, j])
            m[2, i, j] = 0.5 * (s[2, i, j] + s[0, i, j]) - s[1, i, j]
    d[0] = c1[1]
    d[1] = 0.5 * (c1[2] - c1[0])
    misfit = 0.0
    exact = np.empty((4, 4))
    fit = np.empty((4, 4))
    for u in (-0.5, 0.5):
        _reduced.matrix(V0, T, N0 + dN * u, p, exact)
        _load_matrix(u, m[0], m[1], m[2], d[0], d[1], fit)
        for i in range(4):
            scale = 0.0
            for j in range(4):
                scale = max(scale, abs(exact[i, j]))
            for j in range(4):
                if scale > 0.0:
                    misfit = max(misfit, abs(fit[i, j] - exact[i, j]) / scale)
    return misfit


@numba.njit(inline="always")
def _load_matrix(u, m0, m1, m2, d0, d1, out):
    """[B] at u = cos(omega t) from ``_load_polynomial`` (16 x 2 FMA, one division)."""
    for i in range(4):
        for j in range(4):
            out[i, j] = m0[i, j] + u * (m1[i, j] + u * m2[i, j])
    r = 1.0 / (d0 + d1 * u)
    for j in range(4):
        out[1, j] *= r


@numba.njit(inline="always")
def _structured_product(b, w, out):
    """``out = b @ w`` for [B] of Eq. 24: row 2 is (0, 0, 0, 1) (psi' = psi')
    and b[0, 0] = 0 (Delta' does not contain Delta), 44 instead of 64 products."""
    for j in range(4):
        out[0, j] = b[0, 1] * w[1, j] + b[0, 2] * w[2, j] + b[0, 3] * w[3, j]
        out[1, j] = b[1, 0] * w[0, j] + b[1, 1] * w[1, j] + b[1, 2] * w[2, j] + b[1, 3] * w[3, j]
        out[2, j] = w[3, j]
        out[3, j] = b[3, 0] * w[0, j] + b[3, 1] * w[1, j] + b[3, 2] * w[2, j] + b[3, 3] * w[3, j]


@numba.njit(inline="always")
def _rk4_step(w, b0, bm, b1, h, k1, k2, k3, k4, y):
    """One classical RK4 step of W' = B W (B at t, t + h/2, t + h)."""
    _structured_product(b0, w, k1)
    for i in range(4):
        for j in range(4):
            y[i, j] = w[i, j] + 0.5 * h * k1[i, j]
    _structured_product(bm, y, k2)
    for i in range(4):
        for j in range(4):
            y[i, j] = w[i, j] + 0.5 * h * k2[i, j]
    _structured_product(bm, y, k3)
    for i in range(4):
        for j in range(4):
            y[i, j] = w[i, j] + h * k3[i, j]
    _structured_product(b1, y, k4)
    sixth = h / 6.0
    for i in range(4):
        for j in range(4):
            w[i, j] += sixth * (k1[i, j] + 2.0 * (k2[i, j] + k3[i, j]) + k4[i, j])


@numba.njit(cache=True)
def _rk4_nested(omega, m, d, n_fine):
    """E_max with ``n_fine`` (even) RK4 steps and with n_fine / 2 on the same
    nodes (the coarse step's nodes t, t + h, t + 2h are fine nodes): (E_h, E_2h)."""
    m0, m1, m2 = m[0].copy(), m[1].copy(), m[2].copy()
    d0, d1 = d[0], d[1]
    period = 2.0 * math.pi / omega
    h = period / n_fine
    w = np.eye(4)
    wc = np.eye(4)
    b0 = np.empty((4, 4))
    b1 = np.empty((4, 4))
    b2 = np.empty((4, 4))
    b3 = np.empty((4, 4))
    b4 = np.empty((4, 4))
    k1 = np.empty((4, 4))
    k2 = np.empty((4, 4))
    k3 = np.empty((4, 4))
    k4 = np.empty((4, 4))
    y = np.empty((4, 4))
    _load_matrix(1.0, m0, m1, m2, d0, d1, b0)
    quarter = 0.5 * h * omega
    for k in range(n_fine // 2):
        phase = 4 * k * quarter
        _load_matrix(math.cos(phase + quarter), m0, m1, m2, d0, d1, b1)
        _load_matrix(math.cos(phase + 2 * quarter), m0, m1, m2, d0, d1, b2)
        _load_matrix(math.cos(phase + 3 * quarter), m0, m1, m2, d0, d1, b3)
        _load_matrix(math.cos(phase + 4 * quarter), m0, m1, m2, d0, d1, b4)
        _rk4_step(w, b0, b1, b2, h, k1, k2, k3, k4, y)
        _rk4_step(w, b2, b3, b4, h, k1, k2, k3, k4, y)
        _rk4_step(wc, b0, b2, b4, 2.0 * h, k1, k2, k3, k4, y)
        for i in range(4):
            for j in range(4):
                b0[i, j] = b4[i, j]
    return (math.log(_quartic_radius(w)) / period, math.log(_quartic_radius(wc)) / period)


@numba.njit(cache=True, error_model="numpy")
def _magnus_load(omega, m, d, ratio, n_steps):
    """Gauss-Magnus monodromy (balanced) with [B] from ``_load_polynomial``:
    (E_max, log_det = sum ln|det Phi_k|)."""
    m0, m1, m2 = m[0].copy(), m[1].copy(), m[2].copy()
    d0, d1 = d[0], d[1]
    period = 2.0 * math.pi / omega
    h = period / n_steps
    w = np.eye(4)
    work = np.empty((9, 4, 4))
    piv = np.empty(4, dtype=np.int64)
    a1 = np.empty((4, 4))
    a2 = np.empty((4, 4))
    mantissa, exponent = 1.0, 0
    for k in range(n_steps):
        t = k * h
        _load_matrix(math.cos(omega * (t + _C1 * h)), m0, m1, m2, d0, d1, a1)
        _load_matrix(math.cos(omega * (t + _C2 * h)), m0, m1, m2, d0, d1, a2)
        mantissa, e = math.frexp(mantissa * _magnus_step_n(a1, a2, h, ratio, w, work, piv, 4))
        exponent += e
    return math.log(_quartic_radius(w)) / period, math.log(mantissa) + exponent * _LN2


@numba.njit(cache=True)
def _switched_point(row, e_tol, max_steps):
    """(E_max, error estimate, fine steps, method 0 RK4 / 1 Magnus,
    Liouville error or NaN, status) of one point of Eq. 24 (see the module
    docstring, "The switched kernel")."""
    omega = row[4]
    period = 2.0 * math.pi / omega
    m = np.empty((3, 4, 4))
    d = np.empty(2)
    if not _load_polynomial(row, m, d) <= _STRUCTURE_RTOL:
        return np.nan, np.nan, 0, 0, np.nan, SWITCHED_STRUCTURE
    # [B] depends on t through u = cos(omega t) only: the 8 equispaced times
    # of ``default_steps`` are the 5 loads u = cos(k pi / 4)
    b = np.empty((4, 4))
    rho, rho_low = 0.0, np.inf
    for k in range(5):
        _load_matrix(math.cos(k * math.pi / 4.0), m[0], m[1], m[2], d[0], d[1], b)
        radius = _rule_radius(b)
        rho, rho_low = max(rho, radius), min(rho_low, radius)
    _load_matrix(0.0, m[0], m[1], m[2], d[0], d[1], b)     # the mean load
    c3, c2, c1, c0 = _characteristic_polynomial(b)
    ok, _, _, _, omega_s = _quartic_shimmy_roots(c3, c2, c1, c0)
    if not ok:
        omega_s = rho
    n_stable = 2 * int(math.ceil(period * rho / _RK4_STABLE_H_RHO))
    n_accurate = int(math.ceil(_RK4_STEPS_PER_RADIAN * period * omega_s))
    n_rk = max(16, n_stable, n_accurate + n_accurate % 2)
    # Magnus trial where RK4 is held by the tire mode's stability, within a budget.
    budget = _MAGNUS_TRIAL_BUDGET * n_rk / _MAGNUS_STEP_COST
    weak = 0.5 * (rho - rho_low) * period <= _MAGNUS_MODULATION
    if n_stable > n_accurate and weak and budget >= 3 * _MAGNUS_FIRST:
        samples = np.empty((_BALANCE_SAMPLES, 4, 4))
        for k in range(_BALANCE_SAMPLES):
            _load_matrix(math.cos(omega * k * period / _BALANCE_SAMPLES), m[0], m[1], m[2],
                         d[0], d[1], samples[k])
        ratio = _balance(samples)
        n = _MAGNUS_FIRST
        spent = n
        coarse, log_det = _magnus_load(omega, m, d, ratio, n)
        while spent + 2 * n <= budget:
            n *= 2
            spent += n
            fine, log_det = _magnus_load(omega, m, d, ratio, n)
            change = abs(fine - coarse)
            if change / 15.0 <= e_tol and math.isfinite(fine):
                liouville = np.nan
                if period / n * rho <= _MAX_H_RHO:
                    trace = _periodic_trace_integral(_shimmy_matrix, (row,), period, 4)
                    liouville = abs(log_det - trace) / max(abs(trace), 1.0)
                return fine + (fine - coarse) / 15.0, change / 15.0, n, 1, liouville, SWITCHED_OK
            coarse = fine
    n = n_rk
    while n <= max_steps:
        fine, coarse = _rk4_nested(omega, m, d, n)
        if not (math.isfinite(fine) and math.isfinite(coarse)):
            return np.nan, np.nan, n, 0, np.nan, SWITCHED_NOT_FINITE
        estimate = abs(fine - coarse) / 15.0
        if estimate <= e_tol:
            return fine + (fine - coarse) / 15.0, estimate, n, 0, np.nan, SWITCHED_OK
        # 4th order: the estimate scales like n^-4
        grow = (estimate / (_RK4_TARGET * e_tol)) ** 0.25
        n = 2 * int(math.ceil(0.5 * n * min(max(grow, 1.1), 4.0)))
    return np.nan, np.nan, n, 0, np.nan, SWITCHED_NOT_CONVERGED


@numba.njit(parallel=True, cache=True)
def _shimmy_batch_switched(rows, e_tol, max_steps):
    """``_switched_point`` for every row, in ``prange``."""
    count = rows.shape[0]
    e_max = np.empty(count)
    estimate = np.empty(count)
    steps = np.empty(count, dtype=np.int64)
    method = np.empty(count, dtype=np.int64)
    liouville = np.empty(count)
    status = np.empty(count, dtype=np.int64)
    for i in numba.prange(count):
        (e_max[i], estimate[i], steps[i], method[i], liouville[i],
         status[i]) = _switched_point(rows[i], e_tol, max_steps)
    return e_max, estimate, steps, method, liouville, status


def _shimmy_row(p, V0, T, N0, delta_N, omega):
    return np.concatenate(([V0, T, N0, delta_N, omega], p))


@dataclass(frozen=True)
class ShimmyExponents:
    """Floquet growth-decay rates of the shimmy (Eq. 31) at one point.

    V0 (in/s), T (in), N0 and delta_N (lb), omega (rad/s), case (A-G) and
    the period P = 2 pi / omega (s) define the problem.
    e_max : E_max (1/s), > 0 means parametric instability.
    exponents : all four E_i (1/s), descending (a fast, well-damped mode's
        value may be round-off or -inf: see ``floquet.exponent_floor``).
    liouville_error : relative Liouville error of the monodromy (<= 1e-8,
        else ``LiouvilleError`` was raised).
    n_steps : Magnus steps per period used.
    e_change : |E_max(n_steps) - E_max(n_steps/2)| (1/s) from the step
        doubling (<= e_tol; the error itself is about e_change/15), or None
        when n_steps was given.
    floquet : the underlying ``FloquetResult`` (monodromy, multipliers).
    mu1_zero : the load (lb) at which mu1 (Eq. 22) changes sign inside the
        load cycle, NaN if it does not (allowed, reported: ``validity.LoadCycle``).
    """

    V0: float
    T: float
    N0: float
    delta_N: float
    omega: float
    case: str
    e_max: float
    exponents: np.ndarray
    liouville_error: float
    n_steps: int
    e_change: float | None
    floquet: FloquetResult
    mu1_zero: float = math.nan

    @property
    def period(self) -> float:
        return self.floquet.period

    @property
    def stable(self) -> bool:
        """E_max < 0: the shimmy decays."""
        return self.e_max < 0.0


def shimmy_exponents(params: Parameters, V0: float, T: float, delta_N: float,
                     omega: float, case: str = "A", *, e_tol: float = 1e-6,
                     n_steps: int | None = None,
                     liouville_tol: float = 1e-8) -> ShimmyExponents:
    """Floquet exponents of Eq. 24 with N(t) = N0 + delta_N cos(omega t).

    params : the model (``N0 = params.N0``; ``params.V0``, ``params.T`` are
        not used, the point is ``V0`` (in/s), ``T`` (in)).
    delta_N : load amplitude (lb); omega : its frequency (rad/s), period
        P = 2 pi / omega.  The phase of Eq. 30 only shifts the time origin,
        which leaves the multipliers unchanged, so it is not an argument.
    case : "A"-"G", the tire-constant assumptions of Fig. 14 (``CASES``).
    e_tol : E_max accuracy (1/s): steps are doubled from ``default_steps``
        until E_max changes by at most e_tol (``converged_monodromy``);
        ``n_steps`` fixes the step count instead (no doubling).
    liouville_tol : ``LiouvilleError`` if the monodromy's relative
        Liouville error exceeds it.

    Raises ``LoadRangeError`` if over the cycle N, C, C1, K1 or C_L reach
    zero or below (``validity.check_shimmy_cycle``; mu1 changing sign is
    reported in ``mu1_zero``), ``ParameterError`` for a bad V0, omega or case.
    """
    model = case_parameters(params, case)
    V0, T, delta_N, omega = (float(x) for x in (V0, T, delta_N, omega))
    cycle = check_shimmy_cycle(model, V0, T, delta_N, omega, case)
    row = _shimmy_row(model.vector(_P_NAMES), V0, T, model.N0, delta_N, omega)
    period = 2.0 * math.pi / omega
    check = dict(liouville_tol=liouville_tol, on_liouville_failure="raise")
    if n_steps is None:
        result, change = converged_monodromy(_shimmy_matrix, period, e_tol, (row,),
                                             dim=4, **check)
    else:
        result, change = monodromy(_shimmy_matrix, period, int(n_steps), (row,),
                                   dim=4, **check), None
    return ShimmyExponents(V0=V0, T=T, N0=model.N0, delta_N=delta_N, omega=omega,
                           case=case, e_max=result.e_max, exponents=result.exponents,
                           liouville_error=result.liouville_error,
                           n_steps=result.n_steps, e_change=change, floquet=result,
                           mu1_zero=cycle.mu1_zero)


def _on_grid(value, V0, T, name):
    """``value`` (scalar, array broadcastable to the grid, or callable of
    (V0, T) called per point with floats) as a float array of the grid's shape."""
    if callable(value):
        flat = [float(value(v, t)) for v, t in zip(V0.ravel(), T.ravel())]
        return np.array(flat).reshape(V0.shape)
    try:
        return np.broadcast_to(np.asarray(value, dtype=float), V0.shape).copy()
    except ValueError:
        raise ParameterError(f"{name} has shape {np.shape(value)}, not broadcastable to the "
                             f"grid shape {V0.shape}") from None


def floquet_points(params: Parameters, V0, T, delta_N, omega, case: str = "A", *,
                   e_tol: float = 1e-6, n_steps=None, liouville_tol: float = 1e-8,
                   kernel: str = "magnus"):
    """E_max (Eq. 31) at many points (V0_k, T_k, delta_N_k, omega_k), compiled, parallel.

    V0 (in/s), T (in), delta_N (lb), omega (rad/s) : arrays broadcast
        together (scalars allowed), or for delta_N and omega callables
        ``f(V0, T) -> float`` called once per point.
    case : "A"-"G" (``CASES``).
    e_tol : E_max accuracy (1/s) of the a-priori step rule
        (``batch_default_steps``); it is not re-verified by doubling at each
        point (``shimmy_exponents`` does that for one point).  ``n_steps``
        (int or array) overrides the rule.

    kernel : ``"magnus"`` (default, the figures' kernel): every point runs
        ``batch_max_exponent`` (as its cached specialisation
        ``_shimmy_batch_max_exponent``) with the generated matrix inside the
        compiled A, N(t) computed there from the point's row, and the
        Liouville check.  ``"switched"``: the switched kernel (module
        docstring), 4-6 times faster than ``"magnus"`` on the bench's
        maps, E_max checked a posteriori at every point (``e_tol`` is then that check's bound;
        ``n_steps`` is not accepted); use ``switched_points`` for its
        per-point estimates and methods.

    Raises ``LoadRangeError`` (first offending point) before computing
    anything, and ``LiouvilleError`` if any point's Liouville error exceeds
    ``liouville_tol`` (``"switched"``: where the check is made, see
    ``switched_points``).

    Returns ``(e_max, liouville_error, n_steps)``, arrays of the broadcast shape
    (``"switched"``: ``liouville_error`` NaN where no check is made).
    """
    if kernel == "switched":
        if n_steps is not None:
            raise ParameterError("n_steps cannot be given with kernel='switched' "
                                 "(it chooses its steps per point)")
        result = switched_points(params, V0, T, delta_N, omega, case, e_tol=e_tol,
                                 liouville_tol=liouville_tol)
        return result["e_max"], result["liouville_error"], result["n_steps"]
    if kernel != "magnus":
        raise ParameterError(f"kernel = {kernel!r} is not one of magnus, switched")
    rows, shape = _point_rows(params, V0, T, delta_N, omega, case)
    periods = 2.0 * np.pi / rows[:, 4]
    if n_steps is None:
        steps = _shimmy_batch_default_steps(rows, periods, float(e_tol))
    else:
        steps = np.broadcast_to(np.asarray(n_steps, dtype=np.int64), shape).ravel().copy()
        if not np.all(steps >= 1):
            raise ParameterError("n_steps must be at least 1")
    e_max, error = _shimmy_batch_max_exponent(rows, periods, steps)
    worst = int(np.argmax(np.where(np.isfinite(error), error, np.inf)))
    if not error[worst] <= liouville_tol:
        raise LiouvilleError(
            f"Liouville check failed at V0 = {rows[worst, 0]:.6g} in/s, T = {rows[worst, 1]:.6g} in, "
            f"omega = {rows[worst, 4]:.6g} rad/s: error {error[worst]:.3g} > {liouville_tol:.3g} "
            f"with {steps[worst]} steps per period")
    return e_max.reshape(shape), error.reshape(shape), steps.reshape(shape)


_SWITCHED_FAILURES = {
    SWITCHED_NOT_CONVERGED: "E_max did not converge within max_steps RK4 steps",
    SWITCHED_STRUCTURE: "[B] is not quadratic in N with row 2 over C1(N) (Eq. 22 changed?)",
    SWITCHED_NOT_FINITE: "the monodromy is not finite",
    SWITCHED_LIOUVILLE: "the Liouville check failed",
}


def switched_points(params: Parameters, V0, T, delta_N, omega, case: str = "A", *,
                    e_tol: float = 1e-6, liouville_tol: float = 1e-8,
                    max_steps: int = 1 << 22) -> dict:
    """E_max (Eq. 31) at many points with the switched kernel (module docstring).

    Arguments as ``floquet_points``.  Every point is checked a posteriori:
    ``estimate`` <= ``e_tol`` (1/s) -- for RK4 points |E_h - E_2h| / 15 of
    the nested coarse run (the returned value is the Richardson value
    E_h + (E_h - E_2h) / 15, more accurate than the estimate says), for
    Magnus points |E_h - E_2h| / 15 of two step-doubled runs (the returned
    value is again the Richardson value).  Magnus points short enough for it (h rho <= 8) also
    pass the Liouville check (``liouville_tol``); RK4 does not preserve
    det W, so RK4 points have no Liouville check (NaN).

    Returns a dict of arrays of the broadcast shape: ``e_max`` (1/s),
    ``estimate`` (1/s), ``n_steps`` (fine steps per period), ``method``
    ("rk4" or "magnus"), ``liouville_error``.  Raises ``LoadRangeError``
    first as ``floquet_points``, and ``RuntimeError`` naming the first point
    whose check could not be met (``max_steps`` fine RK4 steps).
    """
    rows, shape = _point_rows(params, V0, T, delta_N, omega, case)
    e_max, estimate, steps, method, liouville, status = _shimmy_batch_switched(
        rows, float(e_tol), int(max_steps))
    checked = np.isfinite(liouville)
    status = np.where((status == SWITCHED_OK) & checked & ~(liouville <= liouville_tol),
                      SWITCHED_LIOUVILLE, status)
    if np.any(status != SWITCHED_OK):
        i = int(np.flatnonzero(status != SWITCHED_OK)[0])
        raise RuntimeError(
            f"switched Floquet kernel failed at V0 = {rows[i, 0]:.6g} in/s, T = {rows[i, 1]:.6g} in, "
            f"delta_N = {rows[i, 3]:.6g} lb, omega = {rows[i, 4]:.6g} rad/s: "
            f"{_SWITCHED_FAILURES[int(status[i])]}")
    return {"e_max": e_max.reshape(shape), "estimate": estimate.reshape(shape),
            "n_steps": steps.reshape(shape),
            "method": np.where(method == 1, "magnus", "rk4").reshape(shape),
            "liouville_error": liouville.reshape(shape)}


def _point_rows(params, V0, T, delta_N, omega, case):
    """(rows [V0, T, N0, delta_N, omega, *p] (m, k), broadcast shape) of
    ``floquet_points``' arguments, checked (``validity.check_shimmy_cycle``)."""
    model = case_parameters(params, case)
    arrays = [np.asarray(x, dtype=float) for x in (V0, T, delta_N, omega) if not callable(x)]
    try:
        shape = np.broadcast_shapes(*(a.shape for a in arrays))
    except ValueError:
        raise ParameterError("V0, T, delta_N and omega have shapes "
                             f"{[a.shape for a in arrays]} that do not broadcast together") from None
    V0 = np.broadcast_to(np.asarray(V0, dtype=float), shape)
    T = np.broadcast_to(np.asarray(T, dtype=float), shape)
    dN = _on_grid(delta_N, V0, T, "delta_N")
    om = _on_grid(omega, V0, T, "omega")
    warn_mu1_sign_change(check_shimmy_cycle(model, V0, T, dN, om, case), V0)
    p = model.vector(_P_NAMES)
    rows = np.empty((V0.size, _ROW_HEAD + p.size))
    rows[:, 0], rows[:, 1], rows[:, 2] = V0.ravel(), T.ravel(), model.N0
    rows[:, 3], rows[:, 4], rows[:, _ROW_HEAD:] = dN.ravel(), om.ravel(), p
    return rows, shape


def floquet_map(params: Parameters, V0_grid, T_grid, delta_N, omega, case: str = "A",
                *, e_tol: float = 1e-6, n_steps=None, liouville_tol: float = 1e-8,
                kernel: str = "magnus"):
    """E_max (Eq. 31) over a (T, V0) grid: ``floquet_points`` on the mesh.

    V0_grid (in/s), T_grid (in) : 1-D grids.
    delta_N (lb), omega (rad/s) : scalars, arrays broadcastable to shape
        (len(T_grid), len(V0_grid)), or callables ``f(V0, T) -> float``
        (called once per point), e.g. ``omega = lambda V0, T: V0 / params.R_e``
        and ``delta_N`` from ``loads.normal_load`` (see ``source_load``).
    case, e_tol, n_steps, liouville_tol, kernel : as for ``floquet_points``.

    Returns an ``xarray.Dataset`` with dims (T, V0): ``E_max`` (1/s),
    ``liouville_error``, ``n_steps``, ``delta_N`` (lb), ``omega`` (rad/s),
    ``mu1_zero`` (lb: the load where mu1 of Eq. 22 changes sign inside the
    point's load cycle, NaN where it keeps its sign; such points also raise
    a `validity.Mu1SignChange` warning).
    """
    import xarray as xr

    V0_grid = np.atleast_1d(np.asarray(V0_grid, dtype=float))
    T_grid = np.atleast_1d(np.asarray(T_grid, dtype=float))
    if V0_grid.ndim != 1 or T_grid.ndim != 1:
        raise ParameterError("V0_grid and T_grid must be one-dimensional")
    V0, T = np.meshgrid(V0_grid, T_grid)
    dN = _on_grid(delta_N, V0, T, "delta_N")
    om = _on_grid(omega, V0, T, "omega")
    e_max, error, steps = floquet_points(params, V0, T, dN, om, case, e_tol=e_tol,
                                         n_steps=n_steps, liouville_tol=liouville_tol,
                                         kernel=kernel)
    mu1_zero = check_shimmy_cycle(case_parameters(params, case), V0, T, dN, om, case).mu1_zero
    dims = ("T", "V0")
    return xr.Dataset(
        {"E_max": (dims, e_max, {"units": "1/s", "long_name": "E_max (Eq. 31)"}),
         "mu1_zero": (dims, np.broadcast_to(mu1_zero, V0.shape),
                      {"units": "lb", "long_name": "load where mu1 (Eq. 22) changes sign in the cycle",
                       "description": "NaN where mu1 keeps its sign over the load cycle"}),
         "liouville_error": (dims, error),
         "n_steps": (dims, steps),
         "delta_N": (dims, dN, {"units": "lb"}),
         "omega": (dims, om, {"units": "rad/s"})},
        coords={"T": ("T", T_grid, {"units": "in"}), "V0": ("V0", V0_grid, {"units": "in/s"})},
        attrs={"case": case, "N0": params.N0, "e_tol": e_tol, "liouville_tol": liouville_tol,
               "kernel": kernel})


def source_load(params: Parameters, source: str):
    """``(delta_N, omega)`` callables of (V0, T) for ``floquet_map``: the
    steady load oscillation of an irregularity in ``params`` (Eq. 29-30,
    ``loads.normal_load(params.replace(V0=V0, T=T), source)``), e.g.
    ``source="imbalance"`` with ``params.e1 = 0.25``.

    The load depends on V0 only, so it is computed once per speed (a grid
    of n speeds costs n ``normal_load`` calls, whatever the number of
    trails); T is validated as ``Parameters`` would, once per value.
    """
    from .loads import normal_load

    loads, trails = {}, set()

    def load(V0, T):
        V0, T = float(V0), float(T)
        if V0 not in loads:
            loads[V0] = normal_load(params.replace(V0=V0), source)
        if T not in trails:
            params.replace(T=T)
            trails.add(T)
        return loads[V0]

    return (lambda V0, T: load(V0, T).delta_N), (lambda V0, T: load(V0, T).omega)
