"""The nonlinear forced response of the out-of-true wheel (forced_cycles):
against the linear theory of Fig. 10 (forced.py, an independent complex
solve), its beta^2 departure from it, long simulations of the full 8-state
model, and a fold of the friction-limited response located by continuation."""
import math

import numpy as np
import pytest
from scipy.integrate import solve_ivp

from wheelshimmy import Parameters, forced, forced_cycles, models
from wheelshimmy.generated import reduced_model

PSI = reduced_model.Y_NAMES.index("psi")


def _relative_to_linear(params, beta, model="friction"):
    """|psi_1/beta - Y_psi| / |Y_psi|, the complex first harmonic against
    the linear theory's complex amplitude (modulus and phase)."""
    Y = forced.wobble_amplitudes(params, params.V0, params.T)[PSI]
    r = forced_cycles.forced_response(params.replace(beta=beta), model)
    return abs(r.psi1 / beta - Y) / abs(Y)


def test_small_wobble_is_the_linear_theory_of_fig10():
    # at the sharp T = 6 in resonance (Eq. 27) and off it at T = 8 in
    for T, V0 in ((6.0, 1194.0), (8.0, 800.0)):
        params = Parameters.paper().replace(T=T, V0=V0)
        assert _relative_to_linear(params, 1e-6) < 1e-4


def test_departure_from_linear_theory_grows_as_beta_squared():
    # beta -> -beta is half a wheel revolution, so the first harmonic is odd
    # in beta and psi_1/beta = Y (1 + O(beta^2)): doubling beta quadruples it
    params = Parameters.paper().replace(T=8.0, V0=1300.0)
    d1, d2 = (_relative_to_linear(params, beta) for beta in (1e-3, 2e-3))
    assert d1 > 1e-5                  # far above the shooting accuracy (~1e-10)
    assert d2 / d1 == pytest.approx(4.0, rel=0.02)


def test_compiled_flow_is_scipys_radau():
    params = Parameters.paper().replace(T=6.0, V0=1000.0, beta=1e-3)
    system = forced_cycles.ForcedSystem(params, (), "friction")
    z0 = np.linspace(-1.0, 1.0, len(system.states))
    T = system.period(system.s0)
    x_c, phi_c = forced_cycles.CompiledForcedFlow(system)(z0, system.s0, T)
    x_s, phi_s = forced_cycles.ForcedFlow(system)(z0, system.s0, T)
    assert np.abs(x_c - x_s).max() < 1e-7 * np.abs(x_s).max()
    assert np.abs(phi_c - phi_s).max() < 1e-7 * np.abs(phi_s).max()


def _simulated_first_harmonic(model, params, decay_rate, periods=4, samples=64):
    """|psi_1| (rad) of the full 8-state model (SciPy Radau on the generated
    rhs and Jacobian) started from steady rolling and run until the start-up
    transient has decayed by 1e-5, fitted over ``periods`` revolutions at the
    wheel's measured rotation rate (mean and three harmonics)."""
    fm = models.get(model).full_model
    p = params.vector(fm.PARAM_NAMES)

    def rhs(t, x):
        out = np.empty(8)
        fm.rhs(t, x, p, out)
        return out

    def jac(t, x):
        out = np.empty((8, 8))
        fm.jacobian(t, x, p, out)
        return out

    x0 = np.zeros(8)
    x0[fm.STATE_NAMES.index("eta")] = params.eta0
    x0[fm.STATE_NAMES.index("theta_dot")] = -params.V0 / params.R_e
    t_settle = math.log(1e5) / decay_rate
    t_end = t_settle + periods * 2 * math.pi * params.R_e / params.V0
    t = np.linspace(t_settle, t_end, periods * samples + 1)
    sol = solve_ivp(rhs, (0.0, t_end), x0, method="Radau", jac=jac, rtol=1e-8, atol=1e-10,
                    t_eval=t)
    assert sol.success
    theta, psi = sol.y[fm.STATE_NAMES.index("theta")], sol.y[fm.STATE_NAMES.index("psi")]
    omega = -(theta[-1] - theta[0]) / (t[-1] - t[0])
    phase = omega * (t - t[0])
    basis = np.column_stack([np.ones_like(t)] + [g(k * phase) for k in (1, 2, 3)
                                                 for g in (np.cos, np.sin)])
    c = np.linalg.lstsq(basis, psi, rcond=None)[0]
    return math.hypot(c[1], c[2])


