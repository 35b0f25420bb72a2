"""Checks of the generic Floquet layer (``wheelshimmy.numerics.magnus``) with known answers.

Every expected value below comes from outside the code under test:

* ``expm`` against ``scipy.linalg.expm`` (an independent implementation),
  up to ``||Omega|| ~ 1e3`` and for stiff non-normal matrices, since each
  Magnus step is one such exponential.
* Constant ``A``: ``W = expm(A P)`` and ``E_i = Re eig(A)`` exactly, which
  pins the propagation and Eq. 31 without any time variation.
* Commuting ``A(t) = A0 + f(t) A1``: the Magnus commutator vanishes and
  ``W = expm(A0 P + A1 int f)``; this isolates the Gauss quadrature.
* Mathieu ``x'' + c x' + (a - 2q cos 2t) x = 0``, the textbook periodic
  system: the first instability tongue boundaries ``a = 1 +- q - q^2/8 -+
  q^3/64 ...`` (Abramowitz & Stegun 20.2.25) are a sharp test of accuracy;
  for ``c = 0`` the multipliers lie on the unit circle in the stable region
  (Liouville with ``tr A = 0``), and with damping ``E1 + E2 = -c`` exactly.
  The damped growth rate is compared with an explicit high-order integrator
  (DOP853), fine for this non-stiff system.
* The Mathieu stability chart ``y'' + (a - 2q cos 2t) y = 0`` for q up to 20
  (``scipy.special.mathieu_a`` / ``mathieu_b``, orders 0-3, an independent
  implementation): on the characteristic curves ``a_r(q)``, ``b_r(q)`` a
  solution is periodic, multiplier ``(-1)^r``, ``tr W = 2 (-1)^r``; inside
  the tongues ``E_max > 0`` and outside it is 0, and ``monodromy`` with its
  default (verified) steps gives E_max to 1e-6 1/s against DOP853 at rtol
  1e-13 where 64 steps were off by up to 2e-5 1/s (issue 11, section 5).
* Stiffness, the reason for the method: a Mathieu block next to a decaying
  mode at ``-1e4 1/s`` with ``P = 0.1 s`` (the shimmy regime) must leave the
  Mathieu exponents unchanged, give ``-inf`` (never NaN) for the
  underflowed multiplier, and stay right after a non-normal change of basis.
* A coupled stiff 4x4 system shaped like the shimmy problem (fast mode
  ``~ -1e4 1/s`` modulated at the forcing frequency, a lightly damped
  oscillator forced near ``2 omega_s``): ``E_max`` converges under step
  refinement to better than 1e-6 1/s, at 4th order, to the value of an
  independent stiff solver (Radau on the 16-dimensional variational system).
* The Liouville check must fire when steps are too long, and the compiled
  batch kernel must reproduce the single-point results, also from njit code.
* The SIMD row operations of ``numerics.rows`` against NumPy on random rows.
"""
import math

import numba
import numpy as np
import pytest
import scipy.linalg
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy.integrate import solve_ivp
from scipy.optimize import brentq
from scipy.special import mathieu_a, mathieu_b

from wheelshimmy.numerics import magnus as fq
from wheelshimmy.numerics import quartic
from wheelshimmy.numerics.rows import row_axpy, row_sum3, row_sum4


# ---------------------------------------------------------------------------
# Test systems
# ---------------------------------------------------------------------------

def mathieu(a, q, c=0.0, omega0=1.0):
    """x'' + c omega0 x' + omega0^2 (a - 2q cos(2 omega0 t)) x = 0 as A(t).

    With ``omega0 = 1`` the classical form (period pi); otherwise time is
    scaled by omega0 (period pi / omega0) and exponents scale by omega0.
    """
    def A(t):
        return np.array([[0.0, 1.0],
                         [-omega0**2 * (a - 2.0 * q * math.cos(2.0 * omega0 * t)),
                          -c * omega0]])
    return A


def mathieu_a1(q):
    """Upper boundary a_1(q) of the first tongue (A&S 20.2.25)."""
    return (1 + q - q**2 / 8 - q**3 / 64 - q**4 / 1536 + 11 * q**5 / 36864
            + 49 * q**6 / 589824)


def mathieu_b1(q):
    """Lower boundary b_1(q) = a_1(-q) of the first tongue (A&S 20.2.25)."""
    return mathieu_a1(-q)


