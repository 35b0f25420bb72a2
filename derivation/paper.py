"""The paper's printed equations, transcribed symbol for symbol AS PRINTED.

Errors are kept: this module is what the paper says, not what is right
(``audit.py`` compares it with the derivation, ``errata.toml`` explains every
difference).  Only obvious OCR glyph slips are read as the intended symbol,
each listed in ``errata.toml`` as a ``[[reading]]`` (e.g. "L_r" read as L_f in
Eq. 6).

Conventions of the transcription:

* An equation is a SymPy expression in residual form ``LHS - RHS``; a matrix
  equation is a dict of its entries.  ``EQUATIONS`` maps the audit's key
  (the equation number, ``"U1"``, ``"det"``, ``"22:C"``, ``"24:B43"``,
  ``"29:N0"``, ...) to a ``Printed`` (the expression and the printed line).
* Intermediate quantities the paper defines beside an equation (I_psi, B1,
  B2, A1, A2, A3, F_Z, I_theta, tau, gamma) are symbols here, and
  ``DEFINITIONS`` gives their printed definitions, so that the dimensions of
  the printed terms can be checked at the printed level; the audit
  substitutes them (``expand_definitions``) before comparing.
* Time derivatives: psi' is ``u_psi`` (psi_dot(t)), psi'' is
  ``u_psi.diff(t)``; Delta' and psi_t' are ``Delta.diff(t)``,
  ``psi_t.diff(t)``; the camber rate gamma' is the symbol ``gamma_dot``
  (defined as the time derivative of Eq. 9).
* The tire constants of Eqs. 7-22 are the symbols C, C1, C2, mu1, K1, C_L
  (Eq. 22 defines them).  The nominal load N_o is ``N0``; lambda is ``lam``.
"""
from dataclasses import dataclass

import sympy as sp

from .linearise import r
from .symbols import (C1f, C1fv, C1v, C1vv, C2f, C2v, CLf, CLv, C_D, C_f, C_s,
                      C_v, Delta, F_t, I_XXw, I_YYf, I_YYw, I_ZZw, K1f, K1v,
                      K_T, K_s, L1, L2, M_t, N, N0, R0, T, V0, beta, d, delta_p,
                      e, e1, e2, e3, eta, g, h, lam, m_f, m_w, mu1f, mu1v, nu,
                      psi, psi_t, t, theta, u_eta, u_psi, u_theta)

# -- symbols the paper introduces ------------------------------------------
C, C1, C2, mu1, K1, C_L = sp.symbols("C C1 C2 mu1 K1 C_L", real=True)
"""Tire constants of Eqs. 7, 8, 11 (their load and speed laws are Eq. 22)."""
I_psi, I_theta = sp.symbols("I_psi I_theta", positive=True)
B1, B2, A1, A2, A3, F_Z, tau = sp.symbols("B1 B2 A1 A2 A3 F_Z tau", real=True)
gamma, gamma_dot = sp.symbols("gamma gamma_dot", real=True)
delta, p = sp.symbols("delta p", real=True)
omega_c, omega_r = sp.symbols("omega_c omega_r", positive=True)
d3, d4, d5, d6 = sp.symbols("d3 d4 d5 d6", real=True)
N1_amp, N2_amp, N3_amp = sp.symbols("N1_amp N2_amp N3_amp", positive=True)
L_f = L1 + L2                      # Nomenclature: L_f = L1 + L2
lb = sp.Symbol("lb_unit", positive=True)
"""The unit pound, value 1: the pivot '3100' of Eq. 22 is a load, 3100 lb."""

psi_dd, eta_dd, theta_dd = u_psi.diff(t), u_eta.diff(t), u_theta.diff(t)
Delta_d, psi_t_d = Delta.diff(t), psi_t.diff(t)
s, c = sp.sin, sp.cos


@dataclass(frozen=True)
class Printed:
    """One printed equation ``lhs = rhs`` (a matrix entry or a definition is
    ``lhs`` alone), with ``line`` the printed text it transcribes."""
    lhs: sp.Expr
    rhs: sp.Expr
    line: str

    @property
    def expr(self):
        """Residual form LHS - RHS."""
        return self.lhs - self.rhs

    def terms(self):
        """The printed additive terms: those of the LHS, then of the RHS."""
        return [t for side in (self.lhs, self.rhs) for t in sp.Add.make_args(side) if t != 0]


