"""Floquet exponents of the shimmy with an oscillating normal load (Eq. 31).

Floquet exponents of periodic linear systems ``x' = A(t) x`` (Eq. 31).

With a normal load ``N(t) = N0 + delta_N cos(omega t)`` (Eq. 30) the shimmy
equation (Eq. 24) has coefficients of period ``P = 2 pi / omega``.  Its
fundamental matrix ``W(t)`` (``W' = A W``, ``W(0) = I``) evaluated at ``P``
is the monodromy ``W(P)``; its eigenvalues ``xi_i`` are the Floquet
multipliers and ``E_i = ln|xi_i| / P`` (Eq. 31, units 1/s) the growth-decay
rates.  ``E_max = max E_i > 0`` means parametric instability.

The generic layer (any periodic ``A``, any dimension: ``monodromy``,
``converged_monodromy``, ``exponents``, ``FloquetResult``, the batch
kernels) is `wheelshimmy.numerics.magnus`, re-exported here.  This module is
the shimmy layer (``shimmy_exponents``, ``floquet_points``, ``floquet_map``;
cases A-G of Fig. 14 in ``CASES``): it puts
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
  need the fast multiplier, and classical RK4 in numba is competitive over
  most of the plane (a nested RK4 fine step of the switched kernel below
  costs 46 ns, a Magnus step 350 ns, one thread).  On the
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
* The 4th-order Gauss-Magnus method (`wheelshimmy.numerics.magnus`, its
  docstring: the method, its accuracy, the Liouville check) is exact for
  constant ``A``, propagates the stiff tire mode by its exact exponential
  (stable for every ``h``) and keeps Liouville's formula testable; ~55 % of
  its steps in the shimmy maps need only the degree-7 Pade approximant.
* Exponential Runge-Kutta with only the tire lag's entry B_11 treated
  exactly (`wheelshimmy.numerics.exprk`), measured on the 2 omega_s map
  against RK4 at 16000 steps: the Cox-Matthews ETDRK4 (stiff order 2)
  with L = B_11 e_1 e_1^T is far off everywhere (1e-3 1/s at 60 steps,
  3000 in/s: splitting B_11 off leaves psi_t coupled to Delta with a gain
  ~ B_10 B_01, eigenvalues near 476i at 50 in/s), with the whole psi_t
  column as L (rank one) or after the decoupling below it loses two
  orders at low speed (error ~ n^-2, 1.3e-5 / 6.9e-6 1/s at 200 steps,
  50 in/s, T = 4 in, with step-doubling estimates 5 times too small).  The
  5-stage method of Hochbruck & Ostermann (stiff order 4) on the decoupled
  system ``y = T x``, ``T = I + e_1 l^T``, ``l_j = B_1j / B_11``
  (``_decoupled_matrix``: psi_t measured from its quasi-static value, which
  removes the 1/C1 gains from the psi_t row) converges at 4th order at
  every speed, with |E_h - E_2h| / 15 within 10 % of E_h's error: at 50
  in/s 4.4e-7 1/s with 80 steps, where RK4 needs 445 for stability.  It
  costs 7.3 nested RK4 fine steps per step (336 ns: array code and two phi
  evaluations per step, against RK4's SIMD rows), and above ~500 in/s
  needs more steps than RK4 (2.5e-6 against 2.2e-7 1/s at 80 steps, 3000
  in/s), so it is the switched kernel's choice only in the stiffest
  columns (below ~80 in/s on the 2 omega_s map).

The switched kernel (``floquet_points(..., kernel="switched")``)
----------------------------------------------------------------
Per point, for Eq. 24 only:

* [B] is evaluated from ``fit_load_polynomial``: with N = N0 + delta_N u,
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
  stable too, which doubles the steps in stiff columns.  The floor 24
  omega_s P is what makes the estimate trustworthy: on the 100 x 100
  2 omega_s map, counts of 32-72 pass the test at some points while E_h is
  off by up to 4.6e-5 1/s (the h^4 and h^5 terms of the error cancel in
  E_h - E_2h, e.g. an estimate of 4e-8 at 38 steps, 2821 in/s); from 76
  steps on, every count that passes has its Richardson value within
  8.8e-7 1/s.  W and [B] are held in registers, the rows of W as 4-wide
  SIMD vectors (`wheelshimmy.numerics.rows`), and the loads cos(omega t)
  come from a phase recurrence: 46 ns per fine step (with the coarse run),
  against 188 ns for the same method on arrays with ``math.cos``.
* Hochbruck-Ostermann exponential RK on the decoupled system (above)
  where RK4 is stability-bound and 7.3 times its steps, from 1.25 times
  RK4's accuracy count, cost less than RK4's stable count (and B_11
  carries at least half of rho over the cycle): nested the same way (n
  fine, n/2 coarse steps on the same nodes, the Richardson value returned,
  accepted when |E_h - E_2h| / 15 <= e_tol), no stability floor.
* Magnus, tried first, where RK4 is stability-bound (2 P rho / 2.6 above the accuracy
  count) and the tire mode's rate is weakly modulated (P times half its
  range over the cycle <= 50; Magnus's error comes from that modulation):
  Gauss-Magnus from 32 steps, doubled until ``|E_h - E_2h| / 15 <=
  e_tol`` (the Richardson value returned: on the 200 x 200 imbalance map
  the estimate tracks E_h's error to 1e-9 1/s), within half the cost of
  the cheaper of RK4 and the exponential RK (else that one); no h rho <= 8
  floor, so steps of h |lambda_f| ~ 700 occur (the unbalanced wheel at 50
  in/s: 64 steps against 12029 for RK4); the Liouville check is applied
  where h rho <= 8 (elsewhere the step propagators are numerically singular
  and step doubling is the check).

Which check applies where: every point has the step-doubling estimate of
its method (nested for RK4 and the exponential RK, two runs for Magnus);
Magnus points with h rho <= 8 also pass the Liouville check; RK4 and the
exponential RK do not preserve det W, so their points have no Liouville
check (NaN), only the estimate.

The cost of the nested check: the coarse run shares the fine run's [B]
nodes and is independent of it, so it overlaps with the fine run's
dependency chain.

Measured by region (2 omega_s map 100 x 100, one thread, quiet 2-core AMD
EPYC, best of 3 per column, against the RK4 rule of
``bench/floquet_rk4.py``): below 200 in/s 3.3 times faster (the
exponential RK below ~80 in/s, 96 steps where the rule takes up to 1499),
200-400 in/s 3.2 times (RK4 held by the coarse run's stability, 2 P rho /
2.6 steps), 400-1200 in/s 4.1-4.3 times, above 1200 in/s 4.9 times (76
steps for most points against the rule's 139); the whole map 4.3 times.
Whole maps with 2 threads (bench/bench_floquet_strong.py, 100 x 100 /
200 x 200, the full make bench of 2026-12-22, quiet 2-core AMD EPYC):
2 omega_s 3.9 / 3.8 times faster than the RK4 rule, 14.0 / 13.9 than RK4
doubling, 15.2 / 15.3 than the Magnus kernel; imbalance 6.4 / 6.1 than the
RK4 rule, 25 / 23 than RK4 doubling, 9.8 / 9.7 than Magnus.  (Before the SIMD rows and the phase recurrence, 1.6 /
1.6 and 2.6 / 2.4 against the rule.)  Ours stays within 1e-6 1/s of the
reference (Magnus at 8 times its steps) at every point of both maps
(worst 9.0e-7 on 2 omega_s, 1.5e-7 on the imbalance), while the RK4 rule
is off by up to 1.9e-6 and 5.3e-6 1/s.  The figures keep the Magnus kernel.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numba
import numpy as np

from . import models
from .numerics.magnus import (BALANCE_SAMPLES, GAUSS_C1, GAUSS_C2, MAX_H_RHO, FloquetResult,
                              LiouvilleError, LiouvilleWarning, balance, batch_default_steps,
                              batch_max_exponent, converged_monodromy, default_steps, exponents,
                              magnus_step_flops, magnus_step_n, monodromy,
                              periodic_trace_integral, rule_radius)
from .numerics.exprk import hochbruck_ostermann_step
from .numerics.rows import row_axpy as _row_axpy, row_sum3 as _row_sum3, row_sum4 as _row_sum4
from .numerics.quartic import characteristic_polynomial, quartic_radius, two_real_and_pair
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

ROW_HEAD = 5
"""Row of the compiled shimmy matrix: ``[V0, T, N0, delta_N, omega, *p]``, p
in the variant's ``reduced_model.PARAM_NAMES`` order."""