def reference_monodromy(A, period, dim, method="DOP853", rtol=1e-12, jac=None):
    """W(P) by scipy.integrate.solve_ivp on the dim^2 variational system."""
    def rhs(t, y):
        return (A(t) @ y.reshape(dim, dim)).ravel()
    options = {} if jac is None else {"jac": jac}
    sol = solve_ivp(rhs, (0.0, period), np.eye(dim).ravel(), method=method,
                    rtol=rtol, atol=1e-15, **options)
    assert sol.success
    return sol.y[:, -1].reshape(dim, dim)


@numba.njit(cache=True)
def modulated(t, row, out):
    """A(t) = A0 + cos(omega t) A1 with row = [A0.ravel(), A1.ravel(), omega]."""
    c = math.cos(row[32] * t)
    for i in range(4):
        for j in range(4):
            out[i, j] = row[4 * i + j] + c * row[16 + 4 * i + j]


def shimmy_like(lam_f=1e4, mu=0.3, eps=0.2, ratio=2.0):
    """Row for ``modulated``: a stiff 4x4 shaped like the shimmy problem.

    Modal structure: a fast real mode ``-lam_f (1 + mu cos omega t)`` that
    follows the shimmy angle (the tire lag), a slow real mode (-30 1/s) and
    an oscillator (omega_s ~ 63 rad/s, damping ~ -3 1/s) whose stiffness is
    modulated by ``eps``, coupled both ways; then a fixed badly scaled and
    non-normal change of basis (state components in different units).
    ``omega = ratio * omega_s``.  Returns (row, period).
    """
    ws, sigma, zeta = 60.0, 30.0, 0.02
    A0 = np.array([[-lam_f, 0, lam_f, 0.01 * lam_f],
                   [0, -sigma, 0.5 * sigma, 0],
                   [0, 0, 0, 1],
                   [-0.1 * ws**2, 0.05 * ws**2, -ws**2, -2 * zeta * ws]])
    A1 = np.array([[-mu * lam_f, 0, 0.5 * mu * lam_f, 0],
                   [0, -0.2 * sigma, 0, 0],
                   [0, 0, 0, 0],
                   [0.05 * eps * ws**2, 0, -eps * ws**2, 0]])
    rng = np.random.default_rng(3)
    S = np.diag([1.0, 1e-2, 1.0, 30.0]) @ (np.eye(4) + 0.5 * rng.standard_normal((4, 4)))
    S_inv = np.linalg.inv(S)
    A0, A1 = S @ A0 @ S_inv, S @ A1 @ S_inv
    omega_s = np.abs(np.linalg.eigvals(A0).imag).max()
    omega = ratio * omega_s
    return np.concatenate([A0.ravel(), A1.ravel(), [omega]]), 2 * math.pi / omega


def as_callable(row):
    """Python-callable A(t) of a ``modulated`` row."""
    A0, A1, omega = row[:16].reshape(4, 4), row[16:32].reshape(4, 4), row[32]
    return lambda t: A0 + math.cos(omega * t) * A1


# ---------------------------------------------------------------------------
# expm
# ---------------------------------------------------------------------------

@pytest.mark.parametrize("norm", [1e-3, 1.0, 10.0, 1e2, 1e3])
def test_expm_matches_scipy(norm):
    rng = np.random.default_rng(int(norm * 1000) % 997)
    work, piv, out = np.empty((6, 4, 4)), np.empty(4, np.int64), np.empty((4, 4))
    for _ in range(20):
        # decaying / oscillating spectrum so that expm does not overflow
        S = rng.standard_normal((4, 4))
        D = np.diag(-norm * rng.random(4))
        D[1:3, 1:3] += norm * np.array([[0.0, 1.0], [-1.0, 0.0]])
        for x in (S @ D @ np.linalg.inv(S), norm * rng.standard_normal((4, 4)) / 8):
            if not np.isfinite(scipy.linalg.expm(x)).all():
                continue
            fq.expm(x, out, work, piv)
            ref = scipy.linalg.expm(x)
            assert np.linalg.norm(out - ref) <= 1e-10 * np.linalg.norm(ref)


