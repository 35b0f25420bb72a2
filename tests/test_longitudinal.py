"""Ref. [15]: accelerations and braking-traction forces.

Independent checks:
* the F_x term of [B] against the moment of the force about the steering
  axis, built here from the frames of design.md with cross products, and
  the eigenvalue shift it causes against first-order perturbation theory
  (left and right eigenvectors by SciPy, not by the module);
* the adiabatic correction against a run of dY/dt = [B](V0 + a t) Y by
  SciPy's solve_ivp; the static load shift under acceleration against the
  statics of the inclined strut;
* the windowed growth rate against a synthetic signal of known drifting
  rate and frequency;
* the paper's claims with tolerances computed here from shimmy_mode
  (WKB scale |d lambda/dt|/omega_s) and the strut statics.
"""
import math
import subprocess
import sys

import numpy as np
import pytest
import scipy.linalg
from scipy.integrate import cumulative_trapezoid, solve_ivp

from wheelshimmy import Parameters
from wheelshimmy.generated import full_model, reduced_model
from wheelshimmy.linear import shimmy_mode, stability_map
from wheelshimmy.longitudinal import (ESTIMATOR_FLOOR, LANDING, NEGLIGIBLE_RATE, SMALL_CHANGE,
                                      TAKE_OFF, accelerated_equilibrium, acceleration_run,
                                      adiabatic_correction, braking_effect, critical_trail,
                                      windowed_growth_rates)
from wheelshimmy.simulate import SimulationResult, simulate, steady_rolling

PAPER = Parameters.paper()


def B_matrix(params, V0, T, N=None):
    B = np.empty((4, 4))
    reduced_model.matrix(V0, T, params.N0 if N is None else N,
                         params.vector(reduced_model.PARAM_NAMES), B)
    return B


def I_psi(params, V0, T):
    """The steering inertia that divides the psi'' row of [B], read off the
    damper term: B44 = -(C_D + ...)/I_psi, so dB44/dC_D = -1/I_psi."""
    dB = B_matrix(params.replace(C_D=params.C_D + 1.0), V0, T) - B_matrix(params, V0, T)
    return -1.0 / dB[3, 3]


# -- the F_x term of [B] -----------------------------------------------------------

def steering_moment_per_unit(nu, T):
    """Moments about the steering axis (unit vector K.y) of a force F_x N.x
    and of a cornering force F_t n at the contact point, per unit force and
    per unit lateral deflection Delta, for psi = 0 (design.md's frames:
    K = N rotated about N.z by nu; the axis meets the road at P1; the
    contact point lies T behind P1 and Delta along n = l x N.y, l = N.x)."""
    Nx, Ny, Nz = np.eye(3)
    Ky = math.cos(nu) * Ny - math.sin(nu) * Nx        # top of the axis leans back (-x)
    n = np.cross(Nx, Ny)
    def moment(force, delta):
        r = -T * Nx + delta * n                        # P1 -> contact point, on the road
        return np.cross(r, force) @ Ky
    fx = moment(Nx, 1.0) - moment(Nx, 0.0)             # per unit F_x, per unit Delta
    ft = moment(n, 1.0)                                # per unit F_t (F_t = K1 Delta)
    return fx, ft