def case_parameters(params: Parameters, case: str = "A") -> Parameters:
    """``params`` with the load coefficients of ``case`` (``CASES``) set to 0."""
    try:
        zeroed = CASES[case]
    except (KeyError, TypeError):
        raise ParameterError(f"case = {case!r} is not one of {', '.join(CASES)}") from None
    return params.replace(**{name: 0.0 for name in zeroed})


# The compiled kernels bound to a variant's [B] (``shimmy_matrix``, the batch
# kernels of the Magnus and the switched kernel) are module-level functions of
# ``generated/<variant>/floquet_kernels.py`` (rendered from
# ``derivation/templates/floquet_kernels.py.in``), so that numba caches them on
# disk per variant; the helpers below that receive the variant's functions are
# generic and inlined into them (``inline="always"``, numba IR level).

# The switched kernel (``floquet_points(..., kernel="switched")``): per point
# classical RK4 with a nested Richardson check, or Gauss-Magnus steps checked
# by step doubling where the tire mode makes RK4 stability-bound and Magnus
# needs few steps.  See "The switched kernel" in the module docstring.

_RK4_STABLE_H_RHO = 2.6          # coarse RK4 step 2h: 2 h rho <= 2.6 < 2.785
_RK4_STEPS_PER_RADIAN = 24.0     # a-priori fine steps per radian of omega_s P
_RK4_TARGET = 0.6                # a rerun aims at 0.6 e_tol for |E_h - E_2h| / 15
_MAGNUS_TRIAL_BUDGET = 0.5       # a Magnus trial may cost half the RK4 estimate
_MAGNUS_FIRST = 32              # first Magnus trial count (then 64, 128, ...)
_MAGNUS_MODULATION = 50.0       # Magnus trial only if P (rho_max - rho_min) / 2 <= 50
_MAGNUS_STEP_COST = 7.6         # a Magnus step / a nested RK4 fine step (measured)
_EXPRK_STEP_COST = 7.3          # an exponential RK fine step / a nested RK4 fine step (measured)
_EXPRK_START = 1.25              # its first count: 1.25 times RK4's accuracy count
_EXPRK_DIAGONAL = 0.5            # exponential RK only if -B_11 >= 0.5 rho over the cycle
_STRUCTURE_RTOL = 1e-12
_LN2 = math.log(2.0)

