"""Pseudo-arclength continuation of cycles and their special points, on
normal forms and constructed systems whose answers are known in closed form."""

import numpy as np
import pytest

from numerics_textbook import (bautin_normal_form, brusselator, hopf_normal_form,
                               period_doubling_system, torus_system, van_der_pol)
from wheelshimmy.numerics import continuation as co
from wheelshimmy.numerics import cycles as cy
from wheelshimmy.numerics import equilibria as eq


def test_hopf_normal_form_branch():
    """Every point of the branch from the Hopf point: radius sqrt(mu) to 1e-8,
    period 2 pi / omega, stable, trivial multiplier 1 to 1e-8; the branch stops
    at the requested amplitude."""
    omega = 2.0
    nf = hopf_normal_form(omega)
    h = eq.hopf_point(nf, [0.0, 0.0], [0.1], 0)
    branch = co.cycles_from_hopf(nf, cy.ScipyFlow(nf), h, rho=0.05, ds=0.05, ds_max=0.3,
                                 max_amplitude=0.8, name="mu")
    mu = branch.parameter
    assert branch.stop_reason == "amplitude > 0.8" and len(mu) >= 5
    assert np.all(mu > 0)
    assert np.abs(np.linalg.norm(branch.x0, axis=1) - np.sqrt(mu)).max() < 1e-8
    assert np.abs(branch.period * omega / (2 * np.pi) - 1).max() < 1e-9
    assert np.abs(branch.amplitude / np.sqrt(mu) - 1).max() < 1e-6
    assert np.all(branch.stable) and branch.trivial_error.max() < 1e-8
    assert branch.special == []


def test_bautin_fold_of_cycles():
    """r' = r (mu + r^2 - r^4): the subcritical branch turns at the fold
    mu = -1/4, r^2 = 1/2 (located to 1e-8); unstable before, stable after."""
    bt = bautin_normal_form(1.0)
    h = eq.hopf_point(bt, [0.0, 0.0], [-0.1], 0)
    assert h.l1 > 0
    branch = co.cycles_from_hopf(bt, cy.ScipyFlow(bt), h, rho=0.05, ds=0.05,
                                 max_amplitude=1.0, name="mu")
    assert branch.parameter[1] < 0       # subcritical: cycles where the equilibrium is stable
    folds = [s for s in branch.special if s.kind == "fold"]
    assert len(folds) == 1
    fold = folds[0]
    assert fold.parameter == pytest.approx(-0.25, abs=1e-8)
    assert np.sum(fold.orbit.x0**2) == pytest.approx(0.5, abs=1e-8)
    i = fold.index
    assert branch.label[i] == "fold"
    assert np.all(branch.unstable[:i] == 1) and np.all(branch.unstable[i + 1:] == 0)
    # both sides lie on the closed-form branches r^2 = (1 -+ sqrt(1 + 4 mu)) / 2
    r2 = np.sum(branch.x0**2, axis=1)
    inner = (1 - np.sqrt(1 + 4 * branch.parameter)) / 2
    outer = (1 + np.sqrt(np.maximum(1 + 4 * branch.parameter, 0))) / 2
    assert np.abs(r2[:i] - inner[:i]).max() < 1e-8
    assert np.abs(r2[i + 1:] - outer[i + 1:]).max() < 1e-8


def test_period_doubling_located():
    """A multiplier -exp(2 pi p) crosses -1 at p = 0 (constructed system)."""
    pd = period_doubling_system()
    flow = cy.ScipyFlow(pd, rtol=1e-11, atol=1e-11)
    start = cy.periodic_orbit(pd, flow, [1.0, 0.0, 0.0, 0.0], 6.0, np.array([-0.1]))
    branch = co.continue_cycles(pd, flow, start, 0, ds=0.04, ds_max=0.04,
                                p_range=(-1.0, 0.08), name="p")
    # the message gives the last parameter, past the range's end
    last = branch.parameter[-1]
    assert last > 0.08 and branch.stop_reason == f"p = {last:.10g} left [-1, 0.08]"
    kinds = [s.kind for s in branch.special]
    assert kinds == ["period-doubling"]
    s = branch.special[0]
    assert s.parameter == pytest.approx(0.0, abs=1e-8)
    assert np.min(np.abs(s.orbit.multipliers + 1)) < 1e-8
    assert np.all(branch.stable[: s.index]) and not np.any(branch.stable[s.index + 1:])


def test_torus_located():
    """A complex pair exp(2 pi (p +- 0.3 i)) crosses the unit circle at p = 0."""
    ts = torus_system(0.3)
    flow = cy.ScipyFlow(ts, rtol=1e-11, atol=1e-11)
    start = cy.periodic_orbit(ts, flow, [1.0, 0.0, 0.0, 0.0], 6.0, np.array([-0.1]))
    branch = co.continue_cycles(ts, flow, start, 0, ds=0.04, ds_max=0.04,
                                p_range=(-1.0, 0.08), name="p")
    assert [s.kind for s in branch.special] == ["torus"]
    s = branch.special[0]
    assert s.parameter == pytest.approx(0.0, abs=1e-8)
    pair = np.sort_complex(s.orbit.multipliers[np.abs(s.orbit.multipliers.imag) > 1e-3])
    assert np.abs(pair - np.exp(2j * np.pi * np.array([-0.3, 0.3]))).max() < 1e-8
    assert np.all(branch.stable[: s.index]) and not np.any(branch.stable[s.index + 1:])


