"""The simulation's validity domain (issue 11, section 2): runs stop at the
first instant the normal load N or a tire constant C, C1, K1, C_L, mu1 of
Eq. 22 reaches zero, located within the step.

Checked against independent computations (the event location of the
generic integrator on textbook problems is tests/test_numerics_radau.py):
the closed-form zeros of Eq. 22 (linear in N), SciPy's Radau on the same
generated kernels (bisection on its dense output), and a run of the same
integrator without events (the steps before the event are the same,
bitwise)."""
import math
import subprocess
import sys

import numpy as np
import pytest
from scipy.integrate import solve_ivp
from scipy.optimize import brentq

from wheelshimmy import Parameters, models
from wheelshimmy import simulate as sim
from wheelshimmy.numerics import radau
from wheelshimmy.generated import full_model
from wheelshimmy.longitudinal import PlanePath, acceleration_run
from wheelshimmy.simulate import (EVENT_RTOL, EVENT_XTOL, LeftDomainError, domain_values,
                                  simulate, simulate_batch, steady_rolling)

PAPER = Parameters.paper()
ROAD = dict(delta_p=5.0, lam=200.0, V0=2000.0)           # the issue's road case
LOAD_FREE_TIRE = dict(C_v=0.0, C1v=0.0, C1vv=0.0, mu1v=0.0, K1v=0.0, CLv=0.0)
"""Tire constants independent of the load: only N = 0 bounds the domain."""


# -- the full model ----------------------------------------------------------------------

def run_without_events(params, t_end, x0, t_eval):
    """The same compiled integrator with the validity domain unchecked
    (``q[0] = 0``: the domain's event values are constant)."""
    x_out, x_stop = np.empty((t_eval.size, 8)), np.empty(8)
    counts = np.zeros(radau.N_COUNTS, dtype=np.int64)
    rtol, atol = sim._checked_tolerances(sim.DEFAULT_RTOL, sim.DEFAULT_ATOL)
    p, q = sim._vectors(params, models.get(), check=False)
    ev_t, ev_x, ev_which = np.empty(4), np.empty((4, 8)), np.empty(4, dtype=np.int64)
    status, filled, t_stop, _, _ = models.get().module("integrators").radau5(
        p, q, x0, 0.0, t_end, t_eval, rtol, atol, 0.5, math.inf, 0.0, 10_000_000, x_out,
        x_stop, ev_t, ev_x, ev_which, counts)
    return status, t_eval[:filled], x_out[:filled], counts


def scipy_kernels(params):
    """``(fun, jac)`` of the generated rhs and jacobian for SciPy's solve_ivp."""
    p = params.vector(full_model.PARAM_NAMES)

    def fun(t, x):
        out = np.empty(8)
        full_model.rhs(t, np.ascontiguousarray(x), p, out)
        return out

    def jac(t, x):
        out = np.empty((8, 8))
        full_model.jacobian(t, np.ascontiguousarray(x), p, out)
        return out

    return fun, jac


def scipy_crossing(params, quantity, t_stop, x0):
    """The zero of ``quantity`` on a fine SciPy Radau run of the generated rhs:
    bisection (brentq) on its dense output; the run integrates a little past
    the crossing (or until it fails at a singular boundary)."""
    fun, jac = scipy_kernels(params)

    sol = solve_ivp(fun, (0.0, t_stop * 1.01), x0, method="Radau", jac=jac, rtol=1e-11,
                    atol=1e-13, dense_output=True)
    value = lambda t: domain_values(params, t, sol.sol(t))[quantity]
    return brentq(value, 0.9 * t_stop, min(sol.t[-1], 1.01 * t_stop), xtol=1e-15), sol