# Switched-kernel status codes (``switched_points`` raises for any but OK;
# SWITCHED_LIOUVILLE is set there, against ``liouville_tol``).
SWITCHED_OK = 0
SWITCHED_NOT_CONVERGED = 1
SWITCHED_STRUCTURE = 2
SWITCHED_NOT_FINITE = 3
SWITCHED_LIOUVILLE = 4
# method codes of ``batch_switched``
SWITCHED_RK4 = 0
SWITCHED_MAGNUS = 1
SWITCHED_EXPRK = 2
_METHOD_NAMES = np.array(["rk4", "magnus", "exprk"])


@numba.njit(inline="always")
def fit_load_polynomial(matrix, tire_constants, c1_index, n_constants, row, m, d):
    """[B](N) of Eq. 24 over the load cycle as a polynomial in u = cos(omega t).

    With N = N0 + delta_N u, Eq. 22 makes the tire constants linear in N and
    Eq. 20 divides the psi_t row (row 1) by C1(N), so
    ``B(u) = (m0 + u m1 + u^2 m2)`` with row 1 divided by ``d0 + d1 u`` =
    C1(N(u)) -- exact, from the generated matrix at u = -1, 0, 1.  Returns
    the largest relative misfit of that form against the generated matrix
    at u = -1/2, 1/2 (round-off if the form holds; the caller refuses
    anything above ``_STRUCTURE_RTOL``), or inf where [B] lacks the zero
    pattern ``_structured_product`` relies on (row 2 = (0, 0, 0, 1),
    B[0, 0] = 0; every registered variant has it).  ``matrix(V0, T, N, p, out)`` and
    ``tire_constants(V0, N, p, out)`` are a variant's generated kernels, C1
    its entry ``c1_index`` of ``n_constants`` (``generated/<variant>/
    floquet_kernels.load_polynomial`` binds them).
    """
    V0, T, N0, dN = row[0], row[1], row[2], row[3]
    p = row[ROW_HEAD:]
    s = np.empty((3, 4, 4))
    c1 = np.empty(3)
    constants = np.empty(n_constants)
    for k in range(3):
        N = N0 + dN * (k - 1.0)
        matrix(V0, T, N, p, s[k])
        tire_constants(V0, N, p, constants)
        c1[k] = constants[c1_index]
        for j in range(4):
            s[k, 1, j] *= c1[k]
    for i in range(4):
        for j in range(4):
            m[0, i, j] = s[1, i, j]
            m[1, i, j] = 0.5 * (s[2, i, j] - s[0, i, j])
            m[2, i, j] = 0.5 * (s[2, i, j] + s[0, i, j]) - s[1, i, j]
    d[0] = c1[1]
    d[1] = 0.5 * (c1[2] - c1[0])
    for k in range(3):
        if (s[k, 0, 0] != 0.0 or s[k, 2, 0] != 0.0 or s[k, 2, 1] != 0.0 or s[k, 2, 2] != 0.0
                or s[k, 2, 3] != 1.0):
            return np.inf
    misfit = 0.0
    exact = np.empty((4, 4))
    fit = np.empty((4, 4))
    for u in (-0.5, 0.5):
        matrix(V0, T, N0 + dN * u, p, exact)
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
    """[B] at u = cos(omega t) from ``fit_load_polynomial`` (16 x 2 FMA, one division)."""
    for i in range(4):
        for j in range(4):
            out[i, j] = m0[i, j] + u * (m1[i, j] + u * m2[i, j])
    r = 1.0 / (d0 + d1 * u)
    for j in range(4):
        out[1, j] *= r


_CONTRACT = {"contract"}     # numba fastmath flag: a * b + c may be one fused multiply-add
_ANCHOR = 64                 # the phase recurrence restarts from cos/sin every 64 nodes


@numba.njit(inline="always", fastmath=_CONTRACT)
def _node_phase(j, phase0, step, c, s, cq, sq):
    """(cos, sin) of node j's phase ``phase0 + j step`` from (c, s) of node
    j - 1 and (cq, sq) = (cos, sin) of ``step``: a rotation, recomputed by
    ``math.cos``/``math.sin`` every ``_ANCHOR`` nodes (so the recurrence's
    round-off stays ~ _ANCHOR eps; the two cosines per fine step it saves
    cost more than the rest of a nested RK4 step)."""
    if j % _ANCHOR == 0:
        return math.cos(phase0 + j * step), math.sin(phase0 + j * step)
    return c * cq - s * sq, s * cq + c * sq


@numba.njit(inline="always")
def _structured_entries(a):
    """Rows 0, 1, 3 of a 4 x 4 array as a 12-tuple (row 2 of [B] is (0, 0, 0, 1))."""
    return (a[0, 0], a[0, 1], a[0, 2], a[0, 3], a[1, 0], a[1, 1], a[1, 2], a[1, 3],
            a[3, 0], a[3, 1], a[3, 2], a[3, 3])


