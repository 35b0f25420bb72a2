"""Toy system for the code-generator tests: a double pendulum on a cart.

Built with sympy.physics.mechanics like the real model: one first-order
"actuator" state z that drives the cart, the three Kane coordinates q and
speeds u, time-dependent forcing, and a few nonlinear laws (Abs, sqrt) so
the printer and the analytic Jacobian meet more than polynomials.
State x = [z, q1, q2, q3, u1, u2, u3]: 4 explicit rows, a 3 x 3 mass block.
"""
import sympy as sp
from sympy.physics import mechanics as me

t = me.dynamicsymbols._t
q1, q2, q3 = me.dynamicsymbols("q1 q2 q3")
u1, u2, u3 = me.dynamicsymbols("u1 u2 u3")
z = me.dynamicsymbols("z")
m_c, m1, m2, l1, l2, g, k, k3, c, c_d, tau, b, A, w, I1 = sp.symbols(
    "m_c m1 m2 l1 l2 g k k3 c c_d tau b A w I1", positive=True)
x = [z, q1, q2, q3, u1, u2, u3]
p = [m_c, m1, m2, l1, l2, g, k, k3, c, c_d, tau, b, A, w, I1]
STATE_NAMES = tuple(str(s.func) for s in x)
PARAM_NAMES = tuple(s.name for s in p)


def build():
    """(explicit g, mass matrix M, forcing f) of x' = [g; M^-1 f]."""
    N = me.ReferenceFrame("N")
    O = me.Point("O")
    O.set_vel(N, 0)
    P1 = me.ReferenceFrame("P1")
    P1.orient_axis(N, N.z, q2)
    P2 = me.ReferenceFrame("P2")
    P2.orient_axis(P1, P1.z, q3)
    P1.set_ang_vel(N, u2 * N.z)
    P2.set_ang_vel(N, (u2 + u3) * N.z)
    C = O.locatenew("C", q1 * N.x)
    C.set_vel(N, u1 * N.x)
    B1 = C.locatenew("B1", -l1 * P1.y)
    B1.v2pt_theory(C, N, P1)
    B2 = B1.locatenew("B2", -l2 * P2.y)
    B2.v2pt_theory(B1, N, P2)
    cart = me.Particle("cart", C, m_c)
    rod1 = me.RigidBody("rod1", B1, P1, m1, (me.inertia(P1, 0, 0, I1), B1))
    bob2 = me.Particle("bob2", B2, m2)
    drive = z + A * sp.sin(w * t)
    spring = -k * q1 - k3 * q1 * sp.Abs(q1) - c * u1 - c_d * u1 * sp.sqrt(1 + u1**2)
    loads = [
        (C, (drive + spring - m_c * g * 0) * N.x),
        (B1, -m1 * g * N.y),
        (B2, -m2 * g * N.y),
        (P1, -c * u2 * N.z),
        (P2, -c * u3 * N.z),
    ]
    kane = me.KanesMethod(N, q_ind=[q1, q2, q3], u_ind=[u1, u2, u3],
                          kd_eqs=[q1.diff(t) - u1, q2.diff(t) - u2, q3.diff(t) - u3])
    kane.kanes_equations([cart, rod1, bob2], loads)
    explicit = [(-z + b * sp.cos(q2) * u2) / tau + A * sp.cos(w * t), u1, u2, u3]
    return explicit, kane.mass_matrix, kane.forcing


def render():
    """The whole generated module for the toy system, as text."""
    from derivation import codegen
    explicit, M, f = build()
    functions = codegen.render_linear_solve_functions(
        t=t, x=x, p=p, explicit=explicit, mass_matrix=M, forcing=f)
    return codegen.render_module("Toy double pendulum on a cart (test fixture).",
                                 {"STATE_NAMES": STATE_NAMES, "PARAM_NAMES": PARAM_NAMES},
                                 functions, "0" * 64)