def test_lift_off_is_located_and_the_trajectory_before_it_is_unchanged():
    params = PAPER.replace(**LOAD_FREE_TIRE, **ROAD)
    result = simulate(params, 0.2)
    assert result.left_domain and not result.success and not result.diverged
    exit_ = result.domain_exit
    assert exit_.quantity == "N"
    assert "lift-off" in result.message and "Newton" not in result.message
    assert result.t[-1] == exit_.t and 0.01 < exit_.t < 0.1
    N = result.outputs("N")
    assert np.all(N[:-1] > 0) and abs(N[-1]) < 1e-6 and N[-1] == pytest.approx(exit_.value)
    # located to the tolerance: |N| at the event <= |dN/dt| * tolerance
    dN_dt = abs(N[-2] - N[-3]) / (result.t[-2] - result.t[-3])
    assert abs(exit_.value) <= 2 * dN_dt * (EVENT_XTOL + EVENT_RTOL * exit_.t)
    # the crossing on an independent integration (SciPy Radau, rtol 1e-11):
    # to the event tolerance at the same rtol, to the integration error at 1e-8
    x0 = steady_rolling(params, 0.01)
    t_scipy, _ = scipy_crossing(params, "N", exit_.t, x0)
    assert abs(t_scipy - exit_.t) < 1e-10
    tight = simulate(params, 0.2, rtol=1e-11, atol=1e-13).domain_exit
    assert abs(t_scipy - tight.t) < 1e-12
    # without events the same integrator takes the same steps up to the event
    # (and then flies on with full tire forces)
    t_eval = np.linspace(0.0, 0.2, 201)
    status, t, x, _ = run_without_events(params, 0.2, x0, t_eval)
    before = result.t[:-1]
    assert np.array_equal(t[:before.size], before)
    assert np.array_equal(x[:before.size], result.x[:-1])
    assert t[-1] > exit_.t


@pytest.mark.parametrize("changes", [ROAD, dict(e1=5.0, V0=1000.0), dict(delta_p=1.5, lam=300.0)])
def test_the_cases_of_the_issue_stop_where_mu1_vanishes(changes):
    # Eq. 22: mu1 = mu1f + mu1v (N - N_ref) = 0 at N = N_ref - mu1f / mu1v = 2366 lb,
    # reached before C1 = 0 (2153 lb at 1000 in/s), where the runs used to fail
    params = PAPER.replace(**changes)
    result = simulate(params, 0.2)
    exit_ = result.domain_exit
    assert result.status == sim.LEFT_DOMAIN and exit_.quantity == "mu1"
    N_zero = PAPER.N_ref - PAPER.mu1f / PAPER.mu1v
    assert exit_.N_limit == pytest.approx(N_zero, rel=1e-12) and exit_.above
    assert exit_.N == pytest.approx(N_zero, abs=1e-6)
    assert np.all(result.outputs("N")[:-1] > N_zero)
    assert "mu1" in result.message and f"{N_zero:.6g} lb" in result.message
    t_scipy, _ = scipy_crossing(params, "mu1", exit_.t, steady_rolling(params, 0.01))
    tight = simulate(params, 0.2, rtol=1e-11, atol=1e-13).domain_exit
    assert abs(t_scipy - exit_.t) < 1e-10 and abs(t_scipy - tight.t) < 1e-12


@pytest.mark.parametrize("changes", [dict(e1=5.0, V0=1000.0), dict(delta_p=1.5, lam=300.0)])
def test_a_vanishing_C1_is_an_event_not_a_newton_failure(changes):
    # mu1 load-independent, so C1 = C1f + C1v dN + (C1fv + C1vv dN) V is the
    # first to vanish, where the rhs divides by it (the issue's cases)
    params = PAPER.replace(mu1v=0.0, **changes)
    result = simulate(params, 0.5)
    exit_ = result.domain_exit
    assert result.left_domain and exit_.quantity == "C1", result.message
    V = params.V0
    N_zero = PAPER.N_ref - (PAPER.C1f + PAPER.C1fv * V) / (PAPER.C1v + PAPER.C1vv * V)
    assert exit_.N == pytest.approx(N_zero, abs=1e-6)
    assert abs(exit_.value) < 1e-15                       # s/rad; C1 ~ 1e-3 s/rad at N0
    assert "Newton" not in result.message
    # without events the same steps end in a failed Newton iteration there
    t_eval = np.linspace(0.0, 0.5, 501)
    status, t, x, counts = run_without_events(params, 0.5, steady_rolling(params, 0.01), t_eval)
    assert status == sim.STEP_TOO_SMALL
    assert counts[radau.REASON] in (radau.NEWTON_DIVERGED, radau.NEWTON_NONFINITE)
    assert np.array_equal(t, result.t[:-1]) and np.array_equal(x, result.x[:-1])
    # SciPy's Radau on the same kernels (rtol 1e-11) collapses at the same instant
    _, sol = scipy_crossing_or_failure(params, exit_.t)
    tight = simulate(params, 0.5, rtol=1e-11, atol=1e-13).domain_exit
    assert sol.status == -1 and abs(sol.t[-1] - exit_.t) < 1e-10
    assert abs(sol.t[-1] - tight.t) < 1e-12


