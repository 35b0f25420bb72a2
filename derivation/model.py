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
with the kinematic tire relations; ``full_model(spec)`` substitutes the tire
laws of the variant ``spec`` (``variants.ModelSpec``; the paper's: Eqs. 4, 7,
8, 11, 22) and returns ``U(x) x' = f(x, t)`` (Eq. 21).

Beyond the paper, every variant has a steering torsional stiffness
``K_psi`` (in lb/rad, 0 in the paper): the torque ``-K_psi psi F.y`` of the
sprung mass on the fork, about the steering axis, beside the damper's
``-C_D psi' F.y``.
"""
import dataclasses
from dataclasses import dataclass
from functools import lru_cache

import sympy as sp
from sympy.physics.mechanics import (KanesMethod, Point, ReferenceFrame,
                                     RigidBody, inertia)

from . import variants
from .symbols import (C1f, C1fv, C1v, C1vv, C2f, C2v, CLf, CLv, C_D, C_f, C_s,
                      C_v, Delta, F_t, F_x, I_XXf, I_XXw, I_XYf, I_YYf, I_YYw,
                      I_ZZf, I_ZZw, K1f, K1v, K_psi, K_T, K_s, L1, L2, M_b, M_t, N, N0,
                      N_ref, R0, R_e, V0, a, beta, C_kappa, d, delta_p, e, e1, e2, e3,
                      eta, f_r, g, h, mu, N_min,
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
    down: object     # unit vector from GC towards the road, in the wheel plane
    rho: sp.Expr     # distance from GC to the road point (loaded radius, R0 - delta)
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
                    G_w=G_w, GC=GC, CP=CP, CP_w=CP_w, l=l, n=n, down=down, rho=rho,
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
    """Gravity, the suspension spring and the steering torsional spring
    K_psi (beyond the paper) — they have a potential."""
    return [
        (geo.G_f, -m_f * g * geo.N.y),
        (geo.G_w, -m_w * g * geo.N.y),
        (geo.B, -K_s * eta * geo.F.y),
        (geo.F, -K_psi * psi * geo.F.y),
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
    """Potential of ``conservative_loads`` (gravity, suspension and steering springs)."""
    return (m_f * g * geo.G_f.pos_from(geo.O).dot(geo.N.y)
            + m_w * g * geo.G_w.pos_from(geo.O).dot(geo.N.y)
            + K_s * eta**2 / 2 + K_psi * psi**2 / 2)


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


def equations(spec: variants.ModelSpec = variants.PAPER) -> Equations:
    """Kane's method for psi, eta, theta with the loads as symbols.

    Only the spin option changes the mechanics (the others change the laws
    substituted for the load symbols): spin = rolling adds ``rolling_loads``,
    whose generalised active forces (``generalised_forces``, formed from the
    partial velocities as Kane's method forms them) are added to the paper's
    forcing; the mass matrix and every other load are the paper's."""
    return _equations(spec.spin)


@lru_cache(maxsize=None)
def _equations(spin) -> Equations:
    if spin == "rolling":
        base = _equations("free")
        extra = generalised_forces(geometry(), rolling_loads(geometry()))
        return dataclasses.replace(base, forcing=base.forcing + extra)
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


def rolling_loads(geo: Geometry):
    """spin = rolling: the loads a rolling wheel adds to the paper's.

    * The brake torque ``M_b`` on the wheel about the axle F.z (> 0 brakes a
      wheel rolling forward, theta' < 0) and its reaction ``-M_b F.z`` on the fork.
    * Rolling resistance: the normal load acts a distance f_r rho ahead of the
      contact point along l (the pressure distribution of a rolling tire is
      not symmetric), a torque f_r rho N n on the wheel that opposes the
      spin of a wheel rolling forward.  In steady rolling the slip force
      balances it, F_x = -f_r N: the rolling resistance -f_r N along l.
    The longitudinal force F_x at the contact point is the slip law of
    ``longitudinal_slip`` (``full_model``)."""
    return [
        (geo.W, M_b * geo.F.z + f_r * geo.rho * N * geo.n),
        (geo.F, -M_b * geo.F.z),
    ]


def generalised_forces(geo: Geometry, loads):
    """Generalised active forces of ``loads`` ((point, force) or (frame,
    torque)): sum over loads of load . d(velocity)/d(u_i), with the velocity
    of the point (of the body the point belongs to) or the angular velocity
    of the frame in N, q' replaced by u (Kane's F_r)."""
    Q = sp.zeros(3, 1)
    for where, what in loads:
        moving = where.ang_vel_in(geo.N) if isinstance(where, ReferenceFrame) else where.vel(geo.N)
        v = _qdot_to_u(moving.to_matrix(geo.N))
        f = _qdot_to_u(what.to_matrix(geo.N))
        for i, ui in enumerate(u):
            Q[i] += (f.T * v.diff(ui))[0]
    return Q


def longitudinal_slip(geo: Geometry):
    """spin = rolling: the longitudinal slip kappa (slip ratio, > 0 braking).

    kappa = (v_P . l) / (v_A . l), with P the material point of the wheel at
    the effective rolling radius R_e below the tire centre GC in the wheel
    plane (P = GC + R_e down) and v_A the axle's velocity: the speed at which
    the tread at P slides forward along l over the ground, per unit ground
    speed.  For the upright wheel kappa = 1 + theta' R_e / V, zero
    at the free-rolling spin theta' = -V/R_e of Eq. 23.  Valid for forward
    rolling (v_A . l > 0)."""
    v_P = geo.GC.vel(geo.N) + geo.W.ang_vel_in(geo.N).cross(R_e * geo.down)
    return _qdot_to_u(v_P.dot(geo.l)) / _qdot_to_u(geo.A.vel(geo.N).dot(geo.l))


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


def tire_loads(eq: Equations, load=None):
    """The tire laws: N = K_T delta (Eq. 4), F_t = K1 Delta + C_L Delta'
    (Eq. 11), M_t = mu1 psi_t (Eq. 8), and psi_t' from equating Eqs. 7 and 11
    (the exact form of Eq. 20), with the constants of Eq. 22 at the load
    ``load`` (default the actual load K_T delta) and the actual speed."""
    load = K_T * eq.delta if load is None else load
    tc = tire_constants(load, eq.speed)
    F_tire = tc["K1"] * Delta + tc["C_L"] * eq.Delta_dot
    psi_t_dot = (tc["C"] * F_tire - psi_t + tc["C2"] * eq.gamma) / tc["C1"]
    return {N: load, F_t: F_tire, M_t: tc["mu1"] * psi_t}, psi_t_dot


def linear_tire_law(eq: Equations, load):
    """lateral_force = linear: ``tire_loads`` at the load ``load`` with the
    no-slip patch of Eq. 10 (Delta' of Eq. 18), as (loads, Delta', psi_t')."""
    loads, psi_t_dot = tire_loads(eq, load)
    return loads, eq.Delta_dot, psi_t_dot


def friction_limited_tire_loads(eq: Equations, load=None):
    """lateral_force = friction: the paper's tire whose patch slides when the
    cornering force reaches the friction limit mu N.

    A single-contact-point transient tire with sliding of the contact point,
    in the manner of Pacejka (Tire and Vehicle Dynamics, 3rd ed., 2012,
    Sec. 7.2: the carcass spring and damper carry the force the contact point
    transmits, and the contact point slides once that force is limited by
    friction; cf. the brush model with sliding, Sec. 3.2, and Besselink's
    saturating relaxation, 2000):

    * the force the paper's no-slip patch would carry, F_lin = K1 Delta +
      C_L Delta'_0 (Eq. 11 with Delta'_0 of Eq. 10, the exact Eq. 18), is
      limited smoothly by friction: F_t = mu N tanh(F_lin / (mu N)), so
      |F_t| < mu N at every instant;
    * the patch slides: Eq. 10 is relaxed by a sliding velocity
      v_s = (mu N / C_L) (r - tanh r), r = F_lin / (mu N) (odd, smooth,
      of order r^3), Delta' = Delta'_0 - v_s, which is exactly the rate for
      which the carcass law (Eq. 11) carries F_t: K1 Delta + C_L Delta' = F_t.
      So Delta relaxes towards +-mu N / K1 when the force saturates: the
      tire states stay bounded (|K1 Delta| <= mu N once inside), and psi_t
      follows Eq. 7 with the limited F_t;
    * the aligning torque is limited with the same smooth law:
      M_t = M_max tanh(mu1 psi_t / M_max), M_max = mu N mu1 C, the
      friction-limited force times the pneumatic trail mu1 C of the paper's
      tire at small slip (Eqs. 7, 8): |M_t| < mu N mu1 C.

    For |F_t| <= 1e-3 mu N (and |M_t| <= 1e-3 M_max) every law is the
    paper's to 3.4e-7 relative (tanh r = r (1 - r^2/3 + ...)); all are C^inf
    while N > 0 and C_L > 0 (the sliding rate is set by the carcass damper).
    The load N (of the friction limit and Eq. 22) is ``load``, default the
    actual K_T delta.  Returns (loads, Delta', psi_t')."""
    load = K_T * eq.delta if load is None else load
    tc = tire_constants(load, eq.speed)
    limit = mu * load
    F_lin = tc["K1"] * Delta + tc["C_L"] * eq.Delta_dot
    F_tire = limit * sp.tanh(F_lin / limit)
    Delta_dot = (F_tire - tc["K1"] * Delta) / tc["C_L"]
    psi_t_dot = (tc["C"] * F_tire - psi_t + tc["C2"] * eq.gamma) / tc["C1"]
    M_max = limit * tc["mu1"] * tc["C"]
    return ({N: load, F_t: F_tire, M_t: M_max * sp.tanh(tc["mu1"] * psi_t / M_max)},
            Delta_dot, psi_t_dot)


def light_load_tire_loads(eq: Equations, law, phase=None):
    """contact = unilateral, in contact (delta > 0): the tire law ``law``
    (``linear_tire_law`` or ``friction_limited_tire_loads``: (eq, load) ->
    (loads, Delta', psi_t')) with a light-load range below the load N_min.

    Eq. 22 is a linear fit over the loads of Table 2; extrapolated to small
    loads its constants change sign (for the paper's tire mu1 = 0 at
    2366 lb, C1 = 0 at 2187 lb at 2000 in/s), so the paper's law cannot be
    followed down to lift-off.  Below N_min the tire is the tire at N_min
    whose transmitted loads fade out in proportion to the load:

    * N > N_min (phase ``contact``): the law at the actual load N = K_T delta
      (the paper's);
    * 0 < N <= N_min (phase ``light``), with the fade s = N / N_min and
      Eq. 22 at N_c = N_min:
      F_t = s F_c and M_t = s M_c, (F_c, M_c) the loads of the tire at N_min
      (for the linear law F_c = K1 Delta + C_L Delta'_0 with the no-slip
      Delta'_0 of Eq. 18, M_c = mu1 psi_t); the patch slides so that the
      carcass (Eq. 11) carries the force it transmits,
      K1 Delta + C_L Delta' = F_t, i.e. Delta' = Delta'_0 - (1 - s) F_c / C_L
      (the sliding patch of ``friction_limited_tire_loads``); and the slip
      angle lags the transmitted force, Eq. 7: C1 psi_t' = C F_t - psi_t + C2 gamma.

    The cornering stiffness of the faded tire, s K1 ..., is proportional to
    the load at small loads, as in the Magic Formula's
    K_y = p_Ky1 F_z0 sin(p_Ky4 arctan(F_z / (p_Ky2 F_z0))) (Pacejka, Tire and
    Vehicle Dynamics, 3rd ed., 2012, Ch. 4), which vanishes linearly with F_z.
    Both branches agree at N = N_min (s = 1), so the right-hand side is
    continuous (C^0: a kink at N_min, the phase event ``load`` of
    ``full_model``, where the integrator restarts); as N -> 0 the loads go
    to 0 and the rates to the airborne law (``airborne_tire_rates``, Eq. 22
    at N_min), so it is continuous across lift-off and touchdown too.
    N_min > 0; a tiny N_min keeps the law of ``law`` down to lift-off (for a
    tire whose constants stay > 0 at small loads).

    ``phase`` ``"contact"`` or ``"light"`` returns that branch alone (smooth
    in the state: the kernels of one phase); None a Piecewise in N > N_min.
    Returns (loads, Delta', psi_t', N_c, s) with N_c = max(N, N_min) the load
    at which Eq. 22 is taken and s = N / max(N, N_min)."""
    load = K_T * eq.delta
    loads, Delta_dot, psi_t_dot = law(eq, load)
    tire, _, _ = law(eq, N_min)
    tc = tire_constants(N_min, eq.speed)
    fade = load / N_min
    F_light = fade * tire[F_t]
    light = {F_t: F_light, M_t: fade * tire[M_t]}
    Delta_light = (F_light - tc["K1"] * Delta) / tc["C_L"]
    psi_t_light = (tc["C"] * F_light - psi_t + tc["C2"] * eq.gamma) / tc["C1"]

    def pick(heavy, light_):
        if phase is None:
            return sp.Piecewise((heavy, load > N_min), (light_, True))
        return {"contact": heavy, "light": light_}[phase]

    return ({N: load, **{k: pick(loads[k], v) for k, v in light.items()}},
            pick(Delta_dot, Delta_light), pick(psi_t_dot, psi_t_light),
            pick(load, N_min), pick(sp.S.One, fade))


def airborne_tire_rates(eq: Equations):
    """The tire states while the tire is off the ground (contact = unilateral,
    delta <= 0), where N = F_t = M_t = 0.

    * The patch deflection relaxes with no cornering force: Eq. 11 with
      F_t = 0, K1 Delta + C_L Delta' = 0, so Delta' = -(K1/C_L) Delta.
    * The slip angle follows the tire's lag law, Eq. 7 (the relation whose
      exact form is Eq. 20) with F_t = 0: C1 psi_t' = C2 gamma - psi_t, so it
      relaxes to the camber part C2 gamma.

    The constants of Eq. 22 are taken at the load N_min (and the actual
    speed): those of the light-load tire (``light_load_tire_loads``), whose
    rates tend to these as N -> 0, so the right-hand side is continuous at
    lift-off and touchdown.  At N = 0 they would lie far outside the load
    range of Table 2 (there C1 < 0 above about 100 in/s), which would make
    the relaxation unstable.  Returns (Delta', psi_t')."""
    tc = tire_constants(N_min, eq.speed)
    return -tc["K1"] / tc["C_L"] * Delta, (tc["C2"] * eq.gamma - psi_t) / tc["C1"]


@dataclass(frozen=True)
class FullModel:
    """U(x) x' = f(x, t), Eq. 21, with x = (Delta, psi_t, psi, eta, theta,
    psi', eta', theta'): the explicit first-order part ``explicit`` (Delta',
    psi_t', q') and Kane's mass matrix and forcing for u'."""
    explicit: sp.Matrix      # 5 x 1
    mass_matrix: sp.Matrix   # 3 x 3
    forcing: sp.Matrix       # 3 x 1
    outputs: dict            # named auxiliary quantities (N, F_t, M_t, ...)
    events: dict             # named event functions (zero at a phase change); may be empty


PHASES = {"contact": (1, 1), "light": (1, -1), "airborne": (-1, 0)}
"""The phases of contact = unilateral, each as the signs of the phase events
(delta, load) of ``full_model`` in it (+1: the event value > 0, -1: <= 0,
0: either): in contact N = K_T delta > N_min (the paper's law), light load
0 < N <= N_min (``light_load_tire_loads``), airborne delta <= 0
(``airborne_tire_rates``).  The patterns cover every sign combination
once."""


EVENT_KINDS = {"delta": ("lift-off", "touchdown"), "load": ("light load", "full load")}
"""What a downward and an upward zero of each phase event means: the tire
leaves the ground / lands; N falls below N_min (the light-load law begins) /
rises above it (the paper's law resumes)."""


def phases(spec: variants.ModelSpec) -> dict:
    """The phases of the variant ``spec`` (name -> sign pattern over its
    events, `PHASES`), in the order of ``full_model(spec).events``' phases;
    empty for a variant without phases.  Needs no derivation."""
    return dict(PHASES) if spec.contact == "unilateral" else {}


def _in_contact(contact, airborne, delta, phase=None):
    """``contact`` where the tire is compressed (delta > 0), else ``airborne``;
    in a given ``phase`` its branch alone."""
    if phase is None:
        return sp.Piecewise((contact, delta > 0), (airborne, True))
    return airborne if phase == "airborne" else contact


@lru_cache(maxsize=None)
def full_model(spec: variants.ModelSpec = variants.PAPER, phase: str | None = None) -> FullModel:
    """Eq. 21 of the variant ``spec``.

    contact = unilateral: three phases (`PHASES`), told apart by the signs
    of the event functions ``delta`` (in, the tire deflection: zero at
    lift-off and touchdown) and ``load`` = K_T delta - N_min (lb: zero where
    the light-load range begins): in contact (N > N_min) the paper's law,
    light load (0 < N <= N_min) the law of ``light_load_tire_loads``,
    airborne (delta <= 0) N = F_t = M_t = 0 and ``airborne_tire_rates``.  So
    N = K_T max(delta, 0).  ``phase`` (a name of `PHASES`) gives the
    equations of that phase alone, smooth in the state and derived by the
    same Kane's method (the kernels an integrator that owns the phase
    calls); None picks the phase from the state, by a Piecewise in delta and
    N.  The right-hand side is continuous across the phase boundaries and
    smooth inside each phase.  The output N_c is the load at which Eq. 22 is
    taken (max(N, N_min) in contact, N_min airborne).  The longitudinal
    force F_x at the contact point (prescribed, or the slip force of spin =
    rolling) fades with the cornering force below N_min and vanishes
    airborne.

    spin = rolling: F_x = -C_kappa kappa (``longitudinal_slip``) instead of
    the prescribed F_x, with the loads of ``rolling_loads``; outputs add F_x
    and kappa.

    lateral_force = friction: ``friction_limited_tire_loads``.
    """
    if phase is not None and phase not in phases(spec):
        raise ValueError(f"model {spec.name} has no phase {phase!r}"
                         + (f": one of {', '.join(phases(spec))}" if phases(spec) else ""))
    eq = equations(spec)
    law = friction_limited_tire_loads if spec.lateral_force == "friction" else linear_tire_law
    events = {}
    extra_outputs = {}
    if spec.contact == "unilateral":
        branch = phase if phase in ("contact", "light") else None
        loads, Delta_dot, psi_t_dot, load_c, fade = light_load_tire_loads(eq, law, branch)
    else:
        loads, Delta_dot, psi_t_dot = law(eq, K_T * eq.delta)
    if spec.spin == "rolling":
        loads[F_x] = -C_kappa * longitudinal_slip(geometry())
    if spec.contact == "unilateral":
        loads[F_x] = fade * loads.get(F_x, F_x)
        Delta_air, psi_t_air = airborne_tire_rates(eq)
        loads = {k: _in_contact(v, 0, eq.delta, phase) for k, v in loads.items()}
        Delta_dot = _in_contact(Delta_dot, Delta_air, eq.delta, phase)
        psi_t_dot = _in_contact(psi_t_dot, psi_t_air, eq.delta, phase)
        events["delta"] = eq.delta
        events["load"] = K_T * eq.delta - N_min
    if spec.spin == "rolling":
        extra_outputs = {"F_x": loads[F_x], "kappa": longitudinal_slip(geometry())}
    if spec.contact == "unilateral":
        extra_outputs["N_c"] = _in_contact(load_c, N_min, eq.delta, phase)
    explicit = sp.Matrix([Delta_dot, psi_t_dot] + list(u))
    outputs = {"N": loads[N], "F_t": loads[F_t], "M_t": loads[M_t],
               "gamma": eq.gamma, "delta": eq.delta, "road": eq.road, **extra_outputs}
    return FullModel(explicit=explicit, mass_matrix=eq.mass_matrix,
                     forcing=_substitute_loads(eq.forcing, loads), outputs=outputs, events=events)


def _substitute_loads(expr, loads):
    """``expr`` with each load symbol replaced by its law, all at once.

    ``xreplace``, not ``subs``: the keys are symbols, so the two give the
    same expression, but ``subs`` compares every rebuilt subtree with the
    old one and took 400 of the 600 s of the unilateral derivation.  A law
    may hold its own symbol (F_x -> fade F_x) but no other load's, which
    would make the result depend on the order of substitution."""
    loads = {key: sp.sympify(value) for key, value in loads.items()}
    for key, value in loads.items():
        others = value.free_symbols & (set(loads) - {key})
        if others:
            raise ValueError(f"the law of {key} holds the loads {sorted(map(str, others))}")
    return expr.xreplace(loads)


def lateral_orders(expr, order):
    """The part of ``expr`` of degree ``order`` (0 or 1) in the LATERAL
    quantities: expr(eps * lateral) expanded about eps = 0."""
    eps = sp.Symbol("eps_")
    scale = {v: eps * v for v in LATERAL}
    # xreplace where it means the same: without derivatives it is the
    # simultaneous substitution, and much faster than subs (see
    # _substitute_loads); a derivative (u' in the audit's residuals) needs
    # subs, which carries the substitution through it.
    if expr.atoms(sp.Derivative):
        scaled = expr.subs(scale, simultaneous=True)
    else:
        scaled = expr.xreplace(scale)
    if order == 0:
        return scaled.xreplace({eps: sp.S.Zero})
    return sp.diff(scaled, eps).xreplace({eps: sp.S.Zero})
