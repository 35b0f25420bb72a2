"""Periodic orbits by shooting, Floquet multipliers and branch switching at a
Hopf point, on textbook systems with closed-form or literature answers."""

import numpy as np
import pytest

from numerics_textbook import brusselator, hopf_normal_form, van_der_pol, van_der_pol_hopf
from wheelshimmy.numerics import cycles as cy
from wheelshimmy.numerics import equilibria as eq


def test_van_der_pol_period():
    """mu = 1: T = 6.663286859323130 (literature value) to 1e-9 relative; the
    trivial multiplier is 1 to 1e-8 and the other is exp(int trace) (Liouville)."""
    vdp = van_der_pol()
    orbit = cy.periodic_orbit(vdp, cy.ScipyFlow(vdp), [2.0, 0.0], 6.6, np.array([1.0]))
    assert orbit.T == pytest.approx(6.663286859323130, rel=1e-9)
    assert orbit.trivial_error < 1e-8
    assert orbit.stable
    # Liouville: det Phi(T) = exp(int_0^T mu (1 - x^2) dt); from the samples
    xs = cy.ScipyFlow(vdp).samples(orbit.x0, orbit.p, orbit.T, 2000)
    trace_integral = np.mean(1 - xs[:, 0] ** 2) * orbit.T
    assert abs(orbit.nontrivial[0]) == pytest.approx(np.exp(trace_integral), rel=1e-6)
    # the amplitude of x at mu = 1 is 2.00862 (Andersen & Geer 1982)
    lo, hi = cy.extremes(xs)
    assert hi[0] == pytest.approx(2.00862, abs=2e-5)


def test_hopf_normal_form_cycle_exact():
    """Branch switching on r' = r (mu - r^2), theta' = omega: the cycle is the
    circle of radius sqrt(mu), period 2 pi / omega, multipliers 1 and
    exp(-2 mu T)."""
    omega = 2.0
    nf = hopf_normal_form(omega)
    flow = cy.ScipyFlow(nf)
    h = eq.hopf_point(nf, [0.0, 0.0], [0.1], 0)
    orbit = cy.cycle_from_hopf(nf, flow, h, rho=0.2)
    mu = orbit.p[0]
    assert mu == pytest.approx(0.08, rel=1e-6)      # rho^2 = mu / 2: x = 2 Re(z q), |q| = 1
    assert np.linalg.norm(orbit.x0) == pytest.approx(np.sqrt(mu), rel=1e-8)
    assert orbit.T == pytest.approx(2 * np.pi / omega, rel=1e-9)
    assert orbit.trivial_error < 1e-8
    assert orbit.nontrivial[0] == pytest.approx(np.exp(-2 * mu * orbit.T), rel=1e-8)
    assert orbit.amplitude == pytest.approx(np.sqrt(mu), rel=1e-6)


def test_radau_flow_agrees():
    """The implicit (stiff) route of ScipyFlow gives the same monodromy."""
    nf = hopf_normal_form(1.0)
    x0, p = np.array([0.5, 0.0]), np.array([0.25])
    x1, P1 = cy.ScipyFlow(nf)(x0, p, 2.0)
    x2, P2 = cy.ScipyFlow(nf, method="Radau", rtol=1e-10, atol=1e-12)(x0, p, 2.0)
    assert np.allclose(x1, x2, atol=1e-8) and np.allclose(P1, P2, atol=1e-8)


@pytest.mark.parametrize("system, x0, p, k, p_hopf, closed_form", [
    (van_der_pol_hopf(), [0.0, 0.0], [0.05], 0, 0.0, 2 * np.sqrt(0.01)),
    (brusselator(), [1.0, 2.0], [1.0, 2.1], 1, 2.0, None),
])
def test_amplitude_follows_l1_near_hopf(system, x0, p, k, p_hopf, closed_form):
    """At 1 % distance in the parameter, the half peak-to-peak amplitude of
    each component of the cycle found by shooting matches the normal-form
    prediction 2 |q_j| sqrt(-mu' dp / (omega l1)) within 5 %; for the van der
    Pol form (x'' - (mu - x^2) x' + x = 0) the amplitude of x is also the
    averaging result 2 sqrt(mu)."""
    h = eq.hopf_point(system, x0, p, k)
    assert h.parameter == pytest.approx(p_hopf, abs=1e-12)
    pk = h.parameter + 0.01 * max(1.0, abs(h.parameter))
    rho = np.sqrt(-h.dmu * (pk - h.parameter) / (h.omega * h.l1))
    flow = cy.ScipyFlow(system, rtol=1e-11, atol=1e-11)
    orbit = cy.cycle_from_hopf(system, flow, h, rho)
    assert orbit.p[k] == pytest.approx(pk, rel=1e-12)
    lo, hi = cy.extremes(flow.samples(orbit.x0, orbit.p, orbit.T, 400))
    measured, predicted = (hi - lo) / 2, h.amplitude(pk)
    assert np.all(np.abs(measured / predicted - 1) < 0.05), (measured, predicted)
    assert orbit.stable == h.supercritical
    if closed_form is not None:
        assert measured[0] == pytest.approx(closed_form, rel=0.05)
        assert predicted[0] == pytest.approx(closed_form, rel=1e-6)
