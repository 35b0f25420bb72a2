"""A second, independent route to the mechanics: Lagrange's equations.

Kane's method (``model.equations``) builds the generalised inertia and
active forces from partial velocities.  Here the same frames and points
(``model.geometry``) are used only for *positions and orientations*; the rest
is done from scratch:

* velocities are the time derivatives of the position components in ``N``
  (no ``Point.vel``), angular velocities come from the direction cosine
  matrices, skew(w_B) = C^T C' with C = N.dcm(B) (no ``ang_vel_in``);
* the kinetic energy of fork and wheel, T = sum 1/2 m v.v + 1/2 w.I.w with
  the inertia matrices of Eqs. 2 and 3 in the body frames;
* the potential energy of gravity, the suspension spring and the steering
  torsional spring K_psi, V;
* the mass matrix as the Hessian of T in the generalised speeds, and the
  inertial + conservative part of Lagrange's equations,
  E = d/dt dT/dq' - dT/dq + dV/dq, with the total time derivative taken along
  the motion including the explicit time of the prescribed sprung-mass motion
  r_S = (V0 t + a t^2/2) N.x + h N.y (a rheonomic system).

With the nonconservative loads removed (dampers and road loads:
``NONCONSERVATIVE``), Kane's equations read M u' - forcing = E.  Those loads
(``model.dissipative_and_road_loads``) are checked separately: their
generalised forces by virtual power (``nonconservative_forces``, material
point velocities v_G + w x r, again from positions and the DCMs) added to
Lagrange's forcing give Kane's full forcing.  Everything
here is in plain symbols: ``Q`` (psi, eta, theta), ``U`` (their rates) and
``A`` (their second derivatives), the time ``t`` and the parameter symbols.
"""
from dataclasses import dataclass
from functools import lru_cache

import sympy as sp
from sympy.physics.mechanics import LagrangesMethod

from . import model
from .linearise import trig_reduce
from .symbols import (C_D, C_s, F_t, F_x, I_XXf, I_XXw, I_XYf, I_YYf, I_YYw, I_ZZf,
                      I_ZZw, K_psi, K_s, M_t, N, Delta, beta, eta, g, m_f, m_w, nu, psi, q, t, theta, u)

Q = sp.symbols("psi_q eta_q theta_q", real=True)
U = sp.symbols("psi_u eta_u theta_u", real=True)
A = sp.symbols("psi_a eta_a theta_a", real=True)
DELTA = sp.Symbol("Delta_q", real=True)

NONCONSERVATIVE = {N: 0, F_t: 0, M_t: 0, F_x: 0, C_s: 0, C_D: 0}
"""Setting these to zero leaves only gravity and the suspension spring."""

FORK_INERTIA = sp.Matrix([[I_XXf, I_XYf, 0], [I_XYf, I_YYf, 0], [0, 0, I_ZZf]])
"""Eq. 2 in F (the entries of sympy's ``inertia(F, ixx, iyy, izz, ixy)``)."""
WHEEL_INERTIA = sp.diag(I_XXw, I_YYw, I_ZZw)
"""Eq. 3 in W."""


def to_plain(expr):
    """Replace q''(t), q'(t), u'(t), u(t), q(t), Delta(t) by the plain symbols
    A, U, Q, DELTA."""
    expr = sp.sympify(expr)
    second = {qi.diff(t, 2): ai for qi, ai in zip(q, A)}
    first = {qi.diff(t): ui for qi, ui in zip(q, U)}
    first.update({ui.diff(t): ai for ui, ai in zip(u, A)})
    values = {qi: Qi for qi, Qi in zip(q, Q)}
    values[Delta] = DELTA
    values.update({ui: Ui for ui, Ui in zip(u, U)})
    return expr.xreplace(second).xreplace(first).xreplace(values)


def _components(vector, frame):
    return sp.Matrix([vector.dot(axis) for axis in (frame.x, frame.y, frame.z)])


def body_angular_velocity(body, frame):
    """w of ``body`` in ``frame``, in body components, from C^T C'."""
    C = frame.dcm(body)           # columns: the body's axes in frame components
    angles = (psi, theta, beta, nu)
    Omega = (C.T * C.diff(t)).applyfunc(lambda e: trig_reduce(sp.expand(e), angles))
    return sp.Matrix([Omega[2, 1], Omega[0, 2], Omega[1, 0]])


