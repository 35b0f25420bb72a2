"""Simulation of the model variants through their compiled integrators
(issue 12): the unilateral contact's phases and the friction-limited tire.

Checked against independent routes and physical laws: the paper model's
run with only the N = 0 event (its lift-off instant), SciPy's Radau on the
paper's kernels (the instant N(t) crosses zero, by bisection on its dense
output) and on the friction variant's kernels; N >= 0, no road loads in
flight; |F_t| <= mu N; the sliding patch's bound on Delta.
"""
import numpy as np
import pytest
from scipy.integrate import solve_ivp
from scipy.optimize import brentq

from wheelshimmy import Parameters, models
from wheelshimmy.simulate import (EVENT_RTOL, EVENT_XTOL, SUCCESS, simulate, simulate_batch,
                                  steady_rolling)

PAPER = Parameters.paper()
ROAD = dict(delta_p=5.0, lam=200.0, V0=2000.0)           # the road case
LOAD_FREE_TIRE = dict(C_v=0.0, C1v=0.0, C1vv=0.0, mu1v=0.0, K1v=0.0, CLv=0.0, N_min=1e-6)
"""Tire constants independent of the load, so that none changes sign at small
loads (with the paper's Eq. 22 C1 vanishes at N = 2187 lb at 2000 in/s), and
N_min = 1e-6 lb: the paper's law down to lift-off (N falls from N_min to 0 in
about 1e-11 s, far inside the event tolerance)."""
UNILATERAL = models.get("unilateral")
FRICTION = models.get("friction")


def scipy_kernels(model, params):
    p = params.vector(model.full_model.PARAM_NAMES)

    def fun(t, x):
        out = np.empty(8)
        model.full_model.rhs(t, np.ascontiguousarray(x), p, out)
        return out

    def jac(t, x):
        out = np.empty((8, 8))
        model.full_model.jacobian(t, np.ascontiguousarray(x), p, out)
        return out

    return fun, jac


def normal_load(model, params, t, x):
    out = np.empty(len(model.full_model.OUTPUT_NAMES))
    model.full_model.outputs(t, np.ascontiguousarray(x), params.vector(model.full_model.PARAM_NAMES),
                             out)
    return out[model.full_model.OUTPUT_NAMES.index("N")]


# -- contact = unilateral ----------------------------------------------------------------

@pytest.fixture(scope="module")
def road_runs():
    params = PAPER.replace(**LOAD_FREE_TIRE, **ROAD)
    t_eval = np.linspace(0.0, 0.2, 401)
    return (params, simulate(params, 0.2, t_eval=t_eval, model=UNILATERAL),
            simulate(params, 0.2, t_eval=t_eval))           # the paper's: stops at N = 0


def _event_tolerance(t):
    return EVENT_XTOL + EVENT_RTOL * t


def test_unilateral_follows_the_paper_model_until_it_lifts_off(road_runs):
    params, uni, paper = road_runs
    assert paper.left_domain and paper.domain_exit.quantity == "N"
    light, lift_off = uni.events[:2]
    assert light.kind == "light load" and light.name == "load"
    assert lift_off.kind == "lift-off" and lift_off.name == "delta"
    # until N = N_min the integrator is in the phase contact, whose kernels are
    # the paper's (the same expressions, the same generated arithmetic), so it
    # takes the paper model's steps: the samples are the same numbers, bitwise
    # (the events never change the steps)
    before = uni.t < light.t
    assert before.sum() > 20
    assert np.array_equal(uni.x[before], paper.x[:before.sum()])
    # N falls from N_min = 1e-6 lb to 0 in ~1e-11 s, within the paper model's
    # step that holds its N = 0: the unilateral run locates N = N_min on that
    # step's polynomial, restarts in the phase light and finds delta = 0 on its
    # first step; the paper model, with only the N event (the load-free tire has
    # no other boundary), stops at N = 0 on the same polynomial: one event
    # tolerance apart
    assert 0 < lift_off.t - light.t < 1e-10
    assert abs(lift_off.t - paper.domain_exit.t) <= _event_tolerance(lift_off.t)
    # the instant the paper model's N(t) crosses zero on SciPy's Radau (rtol 1e-11)
    fun, jac = scipy_kernels(models.get("paper"), params)
    sol = solve_ivp(fun, (0.0, 1.01 * lift_off.t), steady_rolling(params, 0.01), method="Radau",
                    jac=jac, rtol=1e-11, atol=1e-13, dense_output=True)
    crossing = brentq(lambda t: normal_load(models.get("paper"), params, t, sol.sol(t)),
                      0.9 * lift_off.t, sol.t[-1], xtol=1e-15)
    assert abs(crossing - lift_off.t) < 1e-9


CYCLE = ["light load", "lift-off", "touchdown", "full load"]
"""The phase events of one bounce: N falls below N_min, the tire leaves the
ground, lands, and N rises above N_min again."""