def test_expm_stiff_nonnormal():
    """||Omega|| ~ 1e3 with one eigenvalue -1e3 in a badly scaled basis."""
    rng = np.random.default_rng(7)
    S = np.diag([1.0, 1e-2, 1.0, 30.0]) @ (np.eye(4) + 0.5 * rng.standard_normal((4, 4)))
    x = S @ np.diag([-1e3, -1.0, -0.3, 0.2]) @ np.linalg.inv(S)
    assert fq._norm1(x, 4) > 1e3
    work, piv, out = np.empty((6, 4, 4)), np.empty(4, np.int64), np.empty((4, 4))
    fq.expm(x, out, work, piv)
    ref = scipy.linalg.expm(x)
    assert np.linalg.norm(out - ref) <= 1e-10 * np.linalg.norm(ref)


# ---------------------------------------------------------------------------
# Exact solutions
# ---------------------------------------------------------------------------

@numba.njit(cache=True)
def constant_matrix(t, a, out):
    out[:, :] = a


def test_constant_coefficients_python_and_compiled():
    rng = np.random.default_rng(1)
    a = rng.standard_normal((4, 4)) - 0.5 * np.eye(4)
    period = 0.7
    expected_w = scipy.linalg.expm(a * period)
    expected_e = np.sort(np.linalg.eigvals(a).real)[::-1]
    for result in (fq.monodromy(lambda t: a, period, 50),
                   fq.monodromy(constant_matrix, period, 50, (a,), dim=4)):
        assert np.allclose(result.W, expected_w, rtol=1e-12, atol=1e-13)
        assert np.allclose(result.exponents, expected_e, rtol=0, atol=1e-11)
        assert result.liouville_error < 1e-13
        assert result.trace_integral == pytest.approx(np.trace(a) * period, rel=1e-13)


def test_commuting_coefficients():
    """A0, A1 polynomials in one matrix M commute: W = expm(A0 P + A1 int f)."""
    rng = np.random.default_rng(2)
    m = rng.standard_normal((3, 3))
    a0, a1 = m - np.eye(3), m @ m - 0.5 * m
    period = 2.0
    omega = 2 * math.pi / period

    def f(t):
        return 0.3 + math.cos(omega * t) + 0.5 * math.sin(2 * omega * t) ** 2

    integral_f = (0.3 + 0.25) * period
    expected = scipy.linalg.expm(a0 * period + a1 * integral_f)
    result = fq.monodromy(lambda t: a0 + f(t) * a1, period, 400)
    assert np.linalg.norm(result.W - expected) <= 1e-10 * np.linalg.norm(expected)
    assert result.liouville_error < 1e-12


# ---------------------------------------------------------------------------
# Mathieu equation
# ---------------------------------------------------------------------------

@pytest.mark.parametrize("q", [0.1, 0.2])
def test_mathieu_first_tongue_boundaries(q):
    """tr W = -2 (multipliers -1) exactly on a = b_1(q) and a = a_1(q)."""
    def trace_plus_two(a):
        return np.trace(fq.monodromy(mathieu(a, q), math.pi, 1000).W) + 2.0

    lower = brentq(trace_plus_two, 1.0 - 2 * q, 1.0, xtol=1e-14)
    upper = brentq(trace_plus_two, 1.0, 1.0 + 2 * q, xtol=1e-14)
    assert lower == pytest.approx(mathieu_b1(q), abs=1e-9)
    assert upper == pytest.approx(mathieu_a1(q), abs=1e-9)


@pytest.mark.parametrize("a", [0.5, 0.86, 1.12, 2.0])
def test_undamped_mathieu_stable_multipliers_on_unit_circle(a):
    """Outside the tongue (q = 0.1, c = 0) |xi| = 1 and E = 0 (Eq. 31)."""
    result = fq.monodromy(mathieu(a, 0.1), math.pi, 200)
    assert np.allclose(np.abs(result.multipliers), 1.0, rtol=0, atol=1e-12)
    assert np.allclose(result.exponents, 0.0, atol=1e-12)
    assert abs(result.log_det) < 1e-12 and result.trace_integral == 0.0


def test_undamped_mathieu_inside_tongue_is_unstable():
    """a = 1, q = 0.1: E_max ~ q/2 (first-order averaging) and E1 = -E2."""
    result = fq.monodromy(mathieu(1.0, 0.1), math.pi, 400)
    assert result.e_max == pytest.approx(0.05, rel=0.02)
    assert result.exponents[0] + result.exponents[1] == pytest.approx(0.0, abs=1e-12)


