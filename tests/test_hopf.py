"""Equilibria and Hopf points of the full model (wheelshimmy.hopf) against
independent routes:

* the wheel angle is cyclic in the generated kernels (and is not, once the
  wheel is out of true: the check can fail); steady rolling is the static
  balance of Parameters.eta0;
* each Hopf point against the bisection of the largest real part of the
  eigenvalues of the generated Jacobian at steady rolling (LAPACK);
* against [B] of Eq. 24: exactly the E_r = 0 of the undropped lateral block
  (reduced_model.matrix_undropped), and Fig. 9's [B] (reduced_model.matrix)
  within the first-order shift of the one term Eq. 24 drops (the gravity
  steering moment, derivation/linearise.py DROPPED), computed from [B]'s
  own eigenvectors;
* l1 from differences of the analytic Jacobian against l1 from differences
  of the rhs alone, at two step sizes;
* the sign of the linear growth on each side and the subcritical Hopf
  bifurcation (l1 > 0) by long simulations of the 8-state model
  (wheelshimmy.simulate, spin free), started inside and outside the
  normal-form amplitude of the unstable cycle.
"""
import types

import numpy as np
import pytest
from scipy.optimize import brentq

from wheelshimmy import Parameters, hopf, simulate, validity
from wheelshimmy.generated import full_model, reduced_model
from wheelshimmy.numerics import equilibria
from wheelshimmy.numerics.system import System

PAPER = Parameters.paper()
STATE = {name: i for i, name in enumerate(full_model.STATE_NAMES)}
KEEP = [i for n, i in STATE.items() if n not in ("theta", "theta_dot")]
LATERAL = [STATE[n] for n in ("Delta", "psi_t", "psi", "psi_dot")]


def _jacobian(par):
    """The generated 8 x 8 Jacobian at simulate.steady_rolling (psi = 0)."""
    J = np.empty((8, 8))
    full_model.jacobian(0.0, simulate.steady_rolling(par), par.vector(full_model.PARAM_NAMES), J)
    return J


def _max_real(par):
    return np.linalg.eigvals(_jacobian(par)[np.ix_(KEEP, KEEP)]).real.max()


def _B(function, par, V0, T):
    B = np.empty((4, 4))
    function(V0, T, par.N0, par.vector(reduced_model.PARAM_NAMES), B)
    return B


def _E_r(function, par, V0, T):
    return np.linalg.eigvals(_B(function, par, V0, T)).real.max()


def _root(g, x, rel):
    return brentq(g, x * (1 - rel), x * (1 + rel), xtol=1e-14 * abs(x), rtol=1e-15)


# -- the autonomous system ------------------------------------------------------

def test_theta_is_cyclic_only_for_the_perfect_wheel():
    rng = np.random.default_rng(7)

    def spread(par):
        p = par.vector(full_model.PARAM_NAMES)
        worst = 0.0
        for _ in range(20):
            x = simulate.steady_rolling(par) + rng.uniform(-0.3, 0.3, 8)
            vals = []
            for theta in (0.0, 1.3, 4.0):
                x[STATE["theta"]] = theta
                f, J = np.empty(8), np.empty((8, 8))
                full_model.rhs(0.0, x, p, f)
                full_model.jacobian(0.0, x, p, J)
                vals.append(np.concatenate([f, J.ravel()]))
            worst = max(worst, np.abs(np.diff(vals, axis=0)).max() / np.abs(vals[0]).max())
        return worst

    assert spread(PAPER) < 1e-14
    assert spread(PAPER.replace(e3=0.05)) > 1e-4
    with pytest.raises(ValueError, match="e1 = 0.1 is out of range"):
        hopf.RollingSystem(PAPER.replace(e1=0.1), ("V0",))
    with pytest.raises(ValueError, match="beta cannot be free"):
        hopf.RollingSystem(PAPER, ("beta",))


def test_model_depending_on_theta_is_refused():
    """A model given as a module-like object (the registry's interface)
    whose rhs depends on theta (a road-like term) is refused; the same
    object without that term is accepted."""
    import numba

    @numba.njit
    def rhs_road(t, x, p, out):
        full_model.rhs(t, x, p, out)
        out[5] += 1e-3 * np.cos(x[4])

    def model(rhs):
        return types.SimpleNamespace(rhs=rhs, jacobian=full_model.jacobian,
                                     STATE_NAMES=full_model.STATE_NAMES,
                                     PARAM_NAMES=full_model.PARAM_NAMES)

    with pytest.raises(ValueError, match="depends on the wheel angle theta"):
        hopf.RollingSystem(PAPER, ("V0",), model=model(rhs_road))
    x = hopf.steady_rolling(PAPER, model=model(full_model.rhs))
    assert x[hopf.RollingSystem(PAPER, ()).states.index("eta")] == pytest.approx(PAPER.eta0)