@pytest.mark.parametrize("V0, T", [(300.0, 2.0), (900.0, 5.5), (2500.0, 4.0)])
def test_fx_enters_B_as_its_moment_about_the_steering_axis(V0, T):
    fx_arm, ft_arm = steering_moment_per_unit(PAPER.nu, T)
    assert fx_arm == pytest.approx(math.cos(PAPER.nu), rel=1e-12)   # the geometry: Delta cos(nu)
    inertia = I_psi(PAPER, V0, T)
    dB = B_matrix(PAPER.replace(F_x=1.0), V0, T) - B_matrix(PAPER, V0, T)
    others = np.delete(dB.ravel(), 3 * 4 + 0)
    assert np.all(others == 0.0)                        # only the psi'' row, Delta column
    assert dB[3, 0] * inertia == pytest.approx(fx_arm, rel=1e-9)
    # the same sign convention as the cornering force's moment T cos(nu) K1 Delta
    dK = B_matrix(PAPER.replace(K1f=PAPER.K1f + 1.0), V0, T) - B_matrix(PAPER, V0, T)
    assert dK[3, 0] * inertia == pytest.approx(ft_arm, rel=1e-9)
    # the full model (exact kinematics), linearised, carries the same term and no other
    p0, p1 = (q.vector(full_model.PARAM_NAMES) for q in (PAPER.replace(V0=V0, T=T),
                                                         PAPER.replace(V0=V0, T=T, F_x=1.0)))
    x = steady_rolling(PAPER.replace(V0=V0, T=T), 0.0)
    J0, J1 = np.empty((8, 8)), np.empty((8, 8))
    full_model.jacobian(0.0, x, p0, J0)
    full_model.jacobian(0.0, x, p1, J1)
    lateral = [full_model.STATE_NAMES.index(s) for s in ("Delta", "psi_t", "psi", "psi_dot")]
    dJ = (J1 - J0)[np.ix_(lateral, lateral)]
    assert dJ[3, 0] == pytest.approx(dB[3, 0], rel=1e-9)
    assert np.allclose(np.delete(dJ.ravel(), 12), 0.0, atol=1e-12)


@pytest.mark.parametrize("V0, T", [(150.0, 4.5), (600.0, 3.0), (1500.0, 5.2), (2800.0, 6.5)])
def test_eigenvalue_shift_is_first_order_perturbation_theory(V0, T):
    """d lambda/dF_x = w^H dB v / (w^H v), with dB = e4 e1^T cos(nu)/I_psi
    from the geometry, against shimmy_mode and stability_map with F_x."""
    B = B_matrix(PAPER, V0, T)
    lam, left, right = scipy.linalg.eig(B, left=True, right=True)
    k = int(np.argmax(lam.imag))
    v, w = right[:, k], left[:, k]
    dB = np.zeros((4, 4))
    dB[3, 0] = steering_moment_per_unit(PAPER.nu, T)[0] / I_psi(PAPER, V0, T)
    predicted = (w.conj() @ dB @ v) / (w.conj() @ v)
    h = 1e-3 * PAPER.N0
    up, down = (shimmy_mode(PAPER.replace(F_x=s * h), V0, T) for s in (1, -1))
    measured = complex(up.E_r - down.E_r, up.omega_s - down.omega_s) / (2 * h)
    assert abs(measured - predicted) <= 1e-5 * abs(predicted)
    grid = stability_map(PAPER.replace(F_x=h), [V0], [T])
    assert grid["E_r"].values[0, 0] == pytest.approx(up.E_r, abs=1e-9)


# -- braking and traction over the plane ---------------------------------------------

V0_GRID = np.linspace(50.0, 3000.0, 60)
T_GRID = np.linspace(0.0, 8.0, 41)


@pytest.fixture(scope="module")
def braking():
    return braking_effect(PAPER, V0_GRID, T_GRID, fractions=(-0.2, -0.1, 0.1, 0.2))


def test_braking_stabilises_and_traction_destabilises_where_the_change_matters(braking):
    for k, fraction in enumerate(braking["fraction"].values):
        d = braking["delta_E_r"].values[k]
        matters = np.abs(d) >= NEGLIGIBLE_RATE
        assert matters.mean() > 0.8, fraction                    # the claim is not vacuous
        assert np.all(np.sign(d[matters]) == np.sign(fraction)), fraction
        # the exceptions: low speeds only, and far below the threshold
        reversed_ = np.sign(d) != np.sign(fraction)
        V0 = np.broadcast_to(V0_GRID, d.shape)
        assert V0[reversed_].max() <= 350.0
        assert np.abs(d[reversed_]).max() < 0.7 * NEGLIGIBLE_RATE


