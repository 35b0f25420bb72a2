"""Equilibria, Hopf points, the first Lyapunov coefficient, Hopf curves.

For ``x' = f(x, p)`` (a ``System``):

* ``equilibrium``: Newton on ``f(x, p) = 0`` with the analytic Jacobian.
* ``hopf_point``: Newton on the standard defining system of a Hopf point
  (the standard augmented system of Kuznetsov, *Elements of Applied
  Bifurcation Theory*, 3rd ed., Ch. 10)
  in the unknowns ``(x, p_k, omega, Re q, Im q)``::

      f(x, p) = 0,  A Re q + omega Im q = 0,  A Im q - omega Re q = 0,
      Re(q_ref^H q) = |q_ref|^2,  Im(q_ref^H q) = 0,

  ``A = f_x(x, p)``, i.e. ``A q = i omega q`` with ``q`` scaled against a
  reference vector.  Its Jacobian is a central difference of the residual
  (which uses only ``f`` and the analytic ``jac``), so it only affects the
  Newton rate, not the root: the located parameter is limited by round-off
  in ``f`` and ``jac`` (~1e-14 relative on the textbook systems).
* ``hopf_points``: a scan of the equilibrium branch over parameter values,
  bracketing changes of the number of complex eigenvalues in the right
  half-plane (bisection), each refined by ``hopf_point`` (Newton).
* ``first_lyapunov``: Kuznetsov's invariant formula for l1 (Ch. 3 for planar
  systems, Ch. 5 for n dimensions by projection on the critical
  eigenspace; cited in issue 13 as Eq. 3.20 / 5.39)::

      l1 = Re[ <p, C(q,q,qb)> - 2 <p, B(q, A^-1 B(q,qb))>
               + <p, B(qb, (2 i omega I - A)^-1 B(q,q))> ] / (2 omega)

  with ``A q = i omega q``, ``A^T p = -i omega p``, ``<q, q> = 1``,
  ``<p, q> = 1`` (``<a, b> = conj(a) . b``).  Normalisation: the Poincare
  normal form is ``z' = (mu(p) + i omega) z + c1 z |z|^2``, ``l1 = Re c1 /
  omega``; the state near the Hopf point is ``x ~ x_H + 2 Re(z q)``.  With
  this normalisation ``r' = r (mu - r^2), theta' = omega`` has
  ``l1 = -2 / omega`` (Guckenheimer & Holmes' coefficient ``a = -1`` of
  ``r' = mu r + a r^3`` is ``a = omega l1 / 2``).  ``l1 < 0``: supercritical
  (stable cycles where the equilibrium is unstable); ``l1 > 0``:
  subcritical.
* ``HopfPoint.amplitude``: the normal-form amplitude of each component,
  ``2 |q_j| sqrt(-mu'(p_H) (p - p_H) / (omega l1))`` (half peak-to-peak,
  leading order in ``sqrt|p - p_H|``).
* ``hopf_curve``: pseudo-arclength continuation of the defining system in
  two parameters (``arclength.trace``), with the generalised Hopf (Bautin)
  points where l1 changes sign located on it (Kuznetsov Ch. 8).
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from . import arclength
from .system import System

_EPS = np.finfo(float).eps


class NoConvergence(RuntimeError):
    """Newton did not converge (message names the problem and the residual)."""


def equilibrium(system: System, x0, p, tol=1e-12, maxiter=30) -> np.ndarray:
    """The equilibrium ``f(x, p) = 0`` nearest (in the Newton sense) to ``x0``."""
    x = np.array(x0, dtype=float)
    for _ in range(maxiter):
        try:
            dx = np.linalg.solve(system.jac(x, p), -np.asarray(system.f(x, p)))
        except np.linalg.LinAlgError:
            raise NoConvergence(f"equilibrium: singular Jacobian at x = {x}: a neutral "
                                "direction (a cyclic coordinate or a free rate) must be "
                                "removed or made a parameter") from None
        x += dx
        if np.linalg.norm(dx) <= tol * (1.0 + np.linalg.norm(x)):
            return x
    raise NoConvergence(f"equilibrium: Newton did not converge from x0 = {x0}, "
                        f"|f| = {np.linalg.norm(system.f(x, p)):.3g}")


def _fd_jacobian(G, u):
    """Central-difference Jacobian of ``G`` at ``u``."""
    g0 = G(u)
    J = np.empty((len(g0), len(u)))
    for j in range(len(u)):
        h = _EPS ** (1.0 / 3.0) * max(1.0, abs(u[j]))
        up, um = u.copy(), u.copy()
        up[j] += h
        um[j] -= h
        J[:, j] = (G(up) - G(um)) / (2 * h)
    return J


def _hopf_residual(system: System, p, free, q_ref):
    """Residual of the Hopf defining system, ``u = (x, p[free], omega, Re q, Im q)``."""
    n, m = len(q_ref), len(free)

    def G(u):
        x, pk, omega = u[:n], u[n:n + m], u[n + m]
        qr, qi = u[n + m + 1:2 * n + m + 1], u[2 * n + m + 1:]
        pp = np.array(p, dtype=float)
        pp[free] = pk
        A = system.jac(x, pp)
        c = np.conj(q_ref) @ (qr + 1j * qi)
        return np.concatenate([system.f(x, pp), A @ qr + omega * qi, A @ qi - omega * qr,
                               [c.real - np.vdot(q_ref, q_ref).real, c.imag]])
    return G


def _critical_pair(A):
    """Eigenvalue with Im > 0 and smallest |Re|, and its eigenvector."""
    lam, V = np.linalg.eig(A)
    cand = np.flatnonzero(lam.imag > 1e-12 * max(1.0, np.abs(lam).max()))
    if cand.size == 0:
        raise NoConvergence("no complex eigenvalue pair: no Hopf point here")
    j = cand[np.argmin(np.abs(lam[cand].real))]
    return lam[j], V[:, j]


@dataclass
class HopfPoint:
    """A Hopf point: equilibrium ``x``, full parameter vector ``p`` (free index
    ``k``), frequency ``omega`` (rad per time unit), eigenvector ``q`` (``A q = i
    omega q``, ``<q, q> = 1``), adjoint ``padj`` (``<padj, q> = 1``), the first
    Lyapunov coefficient ``l1`` (normalisation in the module docstring) and
    the transversality ``dmu = d Re(lambda) / d p_k``."""

    x: np.ndarray
    p: np.ndarray
    k: int
    omega: float
    q: np.ndarray
    padj: np.ndarray
    l1: float
    dmu: float

    @property
    def parameter(self) -> float:
        return float(self.p[self.k])

    @property
    def supercritical(self) -> bool:
        return self.l1 < 0

    def amplitude(self, pk: float) -> np.ndarray:
        """Normal-form half peak-to-peak amplitude of each component at ``p_k = pk``.

        ``2 |q_j| rho`` with ``rho^2 = -dmu (pk - p_H) / (omega l1)``; raises
        ``ValueError`` on the side of the Hopf point where no cycle exists.
        """
        rho2 = -self.dmu * (pk - self.parameter) / (self.omega * self.l1)
        if rho2 < 0:
            raise ValueError(f"no cycle at p = {pk:g}: the normal form of this Hopf point "
                             f"(l1 = {self.l1:.4g}, dmu = {self.dmu:.4g}) has its cycles on "
                             f"the other side of p_H = {self.parameter:.10g}")
        return 2.0 * np.abs(self.q) * np.sqrt(rho2)

    def parameter_for(self, rho: float) -> float:
        """The parameter at which the normal-form cycle has ``|z| = rho``."""
        return self.parameter - self.omega * self.l1 * rho**2 / self.dmu


def first_lyapunov(system: System, x, p, omega, q, padj) -> float:
    """Kuznetsov's first Lyapunov coefficient l1 (module docstring; ``<q,q> = 1``)."""
    A = system.jac(x, p)
    n = len(x)
    qb = np.conj(q)
    h11 = np.linalg.solve(A, system.B(x, p, q, qb))
    h20 = np.linalg.solve(2j * omega * np.eye(n) - A, system.B(x, p, q, q))
    val = (np.vdot(padj, system.C(x, p, q, q, qb))
           - 2 * np.vdot(padj, system.B(x, p, q, h11))
           + np.vdot(padj, system.B(x, p, qb, h20)))
    return float(val.real / (2 * omega))