def _entry(value, line):
    return Printed(sp.sympify(value), sp.Integer(0), line)


def _qdot_to_u(expr):
    return expr.subs({psi.diff(t): u_psi, eta.diff(t): u_eta, theta.diff(t): u_theta})


# -- intermediate definitions (printed beside Eqs. 12, 14, 18, 9) ----------
_gamma_eq9 = psi * s(nu) + beta * (s(nu) * s(theta) - c(nu) * c(theta))

DEFINITIONS = {
    # Eq. 12
    I_psi: _entry(I_XXw * s(theta)**2 + I_YYw * c(theta)**2 + I_YYf + d**2 * m_w
                  + e**2 * m_f - B1 * m_w * d,
                  "I_psi = I_XXw sin^2(theta) + I_YYw cos^2(theta) + I_YYf + d^2 m_w + e^2 m_f - B1 m_w d"),
    B1: _entry(e1 * c(theta) - e2 * s(theta), "B1 = e1 cos(theta) - e2 sin(theta)"),
    B2: _entry(e1 * s(theta) + e2 * c(theta), "B2 = e1 sin(theta) + e2 cos(theta)"),
    A1: _entry(-r * s(nu) - e3 * c(nu) * c(theta) + B1,
               "A1 = -r sin(nu) - e3 cos(nu) cos(theta) + B1"),
    A3: _entry(-r * psi * s(nu) + r * gamma + Delta, "A3 = -r psi sin(nu) + r gamma + Delta"),
    F_Z: _entry(F_t + N * psi * s(nu), "F_Z = F_t + N psi sin(nu)"),
    # Eq. 14
    I_theta: _entry(I_ZZw + m_w * B2**2, "I_theta = I_ZZw + m_w B2^2"),
    A2: _entry(-r * c(nu) + e3 * s(nu) * c(theta) + B2,
               "A2 = -r cos(nu) + e3 sin(nu) cos(theta) + B2"),
    # Eq. 18
    tau: _entry(psi * c(nu) + beta * (c(nu) * s(theta) + s(nu) * c(theta)),
                "tau = psi cos(nu) + beta [cos(nu) sin(theta) + sin(nu) cos(theta)]"),
    # Eq. 9 and its time derivative (the gamma' of Eqs. 10, 18-20)
    gamma: _entry(_gamma_eq9, "gamma = psi sin(nu) + beta (sin(nu) sin(theta) - cos(nu) cos(theta))   (9)"),
    gamma_dot: _entry(_qdot_to_u(_gamma_eq9.diff(t)), "gamma' = d/dt of Eq. 9"),
}
"""Printed intermediate quantities, symbol -> printed definition (``lhs``)."""

# Substitution order: an entry may use the symbols of later entries.
_EXPANSION_ORDER = [I_psi, I_theta, A1, A2, A3, F_Z, tau, gamma, gamma_dot, B1, B2]


def expand_definitions(expr, keep=()):
    """``expr`` with the printed intermediate definitions substituted (all
    but those in ``keep``)."""
    for sym in _EXPANSION_ORDER:
        if sym not in keep:
            expr = expr.subs(sym, DEFINITIONS[sym].lhs)
    return expr


