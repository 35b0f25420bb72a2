"""Hopf points and limit cycles of the friction-limited variant
(F_t = mu N tanh(F_lin / (mu N))) on the reference gear at T = 4 in, against
independent routes:

* each Hopf point against the crossing of the imaginary axis by the
  eigenvalues of the generated 8 x 8 Jacobian at steady rolling (LAPACK,
  Brent's method), to 1e-6 relative;
* the normal form: the first cycle at 1 % from the Hopf point lies on the
  side the sign of l1 predicts, with the stability it predicts, and its
  steer amplitude follows psi_coefficient sqrt|p - p_H| within 5 %;
* the subcritical Hopf point at V0 = 2345 in/s: the branch turns at a fold
  of cycles (a second multiplier at 1) and comes back stable: the bistable
  range; long simulations of the free 8-state model (spin free, not held;
  compiled Radau IIA of the variant's flows) confirm the stable cycle
  (amplitude and period within 0.5 %) and the unstable one (started just
  inside it the shimmy decays to straight rolling, just outside it grows to
  the stable cycle).
"""
import ast

import numpy as np
import pytest
from scipy.optimize import brentq

from wheelshimmy import Parameters, hopf, models

MODEL = models.get("friction")
FM = MODEL.full_model
REF = Parameters.paper().replace(V0=1000.0, T=4.0)
PSI = hopf.RollingSystem(REF, ()).states.index("psi")


def _shimmy_real_part(par):
    """Largest real part of the complex eigenvalues of the 8 x 8 Jacobian
    at steady rolling (theta' = -V0/R_e; the spin's zero eigenvalues are real)."""
    x = np.zeros(8)
    x[FM.STATE_NAMES.index("eta")] = par.eta0
    x[FM.STATE_NAMES.index("theta_dot")] = -par.V0 / par.R_e
    J = np.empty((8, 8))
    FM.jacobian(0.0, x, par.vector(FM.PARAM_NAMES), J)
    lam = np.linalg.eigvals(J)
    return lam[np.abs(lam.imag) > 1.0].real.max()


@pytest.fixture(scope="module")
def points():
    return {"V0": hopf.hopf_points(REF, "V0", np.linspace(50.0, 3000.0, 60), MODEL),
            "T": hopf.hopf_points(REF, "T", np.linspace(0.5, 8.0, 30), MODEL)}


def test_hopf_points_agree_with_the_eigenvalue_crossing(points):
    assert [len(points["V0"]), len(points["T"])] == [2, 1]
    for name, found in points.items():
        for h in found:
            crossing = brentq(lambda v: _shimmy_real_part(REF.replace(**{name: v})),
                              0.99 * h.value, 1.01 * h.value, xtol=1e-12 * h.value)
            assert h.value == pytest.approx(crossing, rel=1e-6), name


@pytest.mark.parametrize("name, which", [("V0", 0), ("T", 0)])
def test_supercritical_points_give_stable_cycles(points, name, which):
    """l1 < 0 at V0 = 118 in/s and at T = 5.51 in: the cycles are stable and
    lie where rolling is unstable, amplitude from the normal form (5 %)."""
    h = points[name][which]
    assert h.l1 < 0
    branch = hopf.cycle_branch(h, max_points=2, flow="radau", rtol=1e-10)
    first = branch.parameter[0]
    assert np.sign(first - h.value) == h.cycle_side == np.sign(h.dE_r)   # unstable rolling
    assert np.all(branch.stable) and branch.trivial_error.max() < 1e-8
    assert branch.amplitude[0] == pytest.approx(h.psi_coefficient * np.sqrt(abs(first - h.value)),
                                                rel=0.05)


@pytest.fixture(scope="module")
def bistable(points):
    h = points["V0"][1]
    flow = h.system.flow(rtol=1e-10)
    branch = hopf.cycle_branch(h, max_points=40, flow=flow, rtol=1e-10, ds=0.2, ds_max=1.0,
                               max_amplitude=0.33, values=[2420.0 / h.system.scale[0]])
    return h, flow, branch