def _complete(system: System, x, p, k, omega, q) -> HopfPoint:
    """Normalise ``q``, find the adjoint, l1 and the transversality."""
    A = system.jac(x, p)
    q = q / np.linalg.norm(q)
    lam, W = np.linalg.eig(A.T)
    padj = W[:, np.argmin(np.abs(lam + 1j * omega))]
    padj = padj / np.conj(np.vdot(padj, q))
    l1 = first_lyapunov(system, x, p, omega, q, padj)
    # d lambda / d p_k = <padj, (A_p + B(., x_p)) q>, x_p = -A^-1 f_p
    h = _EPS ** (1.0 / 3.0) * max(1.0, abs(p[k]))
    pp, pm = np.array(p, float), np.array(p, float)
    pp[k] += h
    pm[k] -= h
    Ap_q = (system.jac(x, pp) - system.jac(x, pm)) @ q / (2 * h)
    xp = -np.linalg.solve(A, system.dfdp(x, p, k))
    dlam = np.vdot(padj, Ap_q + system.B(x, p, xp, q))
    return HopfPoint(x=np.asarray(x, float), p=np.asarray(p, float), k=k, omega=float(omega),
                     q=q, padj=padj, l1=l1, dmu=float(dlam.real))


def hopf_point(system: System, x0, p, k: int, tol=1e-13, maxiter=30) -> HopfPoint:
    """Locate the Hopf point near ``(x0, p)`` in parameter ``p[k]`` (Newton on the
    defining system, started from the critical complex pair of the Jacobian)."""
    p = np.asarray(p, dtype=float)
    x = equilibrium(system, x0, p)
    lam, v = _critical_pair(system.jac(x, p))
    v = v / np.linalg.norm(v)
    n = len(x)
    G = _hopf_residual(system, p, [k], v)
    u = np.concatenate([x, [p[k], lam.imag], v.real, v.imag])
    for _ in range(maxiter):
        du = np.linalg.solve(_fd_jacobian(G, u), -G(u))
        u = u + du
        if np.linalg.norm(du) <= tol * (1.0 + np.linalg.norm(u)):
            break
    else:
        raise NoConvergence(f"hopf_point: Newton on the defining system did not converge "
                            f"(|G| = {np.linalg.norm(G(u)):.3g})")
    pp = p.copy()
    pp[k] = u[n]
    return _complete(system, u[:n], pp, k, u[n + 1], u[n + 2:2 * n + 2] + 1j * u[2 * n + 2:])