def test_unilateral_flies_and_lands_with_N_never_negative(road_runs):
    params, uni, _ = road_runs
    assert uni.status == SUCCESS and uni.success, uni.message
    kinds = [e.kind for e in uni.events]
    assert len(kinds) >= 6 and kinds == (CYCLE * len(kinds))[:len(kinds)]
    # the flight phases are the intervals between a lift-off and the next touchdown
    times = [e.t for e in uni.events if e.name == "delta"]
    assert len(uni.phases) == (len(times) + 1) // 2 >= 2
    for k, (start, end) in enumerate(uni.phases):
        assert start == times[2 * k] and end == (times[2 * k + 1] if 2 * k + 1 < len(times)
                                                  else uni.t[-1])
        assert end > start
    assert "flight phase" in uni.message
    out = uni.all_outputs()
    names = UNILATERAL.full_model.OUTPUT_NAMES
    N, F_t, M_t, delta = (out[:, names.index(n)] for n in ("N", "F_t", "M_t", "delta"))
    assert np.all(N >= 0.0)
    assert all(normal_load(UNILATERAL, params, e.t, e.x) >= 0.0 for e in uni.events)
    flying = np.zeros(uni.t.size, dtype=bool)
    for start, end in uni.phases:
        flying |= (uni.t > start) & (uni.t < end)
    assert flying.sum() > 50
    assert np.all(delta[flying] < 0) and np.all(N[flying] == 0)
    assert np.all(F_t[flying] == 0) and np.all(M_t[flying] == 0)
    assert np.all(delta[~flying] > 0)
    # at each located event its function is zero to the event tolerance
    # (|delta'| <= 100 in/s here, so |N'| <= 100 K_T lb/s)
    d = uni.model.module("integrators")
    rate = {"delta": 100.0, "load": 100.0 * params.K_T}
    for e in uni.events:
        g = np.empty(d.N_EVENTS)
        d.events(e.t, e.x, params.vector(UNILATERAL.full_model.PARAM_NAMES),
                 np.r_[1.0, params.vector(UNILATERAL.reduced_model.PARAM_NAMES)], g)
        assert abs(g[d.EVENT_LABELS.index(e.name)]) < rate[e.name] * 2 * _event_tolerance(e.t)


def test_unilateral_batch_finds_the_phases_of_single_runs(road_runs):
    params, uni, _ = road_runs
    batch, = simulate_batch([params], 0.2, t_eval=uni.t, model=UNILATERAL)
    assert np.array_equal(batch.x, uni.x) and batch.phases == uni.phases


@pytest.fixture(scope="module")
def papers_tire_runs():
    """The issue's road case on the paper's tire (N_min = 2800 lb): the
    unilateral run, and the paper model's, which stops at mu1 = 0 in contact."""
    params = PAPER.replace(**ROAD, model="unilateral")
    t_eval = np.linspace(0.0, PAPERS_TIRE_T_END, 241)
    return (params, simulate(params, PAPERS_TIRE_T_END, t_eval=t_eval, model=UNILATERAL),
            simulate(params, PAPERS_TIRE_T_END, t_eval=t_eval, model="paper"))


PAPERS_TIRE_T_END = 0.2
"""s: two flights (measured: 0.0236-0.0567 s and 0.1208-0.1581 s); |psi| stays
below 0.3 rad (the shimmy grows, about threefold per road period lam/V0 =
0.1 s, and passes max_psi = 0.5 rad at 0.35 s)."""


def test_with_the_papers_tire_it_follows_the_paper_model_until_N_min(papers_tire_runs):
    params, uni, paper = papers_tire_runs
    # the paper model leaves its domain at mu1 = 0 (N = 2366 lb; C1 = 0 would
    # follow at 2187 lb at 2000 in/s)
    assert paper.left_domain and paper.domain_exit.quantity == "mu1"
    assert paper.domain_exit.N == pytest.approx(PAPER.N_ref - PAPER.mu1f / PAPER.mu1v, abs=1e-6)
    # the first instant the paper model's N(t) falls to N_min: SciPy's Radau
    # (rtol 1e-11) on the paper's kernels, an event on N - N_min
    fun, jac = scipy_kernels(models.get("paper"), params)

    def light(t, x):
        return normal_load(models.get("paper"), params, t, x) - params.N_min
    light.terminal, light.direction = True, -1
    sol = solve_ivp(fun, (0.0, paper.domain_exit.t), steady_rolling(params, 0.01), method="Radau",
                    jac=jac, rtol=1e-11, atol=1e-13, events=light)
    t_light = sol.t_events[0][0]
    light = uni.events[0]
    assert light.kind == "light load" and abs(light.t - t_light) < 1e-9
    # until then the integrator is in the phase contact, on the paper's kernels:
    # the paper model's steps, the same samples bitwise
    n = int((uni.t < light.t).sum())
    assert n > 20 and np.array_equal(uni.t[:n], paper.t[:n])
    assert np.array_equal(uni.x[:n], paper.x[:n])
    scale = np.abs(paper.x[:n]).max()
    # and they part after it, before the paper's run stops: the light-load
    # law is not the paper's
    m = int(np.isin(paper.t, uni.t).sum())
    assert m > n
    assert np.abs(uni.x[n:m] - paper.x[n:m]).max() > 1e-8 * scale          # measured 1e-6


