"""Simulation of the full model: checked against eigenvalues computed
independently (LAPACK on the analytic Jacobian and on [B]), an analytic
solution (the vertical suspension oscillator), SciPy's Radau on the same
kernels, synthetic signals of known rate and frequency, and the generic
integrator called directly on the paper's kernels (the variant's cached
integrators take the same steps, bitwise)."""
import math
import os
import subprocess
import sys

import numba
import numpy as np
import pytest

from wheelshimmy import Parameters, models
from wheelshimmy.numerics import radau
from wheelshimmy.generated import full_model, reduced_model
from wheelshimmy.simulate import (SimulationResult, growth_rate, simulate, simulate_batch,
                                  steady_rolling)

PAPER = Parameters.paper()


def shimmy_eigenvalue(matrix):
    eigenvalues = np.linalg.eigvals(matrix)
    return eigenvalues[np.argmax(eigenvalues.imag)]


def full_jacobian(params):
    J = np.empty((8, 8))
    full_model.jacobian(0.0, steady_rolling(params), params.vector(full_model.PARAM_NAMES), J)
    return J


def reduced_B(params):
    B = np.empty((4, 4))
    reduced_model.matrix(params.V0, params.T, params.N0,
                         params.vector(reduced_model.PARAM_NAMES), B)
    return B


@pytest.mark.parametrize("T, psi0, t_end", [
    (6.0, 0.01, 2.0),    # stable: E_r ~ -2.3 1/s
    (4.0, 1e-4, 1.0),    # unstable: E_r ~ +5.5 1/s
])
def test_growth_rate_and_frequency_match_the_linearisation(T, psi0, t_end):
    params = PAPER.replace(V0=1000.0, T=T)
    result = simulate(params, t_end, steady_rolling(params, psi0))
    assert result.success, result.message
    fit = growth_rate(result)
    full = shimmy_eigenvalue(full_jacobian(params))
    paper = shimmy_eigenvalue(reduced_B(params))
    assert (full.real < 0) == (T == 6.0)
    assert abs(fit.frequency / full.imag - 1) < 0.01
    assert abs(fit.rate - full.real) < 0.05
    assert abs(fit.frequency / paper.imag - 1) < 0.03
    assert abs(fit.rate - paper.real) < 0.3
    assert fit.residual < 1e-3


def test_growth_rate_recovers_a_synthetic_damped_sinusoid():
    t = np.linspace(0.0, 3.0, 3001)
    rate, omega = -1.7, 83.0
    psi = (0.02 * np.exp(rate * t) * np.cos(omega * t + 0.4) + 3e-4
           + 0.05 * np.exp(-400.0 * t))                       # offset and a fast transient
    x = np.zeros((t.size, 8))
    x[:, 2] = psi
    result = SimulationResult(t=t, x=x, params=PAPER, status=0, message="", t_end=3.0, stats={})
    fit = growth_rate(result, t_skip=0.1)
    assert fit.rate == pytest.approx(rate, abs=1e-6)
    assert fit.frequency == pytest.approx(omega, rel=1e-8)
    assert fit.amplitude == pytest.approx(0.02 * math.exp(rate * 0.1), rel=1e-6)


def test_steady_rolling_is_an_equilibrium_with_the_static_load():
    result = simulate(PAPER, 0.5, steady_rolling(PAPER, 0.0))
    assert result.success
    steady = steady_rolling(PAPER, 0.0)
    for name in ("Delta", "psi_t", "psi", "eta", "psi_dot", "eta_dot", "theta_dot"):
        k = full_model.STATE_NAMES.index(name)
        assert np.allclose(result.x[:, k], steady[k], rtol=0, atol=1e-9), name
    assert np.allclose(result.state("theta"), -PAPER.V0 / PAPER.R_e * result.t, rtol=1e-10)
    assert np.allclose(result.outputs("N"), PAPER.N0, rtol=1e-10)