def hopf_points(system: System, x0, p, k: int, values) -> list[HopfPoint]:
    """Hopf points of the equilibrium branch through ``x0`` over ``p[k] in values``.

    The equilibrium is followed along the (monotone) grid ``values`` by Newton
    warm starts.  Where the number of complex eigenvalues with positive real
    part changes between two grid values, a complex pair crosses the
    imaginary axis: the interval is bisected on that count down to 1e-3 of
    its width, and the crossing refined by ``hopf_point`` (Newton on the
    defining system).  Two crossings in opposite senses inside one interval
    cancel and are missed: choose the grid accordingly.
    """
    p = np.array(p, dtype=float)

    def state(pk, xg):
        pp = p.copy()
        pp[k] = pk
        x = equilibrium(system, xg, pp)
        lam = np.linalg.eigvals(system.jac(x, pp))
        cx = lam[lam.imag > 1e-12 * max(1.0, np.abs(lam).max())]
        return x, int(np.sum(cx.real > 0))

    found = []
    x, count = state(values[0], x0)
    for a, b in zip(values[:-1], values[1:]):
        xb, count_b = state(b, x)
        if count_b != count:
            lo, hi, xl = a, b, x
            while abs(hi - lo) > 1e-3 * abs(b - a):
                mid = 0.5 * (lo + hi)
                xm, cm = state(mid, xl)
                if cm == count:
                    lo, xl = mid, xm
                else:
                    hi = mid
            pm = p.copy()
            pm[k] = 0.5 * (lo + hi)
            found.append(hopf_point(system, xl, pm, k))
        x, count = xb, count_b
    return found