@pytest.mark.parametrize("V0, T, N0", [(200.0, 1.0, 3100.0), (2500.0, 7.0, 4000.0)])
def test_steady_rolling_is_the_static_balance(V0, T, N0):
    par = PAPER.replace(V0=V0, T=T, N0=N0)
    x = hopf.steady_rolling(par)
    expected = np.zeros(6)
    expected[hopf.RollingSystem(par, ()).states.index("eta")] = par.eta0
    np.testing.assert_allclose(x, expected, rtol=0, atol=1e-12)


def test_out_of_domain_parameter_is_refused():
    with pytest.raises(ValueError, match="C1 = .* out of range"):
        hopf.hopf_points(PAPER, "N0", np.linspace(3000.0, 1000.0, 5)[::-1])


# -- Hopf points ------------------------------------------------------------------

CASES = [  # (field, scan grid, other fields): the paper's Hopf points
    ("V0", np.linspace(50.0, 3000.0, 60), {"T": 4.0}),
    ("T", np.linspace(0.5, 8.0, 30), {"V0": 1000.0}),
    ("C_D", np.linspace(0.0, 100.0, 21), {"V0": 1000.0, "T": 4.0}),
    ("N0", np.linspace(3000.0, 8000.0, 26), {"V0": 1000.0, "T": 4.0}),
]


@pytest.fixture(scope="module")
def points():
    return {name: hopf.hopf_points(PAPER.replace(**others), name, grid)
            for name, grid, others in CASES}


def test_hopf_points_agree_with_the_eigenvalue_crossing(points):
    """Reference case at T = 4 in: unstable from ~118 to ~2345 in/s (two
    points); one point in T at V0 = 1000, in C_D and in N0."""
    assert [len(points[name]) for name, _, _ in CASES] == [2, 1, 1, 1]
    assert 110 < points["V0"][0].value < 125 and 2300 < points["V0"][1].value < 2400
    for name, _, others in CASES:
        base = PAPER.replace(**others)
        for h in points[name]:
            crossing = _root(lambda v: _max_real(base.replace(**{name: v})), h.value, 0.01)
            assert h.value == pytest.approx(crossing, rel=1e-10), name
            lam = np.linalg.eigvals(_jacobian(h.params)[np.ix_(KEEP, KEEP)])
            assert np.abs(lam - 1j * h.omega).min() < 1e-8 * h.omega


@pytest.mark.parametrize("name", ["V0", "T"])
def test_hopf_points_against_eq24(points, name):
    """Exactly [B] before the dropped terms; Fig. 9's [B] within the
    first-order shift of the dropped gravity steering moment."""
    for h in points[name]:
        V0, T = h.params.V0, h.params.T

        def E_r(function, v):
            return _E_r(function, PAPER, v, T) if name == "V0" else _E_r(function, PAPER, V0, v)

        undropped = _root(lambda v: E_r(reduced_model.matrix_undropped, v), h.value, 0.01)
        assert h.value == pytest.approx(undropped, rel=1e-10)
        fig9 = _root(lambda v: E_r(reduced_model.matrix, v), h.value, 0.05)
        shift = _dropped_shift(V0, T, name)
        assert fig9 - h.value == pytest.approx(shift, rel=0.05, abs=1e-9 * h.value)


def _dropped_shift(V0, T, name):
    """First-order shift of [B]'s E_r = 0 in ``name`` caused by removing the
    dropped terms: d E_r = Re(w^H dB v) / (w^H v) with [B]'s left and right
    eigenvectors of the shimmy pair, divided by dE_r/d(name) of [B]."""
    B = _B(reduced_model.matrix, PAPER, V0, T)
    dB = B - _B(reduced_model.matrix_undropped, PAPER, V0, T)
    lam, V = np.linalg.eig(B)
    j = np.argmax(lam.imag)
    wl, Wl = np.linalg.eig(B.T)
    w = Wl[:, np.argmin(np.abs(wl - lam[j]))]
    dE = (w @ dB @ V[:, j] / (w @ V[:, j])).real
    h = 1e-6 * (V0 if name == "V0" else 1.0)
    args = (lambda e: (V0 + e, T)) if name == "V0" else (lambda e: (V0, T + e))
    slope = (_E_r(reduced_model.matrix, PAPER, *args(h))
             - _E_r(reduced_model.matrix, PAPER, *args(-h))) / (2 * h)
    return -dE / slope


