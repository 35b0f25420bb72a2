"""Textbook checks of the exponential Runge-Kutta steps (``wheelshimmy.numerics.exprk``).

Expected values come from outside the code under test: the phi functions
from mpmath at 80 digits, constant-coefficient monodromies from
``scipy.linalg.expm``, a stiff periodic system from SciPy's Radau on the
variational system, the damped Mathieu equation from DOP853.
"""
import math

import mpmath
import numba
import numpy as np
import pytest
import scipy.linalg
from scipy.integrate import solve_ivp

from wheelshimmy.numerics import exprk


@pytest.mark.parametrize("z", [-745.0, -60.0, -3.0, -1.0000001, -0.9999999, -0.3, -1e-3, -1e-9,
                               0.0, 1e-6, 0.5, 0.999, 1.5, 4.0])
def test_phi_functions_match_mpmath(z):
    mpmath.mp.dps = 80     # the difference quotients lose ~3 log10(1/|z|) digits
    zz = mpmath.mpf(z)
    e = mpmath.exp(zz)
    if z == 0.0:
        expected = [1, 1, mpmath.mpf(1) / 2, mpmath.mpf(1) / 6]
    else:
        p1 = (e - 1) / zz
        p2 = (p1 - 1) / zz
        expected = [e, p1, p2, (p2 - mpmath.mpf(1) / 2) / zz]
    got = exprk.phi_functions(z)
    for value, exact in zip(got, expected):
        exact = float(exact)
        assert abs(value - exact) <= 2e-14 * abs(exact) + 1e-300, (z, value, exact)


@numba.njit(cache=True)
def _constant(t, a, out):
    out[:, :] = a


@numba.njit(cache=True)
def _periodic(t, row, out):
    """A(t) = A0 + cos(omega t) A1, row = [A0 (16), A1 (16), omega]."""
    c = math.cos(row[32] * t)
    for i in range(4):
        for j in range(4):
            out[i, j] = row[4 * i + j] + c * row[16 + 4 * i + j]


@numba.njit(cache=True)
def _monodromy(row, period, n, s):
    return exprk.exprk_monodromy(_periodic, (row,), period, n, 4, s)


@numba.njit(cache=True)
def _constant_monodromy(a, period, n, s):
    return exprk.exprk_monodromy(_constant, (a,), period, n, a.shape[0], s)


def test_constant_coefficients_against_expm():
    """Constant A with a stiff entry (h |a| from 25 to 6): E_max of W(P) ->
    max Re eig(A), at least 3rd order there (the stiff regime; 4th once
    h |a| < 3), and W(P) -> expm(A P) once the steps resolve the stiff mode
    (its transient in W's first column is what h |a| >> 1 gets wrong, and
    E_max does not depend on it)."""
    a = np.array([[-2000.0, 30.0, -10.0],
                  [5.0, -1.0, 4.0],
                  [-3.0, -4.0, -2.0]])
    period = 0.5
    e_exact = np.linalg.eigvals(a).real.max()
    errors = np.array([abs(math.log(np.abs(np.linalg.eigvals(
        _constant_monodromy(a, period, n, 0))).max()) / period - e_exact) for n in (40, 80, 160)])
    orders = np.log2(errors[:-1] / errors[1:])
    assert np.all(orders > 2.9), (errors, orders)
    assert errors[-1] < 1e-8
    exact = scipy.linalg.expm(a * period)
    w_errors = [np.abs(_constant_monodromy(a, period, n, 0) - exact).max() / np.abs(exact).max()
                for n in (640, 1280)]
    assert w_errors[1] < 1e-6 and w_errors[0] / w_errors[1] > 12.0, w_errors


def test_without_stiffness_it_is_a_fourth_order_runge_kutta():
    """A[s, s] = 0: the phi functions are 1/k! and the step is the non-stiff
    tableau; the undamped rotation's W(P) = expm(A P) at 4th order."""
    a = np.array([[0.0, 1.0], [-4.0, 0.0]])
    period = math.pi
    exact = scipy.linalg.expm(a * period)
    errors = [np.abs(_constant_monodromy(a, period, n, 0) - exact).max() for n in (32, 64, 128)]
    orders = np.log2(np.array(errors[:-1]) / np.array(errors[1:]))
    assert np.all(orders > 3.8), orders


