"""The fork/wheel/tire model of the paper, built with ``sympy.physics.mechanics``.

Frames and points are those of design.md ("Frames, points, signs"), named as
in the paper's Figs. 1-6:

* ``N`` inertial (x forward, y up), ``K`` the caster frame (``N`` about
  ``N.z`` by ``nu``), ``F`` the fork (``K`` about the steering axis ``K.y`` by
  ``psi``), ``Theta`` the spinning wheel (``F`` about the axle ``F.z`` by
  ``theta``), ``W`` the wheel centre plane (``Theta`` about ``Theta.x`` by the
  wobble ``beta``).
* ``S`` sprung-mass point (prescribed), ``B`` top of fork, ``G_f`` fork mass
  centre, ``A`` axle, ``G_w`` wheel mass centre, ``GC`` tire geometric centre,
  ``CP`` contact point.

The loads of the road on the wheel are applied at the material point of the
wheel that coincides with ``CP`` (``CP_w``), so their generalised forces are
those of forces on the rigid wheel.  The tire slip angle (Eq. 10) is measured
from the velocity of the geometric contact point, which travels along the road.

``equations()`` returns Kane's mass matrix and forcing with the loads ``N``,
``F_t``, ``M_t`` kept as symbols (the form of the printed Eqs. 12-14) together
with the kinematic tire relations; ``full_model()`` substitutes the tire laws
(Eqs. 4, 7, 8, 11, 22) and returns ``U(x) x' = f(x, t)`` (Eq. 21).
"""
from dataclasses import dataclass
from functools import lru_cache

import sympy as sp
from sympy.physics.mechanics import (KanesMethod, Point, ReferenceFrame,
                                     RigidBody, inertia)

from .symbols import (C1f, C1fv, C1v, C1vv, C2f, C2v, CLf, CLv, C_D, C_f, C_s,
                      C_v, Delta, F_t, F_x, I_XXf, I_XXw, I_XYf, I_YYf, I_YYw,
                      I_ZZf, I_ZZw, K1f, K1v, K_T, K_s, L1, L2, M_t, N, N_ref,
                      R0, V0, a, beta, d, delta_p, e, e1, e2, e3, eta, g, h,
                      lam, m_f, m_w, mu1f, mu1v, nu, psi, psi_t, q, t, theta,
                      u, u_eta, u_psi, u_theta)

L_f = L1 + L2


@dataclass(frozen=True)
class Geometry:
    """Frames, points and derived kinematic quantities of the model."""
    N: ReferenceFrame
    K: ReferenceFrame
    F: ReferenceFrame
    Theta: ReferenceFrame
    W: ReferenceFrame
    O: Point
    S: Point
    B: Point
    G_f: Point
    A: Point
    G_w: Point
    GC: Point
    CP: Point        # geometric contact point (moves along the road)
    CP_w: Point      # material point of the wheel at CP (where the loads act)
    l: object        # unit vector along line L (Fig. 5)
    n: object        # unit vector of the cornering force, n = l x N.y
    gamma: sp.Expr   # camber angle (Eq. 9, exact)
    delta: sp.Expr   # radial tire deflection (Eq. 5, exact)
    road: sp.Expr    # road height p under the contact point (Eq. 1)
    speed: sp.Expr   # sprung-mass speed V0 + a t


def tire_constants(load, speed):
    """Load- and speed-dependent tire constants, Eq. 22 (pivot N_ref = 3100 lb)."""
    dn = load - N_ref
    return {
        "C": C_f + C_v * dn,
        "C1": C1f + C1v * dn + (C1fv + C1vv * dn) * speed,
        "C2": C2f + C2v * dn,
        "mu1": mu1f + mu1v * dn,
        "K1": K1f + K1v * dn,
        "C_L": CLf + CLv * dn,
    }


