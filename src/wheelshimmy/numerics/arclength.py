"""Pseudo-arclength continuation of a curve ``G(u) = 0``, ``G: R^(N+1) -> R^N``.

Keller's method as in Seydel, *Practical Bifurcation and Stability Analysis*
(3rd ed., Ch. 4) and Doedel's AUTO notes ("Lecture notes on numerical
analysis of nonlinear equations", on pseudo-arclength continuation): from a point ``u_a`` with unit
tangent ``t_a`` (``DG(u_a) t_a = 0``), the predictor is ``u_a + s t_a`` and the
corrector is Newton on the bordered system

    G(u) = 0,   t_a . (u - u_a - s t_a) = 0,

whose Jacobian ``[[DG], [t_a^T]]`` stays regular at folds, where a natural
parameter would fail.  The new tangent solves ``[[DG], [t_a^T]] t = e_N``,
normalised, so it keeps the orientation of ``t_a``.

The residual may depend on the previous point (the phase condition of a
periodic orbit refers to it): the caller passes ``problem_at(u_ref)`` that
returns ``(G, DG)`` for steps taken from ``u_ref``; tangents are always
those of the problem referred to their own point.

Step control: a step whose corrector fails, or whose tangent turns by more
than ``max_turn`` radians, is retried at half the length, down to ``ds_min``;
a step that converges in at most 3 Newton iterations lets the next one grow
by 1.5 (up to ``ds_max``), one that needs more than 6 shrinks it by 0.7
(6 and 12 iterations of the chord corrector, which converges linearly).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Callable, Iterator

import numpy as np
from scipy.optimize import brentq

Problem = Callable[[np.ndarray], tuple[Callable, Callable]]


class ContinuationError(RuntimeError):
    """The corrector did not converge even at the smallest step."""


@dataclass
class Step:
    """A converged point ``u`` with its unit tangent ``t``, reached by a step ``ds``."""

    u: np.ndarray
    t: np.ndarray
    ds: float
    iterations: int


def tangent(DGu: np.ndarray, t_prev: np.ndarray | None = None) -> np.ndarray:
    """Unit null vector of the ``N x (N+1)`` matrix ``DGu``, oriented along ``t_prev``."""
    if t_prev is None:
        t = np.linalg.svd(DGu)[2][-1]
    else:
        rhs = np.zeros(DGu.shape[1])
        rhs[-1] = 1.0
        t = np.linalg.solve(np.vstack([DGu, t_prev]), rhs)
    t = t / np.linalg.norm(t)
    if t_prev is not None and t @ t_prev < 0:
        t = -t
    return t


def correct(G, DG, u_pred, t, tol=1e-10, maxiter=12, J0=None):
    """Newton on ``G(u) = 0, t.(u - u_pred) = 0``; returns ``(u, DG(u), iterations)``.

    With ``J0`` (the Jacobian ``DG`` at the point the step starts from) the
    iteration is the chord method: ``J0`` throughout, so only ``G`` is
    evaluated until convergence and ``DG`` once at the converged point
    (linear convergence at a rate ``O(|u - u_a|)``, ample for continuation
    steps; worth it when ``DG`` costs much more than ``G``, as the monodromy
    of a shooting problem does).  Converged when the update is below ``tol
    * (1 + |u|)``; raises ``ContinuationError`` otherwise.
    """
    u = np.array(u_pred, dtype=float)
    for it in range(1, maxiter + 1):
        J = DG(u) if J0 is None else J0
        r = np.concatenate([G(u), [t @ (u - u_pred)]])
        if not np.all(np.isfinite(r)):
            break
        du = np.linalg.solve(np.vstack([J, t]), -r)
        u = u + du
        if np.linalg.norm(du) <= tol * (1.0 + np.linalg.norm(u)):
            return u, DG(u), it
    raise ContinuationError(f"corrector did not converge in {maxiter} iterations")


def step(problem_at: Problem, u: np.ndarray, t: np.ndarray, s: float, tol=1e-10,
         chord=False):
    """One predictor-corrector step of length ``s`` from ``(u, t)`` (with
    ``chord`` the corrector is the chord method on ``DG(u)``, see `correct`).

    The new tangent is that of the problem referred to the new point (the
    curve of a reference-dependent residual, such as a phase condition,
    depends on the reference), so consecutive tangents are comparable.
    """
    G, DG = problem_at(u)
    u_new, _, it = correct(G, DG, u + s * t, t, tol=tol, maxiter=20 if chord else 12,
                           J0=DG(u) if chord else None)
    return Step(u_new, tangent(problem_at(u_new)[1](u_new), t), s, it)


def trace(problem_at: Problem, u0, t0, ds, ds_min, ds_max, tol=1e-10,
          max_turn=0.3, chord=False) -> Iterator[Step]:
    """Yield successive points of the curve through ``u0`` in direction ``t0``
    (``chord``: the chord corrector of `correct`; the step control then
    counts its iterations against 6 and 12 instead of 3 and 6).

    The generator runs until the caller stops iterating; it raises
    ``ContinuationError`` when no step down to ``ds_min`` converges.
    """
    grow, shrink = (6, 12) if chord else (3, 6)
    u, t = np.asarray(u0, float), np.asarray(t0, float)
    while True:
        s = ds
        while True:
            try:
                nxt = step(problem_at, u, t, s, tol=tol, chord=chord)
                if np.arccos(np.clip(nxt.t @ t, -1.0, 1.0)) <= max_turn:
                    break
            except (ContinuationError, np.linalg.LinAlgError):
                pass
            s *= 0.5
            if abs(s) < ds_min:
                raise ContinuationError(f"step size fell below ds_min = {ds_min:g}")
        yield nxt
        u, t = nxt.u, nxt.t
        if nxt.iterations <= grow:
            ds = min(1.5 * s, ds_max)
        elif nxt.iterations > shrink:
            ds = max(0.7 * s, ds_min)
        else:
            ds = s


def locate(problem_at: Problem, a: Step, s_b: float, test: Callable[[Step], float],
           xtol=1e-12, chord=False) -> Step:
    """The point between ``a`` and the step ``s_b`` from it where ``test`` vanishes.

    ``test(step) -> float`` must change sign between ``a`` and the point
    reached by the step ``s_b``; Brent's method in the step length ``s``, each
    evaluation a predictor-corrector step from ``a`` (Seydel Ch. 5).
    """
    cache: dict[float, Step] = {}

    def g(s):
        cache[s] = step(problem_at, a.u, a.t, s, chord=chord) if s != 0.0 else a
        return test(cache[s])

    s = brentq(g, 0.0, s_b, xtol=xtol * max(1.0, abs(s_b)), rtol=4 * np.finfo(float).eps)
    return cache[s] if s in cache else step(problem_at, a.u, a.t, s, chord=chord)
