"""The paper's two simplified forms of the derived model.

* ``linearised()`` — the full equations linearised in the lateral motion
  (psi, psi', beta and with them Delta, psi_t, F_t, M_t): the counterpart of
  the printed Eqs. 12-14, [U] and Eq. 18.  The psi equation is odd in the
  lateral quantities and is kept to first order; the eta and theta equations
  are even and are kept to zeroth order (their first-order part vanishes by
  the mirror symmetry z -> -z; ``mirror_symmetry_holds`` checks it).
* ``reduced()`` — [B] of Eq. 24: the lateral block of the linearised model
  for the reference case of the paper (perfect wheel, flat road, constant
  speed, theta' = -V0/R_e from Eq. 23, eta at rest) with the small terms the
  paper drops (``DROPPED``) removed, and the load ``N`` left free so that it
  can oscillate (Eq. 30) both directly and through the tire constants of
  Eq. 22.
"""
from dataclasses import dataclass
from functools import lru_cache

import sympy as sp

from . import model, variants
from .symbols import (K_T, N0, R0, F_t, F_x, M_b, M_t, N, R_e, T, V0, Delta, a, beta, d, delta_p,
                      f_r,
                      e1, e2, e3, eta, g, h, nu, psi, psi_t, t, theta, u,
                      u_eta, u_psi, u_theta, L1, L2)

r = sp.Symbol("r", real=True)
"""Axle height above the road (Eq. 6); the printed equations are written in it."""

u_dot = [ui.diff(t) for ui in u]
Y_STATES = [Delta, psi_t, psi, u_psi]
Y_NAMES = ["Delta", "psi_t", "psi", "psi_dot"]


def in_terms_of_r(expr):
    """Replace the sprung-mass height h by the axle height r (Eq. 6 with the
    road height p: r = h + (eta - L_f) cos(nu) + d sin(nu) - p)."""
    road = model.geometry().road
    return expr.subs(h, r + road - (eta - L1 - L2) * sp.cos(nu) - d * sp.sin(nu))


@dataclass(frozen=True)
class Linearised:
    mass_matrix: sp.Matrix   # 3 x 3 [U1]: psi-row/column to first order
    forcing: sp.Matrix       # 3 x 1 right-hand sides of Eqs. 12-14 (N, F_t, M_t symbols)
    Delta_dot: sp.Expr       # Eq. 18
    gamma: sp.Expr           # Eq. 9
    delta: sp.Expr           # Eq. 5

    def residual(self, i):
        """Row i of U1 u' - f, the form in which Eqs. 12-14 are compared."""
        return sum(self.mass_matrix[i, j] * u_dot[j] for j in range(3)) - self.forcing[i]


@lru_cache(maxsize=None)
def linearised(spec: variants.ModelSpec = variants.PAPER) -> Linearised:
    eq = model.equations(spec)
    lo = model.lateral_orders
    M = eq.mass_matrix
    order = lambda i, j: 1 if (i == 0) != (j == 0) else 0
    mass = sp.Matrix(3, 3, lambda i, j: lo(M[i, j], order(i, j)))
    forcing = sp.Matrix([lo(eq.forcing[0], 1), lo(eq.forcing[1], 0), lo(eq.forcing[2], 0)])
    return Linearised(mass_matrix=mass, forcing=forcing, Delta_dot=lo(eq.Delta_dot, 1),
                      gamma=lo(eq.gamma, 1), delta=lo(eq.delta, 0))


def mirror_symmetry_holds(spec: variants.ModelSpec = variants.PAPER) -> bool:
    """The eta and theta equations have no first-order lateral part, the psi
    equation no zeroth-order part (checked on the exact equations)."""
    eq = model.equations(spec)
    lo = model.lateral_orders
    parts = [lo(eq.forcing[0], 0), lo(eq.forcing[1], 1), lo(eq.forcing[2], 1),
             lo(eq.Delta_dot, 0), lo(eq.gamma, 0)]
    return all(sp.simplify(sp.expand(p)) == 0 for p in parts)


REFERENCE_CASE = {e1: 0, e2: 0, e3: 0, beta: 0, delta_p: 0, a: 0}
"""The paper's reductions (a), (b) and a constant speed."""


def _revolution_average(expr, points=8):
    """Mean over one wheel revolution (theta from 0 to 2 pi), taken as the
    mean over ``points`` equally spaced angles: exact for a trigonometric
    polynomial in theta of degree below ``points`` (the perfect wheel's terms
    are of degree 2: I_XXw sin^2 + I_YYw cos^2, exact when I_XXw = I_YYw as
    in Table 1, and theta' sin(2 theta) terms, whose mean is zero)."""
    samples = [expr.subs(theta, 2 * sp.pi * k / points) for k in range(points)]
    return sp.expand(sum(samples) / points)


def trig_reduce(expr, angles=(theta, nu)):
    """Canonical form modulo sin^2 + cos^2 = 1 for the given angles: the
    numerator and denominator of ``expr`` are reduced as polynomials in
    sin and cos of each angle (cheaper and more predictable than trigsimp)."""
    pairs = [(sp.sin(ang), sp.cos(ang), sp.Dummy("s"), sp.Dummy("c")) for ang in angles]
    expr = expr.subs({f: v for sn, cs, s, c in pairs for f, v in ((sn, s), (cs, c))})
    num, den = sp.fraction(sp.cancel(sp.together(expr)))
    gens = [v for _, _, s, c in pairs for v in (s, c)]
    rel = [s**2 + c**2 - 1 for _, _, s, c in pairs]
    num = sp.reduced(sp.expand(num), rel, *gens)[1]
    den = sp.reduced(sp.expand(den), rel, *gens)[1]
    out = sp.cancel(num / den)
    return out.subs({v: f for sn, cs, s, c in pairs for f, v in ((sn, s), (cs, c))})


