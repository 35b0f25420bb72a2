"""Steady normal-load oscillation of each irregularity (Eqs. 28-30).

The eta equation of the derived model (Kane's, zeroth order in the lateral
motion) is linearised about static rest (eta = eta0, theta' = -V0/R_e,
Eq. 23) and to first order in the amplitude of one source at a time:

* ``imbalance``     (e1, e2): wheel mass centre off the axle, frequency omega_c = V0/R_e;
* ``out_of_round``  (e3): tire centre off the axle, frequency omega_c;
* ``road``          (delta_p, lam): road height p = delta_p cos(2 pi x/lam), omega_r = 2 pi V0/lam.

That leaves m xi'' + c xi' + k xi = G_c cos(phi) + G_s sin(phi) for the
suspension deflection xi = eta - eta0, with phi = omega t the source's phase,
solved by harmonic balance; the normal load follows as
N = N0 + N_c cos(phi) + N_s sin(phi) = N0 + delta_N cos(omega t - Phi).
For the wheel sources phi = -theta, so t = 0 is the instant the wheel angle is
zero; for the road phi is the phase of the road under the contact point, as
in design.md (x = V0 t + const).
"""
from dataclasses import dataclass
from functools import lru_cache

import sympy as sp

from . import model
from .symbols import (F_x, K_T, N, R_e, V0, a, delta_p, e1, e2, e3, eta, lam, t,
                      theta, u_eta, u_theta)

phi = sp.Symbol("phi", real=True)
SOURCES = {
    "imbalance": ((e1, e2), V0 / R_e),
    "out_of_round": ((e3,), V0 / R_e),
    "road": ((delta_p,), 2 * sp.pi * V0 / lam),
}
ALL_AMPLITUDES = (e1, e2, e3, delta_p)


@dataclass(frozen=True)
class LoadHarmonics:
    omega: sp.Expr       # frequency of the source (rad/s)
    N_c: sp.Expr         # normal-load coefficient of cos(phi) (lb)
    N_s: sp.Expr         # of sin(phi) (lb)
    stiffness: sp.Expr   # k of the eta equation (lb/in)
    damping: sp.Expr     # c (lb s/in)
    mass: sp.Expr        # m (lb s^2/in)


def _first_harmonic(expr, points=8):
    """(cos, sin) Fourier coefficients in phi of a trigonometric polynomial."""
    samples = [(expr.subs(phi, 2 * sp.pi * k / points), 2 * sp.pi * k / points)
               for k in range(points)]
    cos_c = sum(v * sp.cos(p) for v, p in samples) * 2 / points
    sin_c = sum(v * sp.sin(p) for v, p in samples) * 2 / points
    return sp.simplify(cos_c), sp.simplify(sin_c)


@lru_cache(maxsize=None)
def harmonics() -> dict:
    """LoadHarmonics for each source, symbolic in V0 and the Parameters."""
    eq = model.equations()
    lo = model.lateral_orders
    lateral_zero = {v: 0 for v in model.LATERAL}
    eta_s, eta_dot = sp.symbols("eta_s eta_dot_s", real=True)
    frozen = {eta: eta_s, u_eta: eta_dot}

    def static(expr):
        return lo(expr, 0).subs(lateral_zero).subs(frozen)

    load = static(K_T * eq.delta)
    f_eta = static(eq.forcing[1]).subs(N, load)
    mass = static(eq.mass_matrix[1, 1])
    rolling = {u_theta: -V0 / R_e, a: 0, F_x: 0}
    out = {}
    for name, (amps, omega) in SOURCES.items():
        others = {s: 0 for s in ALL_AMPLITUDES if s not in amps}
        if name == "road":   # the road's phase under the contact point: p = delta_p cos(phi)
            def phase_of(expr):
                return expr.replace(lambda e: isinstance(e, sp.cos) and e.has(t),
                                    lambda e: sp.cos(phi))
        else:                # the wheel's: theta = -omega_c t = -phi
            def phase_of(expr):
                return expr.subs(theta, -phi)
        f = f_eta.subs(others).subs(rolling)
        n = load.subs(others).subs(rolling)
        at_rest = {s: 0 for s in amps}
        k = -sp.diff(f, eta_s).subs(at_rest)
        c = -sp.diff(f, eta_dot).subs(at_rest)
        m = mass.subs(others).subs(at_rest)
        n_eta = sp.diff(n, eta_s).subs(at_rest)
        for expr in (k, c, m, n_eta):
            assert not expr.has(theta, t, phi), expr
        G_c = G_s = n_c = n_s = 0
        for amp in amps:
            g_amp = sp.diff(f, amp).subs(at_rest).subs(eta_dot, 0)
            g_amp = phase_of(g_amp)
            n_amp = phase_of(sp.diff(n, amp).subs(at_rest))
            for expr in (g_amp, n_amp):
                assert not expr.has(t, theta), f"{name}: {expr}"
            gc, gs = _first_harmonic(g_amp)
            nc, ns = _first_harmonic(n_amp)
            G_c, G_s = G_c + amp * gc, G_s + amp * gs
            n_c, n_s = n_c + amp * nc, n_s + amp * ns
        # (k - m w^2) X_c + c w X_s = G_c ; -c w X_c + (k - m w^2) X_s = G_s
        kk = k - m * omega**2
        det = kk**2 + (c * omega)**2
        X_c = (kk * G_c - c * omega * G_s) / det
        X_s = (c * omega * G_c + kk * G_s) / det
        out[name] = LoadHarmonics(omega=omega, N_c=n_eta * X_c + n_c, N_s=n_eta * X_s + n_s,
                                  stiffness=k, damping=c, mass=m)
    return out