def scipy_crossing_or_failure(params, t_stop):
    fun, jac = scipy_kernels(params)

    sol = solve_ivp(fun, (0.0, 1.01 * t_stop), steady_rolling(params, 0.01), method="Radau",
                    jac=jac, rtol=1e-11, atol=1e-13)
    return sol.t[-1], sol


def test_a_start_outside_the_domain_stops_at_once():
    x0 = steady_rolling(PAPER, 0.01)
    x0[full_model.STATE_NAMES.index("eta")] += 3.0       # wheel lifted 3 in: N < 0
    result = simulate(PAPER, 0.1, x0)
    assert result.left_domain and result.t.tolist() == [0.0]
    exit_ = result.domain_exit
    # N = K_T delta with the deflection delta = delta0 - 3 in cos(nu) (Eq. 5, psi small)
    delta0 = PAPER.N0 / PAPER.K_T
    assert exit_.quantity == "N"
    assert exit_.value == pytest.approx(PAPER.K_T * (delta0 - 3.0 * math.cos(PAPER.nu)), rel=1e-3)


def test_the_batch_stops_each_run_where_simulate_does():
    runs = [PAPER, PAPER.replace(**ROAD), PAPER.replace(**LOAD_FREE_TIRE, **ROAD)]
    t_eval = np.linspace(0.0, 0.2, 201)
    batch = simulate_batch(runs, 0.2, t_eval=t_eval)
    for params, b in zip(runs, batch):
        single = simulate(params, 0.2, t_eval=t_eval)
        assert b.status == single.status
        assert np.array_equal(b.t, single.t) and np.array_equal(b.x, single.x)
    assert batch[0].success
    assert [b.domain_exit.quantity for b in batch[1:]] == ["mu1", "N"]


def test_scipy_methods_stop_at_the_same_event():
    params = PAPER.replace(**ROAD)
    radau5 = simulate(params, 0.1)
    scipy = simulate(params, 0.1, method="scipy-Radau")
    assert scipy.left_domain and scipy.domain_exit.quantity == "mu1"
    assert abs(scipy.domain_exit.t - radau5.domain_exit.t) < 1e-6


def test_an_absurd_speed_stops_at_the_domain_boundary():
    result = simulate(PAPER.replace(V0=1e9), 0.1)
    assert result.left_domain, result.message
    assert result.domain_exit.t < 0.01


def test_reference_runs_take_the_same_steps_as_without_events():
    params = PAPER.replace(V0=1000.0, T=4.0)
    x0 = steady_rolling(params, 1e-4)
    t_eval = np.linspace(0.0, 0.5, 501)
    result = simulate(params, 0.5, x0, t_eval=t_eval)
    status, t, x, counts = run_without_events(params, 0.5, x0, t_eval)
    assert result.success and status == sim.SUCCESS
    assert np.array_equal(result.x, x)
    assert result.stats["steps"] == counts[radau.STEPS]
    assert result.stats["rhs"] == counts[radau.RHS_CALLS]
    assert result.stats["events"] == result.stats["steps"] + 1     # one check per step
    # the reference case lies inside the domain all along
    values = np.array([list(domain_values(params, ti, xi).values())
                       for ti, xi in zip(result.t[::50], result.x[::50])])
    assert np.all(values > 0)