def test_vertical_motion_is_the_suspension_oscillator():
    """Upright wheel, psi = 0: eta moves the axle along the steering axis,
    changing the tire deflection by cos(nu) per unit eta, so
    (m_f + m_w) eta'' + C_s eta' + (K_s + K_T cos^2 nu)(eta - eta0) = 0."""
    x0 = steady_rolling(PAPER, 0.0)
    eps = 0.05
    x0[full_model.STATE_NAMES.index("eta")] += eps
    result = simulate(PAPER, 0.2, x0)
    m, c = PAPER.m_f + PAPER.m_w, PAPER.C_s
    k = PAPER.K_s + PAPER.K_T * math.cos(PAPER.nu) ** 2
    s1, s2 = np.roots([m, c, k])
    a, b = np.linalg.solve([[1.0, 1.0], [s1, s2]], [eps, 0.0])
    expected = PAPER.eta0 + (a * np.exp(s1 * result.t) + b * np.exp(s2 * result.t)).real
    assert np.allclose(result.state("eta"), expected, rtol=0, atol=1e-8)
    assert np.all(result.state("psi") == 0.0)


def test_radau5_agrees_with_scipy_radau_on_the_same_kernels():
    params = PAPER.replace(T=6.0, beta=1e-3, e1=0.01, delta_p=0.02, lam=800.0)
    t_eval = np.linspace(0.0, 0.5, 101)
    ours = simulate(params, 0.5, t_eval=t_eval)
    scipy = simulate(params, 0.5, t_eval=t_eval, method="scipy-Radau")
    assert ours.success and scipy.success
    scale = np.abs(ours.x).max(axis=0) + 1e-6
    assert np.all(np.abs(ours.x - scipy.x).max(axis=0) / scale < 1e-6)


@numba.njit(cache=True)
def _no_events(t, x, p, q, out):
    pass


@numba.njit          # not cached: numba would not see a change of numerics/radau.py
def _paper_integrate(p, x0, t_end, t_out, rtol, atol, x_out, x_stop, counts):
    """numerics.radau.integrate on the paper's generated kernels, no events."""
    ev_t, ev_x, ev_which = np.empty(0), np.empty((0, 8)), np.empty(0, dtype=np.int64)
    return radau.integrate(full_model.rhs, full_model.jacobian, _no_events, p, p, x0, 0.0,
                           t_end, t_out, rtol, atol, 2, 0.5, math.inf, 0.0, 10_000_000,
                           np.empty(0), np.empty(0, dtype=np.bool_), x_out, x_stop, ev_t, ev_x,
                           ev_which, counts)


def test_the_paper_variants_integrators_take_the_steps_of_the_generic_integrator():
    # the unstable reference case (E_r = +5.5 1/s) and a wobbling wheel; the domain
    # events of simulate() never change the steps
    for params in (PAPER.replace(V0=1000.0, T=4.0), PAPER.replace(beta=0.01, V0=800.0)):
        t_eval = np.linspace(0.0, 0.3, 301)
        result = simulate(params, 0.3, t_eval=t_eval, model=models.get("paper"))
        x_out, x_stop = np.empty((301, 8)), np.empty(8)
        counts = np.zeros(radau.N_COUNTS, dtype=np.int64)
        status, filled, *_ = _paper_integrate(
            params.vector(full_model.PARAM_NAMES), steady_rolling(params, 0.01), 0.3, t_eval,
            1e-8, np.full(8, 1e-10), x_out, x_stop, counts)
        assert status == result.status == 0 and filled == 301
        assert np.array_equal(result.x, x_out)
        assert result.stats["steps"] == counts[radau.STEPS]
        assert result.stats["rhs"] == counts[radau.RHS_CALLS]


def test_a_fresh_process_with_a_warm_cache_does_not_compile():
    code = ("from wheelshimmy import Parameters; from wheelshimmy.simulate import simulate; "
            "r = simulate(Parameters.paper(), 0.05); r.all_outputs()")
    exec(code)                                            # warms the cache (if cold)
    proc = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                          env={**os.environ, "NUMBA_DEBUG_CACHE": "1"}, timeout=600)
    assert proc.returncode == 0, proc.stderr
    assert "index saved" not in proc.stdout and "data saved" not in proc.stdout, proc.stdout
    assert "integrators.radau5" in proc.stdout and "data loaded" in proc.stdout


def test_batch_equals_single_runs():
    params = [PAPER.replace(V0=V0, T=T) for V0, T in [(400.0, 6.0), (1500.0, 7.0), (900.0, 4.0)]]
    t_eval = np.linspace(0.0, 0.3, 31)
    batch = simulate_batch(params, 0.3, t_eval=t_eval)
    for par, result in zip(params, batch):
        single = simulate(par, 0.3, t_eval=t_eval)
        assert result.status == single.status == 0
        assert np.allclose(result.x, single.x, rtol=1e-12, atol=1e-15)