@pytest.fixture(scope="module")
def boundary():
    return hopf.stability_boundary(PAPER, ds_max=0.02)


def test_stability_boundary_is_fig9_contour_up_to_the_dropped_term(boundary):
    """Over V0 in [50, 3000], T in [0, 8]: at each point of the full model's
    Hopf curve the trail where [B] (Eq. 24, Fig. 9) has E_r = 0 at that V0
    differs by the first-order shift of the dropped gravity moment (5 %),
    and the undropped [B]'s by round-off."""
    V0, T = boundary.V0.values, boundary["T"].values
    assert V0.min() < 60 and V0.max() > 2990 and np.all(np.diff(V0) > 0)
    assert 5.4 < T.max() < 5.6           # Fig. 9: the stable trail peaks at 5.5 in
    assert np.all(boundary.l1.values > 0)
    worst = 0.0
    for v, t in zip(V0, T):
        undropped = _root(lambda z: _E_r(reduced_model.matrix_undropped, PAPER, v, z), t, 0.01)
        assert t == pytest.approx(undropped, rel=1e-9, abs=1e-9)
        fig9 = _root(lambda z: _E_r(reduced_model.matrix, PAPER, v, z), t, 0.05)
        assert fig9 - t == pytest.approx(_dropped_shift(v, t, "T"), rel=0.05, abs=1e-9)
        worst = max(worst, abs(fig9 - t))
    assert 1e-3 < worst < 0.02           # in: the size of the dropped term's effect
    om = boundary.omega.values
    for i in (0, len(V0) // 2, len(V0) - 1):
        lam = np.linalg.eigvals(_jacobian(PAPER.replace(V0=V0[i], T=T[i]))[np.ix_(KEEP, KEEP)])
        assert np.abs(lam - 1j * om[i]).min() < 1e-7 * om[i]


# -- the first Lyapunov coefficient ---------------------------------------------------

def _rhs_forms(rs, h):
    """B and C from differences of the rhs alone (no Jacobian), step ``h``
    (relative): B by the four-point mixed second difference, C(u, v, w)
    by the eight-point mixed third difference of f."""
    f = rs.system.f

    def split(u):
        return [(u.real, 1.0), (u.imag, 1j)] if np.iscomplexobj(u) else [(u, 1.0)]

    def d2(x, p, u, v):
        out = 0
        for ur, cu in split(np.asarray(u)):
            for vr, cv in split(np.asarray(v)):
                a, b = h * ur, h * vr
                out = out + cu * cv * (f(x + a + b, p) - f(x + a - b, p) - f(x - a + b, p)
                                       + f(x - a - b, p)) / (4 * h * h)
        return out

    def d3(x, p, u, v, w):
        out = 0
        for ur, cu in split(np.asarray(u)):
            for vr, cv in split(np.asarray(v)):
                for wr, cw in split(np.asarray(w)):
                    s = 0
                    for su in (1, -1):
                        for sv in (1, -1):
                            for sw in (1, -1):
                                s = s + su * sv * sw * f(x + h * (su * ur + sv * vr + sw * wr), p)
                    out = out + cu * cv * cw * s / (8 * h ** 3)
        return out

    return System(f=rs.system.f, jac=rs.system.jac, d2=d2, d3=d3)


def test_l1_from_jacobian_agrees_with_l1_from_rhs(points):
    """l1 at the paper's Hopf points (V0 at T = 4, T at V0 = 1000) by the
    numerics layer (differences of the analytic Jacobian) and by third
    differences of the rhs at two steps (0.032 and 0.016 along unit
    directions): the rhs route converges to it as h^2 (measured 3e-7 ->
    8e-8 -> 1e-8, then round-off below h = 8e-3), and both say subcritical
    (l1 > 0)."""
    for h in points["V0"] + points["T"]:
        pt, rs = h.point, h.system
        values = [equilibria.first_lyapunov(_rhs_forms(rs, step), pt.x, pt.p, pt.omega,
                                            pt.q, pt.padj) for step in (3.2e-2, 1.6e-2)]
        errors = [abs(v - h.l1) / abs(h.l1) for v in values]
        assert errors[1] < 1e-6 and errors[1] < 0.35 * errors[0]
        assert h.l1 > 0 and not h.supercritical


# -- simulation of the full model -------------------------------------------------------

def test_simulation_grows_above_and_decays_below_the_hopf_point(points):
    """T at V0 = 1000 in/s, 1 % each side: the growth rate of a 1e-4 rad
    shimmy in the 8-state model has the sign and size d E_r/dT (T - T_H)."""
    h = points["T"][0]
    for rel in (-0.01, 0.01):
        par = h.params.replace(T=h.value * (1 + rel))
        run = simulate.simulate(par, 3.0, simulate.steady_rolling(par, 1e-4), n_out=3001)
        rate = simulate.growth_rate(run, 0.5).rate
        assert rate == pytest.approx(h.dE_r * h.value * rel, rel=0.05)


def test_subcritical_hopf_by_simulation(points):
    """At T = 1.01 T_H (rolling linearly stable) the normal form of the
    subcritical Hopf point puts an unstable cycle at max |psi| = A (0.12 rad):
    the 8-state model, started on the critical eigenvector at 0.7 A, decays;
    at 1.4 A it grows until it stops (|psi| > 0.6 rad, or the load leaves
    the validity domain, whichever comes first)."""
    h = points["T"][0]
    T = h.value * 1.01
    par = h.params.replace(T=T)
    A = h.psi_amplitude(T)
    assert 0.1 < A < 0.15
    q = h.point.q * np.exp(-1j * np.angle(h.point.q[h.system.states.index("psi")]))
    for factor, grows in ((0.7, False), (1.4, True)):
        x0 = simulate.steady_rolling(par)
        x0[KEEP] += factor * A * (q / abs(q[h.system.states.index("psi")])).real
        run = simulate.simulate(par, 6.0, x0, n_out=6001, max_psi=0.6)
        late = np.abs(run.state("psi")[-100:]).max()
        if grows:   # stopped early: |psi| > 0.6 rad, or the load left the domain
            assert not run.success and late > 2 * factor * A
        else:
            assert run.success and late < 0.5 * factor * A


# -- the cycles born at the Hopf points ---------------------------------------------------

@pytest.mark.parametrize("name, which", [("V0", 0), ("V0", 1), ("T", 0)])
def test_cycle_branch_direction_and_amplitude_law(points, name, which):
    """Shooting on the 6-state system: at 1 % from the Hopf point the cycle
    exists on the side l1 and dE_r/dp predict (the side where rolling is
    stable: subcritical), is unstable (one multiplier outside the unit
    circle, the trivial one at 1 to 1e-8), and its steer amplitude is the
    normal form's psi_coefficient sqrt|p - p_H| within 5 %; continued a few
    steps the branch keeps to that side with growing amplitude."""
    h = points[name][which]
    steps = 4 if name == "T" else 2
    branch = hopf.cycle_branch(h, max_points=steps, ds=0.005)
    first = branch.parameter[0]
    assert (first - h.value) / h.value == pytest.approx(0.01 * h.cycle_side, rel=0.2)
    assert np.sign(first - h.value) == -np.sign(h.dE_r)     # rolling stable there
    assert branch.amplitude[0] == pytest.approx(h.psi_coefficient * np.sqrt(abs(first - h.value)),
                                                rel=0.05)
    assert np.all(branch.unstable == 1) and np.all(branch.trivial_error < 1e-8)
    assert np.all(np.sign(branch.parameter - h.value) == h.cycle_side)
    assert np.all(np.diff(branch.amplitude) > 0)


def test_cycle_branch_stops_where_the_load_cycle_leaves_the_domain():
    """With mu1f = 25 mu1v (Eq. 22: mu1 > 0 only above N = 3075 lb) the
    load along the unstable cycle (it falls at second order in psi, ~36 lb
    at 0.12 rad) reaches mu1 = 0 near 0.1 rad: the branch started at 0.1 %
    from the Hopf point ends there with the domain's message, and a start
    at 1 % (0.12 rad) is refused."""
    par = PAPER.replace(mu1f=25 * PAPER.mu1v)
    h = hopf.hopf_points(par, "T", np.linspace(0.5, 8.0, 30))[0]
    branch = hopf.cycle_branch(h, distance=0.001, max_points=40, ds=0.01, ds_max=0.1)
    assert branch.stop_reason.startswith("left the validity domain: tire constant mu1")
    assert 0.05 < branch.amplitude[-1] < 0.12 and len(branch.parameter) >= 2
    with pytest.raises(validity.LoadRangeError, match="mu1 = .* of the shimmy cycle at T = 5.6"):
        hopf.cycle_branch(h, distance=0.01, max_points=2)
