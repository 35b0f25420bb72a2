"""Roots of real quartics and the spectral radius of small real matrices.

Model-independent: a 4 x 4 real matrix ``B``, its characteristic polynomial
``det(s I - B) = s^4 + c3 s^3 + c2 s^2 + c1 s + c0``
(`characteristic_polynomial`, sums of principal minors) and its roots.

* `two_real_and_pair`: Ferrari's method for a quartic with two real roots and
  one complex pair (the structure of [B] of Eq. 24 everywhere on the
  paper's plane: two real tire/lag modes and the shimmy pair), each root
  polished by Newton steps (`newton_quartic`) on the quartic itself; the
  resolvent cubic by `largest_cubic_root` (Cardano).  `roots_match` is the
  Vieta check a caller applies before trusting the roots (they are lost when
  the roots are ~1e12 apart); the callers fall back on LAPACK.
* `quartic_radius`: max |root| of any real 4 x 4 matrix (Cardano on the
  cubic part, Newton on the quartic, a Vieta check, LAPACK otherwise);
  `spectral_radius` is LAPACK's.

All functions are compiled (``numba.njit(cache=True)``) and callable from
compiled code; tests: ``tests/test_numerics_quartic.py`` (polynomials with
known roots, companion matrices, double roots).
"""
from __future__ import annotations

import math

import numba
import numpy as np

__all__ = ["characteristic_polynomial", "largest_cubic_root", "newton_quartic",
           "two_real_and_pair", "roots_match", "spectral_radius", "quartic_radius"]

_RADIUS_NEWTON = 40             # Newton iterations per root (``quartic_radius``)
_RADIUS_RTOL = 1e-12            # its Vieta check


@numba.njit(cache=True)
def characteristic_polynomial(B):
    """det(s I - B) = s^4 + c3 s^3 + c2 s^2 + c1 s + c0 of a 4 x 4 matrix:
    the coefficients are (-1)^k times the sums of its principal k x k minors."""
    c3 = -(B[0, 0] + B[1, 1] + B[2, 2] + B[3, 3])
    c2 = 0.0
    for i in range(4):
        for j in range(i + 1, 4):
            c2 += B[i, i] * B[j, j] - B[i, j] * B[j, i]
    c1 = 0.0
    for i in range(4):
        for j in range(i + 1, 4):
            for k in range(j + 1, 4):
                c1 -= (B[i, i] * (B[j, j] * B[k, k] - B[j, k] * B[k, j])
                       - B[i, j] * (B[j, i] * B[k, k] - B[j, k] * B[k, i])
                       + B[i, k] * (B[j, i] * B[k, j] - B[j, j] * B[k, i]))
    # det B by Laplace expansion in the 2 x 2 minors of rows (0, 1) and (2, 3)
    s01 = B[0, 0] * B[1, 1] - B[0, 1] * B[1, 0]
    s02 = B[0, 0] * B[1, 2] - B[0, 2] * B[1, 0]
    s03 = B[0, 0] * B[1, 3] - B[0, 3] * B[1, 0]
    s12 = B[0, 1] * B[1, 2] - B[0, 2] * B[1, 1]
    s13 = B[0, 1] * B[1, 3] - B[0, 3] * B[1, 1]
    s23 = B[0, 2] * B[1, 3] - B[0, 3] * B[1, 2]
    t01 = B[2, 0] * B[3, 1] - B[2, 1] * B[3, 0]
    t02 = B[2, 0] * B[3, 2] - B[2, 2] * B[3, 0]
    t03 = B[2, 0] * B[3, 3] - B[2, 3] * B[3, 0]
    t12 = B[2, 1] * B[3, 2] - B[2, 2] * B[3, 1]
    t13 = B[2, 1] * B[3, 3] - B[2, 3] * B[3, 1]
    t23 = B[2, 2] * B[3, 3] - B[2, 3] * B[3, 2]
    c0 = s01 * t23 - s02 * t13 + s03 * t12 + s12 * t03 - s13 * t02 + s23 * t01
    return c3, c2, c1, c0


@numba.njit(cache=True)
def largest_cubic_root(b, c, d):
    """The largest real root of u^3 + b u^2 + c u + d (Cardano's formula in
    its cancellation-free form, or the trigonometric one for three real
    roots), polished by Newton steps."""
    p = c - b * b / 3.0
    q = 2.0 * b * b * b / 27.0 - b * c / 3.0 + d
    discriminant = 0.25 * q * q + p * p * p / 27.0
    if discriminant > 0.0:
        A = -math.copysign(1.0, q) * (0.5 * abs(q) + math.sqrt(discriminant)) ** (1.0 / 3.0)
        t = A - p / (3.0 * A) if A != 0.0 else 0.0
    elif p < 0.0:
        cosine = max(-1.0, min(1.0, 1.5 * q / p * math.sqrt(-3.0 / p)))
        t = 2.0 * math.sqrt(-p / 3.0) * math.cos(math.acos(cosine) / 3.0)
    else:
        t = 0.0
    u = t - b / 3.0
    for _ in range(4):
        slope = (3.0 * u + 2.0 * b) * u + c
        if slope == 0.0:
            break
        step = (((u + b) * u + c) * u + d) / slope
        u -= step
        if abs(step) <= 1e-15 * abs(u):
            break
    return u