@lru_cache(maxsize=None)
def geometry() -> Geometry:
    """Frames and points of design.md with exact kinematics."""
    N_ = ReferenceFrame("N")
    K = N_.orientnew("K", "Axis", (nu, N_.z))
    F = K.orientnew("F", "Axis", (psi, K.y))
    Th = F.orientnew("Theta", "Axis", (theta, F.z))
    W = Th.orientnew("W", "Axis", (beta, Th.x))

    O = Point("O")
    O.set_vel(N_, 0)
    x_S = V0 * t + a * t**2 / 2
    S = O.locatenew("S", x_S * N_.x + h * N_.y)
    B = S.locatenew("B", eta * F.y)
    G_f = B.locatenew("G_f", -L1 * F.y + e * F.x)
    A = B.locatenew("A", -L_f * F.y + d * F.x)
    G_w = A.locatenew("G_w", e1 * W.x + e2 * W.y)
    GC = A.locatenew("GC", e3 * (-sp.cos(nu) * W.x + sp.sin(nu) * W.y))
    for point in (S, B, G_f, A, G_w, GC):
        point.set_vel(N_, point.pos_from(O).dt(N_))

    # Contact point: from GC along the steepest downward direction of the
    # wheel plane to the road, then sideways by Delta along n.
    c = N_.y.dot(W.z)                     # sin(gamma)
    cos_gamma = sp.sqrt(1 - c**2)
    down = -(N_.y - c * W.z) / cos_gamma  # unit, in the wheel plane
    l = N_.y.cross(W.z) / cos_gamma
    n = l.cross(N_.y)
    r_GC = GC.pos_from(O)
    y_GC = r_GC.dot(N_.y)
    # The road height is taken at the contact point found on the reference
    # plane y = 0; the exact point differs by p * down.x / cos_gamma, of
    # order delta_p * psi**2 (design.md).
    x_road = r_GC.dot(N_.x) + (y_GC / cos_gamma) * down.dot(N_.x) + Delta * n.dot(N_.x)
    road = delta_p * sp.cos(2 * sp.pi * x_road / lam)
    rho = (y_GC - road) / cos_gamma
    CP = GC.locatenew("CP", rho * down + Delta * n)
    CP.set_vel(N_, CP.pos_from(O).dt(N_))
    CP_w = G_w.locatenew("CP_w", CP.pos_from(G_w))
    CP_w.v2pt_theory(G_w, N_, W)

    return Geometry(N=N_, K=K, F=F, Theta=Th, W=W, O=O, S=S, B=B, G_f=G_f, A=A,
                    G_w=G_w, GC=GC, CP=CP, CP_w=CP_w, l=l, n=n,
                    gamma=sp.asin(c), delta=R0 - rho, road=road,
                    speed=V0 + a * t)


def bodies(geo: Geometry):
    """Fork (inertia of Eq. 2 in F) and wheel (Eq. 3 in W) as rigid bodies."""
    fork = RigidBody("fork", geo.G_f, geo.F, m_f,
                     (inertia(geo.F, I_XXf, I_YYf, I_ZZf, I_XYf, 0, 0), geo.G_f))
    wheel = RigidBody("wheel", geo.G_w, geo.W, m_w,
                      (inertia(geo.W, I_XXw, I_YYw, I_ZZw), geo.G_w))
    return fork, wheel


def conservative_loads(geo: Geometry):
    """Gravity and the suspension spring (they have a potential)."""
    return [
        (geo.G_f, -m_f * g * geo.N.y),
        (geo.G_w, -m_w * g * geo.N.y),
        (geo.B, -K_s * eta * geo.F.y),
    ]


def dissipative_and_road_loads(geo: Geometry):
    """Dampers and the road's loads at CP (design.md), loads kept as symbols."""
    return [
        (geo.B, -C_s * eta.diff(t) * geo.F.y),
        (geo.F, -C_D * psi.diff(t) * geo.F.y),
        (geo.CP_w, N * geo.N.y + F_t * geo.n + F_x * geo.l),
        (geo.W, M_t * geo.N.y),
    ]


def potential_energy(geo: Geometry):
    """Potential of ``conservative_loads`` (gravity and suspension spring)."""
    return (m_f * g * geo.G_f.pos_from(geo.O).dot(geo.N.y)
            + m_w * g * geo.G_w.pos_from(geo.O).dot(geo.N.y)
            + K_s * eta**2 / 2)


def kinematic_equations():
    return [qi.diff(t) - ui for qi, ui in zip(q, u)]


@dataclass(frozen=True)
class Equations:
    """Kane's equations M(q, t) u' = forcing(q, u, Delta, N, F_t, M_t, t)
    and the kinematic tire relations."""
    mass_matrix: sp.Matrix   # 3 x 3, in u' = (psi'', eta'', theta'')
    forcing: sp.Matrix       # 3 x 1, loads N, F_t, M_t as symbols
    Delta_dot: sp.Expr       # Eq. 10 solved exactly for Delta' (Eq. 18)
    gamma: sp.Expr
    delta: sp.Expr
    road: sp.Expr
    speed: sp.Expr


def _qdot_to_u(expr):
    return expr.subs({qi.diff(t): ui for qi, ui in zip(q, u)})