def _stiff_row(lam=2e4, mu=0.3):
    """A stiff periodic 4x4 with the stiffness in entry 0 only: a tire-lag-like
    mode -lam (1 + mu cos omega t) coupled with moderate gains to a damped
    oscillator (omega_s = 60 rad/s, stiffness modulated by 20 %) and a slow
    mode, forced at omega = 2 omega_s (period 0.026 s, |lam| P ~ 520)."""
    ws, zeta, sigma = 60.0, 0.02, 30.0
    a0 = np.array([[-lam, 0.0, 40.0, 2.0],
                   [0.0, -sigma, 0.5 * sigma, 0.0],
                   [0.0, 0.0, 0.0, 1.0],
                   [300.0, 0.05 * ws ** 2, -ws ** 2, -2.0 * zeta * ws]])
    a1 = np.zeros((4, 4))
    a1[0, 0] = -mu * lam
    a1[0, 2] = 10.0
    a1[3, 2] = -0.2 * ws ** 2
    omega = 2.0 * ws
    return np.concatenate([a0.ravel(), a1.ravel(), [omega]]), 2.0 * math.pi / omega


def _reference_emax(row, period):
    a0, a1, omega = row[:16].reshape(4, 4), row[16:32].reshape(4, 4), row[32]

    def a(t):
        return a0 + math.cos(omega * t) * a1

    sol = solve_ivp(lambda t, y: (a(t) @ y.reshape(4, 4)).ravel(), (0.0, period),
                    np.eye(4).ravel(), method="Radau", rtol=1e-13, atol=1e-16,
                    jac=lambda t, y: np.kron(a(t), np.eye(4)))
    assert sol.success
    return math.log(np.abs(np.linalg.eigvals(sol.y[:, -1].reshape(4, 4))).max()) / period


def test_stiff_periodic_system_beyond_the_rk4_limit():
    """E_max to 1e-6 1/s with steps of h |A_00| up to 26 (RK4 needs < 2.8),
    at 4th order, and the step-doubling estimate |E_h - E_2h| / 15 bounds
    the error without overstating it by more than 4 times."""
    row, period = _stiff_row()
    e_ref = _reference_emax(row, period)
    e = {n: math.log(np.abs(np.linalg.eigvals(_monodromy(row, period, n, 0))).max()) / period
         for n in (32, 64, 128)}
    errors = np.array([abs(e[n] - e_ref) for n in (32, 64, 128)])
    assert period / 32 * 2e4 * 1.3 > 20            # the steps are far beyond RK4's limit
    orders = np.log2(errors[:-1] / errors[1:])
    assert np.all(orders > 3.5), (errors, orders)
    assert errors[-1] < 1e-6
    estimate = abs(e[128] - e[64]) / 15.0
    assert errors[-1] <= 1.2 * estimate and estimate <= 4.0 * errors[-1]


def test_damped_mathieu_against_dop853():
    """x'' + c x' + (a - 2 q cos 2t) x = 0 (a = 1.2, q = 0.4, c = 0.1) with the
    damping entry as the 'stiff' one: E_max of the monodromy against DOP853."""
    a, q, c = 1.2, 0.4, 0.1

    def rhs(t, y):
        m = np.array([[0.0, 1.0], [-(a - 2 * q * math.cos(2 * t)), -c]])
        return (m @ y.reshape(2, 2)).ravel()

    sol = solve_ivp(rhs, (0.0, math.pi), np.eye(2).ravel(), method="DOP853", rtol=1e-13,
                    atol=1e-15)
    e_ref = math.log(np.abs(np.linalg.eigvals(sol.y[:, -1].reshape(2, 2))).max()) / math.pi
    row = np.zeros(33)
    # embed in the 4x4 kernel: [x, x'] and two decoupled decaying modes
    a0 = np.zeros((4, 4))
    a0[0, 1] = 1.0
    a0[1, 0], a0[1, 1] = -a, -c
    a0[2, 2], a0[3, 3] = -1.0, -2.0
    a1 = np.zeros((4, 4))
    a1[1, 0] = 2 * q
    row[:16], row[16:32], row[32] = a0.ravel(), a1.ravel(), 2.0
    w = _monodromy(row, math.pi, 256, 1)
    e = math.log(np.abs(np.linalg.eigvals(w[:2, :2])).max()) / math.pi
    assert abs(e - e_ref) < 1e-8