@pytest.mark.parametrize("model, beta", [
    # the rolling wheel's spin follows the ground (slip law, no rolling
    # resistance): a finite wobble, 1.9 % above the linear theory
    ("rolling", 0.03),
    # the friction tire's wheel spins freely and is spun down by the mean
    # O(beta^2) road torque of its own shimmy: a small wobble only
    ("friction", 2e-3),
])
def test_held_spin_response_is_the_long_simulation_of_the_8_state_model(model, beta):
    params = Parameters.paper().replace(T=8.0, V0=1300.0, beta=beta, f_r=0.0)
    flow = forced_cycles.ForcedFlow if model == "rolling" else None
    r = forced_cycles.forced_response(params, model, flow=flow)
    assert r.stable
    decay = -math.log(np.abs(r.multipliers).max()) / r.period
    simulated = _simulated_first_harmonic(model, params, decay)
    assert simulated == pytest.approx(r.amplitude, rel=5e-3)
    if model == "rolling":   # the check can tell the nonlinear response from the linear one
        linear = forced.wobble_response(params, params.V0, params.T) * beta
        assert abs(r.amplitude / linear - 1) > 3 * 5e-3


def test_friction_limited_response_folds_and_changes_stability_at_the_fold():
    # beta = 0.03 rad at T = 6 in: the resonance peak leans to lower speed and
    # folds back (a jump); at the fold a Floquet multiplier crosses +1
    params = Parameters.paper().replace(T=6.0, beta=0.03)
    branch = forced_cycles.forced_branch(params, "friction", (1055.0, 1100.0), max_points=40)
    assert len(branch.folds) >= 1
    i = int(np.flatnonzero(branch.label == "fold")[0])
    assert 1055.0 < branch.folds[0] < 1100.0
    # the located fold: its monodromy has a multiplier at 1 (an independent
    # criterion: the continuation locates the fold by the tangent)
    assert np.min(np.abs(branch.multipliers[i] - 1.0)) < 1e-6
    assert branch.stable[i - 1] and not branch.stable[i + 1]
    # beyond the fold the branch turns back to lower speeds on the unstable side
    assert branch.V0[i + 2] < branch.V0[i]


@pytest.mark.parametrize("change, words", [
    ({"beta": 0.0}, "perfect wheel is not forced"),
    ({"beta": 1e-3, "delta_p": 0.1}, "delta_p = 0.1 is out of range"),
])
def test_refuses_what_has_no_forced_response_at_omega_c(change, words):
    with pytest.raises(ValueError, match=words):
        forced_cycles.ForcedSystem(Parameters.paper().replace(**change), (), "friction")


def test_amplitude_map_finds_a_bistable_point_and_its_cycle_is_the_shooting_orbit():
    from wheelshimmy import hopf, shimmy_map, sweep
    from wheelshimmy.numerics import cycles

    params = Parameters.paper()
    # T = 4 in, V0 = 2400 in/s: just beyond the high-speed Hopf point, so
    # rolling is linearly stable, yet the large start settles on a cycle
    ds = sweep.sweep("amplitude", {"T": [4.0], "V0": [2400.0]}, params, model="friction")
    assert ds.attrs["model_variant"] == "friction"
    assert linear_growth(params, 2400.0, 4.0) < 0
    assert ds.bistable.item() == 1 and ds.amplitude_small.item() == 0
    amplitude = ds.amplitude.item()
    assert amplitude > 0.1
    # shooting on the autonomous 6-state system (hopf.RollingSystem, SciPy's
    # DOP853 flow) from the settled state: a stable orbit of that amplitude
    at = params.replace(T=4.0, V0=2400.0)
    run = shimmy_map.settled_shimmy(at, shimmy_map.DEFAULTS["psi_large"], model="friction")
    rs = hopf.RollingSystem(at, (), models.get("friction"))
    flow = cycles.ScipyFlow(rs.system, method="DOP853", rtol=1e-10, atol=1e-10)
    k = rs.states.index("psi")
    t = np.linspace(0.0, 0.3, 3001)
    psi = flow._state(run.u, rs.s0, 0.3, t_eval=t)[k]
    up = np.flatnonzero((psi[:-1] < 0) & (psi[1:] >= 0))
    period = (t[up[-1]] - t[up[0]]) / (len(up) - 1)
    orbit = cycles.periodic_orbit(rs.system, flow, run.u, period, rs.s0,
                                  measure=lambda s: float(np.ptp(s[:, k]) / 2))
    assert amplitude == pytest.approx(orbit.amplitude, rel=5e-3)
    assert orbit.stable
    # T = 5.6 in, V0 = 1000 in/s: beyond the Hopf point T = 5.5076 in even
    # the large start decays: the gear rolls straight
    assert linear_growth(params, 1000.0, 5.6) < 0
    straight = shimmy_map.settled_shimmy(params.replace(T=5.6), 0.3, model="friction")
    assert shimmy_map.OUTCOMES[straight.outcome] == "decayed"


def linear_growth(params, V0, T):
    """E_max (1/s) of [B] (Eq. 24): the linear verdict on steady rolling."""
    from wheelshimmy import linear
    return linear.shimmy_mode(params, V0, T).E_max
