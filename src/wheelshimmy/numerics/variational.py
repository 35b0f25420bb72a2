"""The flow of ``x' = f(x, p)`` and its variational equation by the compiled
Radau IIA of `numerics.radau`; model-free.

`numerics.cycles` needs ``flow(x0, p, T) -> (x(T), Phi(T))`` with ``Phi' =
f_x(x(t), p) Phi``, ``Phi(0) = I``.  Here the state and ``Phi`` are one
augmented system of ``n + n^2`` unknowns ``z = (x, vec Phi)`` (row-major
``Phi``), integrated by `radau.integrate` (5th-order Radau IIA, L-stable:
the tire-lag eigenvalue, ~ -1e3..-1e4 1/s, costs no small steps):

* ``augmented_rhs``: ``x' = f(x)``, ``Phi' = f_x(x) Phi`` (one analytic
  Jacobian per call);
* ``augmented_jacobian``: the Newton matrix of the Radau stages,
  ``diag(f_x, I (x) f_x)``.  The exact Jacobian of the augmented system is
  block lower triangular -- the ``Phi`` rows also depend on ``x`` through
  the second derivatives, the ``x`` rows never on ``Phi`` -- so this matrix
  has the exact diagonal blocks and omits only the coupling below them: the
  simplified Newton iteration then still converges (its error in ``x``
  contracts as for the state alone and drives the ``Phi`` error one
  iteration behind), at no cost in accuracy (the converged stages solve the
  exact collocation equations), and no second derivatives are needed.

The step-size control sees every component of ``z``, so ``Phi`` is held to
the same tolerances as the state (``atol`` per component: the state's, and
``atol_phi`` for the entries of ``Phi``, which are of order 1 per unit of
the state).  Why the augmented system rather than the derivative of the
discrete step (internal numerical differentiation): it needs nothing of the
integrator's internals, and ``Phi`` then is the monodromy of the ODE to the
tolerance, which is what the Floquet multipliers and the trivial-multiplier
check (``|mu - 1| < 1e-8``) measure; its drawback, LU factors of size ``n +
n^2`` (42 for the 6-state rolling system), costs a few tens of microseconds
per step-size change.

These helpers are ``inline="always"``: a caller binds a model by calling
them from module-level functions that pass module-level kernels
(``derivation/templates/flows.py.in``, rendered per variant; numba caches
them on disk only then).  `CompiledFlow` wraps two such entry points into
the `numerics.cycles` flow interface.
"""
from __future__ import annotations

import math

import numba
import numpy as np

from . import radau
from .equilibria import NoConvergence


@numba.njit(cache=True, inline="always")
def states_of(size):
    """``n`` from the augmented size ``n + n^2``."""
    return int(round((math.sqrt(1.0 + 4.0 * size) - 1.0) / 2.0))


@numba.njit(cache=True, inline="always")
def augmented_rhs(rhs, jacobian, t, z, p, out):
    """``out = (f(x), f_x(x) Phi)`` for ``z = (x, vec Phi)``."""
    n = states_of(z.size)
    x = z[:n]
    rhs(t, x, p, out[:n])
    J = np.empty((n, n))
    jacobian(t, x, p, J)
    for i in range(n):
        for j in range(n):
            s = 0.0
            for k in range(n):
                s += J[i, k] * z[n + k * n + j]
            out[n + i * n + j] = s


@numba.njit(cache=True, inline="always")
def augmented_jacobian(jacobian, t, z, p, out):
    """The Radau Newton matrix ``diag(f_x, I (x) f_x)`` (module docstring)."""
    n = states_of(z.size)
    J = np.empty((n, n))
    jacobian(t, z[:n], p, J)
    out[:, :] = 0.0
    for i in range(n):
        for k in range(n):
            out[i, k] = J[i, k]
            for j in range(n):              # d(Phi_ij)' / d(Phi_kj) = J_ik
                out[n + i * n + j, n + k * n + j] = J[i, k]


@numba.njit(cache=True, inline="always")
def _no_events(t, x, p, q, out):
    pass


@numba.njit(cache=True, inline="always")
def flow(rhs, jacobian, p, x0, T, rtol, atol, atol_phi, max_steps, out, counts):
    """``out = (x(T), vec Phi(T))`` from ``x0`` at ``t = 0`` (``out`` of size
    ``n + n^2``).  Returns the `radau` status (`radau.SUCCESS` = 0)."""
    n = x0.size
    m = n + n * n
    z0 = np.zeros(m)
    z0[:n] = x0
    for i in range(n):
        z0[n + i * n + i] = 1.0
    tol = np.full(m, atol_phi)
    tol[:n] = atol
    return _run(rhs, jacobian, p, z0, T, np.empty(0), rtol, tol, max_steps, out,
                np.empty((0, m)), counts)


