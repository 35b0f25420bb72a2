"""SymPy symbols shared by the derivation, the paper transcription and the audit.

Names follow design.md (the paper's nomenclature in ASCII).  Every parameter
symbol carries the name of the matching ``wheelshimmy.Parameters`` attribute,
so a generated module's ``PARAM_NAMES`` can be read straight off the symbols.
"""
import sympy as sp
from sympy.physics.mechanics import dynamicsymbols

t = dynamicsymbols._t


def _positive(names):
    return sp.symbols(names, positive=True)


def _real(names):
    return sp.symbols(names, real=True)


# Fork (Table 1, Eq. 2).  I_XXf and I_ZZf are not in Table 1; they enter the
# fork's inertia dyadic and the derivation checks that they drop out.
m_f, I_YYf, L1, L2 = _positive("m_f I_YYf L1 L2")
I_XXf, I_ZZf = _positive("I_XXf I_ZZf")
I_XYf, e = _real("I_XYf e")
d = sp.Symbol("d", real=True)
# Wheel (Table 1, Eq. 3)
m_w, I_XXw, I_YYw, I_ZZw, R0, R_e = _positive("m_w I_XXw I_YYw I_ZZw R0 R_e")
# Suspension and steering
K_s, C_s, C_D, nu = _positive("K_s C_s C_D nu")
# Beyond the paper (issue 12): steering torsional stiffness about the
# steering axis (in lb/rad; 0 in the paper)
K_psi = sp.Symbol("K_psi", nonnegative=True)
# Rolling wheel (spin = rolling): longitudinal slip stiffness (lb per unit
# slip), rolling-resistance coefficient, brake torque on the wheel (in lb)
C_kappa = sp.Symbol("C_kappa", positive=True)
f_r = sp.Symbol("f_r", nonnegative=True)
M_b = sp.Symbol("M_b", real=True)
# Friction-limited tire (lateral_force = friction): friction coefficient
mu = sp.Symbol("mu", positive=True)
# Unilateral contact (contact = unilateral): the load below which the tire
# is the tire at N_min with its transmitted forces faded out (lb)
N_min = sp.Symbol("N_min", positive=True)
# Tire (Eqs. 4 and 22, Table 2)
K_T, C_f, K1f, N_ref = _positive("K_T C_f K1f N_ref")
(C_v, C1f, C1v, C1fv, C1vv, C2f, C2v, mu1f, mu1v, K1v, CLf, CLv) = _real(
    "C_v C1f C1v C1fv C1vv C2f C2v mu1f mu1v K1v CLf CLv")
# Operating point
V0, N0 = _positive("V0 N0")
T, h = _real("T h")
# Irregularities
beta, e1, e2, e3, delta_p = _real("beta e1 e2 e3 delta_p")
lam = sp.Symbol("lam", positive=True)
# Longitudinal
a, F_x = _real("a F_x")
g = sp.Symbol("g", positive=True)

# Generalised coordinates (Kane), generalised speeds, tire states.
psi, eta, theta = dynamicsymbols("psi eta theta")
u_psi, u_eta, u_theta = dynamicsymbols("psi_dot eta_dot theta_dot")
Delta, psi_t = dynamicsymbols("Delta psi_t")

q = [psi, eta, theta]
u = [u_psi, u_eta, u_theta]
# Full state in the order of Eq. 21 / design.md
x = [Delta, psi_t, psi, eta, theta, u_psi, u_eta, u_theta]
STATE_NAMES = ["Delta", "psi_t", "psi", "eta", "theta", "psi_dot", "eta_dot", "theta_dot"]

# Loads kept as symbols so the equations of motion can be compared with the
# printed Eqs. 12-14, which are written in N, F_t and M_t.
N, F_t, M_t = _real("N F_t M_t")

# Every parameter symbol, in the order of the Parameters fields (design.md);
# a generated module's PARAM_NAMES is the sublist it uses.
ALL_PARAMS = [
    m_f, I_YYf, I_XYf, L1, L2, e, m_w, I_XXw, I_YYw, I_ZZw, R0,
    K_s, C_s, C_D, nu,
    K_T, C_f, C_v, C1f, C1v, C1fv, C1vv, C2f, C2v, mu1f, mu1v, K1f, K1v, CLf, CLv, N_ref,
    V0, N0, T, beta, e1, e2, e3, delta_p, lam, a, F_x, g,
    K_psi, C_kappa, f_r, M_b, mu, N_min,
    d, h, R_e,
]