def test_branch_to_xarray_roundtrip(tmp_path):
    """The branch writes to NetCDF and reads back with its labels and multipliers."""
    xr = pytest.importorskip("xarray")
    nf = hopf_normal_form(1.0)
    h = eq.hopf_point(nf, [0.0, 0.0], [0.1], 0)
    branch = co.cycles_from_hopf(nf, cy.ScipyFlow(nf, rtol=1e-10, atol=1e-10), h, rho=0.05,
                                 ds=0.1, max_points=4, values=(0.01,), name="mu")
    assert branch.stop_reason == "max_points = 4" and len(branch.parameter) == 4
    assert list(branch.label).count("value") == 1
    path = tmp_path / "branch.nc"
    branch.to_xarray().to_netcdf(path)
    back = xr.load_dataset(path)
    assert np.allclose(back["mu"].values, branch.parameter)
    assert np.allclose(back["multiplier_re"].values + 1j * back["multiplier_im"].values,
                       branch.multipliers)
    assert list(back["stable"].values) == list(branch.stable)
    assert list(back["label"].values) == list(branch.label)


def test_inaccurate_monodromy_stops_the_branch():
    """A loose integrator (rtol 1e-5) cannot return van der Pol's trivial
    multiplier to 1e-8: the branch stops and says why instead of reporting a
    stability it cannot judge."""
    vdp = van_der_pol()
    start = cy.periodic_orbit(vdp, cy.ScipyFlow(vdp), [2.0, 0.0], 6.6, np.array([1.0]))
    flow = cy.ScipyFlow(vdp, rtol=1e-5, atol=1e-5)
    branch = co.continue_cycles(vdp, flow, start, 0, ds=0.05, max_points=5, tol=1e-5)
    assert branch.stop_reason.startswith("trivial multiplier off by")
    assert len(branch.parameter) == 1


def test_van_der_pol_branch_through_mu_1():
    """Continuing van der Pol's cycle from mu = 0.5 and locating mu = 1 on the
    branch gives the literature period 6.663286859323130 to 1e-9; along the
    branch the non-trivial multiplier obeys Liouville, exp(int mu (1 - x^2) dt)."""
    vdp = van_der_pol()
    flow = cy.ScipyFlow(vdp)
    start = cy.periodic_orbit(vdp, flow, [2.0, 0.0], 6.4, np.array([0.5]))
    branch = co.continue_cycles(vdp, flow, start, 0, ds=0.1, ds_max=0.3, p_range=(0.0, 1.3),
                                values=(1.0,), name="mu")
    at = [s for s in branch.special if s.kind == "value"]
    assert len(at) == 1 and at[0].parameter == pytest.approx(1.0, abs=1e-12)
    assert at[0].orbit.T == pytest.approx(6.663286859323130, rel=1e-9)
    for i in (0, at[0].index, len(branch.parameter) - 1):
        xs = flow.samples(branch.x0[i], np.array([branch.parameter[i]]), branch.period[i], 2000)
        liouville = np.exp(branch.parameter[i] * np.mean(1 - xs[:, 0] ** 2) * branch.period[i])
        mu = np.delete(branch.multipliers[i], np.argmin(np.abs(branch.multipliers[i] - 1)))
        assert abs(mu[0]) == pytest.approx(liouville, rel=1e-6)
    assert np.all(branch.stable) and branch.trivial_error.max() < 1e-8


def test_brusselator_branch_against_simulation():
    """From the Hopf point b = 2 (a = 1) to b = 2.6: the branch point located
    at b = 2.5 has the period and amplitude of the attracting cycle found by
    plain long-time simulation (zero crossings of x - a by event location)."""
    from scipy.integrate import solve_ivp

    bs = brusselator()
    h = eq.hopf_point(bs, [1.0, 2.0], [1.0, 1.9], 1)
    branch = co.cycles_from_hopf(bs, cy.ScipyFlow(bs), h, rho=0.05, ds=0.05, ds_max=0.3,
                                 p_range=(1.9, 2.6), values=(2.5,), name="b")
    assert branch.stop_reason.startswith("b = ") and np.all(branch.stable)
    assert branch.stop_reason.endswith("left [1.9, 2.6]") and branch.parameter[-1] > 2.6
    # a caller continuing in a scaled parameter passes its scale: the message is
    # in the caller's units, the returned parameter values stay scaled
    in_units = co.cycles_from_hopf(bs, cy.ScipyFlow(bs), h, rho=0.05, ds=0.05, ds_max=0.3,
                                   p_range=(1.9, 2.01), name="b", unit=10.0)
    m = in_units.parameter.size
    assert m >= 3 and np.allclose(in_units.parameter, branch.parameter[:m], rtol=1e-12)
    assert in_units.stop_reason == f"b = {10 * in_units.parameter[-1]:.10g} left [19, 20.1]"
    at = [s for s in branch.special if s.kind == "value"][0].orbit

    def up_crossing(t, x):
        return x[0] - 1.0
    up_crossing.direction = 1
    sim = solve_ivp(lambda t, x: bs.f(x, np.array([1.0, 2.5])), (0.0, 400.0), [1.1, 2.5],
                    method="DOP853", rtol=1e-12, atol=1e-12, events=up_crossing,
                    dense_output=True)
    crossings = sim.t_events[0]
    assert np.diff(crossings)[-1] == pytest.approx(at.T, rel=1e-8)
    t = np.linspace(crossings[-2], crossings[-1], 4001)
    x = sim.sol(t)[0]
    lo, hi = cy.extremes(cy.ScipyFlow(bs).samples(at.x0, at.p, at.T, 400))
    assert (x.max() - x.min()) / 2 == pytest.approx((hi[0] - lo[0]) / 2, rel=1e-5)

