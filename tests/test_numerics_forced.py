"""Continuation of forced periodic responses (imposed period, no phase
condition) on the forced Hopf normal form, whose responses, folds and torus
points are known in closed form; its flow is a user-written integrator
plugged into ``numerics.cycles`` (tests/numerics_textbook.py)."""

import numpy as np
import pytest

from numerics_textbook import ForcedHopfFlow
from wheelshimmy.numerics import continuation as co
from wheelshimmy.numerics import cycles as cy


def _forced_start(flow, omega, R):
    p = np.array([omega])
    return cy.forced_orbit(flow, flow.response(omega, R), p, 2 * np.pi / omega)


def test_forced_response_folds():
    """Forced Hopf normal form (mu = 1, F = 0.3): the frequency-locked branch
    through the large response at resonance turns at two folds in the forcing
    frequency, where 2 R^2 (mu - R) = F^2 and Delta^2 = -3 R^2 + 4 mu R - mu^2
    (closed form); stable on the outer side, unstable inside."""
    mu, F = 1.0, 0.3
    flow = ForcedHopfFlow(mu, 1.0, F)
    R0 = max(r.real for r in np.roots([1, -2 * mu, mu * mu, -F * F]) if abs(r.imag) < 1e-12)
    start = _forced_start(flow, 1.0, R0)
    assert start.stable and start.trivial is None
    branch = co.continue_forced(flow, start, 0, lambda p: 2 * np.pi / p[0], ds=0.1,
                                ds_max=0.3, max_points=25, name="omega")
    R = np.sum(branch.x0**2, axis=1)
    delta = 1.0 - branch.parameter
    assert np.abs(R * ((mu - R) ** 2 + delta**2) - F * F).max() < 1e-9
    roots = [r.real for r in np.roots([-2, 2 * mu, 0, -F * F]) if abs(r.imag) < 1e-12]
    R_fold = [r for r in roots if -3 * r * r + 4 * mu * r - mu * mu > 0]
    expected = sorted(1.0 + s * np.sqrt(-3 * r * r + 4 * mu * r - mu * mu)
                      for r in R_fold for s in (-1, 1))
    folds = [s for s in branch.special if s.kind == "fold"]
    assert len(folds) == 2
    for s in folds:
        assert min(abs(s.parameter - e) for e in expected) < 1e-8
        assert min(abs(np.sum(s.orbit.x0**2) - r) for r in R_fold) < 1e-8
        assert np.min(np.abs(s.orbit.multipliers - 1)) < 1e-7
    for s in folds:
        assert branch.stable[s.index - 1] != branch.stable[s.index + 1]


def test_forced_response_torus():
    """F = 0.6: the response loses stability to a torus (quasi-periodic
    motion) where the trace vanishes, R = mu / 2, Delta^2 = 2 F^2 / mu -
    mu^2 / 4; the pair there is exp(+- i sqrt(det) T)."""
    mu, F = 1.0, 0.6
    flow = ForcedHopfFlow(mu, 1.0, F)
    omega0 = 2.0
    R0 = max(r.real for r in np.roots([1, -2 * mu, mu * mu + (1 - omega0) ** 2, -F * F])
             if abs(r.imag) < 1e-12)
    start = _forced_start(flow, omega0, R0)
    assert not start.stable
    branch = co.continue_forced(flow, start, 0, lambda p: 2 * np.pi / p[0], ds=0.15,
                                ds_max=0.3, direction=-1.0, p_range=(1.4, 3.0), name="omega")
    tori = [s for s in branch.special if s.kind == "torus"]
    assert len(tori) == 1
    s = tori[0]
    delta = np.sqrt(2 * F * F / mu - mu * mu / 4)
    assert s.parameter == pytest.approx(1.0 + delta, abs=1e-8)
    assert np.sum(s.orbit.x0**2) == pytest.approx(mu / 2, abs=1e-8)
    det = (mu - mu / 2) * (mu - 3 * mu / 2) + delta**2
    angle = np.sqrt(det) * s.orbit.T
    assert np.abs(np.abs(s.orbit.multipliers) - 1).max() < 1e-8
    assert np.exp(1j * angle) == pytest.approx(s.orbit.multipliers[np.argmax(
        s.orbit.multipliers.imag)], abs=1e-8)
    assert not np.any(branch.stable[: s.index]) and np.all(branch.stable[s.index + 1:])
