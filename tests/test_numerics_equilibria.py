"""Equilibria, Hopf points, l1 and Hopf curves on textbook systems (closed forms)."""

import numpy as np
import pytest

from numerics_textbook import (bautin_normal_form, bautin_unfolding, brusselator, hopf_normal_form,
                               van_der_pol_hopf)
from wheelshimmy.numerics import equilibria as eq


def test_hopf_normal_form_point_and_l1():
    """Hopf at mu = 0, omega as given, transversality 1, l1 = -2/omega
    (Guckenheimer-Holmes a = -1 = omega l1 / 2): supercritical."""
    omega = 2.0
    h = eq.hopf_point(hopf_normal_form(omega), [0.05, -0.02], [0.3], 0)
    assert abs(h.parameter) < 1e-12
    assert h.omega == pytest.approx(omega, rel=1e-12)
    assert h.dmu == pytest.approx(1.0, rel=1e-8)
    assert h.l1 == pytest.approx(-2.0 / omega, rel=1e-9)
    assert h.supercritical
    # normalisations of the eigenvectors
    A = hopf_normal_form(omega).jac(h.x, h.p)
    assert np.allclose(A @ h.q, 1j * omega * h.q, atol=1e-12)
    assert np.vdot(h.q, h.q).real == pytest.approx(1.0, abs=1e-14)
    assert np.vdot(h.padj, h.q) == pytest.approx(1.0, abs=1e-14)


def test_bautin_subcritical():
    h = eq.hopf_point(bautin_normal_form(1.5), [0.0, 0.0], [-0.1], 0)
    assert abs(h.parameter) < 1e-12
    assert h.l1 == pytest.approx(2.0 / 1.5, rel=1e-9)
    assert not h.supercritical


def test_van_der_pol_l1_closed_form():
    """x'' - (mu - x^2) x' + x = 0: d Re(lambda)/d mu = 1/2, l1 = -1/4, and the
    normal-form amplitude of x is the averaging result 2 sqrt(mu)."""
    h = eq.hopf_point(van_der_pol_hopf(), [0.0, 0.0], [0.2], 0)
    assert abs(h.parameter) < 1e-12 and h.omega == pytest.approx(1.0, rel=1e-12)
    assert h.dmu == pytest.approx(0.5, rel=1e-8)
    assert h.l1 == pytest.approx(-0.25, rel=1e-9)
    assert h.amplitude(0.01)[0] == pytest.approx(2 * np.sqrt(0.01), rel=1e-8)
    with pytest.raises(ValueError, match="other side"):
        h.amplitude(-0.01)


def test_finite_difference_forms_match_closed_forms():
    """The fallback B, C (differences of the analytic Jacobian) against the
    Brusselator's closed-form derivatives, and l1 computed both ways."""
    fd, exact = brusselator(), brusselator(exact_forms=True)
    x, p = np.array([1.3, 0.7]), np.array([1.3, 2.1])
    rng = np.random.default_rng(1)
    u, v, w = (rng.normal(size=2) + 1j * rng.normal(size=2) for _ in range(3))
    Bx = exact.B(x, p, u, v)
    assert np.abs(fd.B(x, p, u, v) - Bx).max() <= 1e-9 * np.abs(Bx).max()
    Cx = exact.C(x, p, u, v, w)
    assert np.abs(fd.C(x, p, u, v, w) - Cx).max() <= 1e-9 * np.abs(Cx).max()
    h = eq.hopf_point(fd, [1.0, 2.0], [1.0, 1.9], 1)
    l1_exact = eq.first_lyapunov(exact, h.x, h.p, h.omega, h.q, h.padj)
    assert h.l1 == pytest.approx(l1_exact, rel=1e-9)
    assert l1_exact < 0


def test_hopf_scan_finds_the_brusselator_crossings():
    """Scanning b at fixed a finds the one Hopf point b = 1 + a^2, omega = a."""
    a = 1.7
    found = eq.hopf_points(brusselator(), [a, 2.0], [a, 1.5], 1, np.linspace(1.5, 6.0, 10))
    assert len(found) == 1
    assert found[0].parameter == pytest.approx(1 + a * a, rel=1e-12)
    assert found[0].omega == pytest.approx(a, rel=1e-12)
    assert found[0].dmu == pytest.approx(0.5, rel=1e-8)   # trace = b - 1 - a^2