@pytest.mark.parametrize("a, q, c", [(1.0, 0.2, 0.05), (1.05, 0.3, 0.1), (3.0, 0.5, 0.2)])
def test_damped_mathieu(a, q, c):
    """E1 + E2 = -c exactly (Liouville); E_max equals an independent integration."""
    A = mathieu(a, q, c)
    result = fq.monodromy(A, math.pi, 800)
    assert result.exponents.sum() == pytest.approx(-c, abs=1e-12)
    assert result.trace_integral == pytest.approx(-c * math.pi, rel=1e-13)
    reference = fq.exponents(reference_monodromy(A, math.pi, 2), math.pi)
    assert np.allclose(result.exponents, reference, rtol=0, atol=1e-9)


@numba.njit(cache=True)
def mathieu_compiled(t, a, q, out):
    """Compiled A(t) of y'' + (a - 2q cos 2t) y = 0 (period pi)."""
    out[0, 0] = 0.0
    out[0, 1] = 1.0
    out[1, 0] = -(a - 2.0 * q * math.cos(2.0 * t))
    out[1, 1] = 0.0


CHART_Q = (1.0, 5.0, 10.0, 20.0)
CHARACTERISTIC = [(name, r) for r in range(4) for name in ("a", "b") if (name, r) != ("b", 0)]


@pytest.mark.parametrize("q", CHART_Q)
@pytest.mark.parametrize("name, r", CHARACTERISTIC)
def test_mathieu_chart_boundaries_carry_a_periodic_solution(q, name, r):
    """tr W = 2 (-1)^r (a multiplier (-1)^r, E = 0) exactly on a_r(q) / b_r(q).

    The root of tr W(a) - 2 (-1)^r next to SciPy's characteristic value must
    be that value.  (E_max itself is ill-conditioned there, E ~ sqrt(|tr W|
    - 2) / P: at q = 20 the band a_0 < a < b_1 is 4e-6 wide and d tr W / da
    ~ 1e6, so the curve, not E_max, is what can be compared.)
    """
    a = (mathieu_a if name == "a" else mathieu_b)(r, q)
    sign = (-1) ** r
    width = 1e-8 * (1.0 + abs(a))

    def periodic(x):
        return np.trace(fq.monodromy(mathieu_compiled, math.pi, 4096, (x, q), dim=2).W) - 2 * sign

    root = brentq(periodic, a - width, a + width, xtol=1e-15, rtol=1e-15)
    assert abs(root - a) <= 1e-10 * (1.0 + abs(a))


def mathieu_chart_points(q):
    """(a, inside a tongue?) : mid-points of every band between the curves up
    to a_3, and a point 1 below a_0 (the first unstable region)."""
    curves = [mathieu_a(0, q)] + [f(r, q) for r in (1, 2, 3) for f in (mathieu_b, mathieu_a)]
    points = [(curves[0] - 1.0, True)]
    for k in range(len(curves) - 1):
        points.append((0.5 * (curves[k] + curves[k + 1]), k % 2 == 1))
    return points


def reference_mathieu_emax(a, q):
    """E_max of Mathieu by DOP853 at rtol 1e-13 on the 2 x 2 variational system."""
    def rhs(t, y):
        c = -(a - 2.0 * q * math.cos(2.0 * t))
        return [y[1], c * y[0], y[3], c * y[2]]
    sol = solve_ivp(rhs, (0.0, math.pi), [1.0, 0.0, 0.0, 1.0], method="DOP853",
                    rtol=1e-13, atol=1e-15)
    assert sol.success
    y = sol.y[:, -1]
    return fq.exponents(np.array([[y[0], y[2]], [y[1], y[3]]]), math.pi)[0]


@pytest.mark.parametrize("q", CHART_Q)
def test_mathieu_chart_default_steps_keep_1e_6(q):
    """Default monodromy: E_max > 0 in the tongues, 0 between them, and within
    1e-6 1/s of DOP853 everywhere (64 fixed steps miss it by 1e-5 at q = 10)."""
    for a, unstable in mathieu_chart_points(q):
        result = fq.monodromy(mathieu(a, q), math.pi)
        reference = reference_mathieu_emax(a, q)
        assert abs(result.e_max - reference) <= 1e-6, (a, result.n_steps)
        assert result.e_change <= 1e-6
        if unstable:
            assert result.e_max > 1e-3
        else:
            assert abs(result.e_max) <= 1e-6
            assert np.allclose(np.abs(result.multipliers), 1.0, rtol=0, atol=1e-6)