@numba.njit(cache=True, inline="always")
def trajectory(rhs, jacobian, p, x0, t_out, rtol, atol, max_steps, x_out, counts):
    """The states at the times ``t_out`` (increasing, from 0) in ``x_out``.
    Returns the `radau` status."""
    n = x0.size
    last = np.empty(n)
    return _run(rhs, jacobian, p, x0.copy(), t_out[-1], t_out, rtol, np.full(n, atol),
                max_steps, last, x_out, counts)


@numba.njit(cache=True, inline="always")
def _run(rhs, jacobian, p, z0, t_end, t_out, rtol, atol, max_steps, z_end, z_out, counts):
    q = np.empty(0)
    no_ev = np.empty(0)
    status, _, _, _, _ = radau.integrate(
        rhs, jacobian, _no_events, p, q, z0, 0.0, t_end, t_out, rtol, atol, 0, np.inf,
        np.inf, 0.0, max_steps, no_ev, np.empty(0, dtype=np.bool_), z_out, z_end,
        np.empty(0), np.empty((0, z0.size)), np.empty(0, dtype=np.int64), counts)
    return status


STATUS = {radau.SUCCESS: "success", radau.NONFINITE: "the state became non-finite",
          radau.STEP_TOO_SMALL: "the step size collapsed", radau.MAX_STEPS: "too many steps",
          radau.RHS_NOT_FINITE: "the right-hand side is not finite at the start"}


class CompiledFlow:
    """The `numerics.cycles` flow interface over compiled entry points.

    ``augmented(p, x0, T, rtol, atol, atol_phi, max_steps, out, counts) ->
    status`` and ``states(p, x0, t_out, rtol, atol, max_steps, x_out, counts)
    -> status`` are module-level functions built on `flow` and `trajectory`
    (one model's kernels bound in).  ``vector(p) -> (array, time factor)``
    maps the continuation's parameter vector to the kernels' ``p`` and the
    factor by which its time unit is multiplied to give the kernels' (1 if
    the continuation integrates the kernels' own time).  A failed
    integration raises `numerics.equilibria.NoConvergence` naming the
    status.
    """

    def __init__(self, augmented, states, vector, rtol=1e-11, atol=1e-11, atol_phi=None,
                 max_steps=200_000):
        self._augmented, self._states, self._vector = augmented, states, vector
        self.rtol, self.atol = float(rtol), float(atol)
        self.atol_phi = float(atol if atol_phi is None else atol_phi)
        self.max_steps = int(max_steps)
        self.counts = np.zeros(radau.N_COUNTS, dtype=np.int64)
        self.steps = 0

    def _check(self, status, what):
        self.steps += int(self.counts[radau.STEPS])
        if status != radau.SUCCESS:
            raise NoConvergence(f"CompiledFlow ({what}): {STATUS.get(status, status)} "
                                f"after {self.counts[radau.STEPS]} steps")

    def __call__(self, x0, p, T):
        x0 = np.ascontiguousarray(x0, dtype=float)
        n = x0.size
        vec, factor = self._vector(p)
        out = np.empty(n + n * n)
        status = self._augmented(vec, x0, float(T) * factor, self.rtol, self.atol,
                                 self.atol_phi, self.max_steps, out, self.counts)
        self._check(status, "state and variational equation")
        return out[:n].copy(), out[n:].reshape(n, n).copy()

    def trajectory(self, x0, p, t):
        """The states ``(len(t), n)`` at the times ``t`` (in the continuation's
        time unit, increasing from 0)."""
        x0 = np.ascontiguousarray(x0, dtype=float)
        vec, factor = self._vector(p)
        t_out = np.ascontiguousarray(t, dtype=float) * factor
        x_out = np.empty((t_out.size, x0.size))
        status = self._states(vec, x0, t_out, self.rtol, self.atol, self.max_steps, x_out,
                              self.counts)
        self._check(status, "state")
        return x_out

    def state(self, x0, p, T):
        return self.trajectory(x0, p, np.array([0.0, float(T)]))[-1]

    def samples(self, x0, p, T, m):
        return self.trajectory(x0, p, float(T) * np.arange(m + 1) / m)[:m]