# -- the equations ------------------------------------------------------------
EQUATIONS = {
    "1": Printed(p, delta_p * c(V0 * t / lam),
                 "p = delta_p cos[V0 t / lambda]   (1)   ('2 pi lambda is its wavelength')"),
    "4": Printed(N, K_T * delta, "N = K_T delta   (4)"),
    "5": Printed(delta, R0 + e3 * s(theta) - r, "delta = R0 + e3 sin(theta) - r   (5)"),
    "6": Printed(r, (h - p) - (L_f - eta) * c(nu) + d * s(nu),
                 "r = (h - p) - (L_r - eta) cos(nu) + d sin(nu)   (6)"),
    "7": Printed(F_t, (psi_t + C1 * psi_t_d - C2 * gamma) / C,
                 "F_t = (1/C) [psi_t + C1 psi_t' - C2 gamma]   (7)"),
    "8": Printed(M_t, mu1 * psi_t, "M_t = mu1 psi_t   (8)"),
    "9": Printed(gamma, _gamma_eq9,
                 "gamma = psi sin(nu) + beta (sin(nu) sin(theta) - cos(nu) cos(theta))   (9)"),
    "10": Printed(psi_t,
                  -psi * c(nu) - beta * (c(nu) * s(theta) + s(nu) * c(theta))
                  - (Delta_d + r * gamma_dot + d * u_psi) / V0,
                  "psi_t = -psi cos(nu) - beta (cos(nu) sin(theta) + sin(nu) cos(theta)) "
                  "- (Delta' + r gamma' + d psi') / V0   (10)"),
    "11": Printed(F_t, K1 * Delta + C_L * Delta_d, "F_t = K_t Delta + C_L Delta'   (11)"),
    "12": Printed(
        I_psi * psi_dd + beta * c(theta) * (I_YYw - I_ZZw) * theta_dd,
        M_t * c(nu) + A3 * N * s(nu) + (B1 - A1 - d) * F_Z - C_D * u_psi
        + (d * m_w + e * m_f - B1 * m_w) * g * psi * s(nu)
        + beta * u_theta**2 * (I_YYw - I_ZZw) * s(theta)
        + u_psi * u_theta * (B2 * m_w * (B1 - d) - s(theta) * c(theta) * (I_XXw - I_YYw)),
        "[I_psi] psi'' + [beta cos(theta) (I_YYw - I_ZZw)] theta'' = M_t cos(nu) + A3 N sin(nu) + "
        "(B1 - A1 - d) F_Z - C_D psi' + (d m_w + e m_f - B1 m_w) g psi sin(nu) + "
        "beta theta'^2 (I_YYw - I_ZZw) sin(theta) + "
        "psi' theta' (B2 m_w [B1 - d] - sin(theta) cos(theta) [I_XXw - I_YYw])   (12)"),
    "13": Printed(
        (m_f + m_w) * eta_dd - B1 * m_w * d * theta_dd,
        -g * (m_f + m_w) * s(nu) - B2 * m_w * u_theta**2 - C_s * u_eta - K_s * eta + N * c(nu),
        "[m_f + m_w] eta'' - [B1 m_w d] theta'' = -(m_f + m_w) g sin(nu) - B2 m_w theta'^2 - "
        "- C_s eta' - K_s eta + N cos(nu)   (13)"),
    "14": Printed(
        B1 * m_f * eta_dd + I_theta * theta_dd + beta * c(theta) * (I_YYw - I_ZZw) * psi_dd,
        (B2 - A2) * N * s(nu) + A1 * N * c(nu) - B1 * (C_s * u_eta + K_s * eta)
        - B2 * m_w * (g * s(nu) + B1 * u_theta**2) + B1 * m_f * g * c(nu)
        + psi * (B2 * m_w * d + s(theta) * c(theta) * (I_XXw - I_YYw)) + M_t * psi * s(nu),
        "[B1 m_f] eta'' + [I_theta] theta'' + [beta cos(theta) (I_YYw - I_ZZw)] psi'' = "
        "(B2 - A2) N sin(nu) + A1 N cos(nu) - B1 (C_s eta' + K_s eta) - B2 m_w (g sin(nu) + B1 theta'^2) "
        "+ B1 m_f g cos(nu) + psi (B2 m_w d + sin(theta) cos(theta) [I_XXw - I_YYw]) + M_t Psi sin(nu)   (14)"),
    "18": Printed(Delta_d, -V0 * (psi_t + tau) - gamma_dot * r,
                  "Delta' = -V0 [psi_t + tau] - gamma' r   (18)"),
    "19": Printed(F_t, K1 * Delta - C_L * (V0 * (psi_t + tau) + gamma_dot * r),
                  "F_t = K1 Delta - C_L [V0 (psi_t + tau) + gamma' r]   (19)"),
    "20": Printed(psi_t_d, (C * K1 * Delta - psi_t - C2 * gamma
                            - C * C2 * (V0 * (psi_t + tau) + gamma_dot * r)) / C1,
                  "psi_t' = (1/C1) [C K1 Delta - psi_t - C2 gamma - C C2 [V0 (psi_t + tau) + gamma' r]]   (20)"),
    "25": Printed(T, ((R0 - N0 / K_T) * s(nu) - d) / c(nu),
                  "T = (1/cos(nu)) [(R0 - N0/K_T) sin(nu) - d]   (25)"),
}
"""Scalar printed equations by equation number."""

