"""The full model's rolling orbit and its shimmy Floquet exponents (`orbit`).

Independent references: the constant-coefficient limit (perfect wheel: the
monodromy is expm(J P), so E_max is an eigenvalue of the Jacobian), the
harmonic balance of the derivation (`loads.normal_load`) for the load along
the orbit, long free simulations for the periodicity and for the force that
holds the spin (a straight-line fit of the spin rate, not the shooting), and
Eq. 24 itself with the trail following the load for what Eq. 24 leaves out.
"""
import math
import subprocess
import sys

import numpy as np
import pytest

from wheelshimmy import Parameters
from wheelshimmy import floquet as fq
from wheelshimmy.generated import full_model, reduced_model
from wheelshimmy.linear import resonance_speed, shimmy_mode
from wheelshimmy.loads import normal_load
from wheelshimmy.orbit import LATERAL, lateral_matrix, orbit_exponents, rolling_orbit
from wheelshimmy.params import ParameterError
from wheelshimmy.simulate import simulate, simulate_batch, steady_rolling

PAPER = Parameters.paper()


def first_harmonic(orbit, values):
    """(amplitude, phase) of values = a0 + amplitude cos(omega t - phase) over the period."""
    c = np.fft.rfft(values[:-1])[1] * 2.0 / (values.size - 1)
    return abs(c), -np.angle(c)


def test_perfect_wheel_orbit_is_steady_rolling_and_e_max_an_eigenvalue():
    wheel = PAPER.replace(V0=1500.0, T=4.0)
    result = orbit_exponents(wheel)
    orbit = result.orbit
    assert abs(orbit.F_x) < 1e-9
    assert np.ptp(orbit.state("eta")) < 1e-12 and abs(orbit.state("eta")[0] - wheel.eta0) < 1e-12
    assert np.allclose(orbit.state("theta_dot"), -wheel.V0 / wheel.R_e, rtol=1e-12, atol=0)
    J = np.empty((8, 8))
    full_model.jacobian(0.0, steady_rolling(wheel), wheel.vector(full_model.PARAM_NAMES), J)
    eigenvalues = np.linalg.eigvals(J[np.ix_(LATERAL, LATERAL)])
    assert abs(result.e_max - eigenvalues.real.max()) < 1e-9
    # and close to Eq. 24's E_r (only the gravity steering moment is dropped there)
    assert abs(result.e_max - shimmy_mode(wheel, 1500.0, 4.0).E_r) < 0.05


@pytest.mark.parametrize("source, change", [("imbalance", {"e1": 0.25}),
                                            ("out_of_round", {"e3": 0.05})])
def test_load_along_the_orbit_is_the_harmonic_balance_one(source, change):
    wheel = PAPER.replace(V0=1500.0, T=4.0, **change)
    orbit = rolling_orbit(wheel)
    amplitude, phase = first_harmonic(orbit, orbit.N)
    expected = normal_load(wheel, source)
    assert abs(amplitude / expected.delta_N - 1.0) < 0.02
    assert abs(math.remainder(phase - expected.phase, 2.0 * math.pi)) < 0.02
    assert abs(np.mean(orbit.N[:-1]) / wheel.N0 - 1.0) < 0.01


def test_orbit_repeats_in_a_long_run_and_its_force_holds_the_spin():
    wheel = PAPER.replace(V0=2200.0, T=4.25, e1=0.25)
    orbit = rolling_orbit(wheel)
    assert orbit.residual < 1e-10
    assert -10.0 < orbit.F_x < 0.0            # a rolling resistance
    periods = 8
    t = np.arange(periods + 1) * orbit.period
    run = simulate(orbit.params, t[-1], orbit.x0, t_eval=t, rtol=1e-12, atol=1e-13)
    heave = run.x[:, [3, 6, 7]] - orbit.x0[[3, 6, 7]]
    assert np.max(np.abs(heave) / [1.0, wheel.V0 / wheel.R_e, 1.0]) < 1e-7
    assert np.allclose(run.state("theta"), -2.0 * math.pi * np.arange(periods + 1), atol=1e-8)
    # independent estimate: the spin acceleration is linear in F_x; fit it in two runs
    runs = [wheel.replace(F_x=0.0), wheel.replace(F_x=-5.0)]
    t_eval = np.linspace(0.0, 1.5, 1501)
    results = simulate_batch(runs, 1.5, np.array([steady_rolling(r, 1e-6) for r in runs]),
                             t_eval=t_eval)
    keep = t_eval > 0.3
    slopes = [np.polyfit(r.t[keep], r.state("theta_dot")[keep], 1)[0] for r in results]
    assert slopes[0] > 0.0                    # theta' < 0: the free wheel slows down
    assert abs(-5.0 * slopes[0] / (slopes[0] - slopes[1]) / orbit.F_x - 1.0) < 0.01


@pytest.mark.parametrize("change, word", [({"e2": 0.1}, "e2"), ({"beta": 0.01}, "beta"),
                                          ({"delta_p": 0.1}, "delta_p")])
def test_asymmetric_or_road_excited_wheels_are_refused(change, word):
    with pytest.raises(ParameterError, match=word):
        rolling_orbit(PAPER.replace(V0=1500.0, T=4.0, **change))