def test_default_steps_are_verified_not_assumed():
    """Mathieu at q = 10 inside the first tongue: the a-priori count (64) is
    not enough for 1e-6 1/s; the default doubles until it is."""
    a = 0.5 * (mathieu_b(1, 10.0) + mathieu_a(1, 10.0))
    assert fq.default_steps(mathieu(a, 10.0), math.pi) == 64
    first = fq.monodromy(mathieu(a, 10.0), math.pi, 64)
    reference = reference_mathieu_emax(a, 10.0)
    assert abs(first.e_max - reference) > 1e-6
    result = fq.monodromy(mathieu(a, 10.0), math.pi)
    assert result.n_steps > 64 and abs(result.e_max - reference) <= 1e-6
    fixed = fq.monodromy(mathieu(a, 10.0), math.pi, result.n_steps)
    assert fixed.e_change is None and fixed.e_max == result.e_max


def test_default_steps_refuse_an_unconverged_e_max():
    """A cap below what E_max needs is an error naming the multipliers, not a number."""
    a = 0.5 * (mathieu_b(1, 20.0) + mathieu_a(1, 20.0))
    with pytest.raises(RuntimeError, match="not converged.*leading multipliers"):
        fq.monodromy(mathieu(a, 20.0), math.pi, max_steps=128)


# ---------------------------------------------------------------------------
# Stiffness
# ---------------------------------------------------------------------------

def stiff_plus_mathieu(period=0.1, lam=1e4, basis=None):
    """Block diagonal: -lam (1 + 0.3 cos(2 pi t / P)), a damped Mathieu block
    (a = 1, q = 0.2, c = 0.05) scaled to period P, and a mode at -5 1/s;
    optionally in another basis S (A -> S A S^-1)."""
    omega0 = math.pi / period
    block = mathieu(1.0, 0.2, 0.05, omega0)
    S = np.eye(4) if basis is None else basis
    S_inv = np.linalg.inv(S)

    def A(t):
        a = np.zeros((4, 4))
        a[0, 0] = -lam * (1.0 + 0.3 * math.cos(2 * math.pi * t / period))
        a[1:3, 1:3] = block(t)
        a[3, 3] = -5.0
        return S @ a @ S_inv

    return A, block


def test_stiff_block_leaves_mathieu_exponents_unchanged():
    period = 0.1
    A, block = stiff_plus_mathieu(period)
    result = fq.monodromy(A, period)
    alone = fq.monodromy(block, period, result.n_steps)
    assert not np.isnan(result.exponents).any()
    assert np.allclose(result.exponents[:2], alone.exponents, rtol=0, atol=1e-9)
    assert result.exponents[2] == pytest.approx(-5.0, abs=1e-9)
    # exp(-1e4 * 0.1) underflows: the stiff multiplier is 0, its E is -inf
    assert result.multipliers[3] == 0 and result.exponents[3] == -np.inf
    # ... while Liouville still sees it through the step determinants
    expected_trace = (-1e4 - 0.05 * math.pi / period - 5.0) * period
    assert result.trace_integral == pytest.approx(expected_trace, rel=1e-12)
    assert result.liouville_error < 1e-12
    assert result.e_max > 0   # inside the first tongue: unstable


def test_stiff_block_in_nonnormal_basis():
    """A constant change of basis leaves the multipliers unchanged (W -> S W S^-1)."""
    period = 0.1
    rng = np.random.default_rng(5)
    S = np.diag([1.0, 1e3, 1e-2, 10.0]) @ (np.eye(4) + 0.5 * rng.standard_normal((4, 4)))
    A, block = stiff_plus_mathieu(period, basis=S)
    result = fq.monodromy(A, period)
    alone = fq.monodromy(block, period, result.n_steps)
    assert not np.isnan(result.exponents).any()
    assert np.allclose(result.exponents[:2], alone.exponents, rtol=0, atol=1e-8)
    assert result.exponents[2] == pytest.approx(-5.0, abs=1e-7)
    # the fast multiplier is now round-off, reported as unresolved
    assert result.exponents[3] <= result.exponent_floor < result.exponents[2]
    assert result.liouville_error < 1e-10