def test_divergence_stops_with_a_message_and_keeps_the_trajectory():
    params = PAPER.replace(T=3.0)            # unstable, E_r ~ +8 1/s
    result = simulate(params, 5.0, max_psi=0.3)
    assert result.diverged and result.status == 1
    t_stop = result.t[-1]
    assert 0.1 < t_stop < 5.0
    assert f"t = {t_stop:.6g} s" in result.message and "max_psi" in result.message
    psi = result.state("psi")
    assert abs(psi[-1]) > 0.3 and np.all(np.abs(psi[:-1]) <= 0.3)
    assert np.all(np.diff(result.t) > 0) and result.t.size > 100
    before = simulate(params, 0.95 * t_stop, max_psi=0.3, t_eval=result.t[result.t <= 0.9 * t_stop])
    assert np.allclose(before.x, result.x[:before.t.size], rtol=1e-6, atol=1e-9)


def test_failure_to_converge_says_when_and_why():
    result = simulate(PAPER.replace(T=3.0), 5.0, max_psi=1e6, max_steps=300)
    assert result.status < 0 and not result.success
    assert result.message.startswith("failed to converge at t = ")
    assert "max_steps" in result.message
    assert result.t[-1] < 5.0


@pytest.mark.parametrize("kwargs, name", [
    (dict(t_end=0.0), "t_end"),
    (dict(t_end=-1.0), "t_end"),
    (dict(t_end=1.0, x0=np.zeros(7)), "x0"),
    (dict(t_end=1.0, x0=np.full(8, np.nan)), "x0"),
    (dict(t_end=1.0, rtol=0.0), "rtol"),
    (dict(t_end=1.0, max_psi=-1.0), "max_psi"),
    (dict(t_end=1.0, n_out=1), "n_out"),
    (dict(t_end=1.0, t_eval=[0.0, 2.0]), "t_eval"),
    (dict(t_end=1.0, method="euler"), "method"),
])
def test_bad_inputs_name_the_argument(kwargs, name):
    with pytest.raises(ValueError, match=name):
        simulate(PAPER, **kwargs)


def test_negative_speed_is_rejected_by_name():
    with pytest.raises(ValueError, match="V0"):
        simulate(PAPER.replace(V0=-100.0), 1.0)


def read_csv(path):
    """A CSV with leading '#' comment lines and a header row, as a record array."""
    lines = [line for line in path.read_text().splitlines() if not line.startswith("#")]
    return np.genfromtxt(lines, delimiter=",", names=True)


def run_cli(*args, cwd):
    return subprocess.run([sys.executable, "-m", "wheelshimmy", *map(str, args)],
                          capture_output=True, text=True, cwd=cwd, timeout=120)


def test_cli_writes_the_trajectory(tmp_path):
    out = tmp_path / "run.csv"
    result = run_cli("simulate", "--t-end", "0.2", "--T", "6", "--V0", "800", "--out", out,
                     cwd=tmp_path)
    assert result.returncode == 0, result.stderr
    data = read_csv(out)
    assert data.size == 201
    assert data["t_s"][-1] == pytest.approx(0.2)
    assert data["psi"][0] == pytest.approx(0.01)
    assert data["theta_dot"][0] == pytest.approx(-800.0 / PAPER.R_e)
    assert "N" in data.dtype.names


def test_cli_says_why_it_gives_no_growth_rate(tmp_path):
    """At V0 = 1e7 in/s the slowest mode of [B] is real (E_max = -0.099
    1/s), so psi creeps without oscillating and `growth_rate` has nothing
    to fit: the command says so (it printed nothing, as if the line had
    been forgotten), with growth_rate's own reason."""
    result = run_cli("simulate", "--t-end", "0.2", "--V0", "1e7", "--out", tmp_path / "r.csv",
                     cwd=tmp_path)
    assert result.returncode == 0, result.stderr
    line, = [l for l in result.stdout.splitlines() if l.startswith("psi")]
    assert line.startswith("psi: no growth rate fitted (psi does not oscillate after t_skip")


@pytest.mark.parametrize("args, name", [
    (("--t-end", "0"), "--t-end"),
    (("--t-end", "1", "--V0", "-3"), "V0"),
])
def test_cli_bad_values_are_one_line_errors(tmp_path, args, name):
    result = run_cli("simulate", *args, cwd=tmp_path)
    assert result.returncode == 2
    assert len(result.stderr.splitlines()) == 1 and name in result.stderr