@numba.njit(inline="always", fastmath=_CONTRACT)
def _load_entries(u, m0, m1, m2, d0, d1):
    """``_load_matrix`` as a 12-tuple (rows 0, 1, 3 of [B]; ``_structured_entries``
    of m0, m1, m2)."""
    r = 1.0 / (d0 + d1 * u)
    return (m0[0] + u * (m1[0] + u * m2[0]), m0[1] + u * (m1[1] + u * m2[1]),
            m0[2] + u * (m1[2] + u * m2[2]), m0[3] + u * (m1[3] + u * m2[3]),
            r * (m0[4] + u * (m1[4] + u * m2[4])), r * (m0[5] + u * (m1[5] + u * m2[5])),
            r * (m0[6] + u * (m1[6] + u * m2[6])), r * (m0[7] + u * (m1[7] + u * m2[7])),
            m0[8] + u * (m1[8] + u * m2[8]), m0[9] + u * (m1[9] + u * m2[9]),
            m0[10] + u * (m1[10] + u * m2[10]), m0[11] + u * (m1[11] + u * m2[11]))


@numba.njit(inline="always", fastmath=_CONTRACT)
def _structured_product(b, w):
    """The rows of ``[B] @ W`` for [B] of Eq. 24 (``_load_entries``; W by its
    rows): row 2 of [B] is (0, 0, 0, 1) (psi' = psi') and B[0, 0] = 0 (Delta'
    does not contain Delta), 44 instead of 64 products."""
    w0, w1, w2, w3 = w
    return (_row_sum3(b[1], w1, b[2], w2, b[3], w3),
            _row_sum4(b[4], w0, b[5], w1, b[6], w2, b[7], w3),
            w3,
            _row_sum4(b[8], w0, b[9], w1, b[10], w2, b[11], w3))


@numba.njit(inline="always", fastmath=_CONTRACT)
def _rows_axpy(a, x, w):
    return (_row_axpy(a, x[0], w[0]), _row_axpy(a, x[1], w[1]), _row_axpy(a, x[2], w[2]),
            _row_axpy(a, x[3], w[3]))


@numba.njit(inline="always", fastmath=_CONTRACT)
def _rk4_step(w, b0, bm, b1, h):
    """One classical RK4 step of W' = B W (W by its rows, B at t, t + h/2,
    t + h as ``_load_entries``): the rows of W(t + h)."""
    half = 0.5 * h
    k1 = _structured_product(b0, w)
    k2 = _structured_product(bm, _rows_axpy(half, k1, w))
    k3 = _structured_product(bm, _rows_axpy(half, k2, w))
    k4 = _structured_product(b1, _rows_axpy(h, k3, w))
    sixth, third = h / 6.0, h / 3.0
    return (_row_sum4(1.0, w[0], sixth, k1[0], third, _row_axpy(1.0, k2[0], k3[0]), sixth, k4[0]),
            _row_sum4(1.0, w[1], sixth, k1[1], third, _row_axpy(1.0, k2[1], k3[1]), sixth, k4[1]),
            _row_sum4(1.0, w[2], sixth, k1[2], third, _row_axpy(1.0, k2[2], k3[2]), sixth, k4[2]),
            _row_sum4(1.0, w[3], sixth, k1[3], third, _row_axpy(1.0, k2[3], k3[3]), sixth, k4[3]))


@numba.njit(inline="always")
def _rows_radius(w):
    """Spectral radius (``quartic_radius``) of the 4 x 4 matrix with rows w."""
    a = np.empty((4, 4))
    for i in range(4):
        for j in range(4):
            a[i, j] = w[i][j]
    return quartic_radius(a)