def _tidy(expr):
    return sp.factor_terms(trig_reduce(sp.expand(expr)))


DROPPED = {
    "gravity steering moment (d m_w + e m_f) g sin(nu) psi in Eq. 12": g,
}
"""Small terms of the linearised psi equation that Eq. 24 drops, each named
by the symbol that switches it off.  The audit prints their size."""


@dataclass(frozen=True)
class Reduced:
    B: sp.Matrix             # 4 x 4 [B] of Eq. 24, states (Delta, psi_t, psi, psi')
    B_undropped: sp.Matrix   # the same before the DROPPED terms are removed
    wobble: sp.Matrix        # 4 x 2: the forcing beta (w_c cos(theta) + w_s sin(theta))
    I_psi: sp.Expr           # steering inertia (the revolution mean of Eq. 12's I_psi)


def _harmonic(expr, k, trig):
    """Fourier coefficient of cos/sin(k theta) of a trigonometric polynomial."""
    return _revolution_average(2 * expr * trig(k * theta))


ROLLING_STEADY_F_x = -f_r * N - M_b / r
"""spin = rolling: the longitudinal force of steady rolling, from the balance
of the wheel's spin (upright, perfect wheel): the slip force holds the
rolling-resistance torque f_r r N and the brake torque M_b, r F_x = -f_r r N - M_b."""

ROLLING_SPIN_SHIFT = ("steady slip kappa0 = (f_r N + M_b/r)/C_kappa: the rolling wheel spins "
                      "at -V0 (1 - kappa0)/R_e, [B] keeps theta' = -V0/R_e")
"""spin = rolling: the term its [B] leaves out (named; its size is kappa0 ~ 1e-3
relative in the gyroscopic entries at the default C_kappa, f_r)."""


def reduced(spec: variants.ModelSpec = variants.PAPER) -> "Reduced":
    """[B] of Eq. 24 of the variant ``spec``: its contact and lateral-force
    options act only beyond their thresholds (lift-off, sliding), so only the
    spin option changes it."""
    return _reduced(spec.spin)


@lru_cache(maxsize=None)
def _reduced(spin) -> Reduced:
    """[B] of Eq. 24 in terms of V0, T, the load N and the Parameters, and the
    first-order wobble forcing of the out-of-true wheel (beta != 0) with
    theta = -V0 t / R_e (Eq. 23).  spin = rolling: the rolling loads, and F_x
    at its steady value ``ROLLING_STEADY_F_x``."""
    spec = variants.ModelSpec(spin=spin)
    lin = linearised(spec)
    steady = {e1: 0, e2: 0, e3: 0, delta_p: 0, a: 0, u_eta: 0, u_theta: -V0 / R_e}
    if spin == "rolling":
        steady[F_x] = ROLLING_STEADY_F_x
    tc = model.tire_constants(N, V0)
    F_tire = tc["K1"] * Delta + tc["C_L"] * lin.Delta_dot
    lateral_loads = {F_t: F_tire, M_t: tc["mu1"] * psi_t}
    psi_t_dot = (tc["C"] * F_tire - psi_t + tc["C2"] * lin.gamma) / tc["C1"]

    def reference(expr):
        expr = in_terms_of_r(expr.subs(steady)).subs(steady)
        # Eq. 25: d = r sin(nu) - T cos(nu), with r = R0 - N0/K_T the loaded
        # radius at the mean load N0; the instantaneous load N acts directly
        # and through Eq. 22 (the paper replaces N0 by N(t) in [B] only).
        expr = expr.subs(d, r * sp.sin(nu) - T * sp.cos(nu)).subs(r, R0 - N0 / K_T)
        return trig_reduce(sp.expand(expr))

    I_psi = _revolution_average(reference(lin.mass_matrix[0, 0]))
    psi_ddot = reference(lin.forcing[0].subs(lateral_loads)) / I_psi
    rows = [reference(lin.Delta_dot), reference(psi_t_dot), u_psi, psi_ddot]
    at_rest = {v: 0 for v in Y_STATES}
    B_full = sp.Matrix(4, 4, lambda i, j: _tidy(_revolution_average(
        sp.diff(rows[i], Y_STATES[j]).subs(beta, 0))))
    forcing = [sp.diff(row, beta).subs(at_rest).subs(beta, 0) for row in rows]
    wobble = sp.Matrix(4, 2, lambda i, j: _tidy(_harmonic(forcing[i], 1, (sp.cos, sp.sin)[j])))
    for i, f in enumerate(forcing):
        rest = f - wobble[i, 0] * sp.cos(theta) - wobble[i, 1] * sp.sin(theta)
        assert all(_tidy(rest.subs(theta, sp.Rational(k, 5))) == 0 for k in range(3)), \
            f"wobble forcing row {i} is not a pure first harmonic"
    for entry in list(B_full) + list(wobble):
        assert not entry.has(theta, r, h, eta, d, t), entry
        assert not any(entry.has(v) for v in Y_STATES)
    B = B_full.subs({sym: 0 for sym in DROPPED.values()})
    return Reduced(B=B, B_undropped=B_full, wobble=wobble, I_psi=_tidy(I_psi))
