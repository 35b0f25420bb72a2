"""The strong baseline of bench_cycles.py: what a numerics-savvy SciPy user
would write to continue the shimmy cycles of the friction variant in V0
(issue 15, item 3) -- single shooting, Newton, pseudo-arclength.

* The flow: ``scipy.integrate.solve_ivp`` on the 6-state rolling system
  (theta = 0, theta' = -V0/R_e held, as in `hopf.RollingSystem`) with the
  generated, compiled ``full_model.rhs`` and ``full_model.jacobian``,
  extended in one numba kernel by the variational equation Phi' = J Phi
  (the monodromy matrix) and the parameter sensitivity w' = J w + df/dV0
  (df/dV0 by a central difference of the compiled rhs): 48 states, one
  compiled call per right-hand-side evaluation.
* The method: ``DOP853`` at rtol = atol = 1e-10 (the branch's tolerance).
  Measured on one cycle of the branch (V0 ~ 2450 in/s, period 0.075 s):
  DOP853 is the fastest of SciPy's methods here (see
  bench_cycles.py's docstring for the numbers) -- above 2000 in/s the
  tire-lag eigenvalue does not make the rolling system stiff enough for
  Radau/BDF/LSODA's implicit steps to pay for their Python-level Newton
  iterations on the 48 x 48 system.
* The continuation: unknowns X = (u0 (6), period P (s), s = V0 / 1000), the
  same scaling and Euclidean norm as ``hopf.cycle_branch``; equations
  u(P; u0, V0) - u0 = 0, the phase condition f(u_k) . (u0 - u_k) = 0 against
  the previous point u_k, and the pseudo-arclength condition
  tau_k . (X - X_k) = ds; Newton with the exact Jacobian from the
  variational equations (one 48-state integration per iteration),
  predictor X_k + ds tau_k, tangent from the bordered Jacobian, step ds =
  0.03 (ds_max of ours) halved on a failed corrector or a tangent turned by
  more than 0.3 rad, grown by 1.5 after a corrector of <= 3 iterations and
  shrunk by 0.7 after more than 6 (ours' rule); the first cycle from the Hopf
  point's eigenvector at ours' start value and on ours' section (psi = 0),
  corrected by Newton at fixed V0.
  Per point: period, amplitude (half peak-to-peak of psi from 400 samples of
  the last Newton integration, refined by the parabola through the
  neighbours), the Floquet multipliers (eigenvalues of the monodromy
  matrix) and the trivial multiplier's error |mu - 1|.

``scipy.integrate.solve_bvp`` (collocation) was considered and not used:
its boundary conditions cannot carry the pseudo-arclength condition (an
integral over the orbit), so it continues only in a parameter that is
monotone along the branch (the amplitude), its Newton iteration is
Python-level on a sparse system of 6 x (mesh nodes) unknowns that must be
re-meshed, and it gives no monodromy matrix: the multipliers would need a
second integration per point.  AUTO-07p (collocation with pseudo-arclength,
the classical tool) is a Debian package that the project's files cannot
install on a fresh clone, so the bench does not depend on it.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numba
import numpy as np
from scipy.integrate import solve_ivp

from wheelshimmy import models

MODEL = models.get("friction")
FM = MODEL.full_model
KEEP = np.array([i for i, s in enumerate(FM.STATE_NAMES) if s not in ("theta", "theta_dot")])
SPIN = FM.STATE_NAMES.index("theta_dot")
IV0 = FM.PARAM_NAMES.index("V0")
PSI = [FM.STATE_NAMES[i] for i in KEEP].index("psi")
SCALE = 1000.0
"""V0 is continued as s = V0 / SCALE (in/s), as in ours (`hopf.RollingSystem`)."""
SAMPLES = 400
_rhs, _jacobian = FM.rhs, FM.jacobian


@numba.njit(cache=True)
def _full_rhs(u, p, R_e, x8, f8):
    """The generated rhs at the rolling state u (theta = 0, theta' = -V0/R_e)."""
    x8[:] = 0.0
    for a in range(KEEP.size):
        x8[KEEP[a]] = u[a]
    x8[SPIN] = -p[IV0] / R_e
    _rhs(0.0, x8, p, f8)


@numba.njit(cache=True)
def variational_rhs(z, p, R_e, out):
    """d/dt of z = (u (6), Phi (6 x 6, row-major), w (6)): u' = f(u),
    Phi' = J Phi, w' = J w + df/dV0 (central difference, h = 1e-6 V0)."""
    n = KEEP.size
    x8, f8, J8 = np.empty(8), np.empty(8), np.empty((8, 8))
    _full_rhs(z[:n], p, R_e, x8, f8)
    _jacobian(0.0, x8, p, J8)
    for a in range(n):
        out[a] = f8[KEEP[a]]
    h = 1e-6 * p[IV0]
    q = p.copy()
    q[IV0] = p[IV0] + h
    fp = np.empty(8)
    _full_rhs(z[:n], q, R_e, x8, fp)
    q[IV0] = p[IV0] - h
    fm = np.empty(8)
    _full_rhs(z[:n], q, R_e, x8, fm)
    for a in range(n):
        ka = KEEP[a]
        for b in range(n + 1):
            acc = 0.0
            for c in range(n):
                zc = z[n + n * c + b] if b < n else z[n + n * n + c]
                acc += J8[ka, KEEP[c]] * zc
            if b < n:
                out[n + n * a + b] = acc
            else:
                out[n + n * n + a] = acc + (fp[ka] - fm[ka]) / (2.0 * h)


@numba.njit(cache=True)
def state_rhs(u, p, R_e, out):
    x8, f8 = np.empty(8), np.empty(8)
    _full_rhs(u, p, R_e, x8, f8)
    for a in range(KEEP.size):
        out[a] = f8[KEEP[a]]


@dataclass
class Branch:
    """The baseline's branch: per point V0 (in/s), period (s), amplitude
    (rad, half peak-to-peak of psi), multipliers, |mu_trivial - 1|, the
    shooting residual |u(P) - u0|_inf, and the Newton iterations in all."""

    parameter: np.ndarray
    period: np.ndarray
    amplitude: np.ndarray
    multipliers: np.ndarray
    trivial_error: np.ndarray
    residual: np.ndarray
    iterations: int
    integrations: int


class Shooting:
    """Single shooting of the rolling system at the parameters ``params``
    (their V0 replaced along the branch) with ``solve_ivp(method)``."""

    def __init__(self, params, method="DOP853", rtol=1e-10):
        self.p0 = params.vector(FM.PARAM_NAMES)
        self.R_e, self.method, self.rtol = params.R_e, method, rtol
        self.integrations = 0

    def _p(self, s):
        p = self.p0.copy()
        p[IV0] = s * SCALE
        return p

    def f(self, u, s):
        out = np.empty(KEEP.size)
        state_rhs(np.asarray(u, float), self._p(s), self.R_e, out)
        return out

    def jac(self, u, s):
        """The 6 x 6 Jacobian of the rolling system (generated jacobian rows/columns)."""
        p = self._p(s)
        x8, f8, J8 = np.empty(8), np.empty(8), np.empty((8, 8))
        _full_rhs(np.asarray(u, float), p, self.R_e, x8, f8)
        FM.jacobian(0.0, x8, p, J8)
        return J8[np.ix_(KEEP, KEEP)]

    def __call__(self, u0, P, s):
        """u(P), the monodromy Phi(P), du(P)/ds and SAMPLES states over the period."""
        n = KEEP.size
        if not (P > 0 and np.all(np.isfinite(u0)) and math.isfinite(s)):
            raise RuntimeError(f"no flow at P = {P!r}, s = {s!r}")
        p, R_e = self._p(s), self.R_e

        def fun(t, z):
            out = np.empty(z.size)
            variational_rhs(z, p, R_e, out)
            return out

        kw = {}
        if self.method in ("Radau", "BDF", "LSODA"):
            def jac(t, z):
                # block-diagonal diag(J, I (x) J, J): the second-derivative
                # coupling omitted, it only serves the implicit Newton iteration
                J = self.jac(z[:n], s)
                return _block(J)
            kw["jac"] = jac
        z0 = np.concatenate([u0, np.eye(n).ravel(), np.zeros(n)])
        sol = solve_ivp(fun, (0.0, P), z0, method=self.method, rtol=self.rtol, atol=self.rtol,
                        t_eval=np.linspace(0.0, P, SAMPLES + 1), **kw)
        self.integrations += 1
        if not sol.success:
            raise RuntimeError(f"solve_ivp: {sol.message}")
        z = sol.y[:, -1]
        return z[:n], z[n:n + n * n].reshape(n, n), SCALE * z[n + n * n:], sol.y[:n, :-1].T


def _block(J):
    """diag(J, Phi-rows, w): the Jacobian of z' with the second-derivative terms omitted."""
    n = J.shape[0]
    out = np.zeros((n + n * n + n, n + n * n + n))
    out[:n, :n] = J
    # Phi' = J Phi, row-major: d(Phi'[a, b]) / d(Phi[c, b]) = J[a, c]
    out[n:n + n * n, n:n + n * n] = np.kron(J, np.eye(n))
    out[n + n * n:, n + n * n:] = J
    return out


def _amplitude(samples):
    y = samples[:, PSI]

    def refine(j):
        a, b, c = y[j - 1], y[j], y[(j + 1) % len(y)]
        den = a - 2 * b + c
        return b if den == 0 else b - (c - a) ** 2 / (8 * den)
    return 0.5 * (refine(int(np.argmax(y))) - refine(int(np.argmin(y))))


def branch(hopf_point, params, points, ds=0.03, ds_min=1e-7, distance=0.01, tol=1e-10,
           method="DOP853", rtol=1e-10, max_turn=0.3, progress=False):
    """``points`` cycles along the branch born at ``hopf_point``
    (`hopf.ShimmyHopf`, its V0 and omega and its equilibrium system, which
    the setup computed), from ``distance`` (relative) beyond the Hopf value
    on the side of the cycles."""
    shoot = Shooting(params, method, rtol)
    n = KEEP.size
    s = hopf_point.value * (1 + distance * hopf_point.cycle_side) / SCALE
    u_eq = _equilibrium(shoot, hopf_point.x, s)
    lam, vec = np.linalg.eig(shoot.jac(u_eq, s))
    k = int(np.argmin(np.abs(lam - 1j * hopf_point.omega)))
    q = vec[:, k] / vec[PSI, k]
    # on ours' section: psi = 0, psi' = -omega A (so that the same norm and step
    # give the same points; the section sets which states the step moves)
    u0 = u_eq + hopf_point.psi_amplitude(s * SCALE) * (1j * q).real
    P = 2 * math.pi / abs(lam[k].imag)

    # the first cycle: Newton at fixed V0 on (u0, P)
    f_ref, u_ref = shoot.f(u0, s), u0.copy()
    iterations = 0
    for _ in range(20):
        uP, M, _, samples = shoot(u0, P, s)
        A = np.zeros((n + 1, n + 1))
        A[:n, :n], A[:n, n], A[n, :n] = M - np.eye(n), shoot.f(uP, s), f_ref
        G = np.append(uP - u0, f_ref @ (u0 - u_ref))
        d = np.linalg.solve(A, -G)
        u0, P = u0 + d[:n], P + d[n]
        iterations += 1
        if np.linalg.norm(d) <= tol * max(1.0, np.linalg.norm(u0)):
            break
    else:
        raise RuntimeError("the first cycle did not converge")

    X = np.concatenate([u0, [P, s]])
    rows = []

    def record(X, uP, M, samples):
        mu = np.linalg.eigvals(M)
        rows.append((X[n + 1] * SCALE, X[n], _amplitude(samples), mu[np.argsort(-np.abs(mu))],
                     float(np.min(np.abs(mu - 1))), float(np.abs(uP - X[:n]).max())))

    uP, M, dds, samples = shoot(X[:n], X[n], X[n + 1])
    record(X, uP, M, samples)
    top = _top(shoot, X, uP, M, dds, shoot.f(X[:n], X[n + 1]))
    tau = np.linalg.svd(top)[2][-1]
    tau *= np.sign(tau[-1]) * hopf_point.cycle_side
    step = ds
    while len(rows) < points:
        X_k, f_k = X, shoot.f(X[:n], X[n + 1])
        while True:
            try:
                X_new, its, uP, M, dds, samples = _correct(shoot, X_k, f_k, tau, step, tol)
                top = _top(shoot, X_new, uP, M, dds, shoot.f(X_new[:n], X_new[n + 1]))
                tau_new = np.linalg.solve(np.vstack([top, tau]), np.append(np.zeros(n + 1), 1.0))
                tau_new /= np.linalg.norm(tau_new)
                if np.arccos(np.clip(tau_new @ tau, -1.0, 1.0)) <= max_turn:
                    break
            except (RuntimeError, np.linalg.LinAlgError):
                pass
            step *= 0.5
            if step < ds_min:
                raise RuntimeError(f"step fell below {ds_min:g} after {len(rows)} points")
        iterations += its
        record(X_new, uP, M, samples)
        tau, X = tau_new, X_new
        if progress:
            print(len(rows), f"V0 {X[-1] * SCALE:.3f} P {X[n]:.5f} amp {rows[-1][2]:.4f} "
                  f"step {step:.4g} its {its}", flush=True)
        step = min(1.5 * step, ds) if its <= 3 else (0.7 * step if its > 6 else step)
    par, per, amp, mu, triv, res = zip(*rows)
    return Branch(np.array(par), np.array(per), np.array(amp), np.array(mu), np.array(triv),
                  np.array(res), iterations, shoot.integrations)


def _equilibrium(shoot, u, s):
    for _ in range(50):
        d = np.linalg.solve(shoot.jac(u, s), -shoot.f(u, s))
        u = u + d
        if np.linalg.norm(d) <= 1e-13 * max(1.0, np.linalg.norm(u)):
            return u
    raise RuntimeError("no equilibrium")


def _top(shoot, X, uP, M, dds, f_ref):
    """The (n + 1) x (n + 2) Jacobian of shooting and phase condition at X."""
    n = KEEP.size
    top = np.zeros((n + 1, n + 2))
    top[:n, :n] = M - np.eye(n)
    top[:n, n] = shoot.f(uP, X[n + 1])
    top[:n, n + 1] = dds
    top[n, :n] = f_ref
    return top


def _correct(shoot, X_k, f_k, tau, step, tol, max_iterations=8):
    """Newton from the predictor X_k + step tau on shooting, phase and arclength."""
    n = KEEP.size
    X = X_k + step * tau
    for its in range(1, max_iterations + 1):
        uP, M, dds, samples = shoot(X[:n], X[n], X[n + 1])
        G = np.concatenate([uP - X[:n], [f_k @ (X[:n] - X_k[:n]), tau @ (X - X_k) - step]])
        A = np.vstack([_top(shoot, X, uP, M, dds, f_k), tau])
        d = np.linalg.solve(A, -G)
        X = X + d
        if not np.all(np.isfinite(X)):
            break
        if np.linalg.norm(d) <= tol * max(1.0, np.linalg.norm(X)):
            return X, its, uP, M, dds, samples
    raise RuntimeError("corrector did not converge")
