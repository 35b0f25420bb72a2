"""A smooth autonomous system ``x' = f(x, p)`` and the derivatives the
bifurcation numerics need, with finite-difference fallbacks.

The user supplies ``f(x, p) -> (n,)`` and its Jacobian ``jac(x, p) -> (n, n)``
(``p`` is the full parameter vector, a 1-D float array; continuation frees
one or two of its entries by index).  The multilinear forms of the Taylor
expansion ``f(x0 + u) = f(x0) + A u + B(u, u)/2 + C(u, u, u)/6 + ...``
(Kuznetsov, *Elements of Applied Bifurcation Theory*, 3rd ed., Ch. 3 and 5)
may be supplied as ``d2(x, p, u, v)`` and ``d3(x, p, u, v, w)``;
they must accept complex direction vectors (they are multilinear, so
``B(q, conj(q))`` etc. are meant literally, without conjugation).

Finite-difference fallbacks, all built on the *analytic* Jacobian:

* ``B(u, v) = [J(x + h u) - J(x - h u)] v / (2 h)``: central difference,
  truncation ``O(h^2)``, round-off ``O(eps / h)``; with ``h = eps^(1/3)``
  scaled by ``|x|`` and ``|u|`` the relative error is ~1e-10.
* ``C(u, v, w) = [C(u+v, u+v, w) - C(u-v, u-v, w)] / 4`` (polarisation),
  each ``C(a, a, w)`` the five-point second difference of ``J(x + e a) w``
  in ``e``: truncation ``O(h^4)``, round-off ``O(eps / h^2)``; with ``h =
  eps^(1/6)`` the relative error is ~1e-10 (measured in
  tests/test_numerics_equilibria.py: the Brusselator's forms agree with the
  closed-form ones to 1e-9 relative, l1 of the normal forms to 1e-9).
* ``f_p`` (derivative in one parameter): central difference of ``f``,
  relative error ~1e-10.

Complex directions are split into real and imaginary parts (the forms are
multilinear), so the fallback needs only real Jacobian evaluations.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Callable

import numpy as np

_EPS = np.finfo(float).eps


def _step(x: np.ndarray, u: np.ndarray, power: float) -> float:
    """Difference step along direction ``u`` at ``x`` (scaled by both norms)."""
    scale = max(1.0, float(np.linalg.norm(x)))
    return _EPS**power * scale / float(np.linalg.norm(u))


@dataclass(frozen=True)
class System:
    """``x' = f(x, p)`` with Jacobian ``jac``; optional exact forms ``d2``, ``d3``.

    ``f(x, p) -> (n,)``, ``jac(x, p) -> (n, n)`` (d f / d x),
    ``d2(x, p, u, v) -> (n,)`` the bilinear form B, ``d3(x, p, u, v, w) ->
    (n,)`` the trilinear form C, ``fp(x, p, k) -> (n,)`` d f / d p_k.  Any of
    the last three left ``None`` is replaced by a finite difference of the
    analytic Jacobian (accuracy in the module docstring).
    """

    f: Callable[[np.ndarray, np.ndarray], np.ndarray]
    jac: Callable[[np.ndarray, np.ndarray], np.ndarray]
    d2: Callable | None = None
    d3: Callable | None = None
    fp: Callable | None = None

    def B(self, x, p, u, v) -> np.ndarray:
        """Bilinear form ``B(u, v) = sum_jk d^2 f / dx_j dx_k u_j v_k``."""
        if self.d2 is not None:
            return np.asarray(self.d2(x, p, u, v))
        u = np.asarray(u)
        if np.iscomplexobj(u):
            return self.B(x, p, u.real, v) + 1j * self.B(x, p, u.imag, v)
        if not np.any(u):
            return np.zeros(len(x), dtype=np.result_type(v, float))
        h = _step(x, u, 1.0 / 3.0)
        return (self.jac(x + h * u, p) @ v - self.jac(x - h * u, p) @ v) / (2 * h)

    def C(self, x, p, u, v, w) -> np.ndarray:
        """Trilinear form ``C(u, v, w)`` of the third derivatives of ``f``."""
        if self.d3 is not None:
            return np.asarray(self.d3(x, p, u, v, w))
        u, v = np.asarray(u), np.asarray(v)
        if np.iscomplexobj(u):
            return self.C(x, p, u.real, v, w) + 1j * self.C(x, p, u.imag, v, w)
        if np.iscomplexobj(v):
            return self.C(x, p, u, v.real, w) + 1j * self.C(x, p, u, v.imag, w)
        return (self._second(x, p, u + v, w) - self._second(x, p, u - v, w)) / 4

    def _second(self, x, p, a, w) -> np.ndarray:
        """``C(a, a, w)``: the five-point second difference of ``J(x + e a) w`` in ``e``."""
        if not np.any(a):
            return np.zeros(len(x), dtype=np.result_type(w, float))
        h = _step(x, a, 1.0 / 6.0)
        J = self.jac
        d = (-J(x + 2 * h * a, p) + 16 * J(x + h * a, p) - 30 * J(x, p)
             + 16 * J(x - h * a, p) - J(x - 2 * h * a, p))
        return d @ w / (12 * h * h)

    def dfdp(self, x, p, k: int) -> np.ndarray:
        """``d f / d p_k`` at ``(x, p)``."""
        if self.fp is not None:
            return np.asarray(self.fp(x, p, k), dtype=float)
        h = _EPS ** (1.0 / 3.0) * max(1.0, abs(float(p[k])))
        pp, pm = np.array(p, dtype=float), np.array(p, dtype=float)
        pp[k] += h
        pm[k] -= h
        return (np.asarray(self.f(x, pp)) - np.asarray(self.f(x, pm))) / (2 * h)