# ---------------------------------------------------------------------------
# Coupled stiff 4x4 (shimmy-like): convergence and an independent stiff solver
# ---------------------------------------------------------------------------

@pytest.fixture(scope="module")
def stiff_system():
    row, period = shimmy_like()
    A = as_callable(row)
    reference = reference_monodromy(
        A, period, 4, method="Radau", rtol=1e-13,
        jac=lambda t, y: np.kron(A(t), np.eye(4)))
    return row, period, fq.exponents(reference, period)[0]


def test_stiff_emax_converges_at_fourth_order(stiff_system):
    row, period, e_ref = stiff_system
    errors = [abs(fq.monodromy(modulated, period, n, (row,), dim=4).e_max - e_ref)
              for n in (128, 256, 512)]
    orders = np.log2(np.array(errors[:-1]) / np.array(errors[1:]))
    assert np.all(orders > 3.7), orders
    assert errors[-1] < 1e-6


def test_stiff_emax_default_and_converged(stiff_system):
    row, period, e_ref = stiff_system
    default = fq.monodromy(modulated, period, None, (row,), dim=4)
    assert abs(default.e_max - e_ref) < 1e-6
    assert default.liouville_error < 1e-12
    converged, change = fq.converged_monodromy(modulated, period, 1e-8, (row,), dim=4)
    assert change <= 1e-8
    assert abs(converged.e_max - e_ref) < 1e-8


def test_python_and_compiled_paths_agree(stiff_system):
    row, period, _ = stiff_system
    compiled = fq.monodromy(modulated, period, 300, (row,), dim=4)
    python = fq.monodromy(as_callable(row), period, 300)
    assert np.allclose(compiled.W, python.W, rtol=1e-12, atol=0)
    assert compiled.e_max == pytest.approx(python.e_max, abs=1e-12)


# ---------------------------------------------------------------------------
# Liouville check
# ---------------------------------------------------------------------------

def test_liouville_check_fires_on_too_long_steps(stiff_system):
    """h |lambda_f| ~ 30: the step propagators are numerically singular."""
    row, period, _ = stiff_system
    with pytest.raises(fq.LiouvilleError, match="Liouville check failed"):
        fq.monodromy(modulated, period, 16, (row,), dim=4)
    with pytest.warns(fq.LiouvilleWarning):
        result = fq.monodromy(modulated, period, 16, (row,), dim=4,
                              on_liouville_failure="warn")
    assert result.liouville_error > 1e-8


def test_bad_arguments():
    with pytest.raises(TypeError, match="dim="):
        fq.monodromy(modulated, 1.0, 10, (np.zeros(33),))
    with pytest.raises(ValueError, match="on_liouville_failure"):
        fq.monodromy(lambda t: np.eye(2), 1.0, 10, on_liouville_failure="ignore")
    with pytest.raises(FloatingPointError):
        fq.monodromy(lambda t: np.full((2, 2), np.nan), 1.0, 10)


# ---------------------------------------------------------------------------
# exponents (Eq. 31)
# ---------------------------------------------------------------------------

def test_exponents_of_underflowed_multipliers():
    W = np.diag([2.0, 0.0, 0.5, 0.0])
    e = fq.exponents(W, 0.25)
    assert e[0] == pytest.approx(4 * math.log(2.0))
    assert e[1] == pytest.approx(-4 * math.log(2.0))
    assert e[2] == e[3] == -np.inf
    with pytest.raises(ValueError):
        fq.exponents(np.array([[np.nan, 0.0], [0.0, 1.0]]), 1.0)


# ---------------------------------------------------------------------------
# Step rule
# ---------------------------------------------------------------------------

def test_step_rule_radius_is_lapacks():
    """rho of the step rule from the characteristic polynomial (4 x 4, two real
    eigenvalues and a complex pair) agrees with LAPACK to round-off; other
    structures and sizes, and a non-finite A, are LAPACK's own result."""
    out = np.empty((4, 4))
    for lam in (1e2, 1e3, 1e4):
        row, period = shimmy_like(lam_f=lam)
        for t in np.linspace(0.0, period, 8, endpoint=False):
            modulated(t, row, out)
            assert fq.rule_radius(out) == pytest.approx(quartic.spectral_radius(out), rel=1e-13)
    rng = np.random.default_rng(5)
    S = np.diag([1.0, 1e-2, 1.0, 30.0]) @ (np.eye(4) + 0.5 * rng.standard_normal((4, 4)))
    pairs = np.array([[-1.0, 50.0, 0, 0], [-50.0, -1.0, 0, 0], [0, 0, -3.0, 2.0], [0, 0, -2.0, -3.0]])
    for a in (S @ np.diag([-1e3, -20.0, -1.0, 0.5]) @ np.linalg.inv(S),
              S @ pairs @ np.linalg.inv(S), rng.standard_normal((3, 3))):
        assert fq.rule_radius(a) == quartic.spectral_radius(a)
    assert np.isnan(fq.rule_radius(np.full((4, 4), np.nan)))