def test_with_the_papers_tire_it_flies_and_lands_with_N_never_negative(papers_tire_runs):
    params, uni, _ = papers_tire_runs
    assert uni.status == SUCCESS and uni.success, uni.message
    assert uni.domain_exit is None and uni.t[-1] == PAPERS_TIRE_T_END
    assert np.abs(uni.state("psi")).max() < 0.5
    kinds = [e.kind for e in uni.events]
    assert kinds == (CYCLE * len(kinds))[:len(kinds)]
    assert len(uni.phases) >= 2 and "flight phase" in uni.message
    times = [e.t for e in uni.events if e.name == "delta"]
    for k, (start, end) in enumerate(uni.phases):
        assert start == times[2 * k] and end > start
    out = uni.all_outputs()
    names = UNILATERAL.full_model.OUTPUT_NAMES
    N, F_t, M_t, N_c = (out[:, names.index(n)] for n in ("N", "F_t", "M_t", "N_c"))
    assert np.all(N >= 0.0)
    assert all(normal_load(UNILATERAL, params, e.t, e.x) >= 0.0 for e in uni.events)
    flying = np.zeros(uni.t.size, dtype=bool)
    for start, end in uni.phases:
        flying |= (uni.t > start) & (uni.t < end)
    assert flying.sum() > 20
    assert np.all(N[flying] == 0) and np.all(F_t[flying] == 0) and np.all(M_t[flying] == 0)
    # in contact Eq. 22 is taken at max(N, N_min), where every constant is > 0
    assert np.all(N_c == np.maximum(N, params.N_min))
    assert ((N > 0) & (N < params.N_min)).sum() > 5                  # the light-load range
    tc = params.tire_constants(N_c, params.V0)
    assert all(np.all(getattr(tc, name) > 0) for name in ("C", "C1", "K1", "C_L", "mu1"))


# -- lateral_force = friction --------------------------------------------------------------

UNSTABLE = PAPER.replace(V0=1000.0, T=4.0)               # E_r = +5.5 1/s for Eq. 24


def test_friction_limited_shimmy_respects_the_friction_bounds():
    result = simulate(UNSTABLE, 2.5, model=FRICTION, max_psi=3.0)
    assert result.success, result.message
    out = result.all_outputs()
    names = FRICTION.full_model.OUTPUT_NAMES
    N, F_t = out[:, names.index("N")], out[:, names.index("F_t")]
    assert np.all(np.abs(F_t) <= UNSTABLE.mu * N)
    assert np.abs(F_t).max() > 0.99 * UNSTABLE.mu * N.min()          # it saturates
    # the patch slides: Delta' = (F_t - K1 Delta)/C_L with |F_t| < mu N, so Delta
    # cannot grow while |Delta| > mu N / K1: |Delta(t)| <= the running maximum of
    # mu N / K1 (Eq. 22 at the load) since the start (Delta(0) = 0)
    K1 = np.array([UNSTABLE.tire_constants(n, UNSTABLE.V0).K1 for n in N])
    reach = np.maximum.accumulate(UNSTABLE.mu * N / K1)
    assert np.all(np.abs(result.state("Delta")) <= reach * (1 + 1e-9))
    # a bounded oscillation, not exponential growth (Eq. 24: a factor 15 per 0.5 s)
    psi = result.state("psi")
    amplitude = [np.abs(psi[(result.t >= a) & (result.t < a + 0.5)]).max() for a in (1.5, 2.0)]
    assert 0.3 < amplitude[1] < 1.2 and amplitude[1] / amplitude[0] < 1.2


def test_friction_variant_agrees_with_scipy_radau_on_its_kernels():
    # from a large steer angle, so that the force saturates within the run
    t_eval = np.linspace(0.0, 0.15, 151)
    x0 = steady_rolling(UNSTABLE, 0.3)
    ours = simulate(UNSTABLE, 0.15, x0, t_eval=t_eval, model=FRICTION, rtol=1e-10, atol=1e-12)
    ref = simulate(UNSTABLE, 0.15, x0, t_eval=t_eval, model=FRICTION, rtol=1e-10, atol=1e-12,
                   method="scipy-Radau")
    assert ours.success and ref.success
    F_t, N = (ours.outputs(name) for name in ("F_t", "N"))
    assert np.abs(F_t / (UNSTABLE.mu * N)).max() > 0.9           # tanh r, r > 1.4: saturated
    assert np.abs(ours.x - ref.x).max() <= 1e-7 * np.abs(ref.x).max()