def test_subcritical_point_folds_into_a_stable_cycle(bistable):
    h, _, branch = bistable
    assert h.l1 > 0 and h.cycle_side == 1 and h.dE_r < 0     # cycles where rolling is stable
    first = branch.parameter[0]
    assert first > h.value and branch.unstable[0] == 1
    assert branch.amplitude[0] == pytest.approx(h.psi_coefficient * np.sqrt(first - h.value),
                                                rel=0.05)
    folds = [sp for sp in branch.special if sp.kind == "fold"]
    assert len(folds) == 1
    fold = folds[0]
    assert h.value < fold.parameter < 1.1 * h.value
    mu = np.sort(np.abs(fold.orbit.multipliers - 1.0))
    assert mu[1] < 1e-5                                       # a second multiplier at 1
    i = fold.index
    assert np.all(branch.unstable[:i] == 1) and np.all(branch.unstable[i + 1:] == 0)
    # the trivial multiplier is 1 to 1e-8, except next to the fold, where a
    # second multiplier within 1e-2 of 1 makes the pair near-double
    # (continue_cycles then checks Phi f(x0) = f(x0) instead)
    ordinary = branch.label == ""
    loose = ordinary & (branch.trivial_error > 1e-8)
    gap = np.sort(np.abs(branch.multipliers - 1.0), axis=1)[:, 1]
    assert np.all(gap[loose] < 1e-2) and loose.sum() <= 3
    assert branch.trivial_error[ordinary].max() < 1e-6


def test_bistable_range_by_long_simulation(bistable):
    """At V0 = 2420 in/s (inside the bistable range): the stable cycle is
    what the free 8-state model settles on, and the unstable one separates
    decay from growth."""
    h, _, branch = bistable
    at = [i for i in np.flatnonzero(branch.label == "value")]
    assert len(at) == 2
    inner, outer = sorted(at, key=lambda i: branch.amplitude[i])
    rs = h.system
    s = np.array([2420.0 / rs.scale[0]])
    eq = hopf.steady_rolling(rs.parameters(s), MODEL)
    t, x = hopf.long_simulation(rs, s, branch.x0[outer] + 1e-3 * (branch.x0[outer] - eq), 6.0)
    amplitude, period = hopf.oscillation(t, x[:, 2], 20)
    assert amplitude == pytest.approx(branch.amplitude[outer], rel=5e-3)
    assert period == pytest.approx(branch.period[outer], rel=5e-3)
    offset = branch.x0[inner] - eq
    t, x = hopf.long_simulation(rs, s, eq + 0.8 * offset, 25.0, dt=1e-3)
    assert np.abs(x[-1000:, 2]).max() < 0.2 * branch.amplitude[inner]
    t, x = hopf.long_simulation(rs, s, eq + 1.2 * offset, 25.0, dt=1e-3)
    amplitude, period = hopf.oscillation(t, x[:, 2], 10)
    assert amplitude == pytest.approx(branch.amplitude[outer], rel=5e-3)
    assert period == pytest.approx(branch.period[outer], rel=5e-3)


def test_bautin_point_on_the_stability_boundary(points):
    """The friction variant's Hopf curve in (V0, T) is the paper model's
    boundary (the tire law is linear at zero slip) and carries one Bautin
    point, where l1 changes sign between the supercritical low-speed and the
    subcritical high-speed part; a one-parameter Hopf point in T at the
    Bautin speed has l1 ~ 0 there, and the curve passes through the V0 Hopf
    points of T = 4 in."""
    curve = hopf.stability_boundary(REF, ds_max=0.05, model=MODEL)
    (V0_b, T_b), = ast.literal_eval(curve.attrs["bautin_V0_T"])
    l1 = curve.l1.values
    assert np.all(l1[curve.V0.values < 0.9 * V0_b] < 0) and np.all(l1[curve.V0.values > 1.1 * V0_b] > 0)
    at = hopf.hopf_point(REF.replace(V0=V0_b), "T", T_b, MODEL)
    assert at.value == pytest.approx(T_b, rel=1e-8)
    assert abs(at.l1) < 1e-3 * np.abs(l1).max()
    for h in points["V0"]:
        T_curve = np.interp(h.value, curve.V0.values, curve["T"].values)
        assert T_curve == pytest.approx(4.0, abs=2e-3)