def test_braking_change_is_small_beside_the_reference_variation(braking):
    spread = np.ptp(braking["E_r_ref"].values)
    largest = np.abs(braking["delta_E_r"].values).max(axis=(1, 2))
    assert np.all(largest / spread < SMALL_CHANGE)
    # a perturbation: the change is nearly proportional to the force
    by_fraction = dict(zip(braking["fraction"].values, largest))
    assert 1.8 < by_fraction[-0.2] / by_fraction[-0.1] < 2.2
    assert 1.8 < by_fraction[0.2] / by_fraction[0.1] < 2.2
    # and it agrees with the pointwise LAPACK eigenvalues
    j, i = 20, 30
    point = shimmy_mode(PAPER.replace(F_x=-0.2 * PAPER.N0), V0_GRID[i], T_GRID[j]).E_r \
        - shimmy_mode(PAPER, V0_GRID[i], T_GRID[j]).E_r
    assert braking["delta_E_r"].values[0, j, i] == pytest.approx(point, abs=1e-8)


@pytest.mark.parametrize("V0", [400.0, 900.0, 2500.0])
def test_braking_moves_the_stability_boundary_to_smaller_trails(V0):
    reference = critical_trail(PAPER, V0)
    assert shimmy_mode(PAPER, V0, reference).E_r == pytest.approx(0.0, abs=1e-8)
    shifted = [critical_trail(PAPER.replace(F_x=f * PAPER.N0), V0) - reference
               for f in (-0.2, -0.1, 0.1, 0.2)]
    assert shifted[0] < shifted[1] < 0 < shifted[2] < shifted[3]
    assert max(abs(s) for s in shifted) < 0.15 * reference


# -- acceleration ------------------------------------------------------------------------

def synthetic_result(t, psi):
    x = np.zeros((t.size, 8))
    x[:, full_model.STATE_NAMES.index("psi")] = psi
    return SimulationResult(t=t, x=x, params=PAPER, status=0, message="", t_end=float(t[-1]), stats={})


def test_windowed_growth_rate_follows_a_drifting_rate_and_frequency():
    t = np.linspace(0.0, 3.0, 6001)
    rate = -4.0 + 2.5 * t                          # 1/s, through zero at t = 1.6 s
    omega = 70.0 + 5.0 * t                         # rad/s
    psi = 1e-3 * np.exp(cumulative_trapezoid(rate, t, initial=0.0)) \
        * np.cos(cumulative_trapezoid(omega, t, initial=0.0) + 0.3)
    windows = windowed_growth_rates(synthetic_result(t, psi), 0.2)
    assert np.allclose(windows.rate, -4.0 + 2.5 * windows.t, atol=2e-3)
    assert np.allclose(windows.frequency, 70.0 + 5.0 * windows.t, rtol=2e-3)
    envelope = 1e-3 * np.exp(-4.0 * windows.t + 1.25 * windows.t ** 2)
    assert np.allclose(windows.amplitude, envelope, rtol=2e-3)


def test_static_load_shift_under_acceleration_is_the_strut_statics():
    """The d'Alembert force -m a N.x on fork and wheel has the component
    m a sin(nu) along the strut; the strut spring and the tire (stiffness
    K_T cos^2(nu) along the strut) share it."""
    m = PAPER.m_f + PAPER.m_w
    for a in (-300.0, 200.0):
        x, N = accelerated_equilibrium(PAPER, a)
        d_eta = m * a * math.sin(PAPER.nu) / (PAPER.K_s + PAPER.K_T * math.cos(PAPER.nu) ** 2)
        assert x[full_model.STATE_NAMES.index("eta")] - PAPER.eta0 == pytest.approx(d_eta, rel=1e-6)
        assert N - PAPER.N0 == pytest.approx(-PAPER.K_T * math.cos(PAPER.nu) * d_eta, rel=1e-6)