@dataclass
class HopfCurve:
    """Hopf points along a curve in the parameters ``(p[k], p[k2])``: equilibria
    ``x (m, n)``, frequencies ``omega (m,)``, first Lyapunov coefficients
    ``l1 (m,)``; ``bautin`` the located points where l1 changes sign
    (generalised Hopf points, where the bifurcation turns from super- to
    subcritical and a fold of cycles is born)."""

    k: int
    k2: int
    p1: np.ndarray
    p2: np.ndarray
    omega: np.ndarray
    l1: np.ndarray
    x: np.ndarray
    stop_reason: str = ""
    names: tuple[str, str] = field(default=("p1", "p2"))
    bautin: list[HopfPoint] = field(default_factory=list)

    def to_xarray(self):
        import xarray as xr

        return xr.Dataset(
            {self.names[0]: ("point", self.p1), self.names[1]: ("point", self.p2),
             "omega": ("point", self.omega), "l1": ("point", self.l1),
             "x": (("point", "state"), self.x)},
            attrs={"stop_reason": self.stop_reason,
                   "l1_normalisation": "Kuznetsov <q,q>=1: l1 = Re c1 / omega"})


def hopf_curve(system: System, hopf: HopfPoint, k2: int, bounds, ds=0.05, ds_min=1e-6,
               ds_max=0.2, max_points=200, direction=1.0, names=("p1", "p2")) -> HopfCurve:
    """Continue ``hopf`` in the parameters ``p[hopf.k]`` and ``p[k2]``.

    ``bounds = ((lo1, hi1), (lo2, hi2))``: the curve stops when it leaves that
    box, after ``max_points``, or when the pair collides on the real axis
    (omega -> 0, a Bogdanov-Takens point; stop_reason says which).
    ``direction`` (+1 / -1) chooses the initial sense along the curve relative
    to increasing ``p[k2]``.
    """
    n, k = len(hopf.x), hopf.k
    free = [k, k2]

    def unpack(u):
        pp = hopf.p.copy()
        pp[free] = u[n:n + 2]
        return u[:n], pp, u[n + 2], u[n + 3:2 * n + 3] + 1j * u[2 * n + 3:]

    def problem_at(u_ref):
        q_ref = unpack(u_ref)[3]
        G = _hopf_residual(system, hopf.p, free, q_ref)
        return G, (lambda u: _fd_jacobian(G, u))

    u0 = np.concatenate([hopf.x, hopf.p[free], [hopf.omega], hopf.q.real, hopf.q.imag])
    t0 = arclength.tangent(problem_at(u0)[1](u0))
    if np.sign(t0[n + 1]) != np.sign(direction):
        t0 = -t0
    def point(st):
        x, pp, omega, q = unpack(st.u)
        return _complete(system, x, pp, k, omega, q)

    rows = [(hopf.x, hopf.p[k], hopf.p[k2], hopf.omega, hopf.l1)]
    bautin = []
    reason = f"max_points = {max_points}"
    (lo1, hi1), (lo2, hi2) = bounds
    prev = arclength.Step(u0, t0, 0.0, 0)
    try:
        for st in arclength.trace(problem_at, u0, t0, ds, ds_min, ds_max):
            x, pp, omega, q = unpack(st.u)
            if not (lo1 <= pp[k] <= hi1 and lo2 <= pp[k2] <= hi2):
                reason = "left the parameter box"
                break
            if omega <= 1e-8 * max(1.0, abs(hopf.omega)):
                reason = "omega -> 0 (Bogdanov-Takens point)"
                break
            pt = point(st)
            if pt.l1 * rows[-1][4] < 0:
                bautin.append(point(arclength.locate(problem_at, prev, st.ds,
                                                     lambda s: point(s).l1)))
            rows.append((x, pp[k], pp[k2], omega, pt.l1))
            prev = st
            if len(rows) >= max_points:
                break
    except arclength.ContinuationError as exc:
        reason = str(exc)
    x, p1, p2, om, l1 = (np.array(c) for c in zip(*rows))
    return HopfCurve(k=k, k2=k2, p1=p1, p2=p2, omega=om, l1=l1, x=x, stop_reason=reason,
                     names=tuple(names), bautin=bautin)