def test_no_hopf_point_without_complex_pair():
    """A node (real eigenvalues) has no Hopf point: refused, not invented."""
    # Brusselator at a = 0.2, b = 0.01: J = [[b-1, a^2], [-b, -a^2]], real eigenvalues
    with pytest.raises(eq.NoConvergence, match="no complex eigenvalue pair"):
        eq.hopf_point(brusselator(), [0.2, 0.05], [0.2, 0.01], 1)


def test_brusselator_hopf_curve_closed_form():
    """Two-parameter continuation of the Hopf point in (b, a) stays on
    b = 1 + a^2 with omega = a, over a in [1, 3]."""
    h = eq.hopf_point(brusselator(), [1.0, 2.0], [1.0, 1.9], 1)
    curve = eq.hopf_curve(brusselator(), h, 0, ((0.0, 20.0), (0.5, 3.0)), ds=0.1, ds_max=0.5,
                          names=("b", "a"))
    assert curve.stop_reason == "left the parameter box"
    assert curve.p2.max() > 2.9 and len(curve.p2) > 5
    assert np.abs(curve.p1 - (1 + curve.p2**2)).max() < 1e-10
    assert np.abs(curve.omega - curve.p2).max() < 1e-10
    assert np.all(curve.l1 < 0)
    ds = curve.to_xarray()
    assert set(ds.data_vars) >= {"b", "a", "omega", "l1", "x"}


def test_hopf_scan_finds_a_second_pair_crossing():
    """Two uncoupled Hopf normal forms, mu_1 = p - 1 (omega 1) and mu_2 = 2 - p
    (omega 3): the scan finds both crossings although one pair is unstable
    throughout the other's crossing."""
    from wheelshimmy.numerics.system import System

    def f(z, p):
        out = []
        for (x, y), mu, om in ((z[:2], p[0] - 1, 1.0), (z[2:], 2 - p[0], 3.0)):
            g = mu - x * x - y * y
            out += [g * x - om * y, om * x + g * y]
        return np.array(out)

    def jac(z, p):
        J = np.zeros((4, 4))
        for i, mu, om in ((0, p[0] - 1, 1.0), (2, 2 - p[0], 3.0)):
            x, y = z[i:i + 2]
            g = mu - x * x - y * y
            J[i:i + 2, i:i + 2] = [[g - 2 * x * x, -om - 2 * x * y],
                                   [om - 2 * x * y, g - 2 * y * y]]
        return J

    found = eq.hopf_points(System(f, jac), np.zeros(4), [0.0], 0, np.linspace(0.1, 2.9, 8))
    assert [h.parameter for h in found] == pytest.approx([1.0, 2.0], abs=1e-12)
    assert [h.omega for h in found] == pytest.approx([1.0, 3.0], rel=1e-12)
    assert [h.dmu for h in found] == pytest.approx([1.0, -1.0], rel=1e-8)
    assert [h.l1 for h in found] == pytest.approx([-2.0, -2.0 / 3.0], rel=1e-9)


def test_bautin_point_on_a_hopf_curve():
    """Along the Hopf curve mu = 0 of r' = r (mu + beta r^2 - r^4), l1 =
    2 beta / omega changes sign at the generalised Hopf point beta = 0."""
    omega = 1.5
    system = bautin_unfolding(omega)
    h = eq.hopf_point(system, [0.0, 0.0], [0.1, -0.8], 0)
    curve = eq.hopf_curve(system, h, 1, ((-1.0, 1.0), (-1.0, 0.6)), ds=0.2, ds_max=0.3,
                          names=("mu", "beta"))
    assert np.abs(curve.p1).max() < 1e-12
    assert np.abs(curve.l1 - 2 * curve.p2 / omega).max() < 1e-9
    assert len(curve.bautin) == 1
    gh = curve.bautin[0]
    assert gh.p[1] == pytest.approx(0.0, abs=1e-8) and abs(gh.l1) < 1e-8


def test_neutral_direction_is_refused_with_a_reason():
    """A cyclic coordinate (x3' = 0 whatever x3) makes the Jacobian singular:
    refused with the reason, not a bare LinAlgError."""
    from wheelshimmy.numerics.system import System

    nf = hopf_normal_form(1.0)
    system = System(lambda x, p: np.append(nf.f(x[:2], p), 0.0),
                    lambda x, p: np.pad(nf.jac(x[:2], p), ((0, 1), (0, 1))))
    with pytest.raises(eq.NoConvergence, match="neutral direction"):
        eq.equilibrium(system, [0.1, 0.1, 0.0], np.array([-0.2]))