def test_adiabatic_correction_matches_a_time_varying_reduced_run():
    """dY/dt = [B](V0 + a t) Y integrated by SciPy: its windowed growth rate
    is E_r(V(t)) + a kappa(V(t)), not E_r alone."""
    path, p = TAKE_OFF, PAPER.vector(reduced_model.PARAM_NAMES)

    def B_at(t, y=None):
        B = np.empty((4, 4))
        reduced_model.matrix(path.V_start + path.a * t, path.T, PAPER.N0, p, B)
        return B

    lam, vectors = np.linalg.eig(B_at(0.0))
    k = int(np.argmax(lam.imag))
    y0 = (1e-4 * vectors[:, k] / vectors[2, k]).real
    t = np.linspace(0.0, path.duration, int(round(path.duration / 5e-4)) + 1)
    sol = solve_ivp(lambda s, y: B_at(s) @ y, (0.0, path.duration), y0, method="Radau", jac=B_at,
                    t_eval=t, rtol=1e-10, atol=1e-16)
    windows = windowed_growth_rates(synthetic_result(t, sol.y[2]), 0.2)
    V = path.V_start + path.a * windows.t
    E_r = np.array([shimmy_mode(PAPER, s, path.T).E_r for s in V])
    correction = adiabatic_correction(PAPER, V, path.T, path.a)
    assert np.abs(correction).max() > 0.05                       # not negligible against the check
    assert np.all(np.abs(windows.rate - E_r - correction) < ESTIMATOR_FLOOR)
    assert np.abs(windows.rate - E_r - correction).max() < 0.5 * np.abs(correction).max()


@pytest.fixture(scope="module", params=[TAKE_OFF, LANDING], ids=["take-off", "landing"])
def run(request):
    return acceleration_run(PAPER, request.param)


def wkb_scale(path, V):
    """|d lambda/dt| / omega_s along the path, from shimmy_mode."""
    out = []
    for s in V:
        h = 0.5
        up, down, mid = (shimmy_mode(PAPER, s + d, path.T) for d in (h, -h, 0.0))
        out.append(abs(path.a * complex(up.E_r - down.E_r, up.omega_s - down.omega_s) / (2 * h))
                   / mid.omega_s)
    return np.array(out)


def test_the_path_crosses_the_stability_boundary(run):
    E_r = run.E_r
    assert E_r[0] < -2.0 and E_r[-1] > 2.0                       # stable, then unstable
    assert np.count_nonzero(np.signbit(E_r[1:]) != np.signbit(E_r[:-1])) == 1


def test_simulated_growth_follows_the_quasi_static_E_r(run):
    """The paper's claim, with the tolerance of first-order effects of a:
    the adiabatic scale |d lambda/dt|/omega_s, the load shift by the
    d'Alembert force (strut statics) and the estimator floor."""
    path, windows = run.path, run.windows
    V = path.V_start + path.a * windows.t
    E_r = np.array([shimmy_mode(PAPER, s, path.T).E_r for s in V])
    m = PAPER.m_f + PAPER.m_w
    d_eta = m * path.a * math.sin(PAPER.nu) / (PAPER.K_s + PAPER.K_T * math.cos(PAPER.nu) ** 2)
    loaded = PAPER.replace(N0=PAPER.N0 - PAPER.K_T * math.cos(PAPER.nu) * d_eta)
    load_shift = np.array([shimmy_mode(loaded, s, path.T).E_r for s in V]) - E_r
    tolerance = wkb_scale(path, V) + np.abs(load_shift) + ESTIMATOR_FLOOR
    deviation = windows.rate - E_r
    assert np.all(np.abs(deviation) <= tolerance)
    # negligible: a few per cent of what E_r does along the path
    assert np.abs(deviation).max() < 0.03 * np.ptp(run.E_r)
    # decays where stable, grows where unstable
    clear = np.abs(E_r) > tolerance
    assert clear.mean() > 0.8
    assert np.all(np.sign(windows.rate[clear]) == np.sign(E_r[clear]))
    # the envelope psi0 exp(int E_r dt) within the integrated tolerance
    inside = (run.peak_t >= windows.t[0]) & (run.peak_t <= windows.t[-1])
    predicted = np.interp(run.peak_t, run.t, run.envelope)
    budget = np.interp(run.peak_t, windows.t, cumulative_trapezoid(tolerance, windows.t, initial=0.0))
    error = np.log(run.peak_psi / predicted)
    assert np.all(np.abs(error[inside] - error[inside][0]) <= budget[inside] + 0.02)


def test_the_deviation_is_the_adiabatic_lag_plus_the_quasi_static_shift(run):
    explained = run.adiabatic + run.quasi_static - run.E_r_windows
    assert np.all(np.abs(run.deviation - explained) < ESTIMATOR_FLOOR)


# -- command line -------------------------------------------------------------------------