def kinetic_energy(geo=None):
    """T of fork and wheel in q(t), q'(t), t (Koenig: translation of the mass
    centre + rotation about it)."""
    geo = geo or model.geometry()
    T = 0
    for point, frame, mass, inertia in ((geo.G_f, geo.F, m_f, FORK_INERTIA),
                                        (geo.G_w, geo.W, m_w, WHEEL_INERTIA)):
        v = _components(point.pos_from(geo.O), geo.N).diff(t)
        w = body_angular_velocity(frame, geo.N)
        T += mass * (v.T * v)[0] / 2 + (w.T * inertia * w)[0] / 2
    return T


def potential_energy(geo=None):
    """V of gravity (on both mass centres), the suspension spring and the
    steering torsional spring (K_psi psi^2 / 2: psi is the rotation of the
    fork about the steering axis relative to the sprung mass)."""
    geo = geo or model.geometry()
    height = lambda point: point.pos_from(geo.O).dot(geo.N.y)  # noqa: E731
    return (g * (m_f * height(geo.G_f) + m_w * height(geo.G_w)) + K_s * eta**2 / 2
            + K_psi * psi**2 / 2)


def _material_velocity(point, body, mass_centre, geo):
    """Velocity of the material point of ``body`` at ``point``: v_G + w x r_GP."""
    v_G = _components(mass_centre.pos_from(geo.O), geo.N).diff(t)
    C = geo.N.dcm(body)
    w = C * body_angular_velocity(body, geo.N)             # N components
    r = _components(point.pos_from(mass_centre), geo.N)
    return v_G + w.cross(r), w


def nonconservative_forces(geo=None, spin="free"):
    """Generalised forces of ``model.dissipative_and_road_loads`` (and, for
    spin = rolling, ``model.rolling_loads``) by virtual power:
    Q_i = sum F . dv/dU_i + tau . dw/dU_i, with v the velocity of the
    material point of the body the load acts on and w that body's angular
    velocity (the loads themselves held fixed); in plain symbols."""
    geo = geo or model.geometry()
    fork = (geo.F, geo.G_f)
    wheel = (geo.W, geo.G_w)
    acts_on = {geo.B: fork, geo.F: fork, geo.CP_w: wheel, geo.W: wheel}
    loads = model.dissipative_and_road_loads(geo)
    if spin == "rolling":
        loads = loads + model.rolling_loads(geo)
    Q_nc = sp.zeros(3, 1)
    for where, load in loads:
        body, centre = acts_on[where]
        v, w = _material_velocity(centre if where is body else where, body, centre, geo)
        moving = to_plain(w if where is body else v)
        load = to_plain(_components(load, geo.N))
        Q_nc += sp.Matrix([(load.T * moving.diff(Ui))[0] for Ui in U])
    return Q_nc


@dataclass(frozen=True)
class LagrangeEquations:
    """E(Q, U, A, t) = mass_matrix A - forcing = d/dt dT/dU - dT/dQ + dV/dQ."""
    T: sp.Expr               # kinetic energy in Q, U, t
    V: sp.Expr               # potential energy in Q, t
    mass_matrix: sp.Matrix   # 3 x 3 Hessian of T in U
    forcing: sp.Matrix       # 3 x 1: everything of E but the A terms, negated

    def residual(self):
        return self.mass_matrix * sp.Matrix(A) - self.forcing


@lru_cache(maxsize=None)
def equations() -> LagrangeEquations:
    """Lagrange's equations of the conservative rheonomic system."""
    geo = model.geometry()
    T = to_plain(kinetic_energy(geo))
    V = to_plain(potential_energy(geo))
    p = sp.Matrix([sp.diff(T, Ui) for Ui in U])           # generalised momenta
    M = p.jacobian(U)
    # Total time derivative of p along the motion, less the A terms (M A).
    dp = p.jacobian(Q) * sp.Matrix(U) + p.diff(t)
    forcing = -(dp - sp.Matrix([sp.diff(T, Qi) for Qi in Q])
                + sp.Matrix([sp.diff(V, Qi) for Qi in Q]))
    return LagrangeEquations(T=T, V=V, mass_matrix=M, forcing=forcing)


@lru_cache(maxsize=None)
def sympy_lagranges_method():
    """The same equations via ``sympy.physics.mechanics.LagrangesMethod`` on
    L = T - V (a third opinion): (mass_matrix, forcing) in plain symbols."""
    geo = model.geometry()
    lm = LagrangesMethod(kinetic_energy(geo) - potential_energy(geo), q, frame=geo.N)
    lm.form_lagranges_equations()
    return to_plain(lm.mass_matrix), to_plain(lm.forcing)


@lru_cache(maxsize=None)
def kane_conservative():
    """Kane's mass matrix and forcing with the nonconservative loads removed,
    in plain symbols."""
    eq = model.equations()
    return to_plain(eq.mass_matrix), to_plain(eq.forcing.subs(NONCONSERVATIVE))