EQ22 = {
    "C": Printed(C, C_f + C_v * (N - 3100 * lb), "C = C_f + C_v (N - 3100)"),
    "C1": Printed(C1, C1f + C1v * (N - 3100 * lb) + (C1fv + C1vv * (N - 3100 * lb)) * V0,
                  "C1 = C1f + C1v (N - 3100) + [C1fv + C1vv (N - 3100)] V0"),
    "C2": Printed(C2, C2f + C2v * (N - 3100 * lb), "C2 = C2f + C2v (N - 3100)"),
    "mu1": Printed(mu1, mu1f + mu1v * (N - 3100 * lb), "mu1 = mu1f + mu1v (N - 3100)"),
    "K1": Printed(K1, K1f + K1v * (N - 3100 * lb), "K1 = K1f + K1v (N - 3100)"),
    "C_L": Printed(C_L, CLf + CLv * (N - 3100 * lb), "C_L = C_Lf + C_Lv (N - 3100)"),
}
"""Eq. 22: the load and speed laws of the tire constants (pivot 3100 lb)."""

U1 = {
    (0, 0): _entry(I_psi, "I_psi"),
    (0, 1): _entry(0, "0"),
    (0, 2): _entry(beta * c(theta) * (I_YYw - I_ZZw), "beta cos(theta) (I_YYw - I_ZZw)"),
    (1, 0): _entry(0, "0"),
    (1, 1): _entry(m_f + m_w, "(m_f + m_w)"),
    (1, 2): _entry(-B1 * m_w, "-B1 m_w"),
    (2, 0): _entry(beta * c(theta) * (I_YYw - I_ZZw), "beta cos(theta) (I_YYw - I_ZZw)"),
    (2, 1): _entry(B1 * m_f, "B1 m_f"),
    (2, 2): _entry(I_theta, "I_theta"),
}
"""[U1]: the 3 x 3 block of [U] (Eq. 21) acting on (psi'', eta'', theta'')."""

DET_U = _entry((m_f + m_w) * I_psi * I_theta + B1**2 * m_f * m_w * I_psi,
               "The determinant of [U] is (m_f + m_w) I_psi I_theta + B1^2 m_f m_w I_psi.")
"""Footnote to Eq. 21."""

B = {
    (0, 0): _entry(0, "B11 = 0"),
    (0, 1): _entry(-V0, "B12 = -V0"),
    (0, 2): _entry(-V0 * c(nu), "B13 = -V0 cos(nu)"),
    (0, 3): _entry(-T * c(nu), "B14 = -T cos(nu)"),
    (1, 0): _entry((C * K1) / C1, "B21 = (C K1)/C1"),
    (1, 1): _entry(-(1 + C * C_L * V0) / C1, "B22 = -(1 + C C_L V0)/C1"),
    (1, 2): _entry(-(C * C_L * V0 * c(nu) - C2 * s(nu)) / C1,
                   "B23 = -(C C_L V0 cos(nu) - C2 sin(nu))/C1"),
    (1, 3): _entry(-(C * C_L * T * c(nu)) / C1, "B24 = -(C C_L T cos(nu))/C1"),
    (2, 0): _entry(0, "B31 = 0"),
    (2, 1): _entry(0, "B32 = 0"),
    (2, 2): _entry(0, "B33 = 0"),
    (2, 3): _entry(1, "B34 = 1"),
    (3, 0): _entry((N0 * s(nu) + K1 * T * c(nu)) / I_psi, "B41 = (N0 sin(nu) + K1 T cos(nu))/I_psi"),
    (3, 1): _entry((mu1 * c(nu) - V0 * C_L * T * c(nu)) / I_psi,
                   "B42 = (mu1 cos(nu) - V0 C_L T cos(nu))/I_psi"),
    (3, 2): _entry((N0 * s(nu) * c(nu) * T - V0 * C_L * c(nu)**2) / I_psi,
                   "B43 = (N0 sin(nu) cos(nu) T - V0 C_L cos^2(nu))/I_psi"),
    (3, 3): _entry(-(C_D + C_L * T**2 * c(nu)**2) / I_psi,
                   "B44 = -(C_D + C_L T^2 cos^2(nu))/I_psi"),
}
"""[B] of Eq. 24, states (Delta, psi_t, psi, psi'); (i, j) is B_{i+1, j+1}."""