@numba.njit(cache=True, fastmath=_CONTRACT)
def _rk4_nested(omega, m, d, n_fine):
    """E_max with ``n_fine`` (even) RK4 steps and with n_fine / 2 on the same
    nodes (the coarse step's nodes t, t + h, t + 2h are fine nodes): (E_h, E_2h).

    W and [B] live in tuples, the rows of W as SIMD vectors
    (`wheelshimmy.numerics.rows`; no array traffic), and the loads u =
    cos(omega t) of the equispaced nodes come from ``_node_phase``.
    Measured (one thread, 2-core AMD EPYC): 45-47 ns per fine step, against
    188 ns with arrays and ``math.cos``."""
    m0 = _structured_entries(m[0])
    m1 = _structured_entries(m[1])
    m2 = _structured_entries(m[2])
    d0, d1 = d[0], d[1]
    period = 2.0 * math.pi / omega
    h = period / n_fine
    identity = ((1.0, 0.0, 0.0, 0.0), (0.0, 1.0, 0.0, 0.0), (0.0, 0.0, 1.0, 0.0),
                (0.0, 0.0, 0.0, 1.0))
    w = identity
    wc = identity
    b0 = _load_entries(1.0, m0, m1, m2, d0, d1)
    quarter = 0.5 * h * omega
    cq, sq = math.cos(quarter), math.sin(quarter)
    c, s = 1.0, 0.0
    for k in range(n_fine // 2):
        c, s = _node_phase(4 * k + 1, 0.0, quarter, c, s, cq, sq)
        b1 = _load_entries(c, m0, m1, m2, d0, d1)
        c, s = _node_phase(4 * k + 2, 0.0, quarter, c, s, cq, sq)
        b2 = _load_entries(c, m0, m1, m2, d0, d1)
        c, s = _node_phase(4 * k + 3, 0.0, quarter, c, s, cq, sq)
        b3 = _load_entries(c, m0, m1, m2, d0, d1)
        c, s = _node_phase(4 * k + 4, 0.0, quarter, c, s, cq, sq)
        b4 = _load_entries(c, m0, m1, m2, d0, d1)
        w = _rk4_step(_rk4_step(w, b0, b1, b2, h), b2, b3, b4, h)
        wc = _rk4_step(wc, b0, b2, b4, 2.0 * h)
        b0 = b4
    return math.log(_rows_radius(w)) / period, math.log(_rows_radius(wc)) / period


@numba.njit(inline="always")
def _decoupled_matrix(u, sine, omega, m0, m1, m2, d0, d1, out):
    """[B~] = T [B] T^-1 + T' T^-1 at u = cos(omega t), sine = sin(omega t):
    Eq. 24 in the coordinates y = T x, T = I + e_1 l^T, l_j = B_1j / B_11
    (j != 1, l_1 = 0; C1 cancels, so l is a ratio of quadratics in u).

    T is periodic with det T = 1, so the monodromies of [B] and [B~] are
    similar (same multipliers).  y_1 = psi_t + l . x is the tire lag's
    distance from its quasi-static value: the stiff row of [B] couples psi_t
    to Delta, psi, psi' with gains ~ 1/C1 (as large as B_11 itself), the
    row of [B~] only with gains ~ [B] / B_11 times the slow entries, so
    B~_11 ~ B_11 is the only stiff entry (``numerics.exprk`` needs that).
    Row 2 stays (0, 0, 0, 1); B~_00 = -B_01 l_0 is not zero."""
    _load_matrix(u, m0, m1, m2, d0, d1, out)
    q1 = m0[1, 1] + u * (m1[1, 1] + u * m2[1, 1])
    dq1 = m1[1, 1] + 2.0 * u * m2[1, 1]
    rate = -omega * sine / (q1 * q1)          # du/dt / q1^2
    l0 = (m0[1, 0] + u * (m1[1, 0] + u * m2[1, 0])) / q1
    l2 = (m0[1, 2] + u * (m1[1, 2] + u * m2[1, 2])) / q1
    l3 = (m0[1, 3] + u * (m1[1, 3] + u * m2[1, 3])) / q1
    dl0 = rate * ((m1[1, 0] + 2.0 * u * m2[1, 0]) * q1 - l0 * q1 * dq1)
    dl2 = rate * ((m1[1, 2] + 2.0 * u * m2[1, 2]) * q1 - l2 * q1 * dq1)
    dl3 = rate * ((m1[1, 3] + 2.0 * u * m2[1, 3]) * q1 - l3 * q1 * dq1)
    for k in range(4):
        c = out[k, 1]
        out[k, 0] -= c * l0
        out[k, 2] -= c * l2
        out[k, 3] -= c * l3
    for j in range(4):
        out[1, j] += l0 * out[0, j] + l2 * out[2, j] + l3 * out[3, j]
    out[1, 0] += dl0
    out[1, 2] += dl2
    out[1, 3] += dl3


@numba.njit(inline="always")
def _decoupled_product(b, w, out):
    """``out = b @ w`` for [B~] (``_decoupled_matrix``): row 2 is (0, 0, 0, 1)."""
    for j in range(4):
        out[0, j] = b[0, 0] * w[0, j] + b[0, 1] * w[1, j] + b[0, 2] * w[2, j] + b[0, 3] * w[3, j]
        out[1, j] = b[1, 0] * w[0, j] + b[1, 1] * w[1, j] + b[1, 2] * w[2, j] + b[1, 3] * w[3, j]
        out[2, j] = w[3, j]
        out[3, j] = b[3, 0] * w[0, j] + b[3, 1] * w[1, j] + b[3, 2] * w[2, j] + b[3, 3] * w[3, j]


@numba.njit(cache=True)
def _exprk_nested(omega, m, d, n_fine):
    """E_max with ``n_fine`` (even) Hochbruck-Ostermann steps on [B~]
    (``_decoupled_matrix``, stiff entry 1) and with n_fine / 2 on the same
    nodes: (E_h, E_2h).  The nodes' (cos, sin) of omega t from ``_node_phase``."""
    m0, m1, m2 = m[0].copy(), m[1].copy(), m[2].copy()
    d0, d1 = d[0], d[1]
    period = 2.0 * math.pi / omega
    h = period / n_fine
    w = np.eye(4)
    wc = np.eye(4)
    b = np.empty((5, 4, 4))
    g = np.empty((5, 4, 4))
    y = np.empty((4, 4))
    _decoupled_matrix(1.0, 0.0, omega, m0, m1, m2, d0, d1, b[0])
    quarter = 0.5 * h * omega
    cq, sq = math.cos(quarter), math.sin(quarter)
    c, s = 1.0, 0.0
    for k in range(n_fine // 2):
        for q in range(1, 5):
            c, s = _node_phase(4 * k + q, 0.0, quarter, c, s, cq, sq)
            _decoupled_matrix(c, s, omega, m0, m1, m2, d0, d1, b[q])
        hochbruck_ostermann_step(w, b[0], b[1], b[2], h, 1, _decoupled_product, g, y)
        hochbruck_ostermann_step(w, b[2], b[3], b[4], h, 1, _decoupled_product, g, y)
        hochbruck_ostermann_step(wc, b[0], b[2], b[4], 2.0 * h, 1, _decoupled_product, g, y)
        for i in range(4):
            for j in range(4):
                b[0, i, j] = b[4, i, j]
    return (math.log(quartic_radius(w)) / period, math.log(quartic_radius(wc)) / period)


@numba.njit(cache=True, error_model="numpy")
def _magnus_load(omega, m, d, ratio, n_steps):
    """Gauss-Magnus monodromy (balanced) with [B] from ``fit_load_polynomial``:
    (E_max, log_det = sum ln|det Phi_k|); the Gauss nodes' cos(omega t) by
    ``_node_phase``."""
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
    step = omega * h
    cq, sq = math.cos(step), math.sin(step)
    c1 = s1 = c2 = s2 = 0.0
    for k in range(n_steps):
        c1, s1 = _node_phase(k, GAUSS_C1 * step, step, c1, s1, cq, sq)
        c2, s2 = _node_phase(k, GAUSS_C2 * step, step, c2, s2, cq, sq)
        _load_matrix(c1, m0, m1, m2, d0, d1, a1)
        _load_matrix(c2, m0, m1, m2, d0, d1, a2)
        mantissa, e = math.frexp(mantissa * magnus_step_n(a1, a2, h, ratio, w, work, piv, 4))
        exponent += e
    return math.log(quartic_radius(w)) / period, math.log(mantissa) + exponent * _LN2


@numba.njit(inline="always")
def switched_point(shimmy_matrix, load_polynomial, row, e_tol, max_steps):
    """(E_max, error estimate, fine steps, method 0 RK4 / 1 Magnus,
    Liouville error or NaN, status) of one point of Eq. 24 (see the module
    docstring, "The switched kernel").  ``shimmy_matrix(t, row, out)`` and
    ``load_polynomial(row, m, d)`` (`fit_load_polynomial`) are a variant's
    (``generated/<variant>/floquet_kernels.py``, which binds them)."""
    omega = row[4]
    period = 2.0 * math.pi / omega
    m = np.empty((3, 4, 4))
    d = np.empty(2)
    if not load_polynomial(row, m, d) <= _STRUCTURE_RTOL:
        return np.nan, np.nan, 0, SWITCHED_RK4, np.nan, SWITCHED_STRUCTURE
    # [B] depends on t through u = cos(omega t) only: the 8 equispaced times
    # of ``default_steps`` are the 5 loads u = cos(k pi / 4)
    b = np.empty((4, 4))
    rho, rho_low, diagonal = 0.0, np.inf, np.inf
    for k in range(5):
        _load_matrix(math.cos(k * math.pi / 4.0), m[0], m[1], m[2], d[0], d[1], b)
        radius = rule_radius(b)
        rho, rho_low = max(rho, radius), min(rho_low, radius)
        diagonal = min(diagonal, -b[1, 1] / radius)
    _load_matrix(0.0, m[0], m[1], m[2], d[0], d[1], b)     # the mean load
    c3, c2, c1, c0 = characteristic_polynomial(b)
    ok, _, _, _, omega_s = two_real_and_pair(c3, c2, c1, c0)
    if not ok:
        omega_s = rho
    n_stable = 2 * int(math.ceil(period * rho / _RK4_STABLE_H_RHO))
    n_accurate = int(math.ceil(_RK4_STEPS_PER_RADIAN * period * omega_s))
    n_rk = max(16, n_stable, n_accurate + n_accurate % 2)
    # the exponential RK method where RK4 is held by the tire mode's stability
    # and that mode is the psi_t entry (B_11 < 0, at least half of rho)
    n_exp = max(16, 2 * int(math.ceil(0.5 * _EXPRK_START * n_accurate)))
    exponential = diagonal >= _EXPRK_DIAGONAL and _EXPRK_STEP_COST * n_exp < n_rk
    cost = _EXPRK_STEP_COST * n_exp if exponential else n_rk
    # Magnus trial where RK4 is held by the tire mode's stability, within a budget.
    budget = _MAGNUS_TRIAL_BUDGET * cost / _MAGNUS_STEP_COST
    weak = 0.5 * (rho - rho_low) * period <= _MAGNUS_MODULATION
    if n_stable > n_accurate and weak and budget >= 3 * _MAGNUS_FIRST:
        samples = np.empty((BALANCE_SAMPLES, 4, 4))
        for k in range(BALANCE_SAMPLES):
            _load_matrix(math.cos(omega * k * period / BALANCE_SAMPLES), m[0], m[1], m[2],
                         d[0], d[1], samples[k])
        ratio = balance(samples)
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
                if period / n * rho <= MAX_H_RHO:
                    trace = periodic_trace_integral(shimmy_matrix, (row,), period, 4)
                    liouville = abs(log_det - trace) / max(abs(trace), 1.0)
                return (fine + (fine - coarse) / 15.0, change / 15.0, n, SWITCHED_MAGNUS, liouville,
                        SWITCHED_OK)
            coarse = fine
    n = n_exp if exponential else n_rk
    method = SWITCHED_EXPRK if exponential else SWITCHED_RK4
    while n <= max_steps:
        if exponential:
            fine, coarse = _exprk_nested(omega, m, d, n)
        else:
            fine, coarse = _rk4_nested(omega, m, d, n)
        if not (math.isfinite(fine) and math.isfinite(coarse)):
            return np.nan, np.nan, n, method, np.nan, SWITCHED_NOT_FINITE
        estimate = abs(fine - coarse) / 15.0
        if estimate <= e_tol:
            return fine + (fine - coarse) / 15.0, estimate, n, method, np.nan, SWITCHED_OK
        # 4th order: the estimate scales like n^-4
        grow = (estimate / (_RK4_TARGET * e_tol)) ** 0.25
        n = 2 * int(math.ceil(0.5 * n * min(max(grow, 1.1), 4.0)))
    return np.nan, np.nan, n, method, np.nan, SWITCHED_NOT_CONVERGED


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
                     n_steps: int | None = None, liouville_tol: float = 1e-8,
                     model=None) -> ShimmyExponents:
    """Floquet exponents of Eq. 24 with N(t) = N0 + delta_N cos(omega t).

    params : the parameters (``N0 = params.N0``; ``params.V0``, ``params.T``
        are not used, the point is ``V0`` (in/s), ``T`` (in)).
    model : the variant whose [B] is used (a `models.Model`; None: the
        paper's), through its cached ``floquet_kernels.shimmy_matrix``.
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
    model = models.resolve(model, params)
    case_params = case_parameters(params, case)
    V0, T, delta_N, omega = (float(x) for x in (V0, T, delta_N, omega))
    cycle = check_shimmy_cycle(case_params, V0, T, delta_N, omega, case)
    row = _shimmy_row(case_params.vector(model.reduced_model.PARAM_NAMES), V0, T,
                      case_params.N0, delta_N, omega)
    period = 2.0 * math.pi / omega
    check = dict(liouville_tol=liouville_tol, on_liouville_failure="raise")
    kernels = model.module("floquet_kernels")
    check["compiled"] = (kernels.monodromy, kernels.default_steps)     # cached on disk
    if n_steps is None:
        result, change = converged_monodromy(kernels.shimmy_matrix, period, e_tol, (row,), dim=4,
                                             **check)
    else:
        result, change = monodromy(kernels.shimmy_matrix, period, int(n_steps), (row,), dim=4,
                                   **check), None
    return ShimmyExponents(V0=V0, T=T, N0=case_params.N0, delta_N=delta_N, omega=omega,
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
                   kernel: str = "magnus", model=None):
    """E_max (Eq. 31) at many points (V0_k, T_k, delta_N_k, omega_k), compiled, parallel.

    model : the variant whose [B] is used (None: ``params.model``, the paper's by default); its kernels
        are ``generated/<variant>/floquet_kernels.py``, cached on disk.

    V0 (in/s), T (in), delta_N (lb), omega (rad/s) : arrays broadcast
        together (scalars allowed), or for delta_N and omega callables
        ``f(V0, T) -> float`` called once per point.
    case : "A"-"G" (``CASES``).
    e_tol : E_max accuracy (1/s) of the a-priori step rule
        (``batch_default_steps``); it is not re-verified by doubling at each
        point (``shimmy_exponents`` does that for one point).  ``n_steps``
        (int or array) overrides the rule.

    kernel : ``"magnus"`` (default, the figures' kernel): every point runs
        ``batch_max_exponent`` (as its cached specialisation, the variant's
        ``floquet_kernels.batch_max_exponent``) with the generated matrix inside the
        compiled A, N(t) computed there from the point's row, and the
        Liouville check.  ``"switched"``: the switched kernel (module
        docstring), several times faster than ``"magnus"`` on the bench's
        maps (bench/results.json), E_max checked a posteriori at every point (``e_tol`` is then that check's bound;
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
                                 liouville_tol=liouville_tol, model=model)
        return result["e_max"], result["liouville_error"], result["n_steps"]
    if kernel != "magnus":
        raise ParameterError(f"kernel = {kernel!r} is not one of magnus, switched")
    model = models.resolve(model, params)
    kernels = model.module("floquet_kernels")
    rows, shape = _point_rows(params, V0, T, delta_N, omega, case, model)
    periods = 2.0 * np.pi / rows[:, 4]
    if n_steps is None:
        steps = kernels.batch_default_steps(rows, periods, float(e_tol))
    else:
        steps = np.broadcast_to(np.asarray(n_steps, dtype=np.int64), shape).ravel().copy()
        if not np.all(steps >= 1):
            raise ParameterError("n_steps must be at least 1")
    e_max, error = kernels.batch_max_exponent(rows, periods, steps)
    worst = int(np.argmax(np.where(np.isfinite(error), error, np.inf)))
    if not error[worst] <= liouville_tol:
        raise LiouvilleError(
            f"Liouville check failed at V0 = {rows[worst, 0]:.6g} in/s, T = {rows[worst, 1]:.6g} in, "
            f"omega = {rows[worst, 4]:.6g} rad/s: error {error[worst]:.3g} > {liouville_tol:.3g} "
            f"with {steps[worst]} steps per period")
    return e_max.reshape(shape), error.reshape(shape), steps.reshape(shape)


_SWITCHED_FAILURES = {
    SWITCHED_NOT_CONVERGED: "E_max did not converge within max_steps steps",
    SWITCHED_STRUCTURE: ("[B] is not quadratic in N with row 2 over C1(N), or lacks the zero "
                         "pattern of Eq. 24 (psi' row, B[0, 0] = 0): use kernel='magnus'"),
    SWITCHED_NOT_FINITE: "the monodromy is not finite",
    SWITCHED_LIOUVILLE: "the Liouville check failed",
}


def switched_points(params: Parameters, V0, T, delta_N, omega, case: str = "A", *,
                    e_tol: float = 1e-6, liouville_tol: float = 1e-8,
                    max_steps: int = 1 << 22, model=None) -> dict:
    """E_max (Eq. 31) at many points with the switched kernel (module docstring).

    Arguments as ``floquet_points`` (``model``: the variant, None the
    paper's; its ``floquet_kernels.batch_switched``).  Every point is checked a posteriori:
    ``estimate`` <= ``e_tol`` (1/s) -- for RK4 and exponential-RK points
    |E_h - E_2h| / 15 of the nested coarse run (the returned value is the
    Richardson value E_h + (E_h - E_2h) / 15, more accurate than the
    estimate says), for
    Magnus points |E_h - E_2h| / 15 of two step-doubled runs (the returned
    value is again the Richardson value).  Magnus points short enough for it (h rho <= 8) also
    pass the Liouville check (``liouville_tol``); RK4 and the exponential
    RK do not preserve det W, so their points have no Liouville check (NaN).

    Returns a dict of arrays of the broadcast shape: ``e_max`` (1/s),
    ``estimate`` (1/s), ``n_steps`` (fine steps per period), ``method``
    ("rk4", "exprk" or "magnus"), ``liouville_error``.  Raises ``LoadRangeError``
    first as ``floquet_points``, and ``RuntimeError`` naming the first point
    whose check could not be met (``max_steps`` fine steps).
    """
    model = models.resolve(model, params)
    rows, shape = _point_rows(params, V0, T, delta_N, omega, case, model)
    e_max, estimate, steps, method, liouville, status = model.module(
        "floquet_kernels").batch_switched(rows, float(e_tol), int(max_steps))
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
            "method": _METHOD_NAMES[method].reshape(shape),
            "liouville_error": liouville.reshape(shape)}


def _point_rows(params, V0, T, delta_N, omega, case, model):
    """(rows [V0, T, N0, delta_N, omega, *p] (m, k), p in ``model``'s
    ``reduced_model.PARAM_NAMES`` order, broadcast shape) of
    ``floquet_points``' arguments, checked (``validity.check_shimmy_cycle``)."""
    case_params = case_parameters(params, case)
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
    warn_mu1_sign_change(check_shimmy_cycle(case_params, V0, T, dN, om, case), V0)
    p = case_params.vector(model.reduced_model.PARAM_NAMES)
    rows = np.empty((V0.size, ROW_HEAD + p.size))
    rows[:, 0], rows[:, 1], rows[:, 2] = V0.ravel(), T.ravel(), case_params.N0
    rows[:, 3], rows[:, 4], rows[:, ROW_HEAD:] = dN.ravel(), om.ravel(), p
    return rows, shape


def floquet_map(params: Parameters, V0_grid, T_grid, delta_N, omega, case: str = "A",
                *, e_tol: float = 1e-6, n_steps=None, liouville_tol: float = 1e-8,
                kernel: str = "magnus", model=None):
    """E_max (Eq. 31) over a (T, V0) grid: ``floquet_points`` on the mesh.

    V0_grid (in/s), T_grid (in) : 1-D grids.
    delta_N (lb), omega (rad/s) : scalars, arrays broadcastable to shape
        (len(T_grid), len(V0_grid)), or callables ``f(V0, T) -> float``
        (called once per point), e.g. ``omega = lambda V0, T: V0 / params.R_e``
        and ``delta_N`` from ``loads.normal_load`` (see ``source_load``).
    case, e_tol, n_steps, liouville_tol, kernel, model : as for ``floquet_points``.

    Returns an ``xarray.Dataset`` with dims (T, V0): ``E_max`` (1/s),
    ``liouville_error``, ``n_steps``, ``delta_N`` (lb), ``omega`` (rad/s),
    ``mu1_zero`` (lb: the load where mu1 of Eq. 22 changes sign inside the
    point's load cycle, NaN where it keeps its sign; such points also raise
    a `validity.Mu1SignChange` warning); attributes include ``model_variant``,
    the variant's name.
    """
    import xarray as xr

    V0_grid = np.atleast_1d(np.asarray(V0_grid, dtype=float))
    T_grid = np.atleast_1d(np.asarray(T_grid, dtype=float))
    if V0_grid.ndim != 1 or T_grid.ndim != 1:
        raise ParameterError("V0_grid and T_grid must be one-dimensional")
    V0, T = np.meshgrid(V0_grid, T_grid)
    dN = _on_grid(delta_N, V0, T, "delta_N")
    om = _on_grid(omega, V0, T, "omega")
    model = models.resolve(model, params)
    e_max, error, steps = floquet_points(params, V0, T, dN, om, case, e_tol=e_tol,
                                         n_steps=n_steps, liouville_tol=liouville_tol,
                                         kernel=kernel, model=model)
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
               "kernel": kernel, "model_variant": model.name})


def source_load(params: Parameters, source: str, *, model=None):
    """``(delta_N, omega)`` callables of (V0, T) for ``floquet_map``: the
    steady load oscillation of an irregularity in ``params`` (Eq. 29-30,
    ``loads.normal_load(params.replace(V0=V0, T=T), source)``), e.g.
    ``source="imbalance"`` with ``params.e1 = 0.25``; ``model``: the
    variant whose load harmonics are used (None: ``params.model``, the paper's by default).

    The load depends on V0 only, so it is computed once per speed (a grid
    of n speeds costs n ``normal_load`` calls, whatever the number of
    trails); T is validated as ``Parameters`` would, once per value.
    """
    from .loads import normal_load

    loads, trails = {}, set()

    def load(V0, T):
        V0, T = float(V0), float(T)
        if V0 not in loads:
            loads[V0] = normal_load(params.replace(V0=V0), source, model=model)
        if T not in trails:
            params.replace(T=T)
            trails.add(T)
        return loads[V0]

    return (lambda V0, T: load(V0, T).delta_N), (lambda V0, T: load(V0, T).omega)
