"""Quartic roots and spectral radii (``wheelshimmy.numerics.quartic``) on
polynomials and matrices with known roots.

Independent references: the roots a polynomial is built from (its
coefficients by ``numpy.poly``, i.e. by convolution), companion matrices
(whose characteristic polynomial is the one they are built from), numpy's
``poly`` of a matrix (from LAPACK's eigenvalues) and LAPACK's spectral
radius.
"""
import numpy as np
import pytest

from wheelshimmy.numerics import quartic


def coefficients(roots):
    """(c3, c2, c1, c0) of prod (s - r_i), from numpy's convolution."""
    c = np.poly(np.asarray(roots, dtype=complex))
    assert np.allclose(c.imag, 0.0)
    return tuple(float(x) for x in c.real[1:])


def companion(c3, c2, c1, c0):
    """The companion matrix of s^4 + c3 s^3 + c2 s^2 + c1 s + c0."""
    m = np.zeros((4, 4))
    m[1:, :3] = np.eye(3)
    m[:, 3] = [-c0, -c1, -c2, -c3]
    return m


@pytest.mark.parametrize("real, pair", [
    ((-3.0, -1.0), complex(-0.5, 7.0)),
    ((-1.4e3, -30.0), complex(2.0, 40.0)),        # a stiff mode far from the pair, unstable pair
    ((-9.7e3, -12.0), complex(-4.0, 95.0)),
    ((-2.0, 5.0), complex(0.0, 3.0)),             # a positive real root, the pair on the axis
])
def test_two_real_and_a_pair_from_known_roots(real, pair):
    c = coefficients([*real, pair, pair.conjugate()])
    ok, r1, r2, e_r, omega_s = quartic.two_real_and_pair(*c)
    assert ok
    scale = max(abs(real[0]), abs(real[1]), abs(pair))
    assert r1 == pytest.approx(real[0], rel=1e-12, abs=1e-12 * scale)
    assert r2 == pytest.approx(real[1], rel=1e-12, abs=1e-12 * scale)
    assert e_r == pytest.approx(pair.real, abs=1e-12 * scale)
    assert omega_s == pytest.approx(pair.imag, rel=1e-12)
    assert quartic.roots_match(*c, r1, r2, e_r, omega_s)
    assert not quartic.roots_match(*c, r1, r2, e_r + 1e-3 * scale, omega_s)


def test_biquadratic_branch():
    """(s^2 - 1)(s^2 + 4) = s^4 + 3 s^2 - 4 has no odd terms (the resolvent's
    root is 0): roots +-1 and +-2i."""
    ok, r1, r2, e_r, omega_s = quartic.two_real_and_pair(0.0, 3.0, 0.0, -4.0)
    assert ok
    assert (r1, r2) == (pytest.approx(-1.0, rel=1e-14), pytest.approx(1.0, rel=1e-14))
    assert e_r == pytest.approx(0.0, abs=1e-14)
    assert omega_s == pytest.approx(2.0, rel=1e-14)


@pytest.mark.parametrize("roots", [
    (-1.0, -2.0, -3.0, -4.0),                                   # four real
    (complex(-1, 2), complex(-1, -2), complex(-3, 5), complex(-3, -5)),   # two pairs
])
def test_other_structures_are_refused(roots):
    assert not quartic.two_real_and_pair(*coefficients(roots))[0]


def test_double_real_root():
    """(s + 2)^2 (s^2 + 2 s + 10): a double real root -2 and -1 +- 3i.  At a
    double root the roots are determined to ~sqrt(eps) only."""
    c = coefficients([-2.0, -2.0, complex(-1, 3), complex(-1, -3)])
    ok, r1, r2, e_r, omega_s = quartic.two_real_and_pair(*c)
    assert ok
    assert r1 == pytest.approx(-2.0, rel=1e-7) and r2 == pytest.approx(-2.0, rel=1e-7)
    assert (e_r, omega_s) == (pytest.approx(-1.0, rel=1e-10), pytest.approx(3.0, rel=1e-10))
    # the dominant root double: (s - 3)^2 (s^2 + 1), spectral radius 3
    w = companion(*coefficients([3.0, 3.0, 1j, -1j]))
    assert quartic.quartic_radius(w) == pytest.approx(3.0, rel=1e-7)


def test_characteristic_polynomial_of_companion_and_random_matrices():
    """A companion matrix gives back its polynomial; a random matrix gives
    numpy's poly (from LAPACK's eigenvalues)."""
    c = (0.7, -3.1, 2.5, 11.0)
    assert quartic.characteristic_polynomial(companion(*c)) == pytest.approx(c, rel=1e-15)
    rng = np.random.default_rng(3)
    for _ in range(20):
        a = rng.standard_normal((4, 4))
        expected = np.poly(a)[1:]
        got = quartic.characteristic_polynomial(a)
        assert np.allclose(got, expected, rtol=1e-10, atol=1e-12)


def test_quartic_radius_of_companion_matrices():
    """max |root| of the polynomial a companion matrix is built from, also
    with the dominant root complex, or negative, or tiny next to it."""
    for roots, radius in [((0.5, -0.2, complex(0.1, 0.9), complex(0.1, -0.9)), abs(complex(0.1, 0.9))),
                          ((-4.0, 1.0, 0.5, 1e-30), 4.0),
                          ((2.0, 1.5, complex(-0.3, 0.2), complex(-0.3, -0.2)), 2.0)]:
        w = companion(*coefficients(roots))
        assert quartic.quartic_radius(w) == pytest.approx(radius, rel=1e-12)
        assert quartic.spectral_radius(w) == pytest.approx(radius, rel=1e-10)
    assert np.isnan(quartic.quartic_radius(np.full((4, 4), np.inf)))


def test_largest_cubic_root():
    """(u - 1)(u - 2)(u - 5): three real roots; (u + 2)(u^2 - 2u + 5): one."""
    assert quartic.largest_cubic_root(-8.0, 17.0, -10.0) == pytest.approx(5.0, rel=1e-15)
    assert quartic.largest_cubic_root(0.0, 1.0, 10.0) == pytest.approx(-2.0, rel=1e-15)