@numba.njit(cache=True)
def newton_quartic(c3, c2, c1, c0, s):
    """Newton polish of a root s (real or complex: numba compiles one
    version for each) of s^4 + c3 s^3 + c2 s^2 + c1 s + c0."""
    for _ in range(4):
        slope = ((4.0 * s + 3.0 * c3) * s + 2.0 * c2) * s + c1
        if slope == 0.0:
            break
        step = ((((s + c3) * s + c2) * s + c1) * s + c0) / slope
        s -= step
        if abs(step) <= 1e-15 * abs(s):
            break
    return s


@numba.njit(cache=True)
def two_real_and_pair(c3, c2, c1, c0):
    """Roots of s^4 + c3 s^3 + c2 s^2 + c1 s + c0 when they are two real
    roots and one complex pair: (ok, r1, r2, E_r, omega_s), r1 <= r2,
    omega_s > 0; ok is False for any other structure.

    Ferrari: with s = y - c3/4 the depressed quartic y^4 + P y^2 + Q y + R
    factors as (y^2 + a y + b)(y^2 - a y + g), a^2 the largest root of the
    resolvent cubic u^3 + 2P u^2 + (P^2 - 4R) u - Q^2; one real quadratic
    factor must have real roots and the other a complex pair.  Every root
    is then polished by Newton steps on the quartic itself.
    """
    sq = c3 * c3
    P = c2 - 0.375 * sq
    Q = c1 - 0.5 * c3 * c2 + 0.125 * sq * c3
    R = c0 - 0.25 * c3 * c1 + sq * c2 / 16.0 - 3.0 * sq * sq / 256.0
    u = max(largest_cubic_root(2.0 * P, P * P - 4.0 * R, -Q * Q), 0.0)
    a = math.sqrt(u)
    if a > 1e-9 * (math.sqrt(abs(P)) + math.sqrt(math.sqrt(abs(R)))):
        b = 0.5 * (P + u - Q / a)
        g = 0.5 * (P + u + Q / a)
    else:  # biquadratic: (y^2 + b)(y^2 + g), b + g = P, b g = R
        a = 0.0
        discriminant = P * P - 4.0 * R
        if discriminant < 0.0:
            return False, 0.0, 0.0, 0.0, 0.0
        b = 0.5 * (P - math.sqrt(discriminant))
        g = 0.5 * (P + math.sqrt(discriminant))
    # the factors in s: s^2 + a1 s + b1 and s^2 + a2 s + b2
    a1 = 0.5 * c3 + a
    b1 = sq / 16.0 + 0.25 * a * c3 + b
    a2 = 0.5 * c3 - a
    b2 = sq / 16.0 - 0.25 * a * c3 + g
    d1 = a1 * a1 - 4.0 * b1
    d2 = a2 * a2 - 4.0 * b2
    if d1 >= 0.0 and d2 < 0.0:
        a_real, b_real, d_real, a_pair, d_pair = a1, b1, d1, a2, d2
    elif d2 >= 0.0 and d1 < 0.0:
        a_real, b_real, d_real, a_pair, d_pair = a2, b2, d2, a1, d1
    else:
        return False, 0.0, 0.0, 0.0, 0.0
    q = -0.5 * (a_real + math.copysign(math.sqrt(d_real), a_real))
    r1 = newton_quartic(c3, c2, c1, c0, q)
    r2 = newton_quartic(c3, c2, c1, c0, b_real / q if q != 0.0 else 0.0)
    z = newton_quartic(c3, c2, c1, c0, complex(-0.5 * a_pair, 0.5 * math.sqrt(-d_pair)))
    if r1 > r2:
        r1, r2 = r2, r1
    return True, r1, r2, z.real, abs(z.imag)