# -- longitudinal --------------------------------------------------------------------------

def test_longitudinal_reports_a_domain_stop():
    path = PlanePath("custom path", 4.0, 1000.0, 1200.0, 500.0)
    with pytest.raises(LeftDomainError, match="mu1") as info:
        acceleration_run(PAPER.replace(e1=5.0), path)
    assert info.value.result.domain_exit.quantity == "mu1"


# -- the command line ------------------------------------------------------------------------

COMPILING = "wheelshimmy: note: numba is compiling"


def run(*args, cwd):
    """The command in a subprocess, without the compile notice of a cold cache."""
    proc = subprocess.run([sys.executable, "-m", "wheelshimmy", *map(str, args)], cwd=cwd,
                          capture_output=True, text=True, timeout=600)
    proc.stderr = "".join(line for line in proc.stderr.splitlines(keepends=True)
                          if not line.startswith(COMPILING))
    return proc


def write_params(tmp_path, **changes):
    path = tmp_path / "gear.toml"
    PAPER.replace(**changes).to_toml(path)
    return path


def test_cli_simulate_stops_at_the_boundary_with_status_3_and_keeps_the_partial_run(tmp_path):
    gear = write_params(tmp_path, **ROAD)
    proc = run("simulate", "--params", gear, "--t-end", 0.2, "--out", "r.csv", "--plot", "r.png",
               cwd=tmp_path)
    assert proc.returncode == 3, proc.stderr
    assert "Traceback" not in proc.stderr
    header, *lines = proc.stdout.splitlines()
    assert header.startswith("parameter set: ")
    assert lines[0].startswith("stopped where the motion leaves the model's validity domain")
    assert "mu1" in lines[0] and "Newton" not in proc.stdout
    data = np.loadtxt(tmp_path / "r.csv", delimiter=",", comments="#", skiprows=4)
    t_stop = simulate(PAPER.replace(**ROAD), 0.2, progress=False).domain_exit.t
    assert data[-1, 0] == pytest.approx(t_stop, abs=1e-7)
    assert (tmp_path / "r.png").stat().st_size > 0


def test_cli_simulate_absurd_speed_warns_and_stops(tmp_path):
    proc = run("simulate", "--V0", "1e9", "--t-end", 0.1, "--out", "r.csv", cwd=tmp_path)
    assert proc.returncode == 3, proc.stderr
    assert "Traceback" not in proc.stderr
    warning, = proc.stderr.splitlines()
    assert "--V0 = 1e+09 in/s" in warning and "0-4000 in/s" in warning
    assert "validity domain" in proc.stdout.splitlines()[1]      # below the parameter set's line


def test_cli_simulate_help_documents_the_exit_status(tmp_path):
    proc = run("simulate", "--help", cwd=tmp_path)
    assert proc.returncode == 0
    text = " ".join(proc.stdout.split())
    assert "exit status: 0" in text and "3 stopped where the motion leaves" in text


def test_cli_longitudinal_domain_stop_and_window_advice(tmp_path):
    gear = write_params(tmp_path, e1=5.0)
    custom = ("--only", "acceleration", "--T", 4, "--V-start", 1000, "--V-end", 1200, "--a", 500)
    proc = run("longitudinal", "--params", gear, *custom, "--out", "r.md", cwd=tmp_path)
    assert proc.returncode == 3, proc.stderr
    line, warning = proc.stderr.splitlines()   # the stop, then the plausibility warning on e1
    assert "validity domain" in line and "mu1" in line
    assert "warning" in warning and "e1" in warning
    assert proc.stdout == "" and not (tmp_path / "r.md").exists()
    # a window too short for two shimmy periods: the advice names the option
    proc = run("longitudinal", *custom, "--window", 0.02, cwd=tmp_path)
    assert proc.returncode == 2
    line, = proc.stderr.splitlines()
    assert "--window" in line and "0.02 s" in line