@lru_cache(maxsize=None)
def equations() -> Equations:
    """Kane's method for psi, eta, theta with the loads as symbols."""
    geo = geometry()
    kane = KanesMethod(geo.N, q_ind=q, u_ind=u, kd_eqs=kinematic_equations())
    loads = conservative_loads(geo) + dissipative_and_road_loads(geo)
    kane.kanes_equations(list(bodies(geo)), _qdot_to_u_loads(loads))
    mass = kane.mass_matrix
    forcing = kane.forcing
    for sym in (I_XXf, I_ZZf, I_XYf):
        assert not (mass.has(sym) or forcing.has(sym)), sym
    return Equations(mass_matrix=mass, forcing=forcing,
                     Delta_dot=_slip_kinematics(geo), gamma=_qdot_to_u(geo.gamma),
                     delta=geo.delta, road=geo.road, speed=geo.speed)


def _qdot_to_u_loads(loads):
    out = []
    for where, what in loads:
        out.append((where, what.subs({qi.diff(t): ui for qi, ui in zip(q, u)})))
    return out


def _slip_kinematics(geo: Geometry):
    """Delta' from the slip-angle definition (Eq. 10), exactly.

    The slip angle psi_t is the angle from the direction L of the wheel to the
    velocity of the contact point, positive towards -n:
    tan(psi_t) = -(V_CP . n) / (V_CP . l).  Both projections are linear in
    Delta', so the relation is solved for Delta' (the exact form of Eq. 18).
    """
    v = _qdot_to_u(geo.CP.vel(geo.N).to_matrix(geo.N))
    dd = sp.Symbol("Delta_dot_")
    v = v.subs(Delta.diff(t), dd)
    v_n = (v.T * geo.n.to_matrix(geo.N))[0]
    v_l = (v.T * geo.l.to_matrix(geo.N))[0]
    # v_n + tan(psi_t) v_l = 0 is linear in Delta'
    k = sp.diff(v_n, dd) + sp.tan(psi_t) * sp.diff(v_l, dd)
    rest = v_n.subs(dd, 0) + sp.tan(psi_t) * v_l.subs(dd, 0)
    return -rest / k


LATERAL = (psi, u_psi, beta, Delta, psi_t, F_t, M_t)
"""Quantities that change sign under the mirror z -> -z (odd in the lateral
motion).  The psi equation is odd in them, the eta and theta equations even."""


def tire_loads(eq: Equations):
    """The tire laws: N = K_T delta (Eq. 4), F_t = K1 Delta + C_L Delta'
    (Eq. 11), M_t = mu1 psi_t (Eq. 8), and psi_t' from equating Eqs. 7 and 11
    (the exact form of Eq. 20), with the constants of Eq. 22 at the actual
    load and speed."""
    load = K_T * eq.delta
    tc = tire_constants(load, eq.speed)
    F_tire = tc["K1"] * Delta + tc["C_L"] * eq.Delta_dot
    psi_t_dot = (tc["C"] * F_tire - psi_t + tc["C2"] * eq.gamma) / tc["C1"]
    return {N: load, F_t: F_tire, M_t: tc["mu1"] * psi_t}, psi_t_dot


@dataclass(frozen=True)
class FullModel:
    """U(x) x' = f(x, t), Eq. 21, with x = (Delta, psi_t, psi, eta, theta,
    psi', eta', theta'): the explicit first-order part ``explicit`` (Delta',
    psi_t', q') and Kane's mass matrix and forcing for u'."""
    explicit: sp.Matrix      # 5 x 1
    mass_matrix: sp.Matrix   # 3 x 3
    forcing: sp.Matrix       # 3 x 1
    outputs: dict            # named auxiliary quantities (N, F_t, M_t, ...)


@lru_cache(maxsize=None)
def full_model() -> FullModel:
    eq = equations()
    loads, psi_t_dot = tire_loads(eq)
    explicit = sp.Matrix([eq.Delta_dot, psi_t_dot] + list(u))
    outputs = {"N": loads[N], "F_t": loads[F_t], "M_t": loads[M_t],
               "gamma": eq.gamma, "delta": eq.delta, "road": eq.road}
    return FullModel(explicit=explicit, mass_matrix=eq.mass_matrix,
                     forcing=eq.forcing.subs(loads), outputs=outputs)


def lateral_orders(expr, order):
    """The part of ``expr`` of degree ``order`` (0 or 1) in the LATERAL
    quantities: expr(eps * lateral) expanded about eps = 0."""
    eps = sp.Symbol("eps_")
    scaled = expr.subs({v: eps * v for v in LATERAL}, simultaneous=True)
    if order == 0:
        return scaled.subs(eps, 0)
    return sp.diff(scaled, eps).subs(eps, 0)