@numba.njit(cache=True)
def roots_match(c3, c2, c1, c0, r1, r2, E_r, omega_s, rtol=1e-6):
    """Whether the roots r1, r2, E_r +- i omega_s give back the quartic's
    coefficients (Vieta: the four elementary symmetric functions) to
    ``rtol`` of the size of their terms."""
    m2 = E_r * E_r + omega_s * omega_s
    terms = ((-(r1 + r2 + 2.0 * E_r), c3, abs(r1) + abs(r2) + 2.0 * abs(E_r)),
             (r1 * r2 + 2.0 * E_r * (r1 + r2) + m2, c2,
              abs(r1 * r2) + 2.0 * abs(E_r) * (abs(r1) + abs(r2)) + m2),
             (-(2.0 * E_r * r1 * r2 + (r1 + r2) * m2), c1,
              2.0 * abs(E_r * r1 * r2) + (abs(r1) + abs(r2)) * m2),
             (r1 * r2 * m2, c0, abs(r1 * r2) * m2))
    for value, coefficient, size in terms:
        if abs(value - coefficient) > rtol * max(size, abs(coefficient)):
            return False
    return True


@numba.njit(cache=True)
def spectral_radius(w):
    """max_i |xi_i| of a real square matrix (NaN if w is not finite)."""
    if not np.all(np.isfinite(w)):
        return np.nan
    return np.max(np.abs(np.linalg.eigvals(w.astype(np.complex128))))


@numba.njit(cache=True)
def quartic_radius(w):
    """max_i |xi_i| of a real 4 x 4 matrix from its characteristic polynomial
    (NaN if w is not finite), 10 times cheaper than LAPACK.

    The roots of the cubic s^3 + c3 s^2 + c2 s + c1 (Cardano; the quartic
    without c0 = det w, which a monodromy with a decayed tire mode makes
    negligible) and -c0 / c1 are the starting points of Newton iterations
    on the full quartic; the polished roots must reproduce c3, c2, c1
    (Vieta, 1e-12), else the result is LAPACK's.  The largest root of a
    monodromy is well separated from the fast one, so it is well
    conditioned in the coefficients.  The switched Floquet kernel uses it for E_max
    (``floquet``); tests compare it with LAPACK and with polynomials of known roots.
    """
    if not np.all(np.isfinite(w)):
        return np.nan
    c3, c2, c1, c0 = characteristic_polynomial(w)
    # cubic t^3 + p t + q with s = t - c3 / 3
    shift = c3 / 3.0
    p = c2 - c3 * shift
    q = 2.0 * shift ** 3 - c2 * shift + c1
    roots = np.empty(4, dtype=np.complex128)
    disc = (q / 2.0) ** 2 + (p / 3.0) ** 3
    if disc >= 0.0:
        sq = math.sqrt(disc)
        u = math.copysign(abs(-q / 2.0 + sq) ** (1.0 / 3.0), -q / 2.0 + sq)
        v = math.copysign(abs(-q / 2.0 - sq) ** (1.0 / 3.0), -q / 2.0 - sq)
        roots[0] = u + v - shift
        roots[1] = complex(-(u + v) / 2.0 - shift, (u - v) * math.sqrt(3.0) / 2.0)
        roots[2] = roots[1].conjugate()
    else:
        r = 2.0 * math.sqrt(-p / 3.0)
        phi = math.acos(max(-1.0, min(1.0, 3.0 * q / (p * r))))
        for k in range(3):
            roots[k] = r * math.cos((phi - 2.0 * math.pi * k) / 3.0) - shift
    roots[3] = -c0 / c1 if c1 != 0.0 else 0.0
    for k in range(4):
        z = roots[k]
        for _ in range(_RADIUS_NEWTON):
            f = (((z + c3) * z + c2) * z + c1) * z + c0
            df = ((4.0 * z + 3.0 * c3) * z + 2.0 * c2) * z + c1
            if df == 0.0:
                break
            step = f / df
            z -= step
            if abs(step) <= 1e-15 * abs(z):
                break
        roots[k] = z
    # Vieta: the four polished roots must be the four roots (no start lost
    # to a neighbour's root), else LAPACK
    e1 = roots[0] + roots[1] + roots[2] + roots[3]
    e2 = 0j
    e3 = 0j
    scale1, scale2, scale3 = 0.0, 0.0, 0.0
    for i in range(4):
        scale1 += abs(roots[i])
        for j in range(i + 1, 4):
            e2 += roots[i] * roots[j]
            scale2 += abs(roots[i] * roots[j])
            for k in range(j + 1, 4):
                e3 += roots[i] * roots[j] * roots[k]
                scale3 += abs(roots[i] * roots[j] * roots[k])
    if (abs(e1 + c3) > _RADIUS_RTOL * scale1 or abs(e2 - c2) > _RADIUS_RTOL * scale2
            or abs(e3 + c1) > _RADIUS_RTOL * scale3):
        return spectral_radius(w)
    best = 0.0
    for k in range(4):
        best = max(best, abs(roots[k]))
    return best