def test_quartic_radius_is_lapacks():
    """The spectral radius of the switched kernel (characteristic polynomial,
    Cardano, Newton) against LAPACK on monodromies of the stiff 4 x 4
    (real and complex dominant pairs, a fast multiplier near 0) and on
    random matrices."""
    rng = np.random.default_rng(11)
    matrices = [rng.standard_normal((4, 4)) for _ in range(50)]
    for lam in (1e2, 1e3, 1e4):
        for ratio in (1.6, 2.0, 2.05):
            row, period = shimmy_like(lam_f=lam, eps=0.3, ratio=ratio)
            matrices.append(fq.monodromy(modulated, period, 400, (row,), dim=4).W)
    for w in matrices:
        assert quartic.quartic_radius(w) == pytest.approx(quartic.spectral_radius(w), rel=1e-11)
    assert np.isnan(quartic.quartic_radius(np.full((4, 4), np.nan)))

# ---------------------------------------------------------------------------
# Batch kernel
# ---------------------------------------------------------------------------

@numba.njit
def batch_from_njit(args, periods, n_steps):
    return fq.batch_max_exponent(modulated, args, periods, n_steps, 4)


def test_batch_kernel_matches_single_points():
    points = [shimmy_like(lam_f=lam, eps=eps, ratio=ratio)
              for lam in (1e3, 1e4) for eps in (0.0, 0.3) for ratio in (1.6, 2.05)]
    args = np.array([row for row, _ in points])
    periods = np.array([period for _, period in points])
    n_steps = fq.batch_default_steps(modulated, args, periods, 4)
    e_max, liouville = fq.batch_max_exponent(modulated, args, periods, n_steps, 4)
    e_njit, _ = batch_from_njit(args, periods, n_steps)
    for i, (row, period) in enumerate(points):
        assert n_steps[i] == fq.default_steps(modulated, period, (row,), dim=4)
        single = fq.monodromy(modulated, period, int(n_steps[i]), (row,), dim=4)
        assert e_max[i] == pytest.approx(single.e_max, abs=1e-10)
        assert liouville[i] < 1e-12
        # trapezoidal tr A integral of the kernel vs quad of monodromy
        assert liouville[i] == pytest.approx(single.liouville_error, abs=1e-12)
    assert np.array_equal(e_njit, e_max)


@numba.njit
def _row_operations(a, x, b, y, c, z, e, v):
    return row_axpy(a, x, y), row_sum3(a, x, b, y, c, z), row_sum4(a, x, b, y, c, z, e, v)


@given(st.lists(st.floats(-1e6, 1e6), min_size=20, max_size=20))
@settings(max_examples=60, deadline=None)
def test_simd_rows_are_numpys_row_operations(values):
    """``numerics.rows`` (4-wide fused multiply-adds in LLVM) against NumPy:
    y + a x, a x + b y + c z and a x + b y + c z + e v, every lane, to the
    round-off of the sums (fused or not, the terms are the same)."""
    a, b, c, e = values[:4]
    x, y, z, v = (tuple(values[4 + 4 * k: 8 + 4 * k]) for k in range(4))
    axpy, sum3, sum4 = _row_operations(a, x, b, y, c, z, e, v)
    X, Y, Z, V = (np.array(r) for r in (x, y, z, v))
    for got, terms in ((axpy, (a * X, Y)), (sum3, (a * X, b * Y, c * Z)),
                       (sum4, (a * X, b * Y, c * Z, e * V))):
        expected = sum(terms)
        scale = sum(np.abs(t) for t in terms)
        assert np.all(np.abs(np.array(got) - expected) <= 4e-16 * len(terms) * scale + 1e-300)