def cli(*args):
    return subprocess.run([sys.executable, "-m", "wheelshimmy", *map(str, args)],
                          capture_output=True, text=True, timeout=300)


def test_longitudinal_command_reports_both_claims_reproduced(tmp_path):
    out = tmp_path / "ref15.md"
    result = cli("longitudinal", "--out", out)
    assert result.returncode == 0, result.stderr
    assert result.stdout.startswith("## Results of ref. [15] reproduced")
    assert result.stdout.count("-- reproduced") == 2
    assert out.read_text() == result.stdout


@pytest.mark.parametrize("args, names", [
    (("--T", "5", "--a", "200"), "--V-start"),
    (("--T", "5", "--V-start", "900", "--V-end", "100", "--a", "200"), "a = 200"),
    (("--T", "5", "--V-start", "-5", "--V-end", "100", "--a", "200"), "--V-start = -5"),
    (("--T", "4.5", "--V-start", "100", "--V-end", "0", "--a", "-300"), "--V-end = 0 is out of range"),
    (("--T", "4.5", "--V-start", "100", "--V-end", "nan", "--a", "-300"), "--V-end = nan"),
    (("--fractions", "0.1,x"), "--fractions"),
])
def test_longitudinal_command_rejects_bad_input_in_one_line(args, names):
    result = cli("longitudinal", *args)
    assert result.returncode == 2
    assert "Traceback" not in result.stderr
    assert len(result.stderr.splitlines()) == 1, result.stderr
    assert names in result.stderr


def test_figures_write_png_csv_and_report(tmp_path):
    from wheelshimmy.figures import FIGURES, make_figures
    import wheelshimmy.figures_longitudinal  # noqa: F401  registers the figures

    assert {"acceleration", "braking"} <= set(FIGURES)
    paths = make_figures(["acceleration", "braking"], PAPER, tmp_path)
    assert sorted(p.name for p in paths) == sorted(
        [f"ref15_{k}.{s}" for k in ("acceleration", "braking") for s in ("png", "csv", "md")]
        + ["ref15_acceleration_psi.csv"])
    for path in paths:
        assert path.stat().st_size > 0
    lines = [line for line in (tmp_path / "ref15_braking.csv").read_text().splitlines()
             if not line.startswith("#")]
    assert lines[0].split(",")[:3] == ["V0_in_per_s", "T_in", "E_r_ref_per_s"]
    data = np.loadtxt(lines[1:], delimiter=",")
    assert data.shape == (201 * 161, 7) and np.all(np.isfinite(data))
    assert list(tmp_path.glob(".*.tmp")) == []


@pytest.mark.parametrize("V_start, V_end, a", [(100.0, 900.0, 200.0), (2200.0, 1000.0, -200.0)])
def test_rolling_wheel_spin_follows_the_ground_speed_through_our_integrator(V_start, V_end, a):
    """Take-off and landing of ref. [15] with spin = rolling (the variant's compiled
    integrator), no calibrated F_x: after 0.1 s the spin is within 0.5 % of V/R_e
    (the slip that accelerates the wheel and holds the rolling resistance is
    I_ZZw a / (R_e rho C_kappa) + f_r N / C_kappa ~ 3e-3); the paper's free wheel
    keeps its initial spin and drifts away from V/R_e by far more."""
    params = Parameters.paper().replace(V0=V_start, a=a, T=5.0)
    t_end = (V_end - V_start) / a
    for model, bound in (("rolling", 5e-3), ("paper", None)):
        run = simulate(params, t_end, model=model, n_out=801)
        assert run.success, run.message
        later = run.t > 0.1
        spin = -run.state("theta_dot")[later] * params.R_e / (V_start + a * run.t[later])
        if bound is None:
            assert np.abs(spin - 1).max() > 0.5
        else:
            assert np.abs(spin - 1).max() < bound


def test_acceleration_run_takes_the_model():
    run = acceleration_run(PAPER, TAKE_OFF, model="rolling")
    assert run.result.model.name == "rolling" and run.result.success
    spin = -run.result.state("theta_dot") * PAPER.R_e / run.V
    assert np.abs(spin[run.t > 0.1] - 1).max() < 5e-3