@pytest.mark.parametrize("T", [3.0, 4.5, 6.0])
def test_what_eq24_leaves_out_is_the_trail_change_and_the_eccentric_mass(T):
    """Along omega_c = 2 omega_s: the full model's lateral equation along the
    orbit with e1 = 0 in it (the eccentric-mass terms out, the orbit's
    heave, load and spin kept) agrees with Eq. 24 once the trail follows the
    tire deflection, dT = -(N - N0) tan(nu)/K_T; without that Eq. 24 is
    further off, and the eccentric-mass terms account for the rest."""
    V0 = resonance_speed(PAPER, T, 2)
    wheel = PAPER.replace(V0=V0, T=T, e1=0.25)
    full = orbit_exponents(wheel)
    orbit = full.orbit
    without_mass, _ = fq.converged_monodromy(
        lateral_matrix(orbit, orbit.params.replace(e1=0.0)), orbit.period)
    load = normal_load(wheel, "imbalance")
    p = wheel.vector(reduced_model.PARAM_NAMES)

    def eq24(t, trail_follows):
        dN = load.delta_N * math.cos(load.omega * t)
        trail = T - dN * math.tan(wheel.nu) / wheel.K_T if trail_follows else T
        out = np.empty((4, 4))
        reduced_model.matrix(V0, trail, wheel.N0 + dN, p, out)
        return out

    e24, _ = fq.converged_monodromy(lambda t: eq24(t, False), orbit.period)
    e24_trail, _ = fq.converged_monodromy(lambda t: eq24(t, True), orbit.period)
    assert abs(e24_trail.e_max - without_mass.e_max) < 0.08
    assert abs(e24.e_max - without_mass.e_max) > 0.13
    assert abs(full.e_max - without_mass.e_max) < 0.4
    assert abs(full.e_max - e24.e_max) > 0.1


def test_command_line_full_model(tmp_path):
    params = tmp_path / "unbalanced.toml"
    PAPER.replace(e1=0.25).to_toml(params)
    run = lambda *a: subprocess.run(  # noqa: E731
        [sys.executable, "-m", "wheelshimmy", "floquet", "--params", str(params), *a],
        capture_output=True, text=True, timeout=300)
    ok = run("--V0", "2200", "--T", "4.25", "--full-model")
    assert ok.returncode == 0, ok.stderr
    expected = orbit_exponents(PAPER.replace(V0=2200.0, T=4.25, e1=0.25))
    assert f"E_max = {expected.e_max:.6g} 1/s" in ok.stdout
    assert f"F_x holding the spin = {expected.orbit.F_x:.6g} lb" in ok.stdout
    bad = run("--full-model", "--delta-N", "100")
    assert bad.returncode == 2 and "--delta-N cannot be combined with --full-model" in bad.stderr


def test_full_model_and_eq24_agree_off_the_parametric_resonance():
    """Fig. 17 (T = 4.3 in): off the omega_c = 2 omega_s tongue the imbalance
    barely moves E_max and the two routes agree; on it the full model loses
    more stability than Eq. 24."""
    T = 4.3
    V_res = resonance_speed(PAPER, T, 2)
    for V0, on_tongue in ((V_res - 80.0, False), (V_res, True), (V_res + 80.0, False)):
        wheel = PAPER.replace(V0=V0, T=T, e1=0.25)
        load = normal_load(wheel, "imbalance")
        e24 = fq.shimmy_exponents(PAPER, V0, T, load.delta_N, load.omega).e_max
        full = orbit_exponents(wheel).e_max
        E_r = shimmy_mode(PAPER, V0, T).E_r
        if on_tongue:
            assert full > e24 + 0.2 and e24 > E_r + 0.3
        else:
            assert abs(full - e24) < 0.05 and abs(e24 - E_r) < 0.05


def test_rolling_wheel_orbit_needs_no_calibrated_force():
    """spin = rolling: the slip force holds the spin, so the shooting finds the
    orbit (and its period) with F_x left alone; the mean slip force balances the
    rolling resistance -f_r N0 plus the suspension damper's losses, which the free
    wheel's calibrated F_x measures (the paper model's orbit, an independent run)."""
    wheel = PAPER.replace(V0=2200.0, T=4.25, e1=0.25)
    free = rolling_orbit(wheel)
    rolling = rolling_orbit(wheel, model="rolling")
    assert rolling.model.name == "rolling" and rolling.params.F_x == wheel.F_x == 0.0
    assert rolling.residual < 1e-10
    assert abs(rolling.state("theta")[-1] + 2.0 * math.pi) < 1e-9
    # a little longer than 2 pi R_e / V0: the wheel slips by ~f_r N0 / C_kappa
    revolution = 2.0 * math.pi * wheel.R_e / wheel.V0
    slip = rolling.period / revolution - 1.0
    assert 0.0 < slip < 2 * wheel.f_r * wheel.N0 / wheel.C_kappa
    expected = -wheel.f_r * wheel.N0 + free.F_x
    assert rolling.F_x == pytest.approx(expected, rel=0.03)
    # the orbit repeats in a run of the rolling model (the spin is held)
    run = simulate(rolling.params, 4 * rolling.period, rolling.x0,
                   t_eval=np.arange(5) * rolling.period, rtol=1e-12, atol=1e-13, model="rolling")
    assert np.allclose(run.state("theta"), -2.0 * math.pi * np.arange(5), atol=1e-8)