_amp3 = sp.sqrt(d3**2 + d4**2)
_amp5 = sp.sqrt(d5**2 + d6**2)
EQ29 = {
    "N0": Printed(N0, K_s * K_T * (R0 - h - d * s(nu) + L_f * c(nu)) / (K_s + c(nu)**2 * K_T),
                  "N_o = K_s K_T [R_o - h - d sin(nu) + L_f cos(nu)] / [K_s + cos^2(nu) K_T]"),
    "omega_r": Printed(omega_r, 2 * sp.pi * V0 / lam, "omega_r = 2 pi V_o / lambda"),
    "d3": Printed(d3, K_s + c(nu)**2 * K_T - (m_f + m_w) * omega_c**2,
                  "d3 = K_s + cos^2(nu) K_T - (m_f + m_w) omega_c^2"),
    "d4": Printed(d4, C_s * omega_c, "d4 = C_s omega_c"),
    "d5": Printed(d5, K_s + c(nu)**2 * K_T - (m_f + m_w) * omega_r**2,
                  "d5 = K_s + cos^2(nu) K_T - (M_f + m_w) omega_r^2"),
    "d6": Printed(d6, C_s * omega_r, "d6 = C_s omega_r"),
    "N1": Printed(N1_amp, m_w * omega_c**2 * sp.sqrt(e1**2 + e2**2) / _amp3,
                  "N1(t) = m_w omega_c^2 sqrt(e1^2 + e2^2) / sqrt(d3^2 + d4^2) cos(-omega_c t - Phi1)"),
    "N2": Printed(N2_amp, K_T * e3 * sp.sqrt(1 - (K_T * c(nu)**2 * d3 / _amp3)**2
                                             + (K_T * c(nu)**2 * d4 / _amp3)**2),
                  "N2(t) = K_T e3 [1 - (K_T cos^2(nu) d3 / sqrt(d3^2 + d4^2))^2 + "
                  "(K_T cos^2(nu) d4 / sqrt(d3^2 + d4^2))^2]^(1/2) cos(-omega_c t - Phi2)"),
    "N3": Printed(N3_amp, K_T * delta_p * sp.sqrt(1 - (K_T * c(nu)**2 * d5 / _amp5)**2
                                                  + (K_T * c(nu)**2 * d6 / _amp5)**2),
                  "N3(t) = K_T delta_p [1 - (K_T cos^2(nu) d5 / sqrt(d5^2 + d6^2))^2 + "
                  "(K_T cos^2(nu) d6 / sqrt(d5^2 + d6^2))^2]^(1/2) cos(omega_r t - Phi3)"),
}
"""Eq. 29, the parts that follow from the model: the static load N_o, the
road frequency, the suspension's dynamic stiffnesses d3-d6 and the
amplitudes of the oscillating loads N1-N3 (the transient N_T, whose d1, d2
are set by initial conditions, and the phases Phi are not compared)."""

# -- Tables 1 and 2: values and units as printed ------------------------------
TABLE1 = {
    "m_f": (0.07, "lb.sec.^2/in."), "m_w": (0.145, "lb.sec.^2/in."),
    "I_YYf": (0.4, "lb.sec.^2 in."), "I_XYf": (0.0, "lb.sec.^2 in."),
    "I_XXw": (6.5, "lb.sec.^2 in."), "I_YYw": (6.5, "lb.sec.^2 in."),
    "I_ZZw": (11.0, "lb.sec.^2 in."),
    "L1": (15.0, "in."), "L2": (15.0, "in."), "e": (0.0, "in."), "R0": (13.5, "in."),
    "K_s": (750.0, "lb./in."), "C_s": (45.0, "lb.sec./in."), "C_D": (0.0, "in.lb.sec."),
    "nu": (27.0, "deg."),
}
"""Table 1 as printed: name -> (value, units)."""

TABLE2 = {
    "K_T": (1350.0, "lbs./in."),
    "C_f": (0.75e-4, "rad./lb."),
    "C_v": (0.33548e-7, "rad."),
    "C1f": (0.0, "sec./rad."),
    "C1v": (-0.86021e-7, "sec./rad.lb."),
    "C1fv": (0.11e-5, "sec.^2/in."),
    "C1vv": (0.12473e-8, "sec.^2/in.lb."),
    "C2f": (0.1, "rad."),
    "C2v": (0.0, "1/lb."),
    "mu1f": (8.9, "in.lb./rad."),
    "mu1v": (0.12129e2, "in./rad."),
    "K1f": (1615.0, "lb./in."),
    "K1v": (-0.10753, "1/in."),
    "CLf": (8.9, "lb.sec./in."),
    "CLv": (0.15914e-2, "sec./in."),
}
"""Table 2 as printed: name -> (value, units)."""
