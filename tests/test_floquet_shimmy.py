"""Eq. 24 with an oscillating normal load: the paper's claims, quantified.

Section 3, "The Effect of Normal Load Oscillations on Wheel Shimmy": Floquet
theory (Eq. 31) of Eq. 24 with N(t) = N0 + delta_N cos(omega t) (Eq. 30),
cases A-G (Fig. 14), the unbalanced wheel (Figs. 15-17).

Independent routes used as references:

* delta_N = 0: the eigenvalues of [B] (``linear.shimmy_mode``, LAPACK) --
  the monodromy route must give E_max = E_r;
* step refinement (Richardson) for the accuracy of E_max;
* the case lists checked through what they mean: which tire constants of
  Eq. 22 (``Parameters.tire_constants``) then change with N;
* simulations of the full model (``simulate``) and, for them, the Floquet
  exponents of the full model itself along its rolling orbit
  (``orbit.orbit_exponents``).
"""
import math
import subprocess
import sys

import numpy as np
import pytest

from wheelshimmy import Parameters
from wheelshimmy import figures_floquet as ff
from wheelshimmy import floquet as fq
from wheelshimmy.linear import resonance_speed, shimmy_mode
from wheelshimmy.loads import normal_load
from wheelshimmy.orbit import orbit_exponents

PAPER = Parameters.paper()
N0 = PAPER.N0


def tolerance(rate):
    """The agreement asked for along Fig. 16: 5 % of |E_max| + 0.1 1/s."""
    return 0.05 * abs(rate) + 0.1


# -- cases A-G ------------------------------------------------------------------

# Transcribed from the paper's list above Fig. 14 (coefficients set to zero).
PAPER_LISTS = {
    "A": set(),
    "B": {"K1v", "CLv", "mu1v", "C1v", "C1vv", "C_v", "C2v"},
    "C": {"K1v", "CLv", "mu1v", "C1v", "C1vv", "C2v"},
    "D": {"K1v", "CLv", "mu1v", "C_v", "C2v"},
    "E": {"K1v", "CLv", "C1v", "C1vv", "C_v", "C2v"},
    "F": {"K1v", "mu1v", "C1v", "C1vv", "C_v", "C2v"},
    "G": {"CLv", "mu1v", "C1v", "C1vv", "C_v", "C2v"},
}
# What each case means: the constants that still vary with N (C2v = 0 in Table 2).
VARYING = {"A": {"C", "C1", "mu1", "K1", "C_L"}, "B": set(), "C": {"C"}, "D": {"C1"},
           "E": {"mu1"}, "F": {"C_L"}, "G": {"K1"}}


@pytest.mark.parametrize("case", "ABCDEFG")
def test_cases_are_the_paper_lists_and_mean_what_they_say(case):
    assert set(fq.CASES[case]) == PAPER_LISTS[case]
    model = fq.case_parameters(PAPER, case)
    low, high = model.tire_constants(N0 - 300.0, 1500.0), model.tire_constants(N0 + 300.0, 1500.0)
    varying = {name for name in low._fields if getattr(low, name) != getattr(high, name)}
    assert varying == VARYING[case]
    # N0 = N_ref: the constants at the mean load are Table 2's in every case
    assert model.tire_constants(N0, 1500.0) == PAPER.tire_constants(N0, 1500.0)


def test_unknown_case_is_rejected():
    with pytest.raises(fq.ParameterError, match="case = 'H'"):
        fq.shimmy_exponents(PAPER, 1000.0, 4.0, 100.0, 150.0, case="H")


# -- delta_N = 0: Floquet = eigenvalues -----------------------------------------

@pytest.mark.parametrize("V0, T", [(100.0, 4.0), (1000.0, 4.0), (2000.0, 5.0), (3000.0, 7.0)])
def test_zero_amplitude_gives_the_eigenvalues(V0, T):
    """An independent route: LAPACK eigenvalues of [B] vs the monodromy of
    the (then constant) Eq. 24 over an arbitrary period."""
    mode = shimmy_mode(PAPER, V0, T)
    for omega in (0.7 * mode.omega_s, 2.0 * mode.omega_s):
        result = fq.shimmy_exponents(PAPER, V0, T, 0.0, omega)
        assert abs(result.e_max - mode.E_r) < 1e-6
        assert abs(result.exponents[1] - mode.E_r) < 1e-6          # the conjugate pair
        slow = mode.eigenvalues[1].real                            # the slower real mode
        assert abs(result.exponents[2] - slow) < 1e-6 * abs(slow)
        assert result.liouville_error < 1e-8
    points = fq.floquet_points(PAPER, V0, T, 0.0, 2.0 * mode.omega_s)[0]
    assert abs(points - mode.E_r) < 1e-6


# -- accuracy ---------------------------------------------------------------------

@pytest.mark.parametrize("V0, T, ratio", [(2000.0, 5.0, 2.0),     # inside the tongue
                                          (200.0, 5.0, 2.0),      # stiff: fast mode ~ -5e3 1/s
                                          (1000.0, 6.0, 2.02)])   # near a tongue edge
def test_e_max_converges_to_1e_6_under_step_refinement(V0, T, ratio):
    omega = ratio * shimmy_mode(PAPER, V0, T).omega_s
    result = fq.shimmy_exponents(PAPER, V0, T, 0.1 * N0, omega)
    n = result.n_steps
    fine = [fq.shimmy_exponents(PAPER, V0, T, 0.1 * N0, omega, n_steps=k * n).e_max
            for k in (2, 4)]
    # 4th order: the change drops ~16x per doubling; extrapolate
    extrapolated = fine[1] + (fine[1] - fine[0]) / 15.0
    assert abs(fine[1] - fine[0]) < abs(result.e_max - fine[0]) / 8 + 1e-9
    assert abs(result.e_max - extrapolated) < 1e-6
    assert result.e_change <= 1e-6
    # the compiled map with its a-priori step rule, within a few 1e-6
    assert abs(fq.floquet_points(PAPER, V0, T, 0.1 * N0, omega)[0] - extrapolated) < 3e-6


@pytest.mark.parametrize("case", list(fq.CASES))
def test_load_polynomial_of_the_switched_kernel_is_the_generated_matrix(case):
    """[B](N(u)) as (m0 + u m1 + u^2 m2) with row 1 over C1(N(u)) reproduces
    the generated matrix to round-off at loads it was not fitted at, for
    every variant's [B] (each variant's compiled ``load_polynomial``)."""
    from wheelshimmy import models

    params = fq.case_parameters(PAPER, case)
    for model in models.list():
        reduced, kernels = model.reduced_model, model.module("floquet_kernels")
        p = params.vector(reduced.PARAM_NAMES)
        for V0, T, dN in ((80.0, 0.5, 0.2 * N0), (1500.0, 6.0, 0.1 * N0), (3000.0, 8.0, 0.25 * N0)):
            row = np.concatenate(([V0, T, N0, dN, 100.0], p))
            m, d = np.empty((3, 4, 4)), np.empty(2)
            assert kernels.load_polynomial(row, m, d) < 1e-13, model.name
            exact, fit = np.empty((4, 4)), np.empty((4, 4))
            for u in np.linspace(-1.0, 1.0, 9):
                reduced.matrix(V0, T, N0 + dN * u, p, exact)
                fq._load_matrix(u, m[0], m[1], m[2], d[0], d[1], fit)
                scale = np.abs(exact).max(axis=1, keepdims=True)
                assert np.all(np.abs(fit - exact) <= 1e-13 * scale), model.name


def _paper_load_polynomial(V0, T, dN, omega):
    """(p, m, d): the paper's parameter vector and the switched kernel's load
    polynomial of [B] (``fit_load_polynomial``) at one point."""
    from wheelshimmy.generated.paper import floquet_kernels, reduced_model

    p = PAPER.vector(reduced_model.PARAM_NAMES)
    m, d = np.empty((3, 4, 4)), np.empty(2)
    floquet_kernels.load_polynomial(np.concatenate(([V0, T, N0, dN, omega], p)), m, d)
    return p, m, d


@pytest.mark.parametrize("V0, T, n", [(2000.0, 3.0, 76), (600.0, 7.0, 130), (1500.0, 0.5, 1000)])
def test_nested_rk4_is_classical_rk4_on_the_generated_matrix(V0, T, n):
    """The switched kernel's nested RK4 (W and [B] in registers, loads from a
    phase recurrence, fused multiply-adds) against a plain NumPy RK4 of
    W' = B(t) W with the generated matrix at cos(omega t): the fine run (n
    steps) and the coarse run (n / 2) each to round-off.  n = 1000 runs the
    recurrence across many restarts (``_ANCHOR``)."""
    from wheelshimmy.generated.paper import reduced_model

    dN = 0.15 * N0
    omega = 2.0 * shimmy_mode(PAPER, V0, T).omega_s
    p, m, d = _paper_load_polynomial(V0, T, dN, omega)

    def matrix(t):
        b = np.empty((4, 4))
        reduced_model.matrix(V0, T, N0 + dN * math.cos(omega * t), p, b)
        return b

    def rk4(steps):
        period = 2 * math.pi / omega
        h, w = period / steps, np.eye(4)
        for k in range(steps):
            t = k * h
            k1 = matrix(t) @ w
            k2 = matrix(t + h / 2) @ (w + h / 2 * k1)
            k3 = matrix(t + h / 2) @ (w + h / 2 * k2)
            k4 = matrix(t + h) @ (w + h * k3)
            w = w + h / 6 * (k1 + 2 * k2 + 2 * k3 + k4)
        return math.log(np.abs(np.linalg.eigvals(w)).max()) / period

    fine, coarse = fq._rk4_nested(omega, m, d, n)
    assert abs(fine - rk4(n)) < 1e-9
    assert abs(coarse - rk4(n // 2)) < 1e-9


@pytest.mark.parametrize("V0, T", [(50.0, 4.0), (300.0, 1.0), (2000.0, 7.0)])
def test_decoupled_matrix_is_the_lyapunov_transform_of_the_generated_one(V0, T):
    """[B~] of the exponential RK branch against T B T^-1 + T' T^-1 built from
    the generated matrix (T = I + e_1 l^T, l_j = B_1j / B_11, T' by central
    differences), and its multipliers against those of [B] (a similarity)."""
    from wheelshimmy.generated.paper import reduced_model

    omega, dN = 150.0, 0.1 * N0
    p, m, d = _paper_load_polynomial(V0, T, dN, omega)

    def transform(t):
        b = np.empty((4, 4))
        reduced_model.matrix(V0, T, N0 + dN * math.cos(omega * t), p, b)
        lt = b[1] / b[1, 1]
        lt[1] = 0.0
        return np.eye(4) + np.outer(np.eye(4)[1], lt), b

    for t in np.linspace(0.0, 2 * math.pi / omega, 7):
        tt, b = transform(t)
        step = 1e-6 / omega
        derivative = (transform(t + step)[0] - transform(t - step)[0]) / (2 * step)
        expected = tt @ b @ np.linalg.inv(tt) + derivative @ np.linalg.inv(tt)
        got = np.empty((4, 4))
        fq._decoupled_matrix(math.cos(omega * t), math.sin(omega * t), omega, m[0], m[1], m[2],
                             d[0], d[1], got)
        scale = np.abs(expected).max(axis=1, keepdims=True)
        assert np.all(np.abs(got - expected) <= 1e-7 * scale)
    fine, _ = fq._exprk_nested(omega, m, d, 2000)
    reference = fq.shimmy_exponents(PAPER, V0, T, dN, omega, e_tol=1e-9).e_max
    assert abs(fine - reference) < 1e-8


@pytest.mark.parametrize("V0, T, source, expected",
                         [(60.0, 2.0, "imbalance", "magnus"),   # h rho ~ 700
                          (150.0, 6.0, "imbalance", "rk4"),     # stability-bound, still cheaper
                          (1500.0, 4.0, "imbalance", "rk4"),
                          (50.0, 5.0, "2ws", "exprk"),          # RK4 would be stability-bound
                          (700.0, 2.0, "2ws", "rk4"),
                          (2500.0, 7.0, "2ws", "rk4")])
def test_switched_kernel_keeps_1e_6(V0, T, source, expected):
    """The switched kernel against the Magnus route converged to 1e-9 1/s
    (step doubling), with its a-posteriori estimate within e_tol."""
    if source == "imbalance":
        wheel = PAPER.replace(e1=0.25, e2=0.0)
        load = normal_load(wheel.replace(V0=V0), "imbalance")
        dN, omega = load.delta_N, load.omega
    else:
        wheel, dN, omega = PAPER, 0.1 * N0, 2.0 * shimmy_mode(PAPER, V0, T).omega_s
    reference = fq.shimmy_exponents(wheel, V0, T, dN, omega, e_tol=1e-9).e_max
    result = fq.switched_points(wheel, V0, T, dN, omega)
    assert abs(float(result["e_max"]) - reference) <= 1e-6
    assert float(result["estimate"]) <= 1e-6
    assert result["method"] == expected
    e_map = fq.floquet_points(wheel, V0, T, dN, omega, kernel="switched")[0]
    assert float(e_map) == float(result["e_max"])


def test_switched_kernel_refuses_what_it_cannot_do():
    with pytest.raises(fq.ParameterError, match="n_steps"):
        fq.floquet_points(PAPER, 1000.0, 4.0, 0.1 * N0, 150.0, kernel="switched", n_steps=100)
    with pytest.raises(fq.ParameterError, match="kernel"):
        fq.floquet_points(PAPER, 1000.0, 4.0, 0.1 * N0, 150.0, kernel="hill")
    with pytest.raises(RuntimeError, match="did not converge"):
        fq.switched_points(PAPER, 1000.0, 4.0, 0.1 * N0, 150.0, max_steps=20)
    with pytest.raises(fq.LoadRangeError):
        fq.switched_points(PAPER, 1000.0, 4.0, 1.2 * N0, 150.0)

def test_map_matches_single_points_and_takes_callables():
    V0_grid, T_grid = np.array([500.0, 1500.0, 2500.0]), np.array([4.0, 6.0])
    ds = fq.floquet_map(PAPER, V0_grid, T_grid, lambda V0, T: 0.05 * N0,
                        lambda V0, T: V0 / PAPER.R_e)
    assert ds["E_max"].dims == ("T", "V0") and ds["E_max"].shape == (2, 3)
    for j, T in enumerate(T_grid):
        for i, V0 in enumerate(V0_grid):
            single = fq.shimmy_exponents(PAPER, V0, T, 0.05 * N0, V0 / PAPER.R_e)
            assert abs(ds["E_max"].values[j, i] - single.e_max) < 3e-6
    assert float(ds["liouville_error"].max()) < 1e-8


def test_source_load_computes_each_speed_once(monkeypatch):
    """The callables of ``source_load`` give normal_load's numbers at (V0, T),
    with one normal_load call per speed, and reject a bad V0 or T."""
    from wheelshimmy import loads

    wheel = PAPER.replace(e1=0.25)
    calls = []
    normal_load = loads.normal_load
    monkeypatch.setattr(loads, "normal_load",
                        lambda p, s, model=None: calls.append(p.V0) or normal_load(p, s, model=model))
    delta_N, omega = fq.source_load(wheel, "imbalance")
    for V0 in (300.0, 1200.0):
        for T in (1.0, 4.0, 7.0):
            expected = normal_load(wheel.replace(V0=V0, T=T), "imbalance")
            assert delta_N(V0, T) == expected.delta_N and omega(V0, T) == expected.omega
    assert calls == [300.0, 1200.0]
    for V0, T in ((300.0, math.nan), (-1.0, 4.0)):
        with pytest.raises(fq.ParameterError):
            delta_N(V0, T)


def test_liouville_failure_raises():
    """Too few steps for the stiff mode at 100 in/s: the step propagators are
    numerically singular and the Liouville check must catch it."""
    with pytest.raises(fq.LiouvilleError, match="Liouville check failed at V0 = 100"):
        fq.floquet_points(PAPER, 100.0, 4.0, 310.0, 7.9, n_steps=8)
    with pytest.raises(fq.LiouvilleError):
        fq.shimmy_exponents(PAPER, 100.0, 4.0, 310.0, 7.9, n_steps=8)


# -- out-of-range loads -------------------------------------------------------------

def critical_amplitude(V0):
    """delta_N at which C1 = C1v dN + (C1fv + C1vv dN) V0 (Eq. 22, C1f = 0)
    reaches 0 at N = N0 - delta_N."""
    p = PAPER
    return p.C1fv * V0 / (p.C1v + p.C1vv * V0)


def test_c1_out_of_range_raises_with_constant_load_and_speed():
    critical = critical_amplitude(1500.0)
    assert 0.29 < critical / N0 < 0.30          # so delta_N/N0 = 0.3 must fail at 1500 in/s
    with pytest.raises(fq.LoadRangeError) as info:
        fq.shimmy_exponents(PAPER, 1500.0, 4.0, 0.3 * N0, 160.0)
    message = str(info.value)
    assert "C1" in message and "N = 2170 lb" in message and "V0 = 1500 in/s" in message
    fq.shimmy_exponents(PAPER, 1500.0, 4.0, 0.999 * critical, 160.0)    # just inside: a number
    with pytest.raises(fq.LoadRangeError, match="C1"):
        fq.shimmy_exponents(PAPER, 1500.0, 4.0, -1.001 * critical, 160.0)  # sign of delta_N
    with pytest.raises(fq.LoadRangeError, match="V0 = 2000 in/s"):
        fq.floquet_map(PAPER, [500.0, 2000.0], [4.0], 0.3 * N0, 100.0)


def test_other_constants_and_lift_off_raise():
    with pytest.raises(fq.LoadRangeError, match="tire leaves the road"):
        fq.shimmy_exponents(PAPER, 1000.0, 4.0, 1.0 * N0, 100.0)
    # C = C_f + C_v (N - 3100) reaches 0 at N = 864 lb, K1 = K1f + K1v (N - 3100)
    # at 1485 lb with K1v = 1; C1 is made load-independent so that it stays > 0
    with pytest.raises(fq.LoadRangeError, match="tire constant C "):
        fq.shimmy_exponents(PAPER.replace(C1vv=0.0, C1v=0.0), 1000.0, 4.0, 0.75 * N0, 100.0)
    with pytest.raises(fq.LoadRangeError, match="tire constant K1 "):
        fq.shimmy_exponents(PAPER.replace(K1v=1.0, C1v=0.0, C1vv=0.0), 1000.0, 4.0, 0.6 * N0, 100.0)


def test_command_line():
    run = lambda *a: subprocess.run([sys.executable, "-m", "wheelshimmy", "floquet", *a],  # noqa: E731
                                    capture_output=True, text=True, timeout=300)
    ok = run("--V0", "2000", "--T", "5", "--delta-N", "310", "--omega-ratio", "2")
    assert ok.returncode == 0, ok.stderr
    expected = fq.shimmy_exponents(PAPER, 2000.0, 5.0, 310.0,
                                   2.0 * shimmy_mode(PAPER, 2000.0, 5.0).omega_s)
    assert f"E_max = {expected.e_max:.6g} 1/s" in ok.stdout
    assert "Liouville error" in ok.stdout and "verdict: unstable" in ok.stdout
    bad = run("--V0", "1500", "--T", "4", "--delta-N", "930", "--omega", "160")
    assert bad.returncode == 2 and len(bad.stderr.splitlines()) == 1
    assert "C1" in bad.stderr and "Traceback" not in bad.stderr


# -- Figs. 12-14 ------------------------------------------------------------------------

@pytest.fixture(scope="module")
def sweep():
    ratios = np.unique(np.concatenate([np.arange(0.5, 3.0001, 0.005),
                                       np.linspace(0.995, 1.005, 201),
                                       np.linspace(1.95, 2.05, 401)]))
    return ff.frequency_sweep(PAPER, ratios=ratios)


def test_load_oscillation_matters_only_near_twice_the_shimmy_frequency(sweep):
    """Fig. 12 (delta_N/N0 = 0.1).  |E_max - E_r| > 0.1 |E_r| + 0.01 only in a
    band 1.97 < omega/omega_s < 2.04 (0.03-0.065 wide at the two points with
    |E_r| < 3 1/s; at E_r = -7.9 1/s the peak, 0.75 1/s, stays below that
    threshold), apart from the second-order resonance at omega ~ omega_s,
    0.002 wide, which crosses it only at the small-margin point and there by
    < 0.09 1/s.  Everywhere else E_max - E_r is a uniform shift (the mean
    effect of the load cycle on [B]) at least 10x smaller than the peak at 2."""
    r = sweep["ratio"]
    main = (r > 1.97) & (r < 2.04)
    second = (r > 0.999) & (r < 1.003)
    for k in range(len(sweep["V0"])):
        deviation = np.abs(sweep["E_max"][k] - sweep["E_r"][k])
        threshold = 0.1 * abs(sweep["E_r"][k]) + 0.01
        appreciable = deviation > threshold
        assert not np.any(appreciable & ~main & ~second)
        if abs(sweep["E_r"][k]) < 3.0:
            assert 0.03 < np.ptp(r[appreciable & main]) < 0.065
            assert (deviation[main] - threshold).max() > 0.5
        assert (deviation[second] - threshold).max() < 0.09
        assert deviation[main].max() > 10 * deviation[~main & ~second].max()
    assert sweep["liouville_error"].max() < 1e-8


def test_e_max_rises_monotonically_with_the_amplitude_at_twice_the_shimmy_frequency():
    """Fig. 13: at omega = 2 omega_s, E_max rises with delta_N/N0 (0 to 0.2);
    at 0 it is E_r; the small-margin point turns unstable."""
    d = ff.amplitude_sweep(PAPER)
    assert np.all(np.diff(d["E_max"], axis=1) > 0)
    assert np.allclose(d["E_max"][:, 0], d["E_r"], atol=3e-6)
    assert d["E_max"][0, -1] > 0 > d["E_r"][0]
    assert d["liouville_error"].max() < 1e-8


def test_case_b_changes_e_max_least_and_case_c_most():
    """Fig. 14 at (500 in/s, 6.5 in): the direct N terms alone (B) change
    E_max least, the cornering stiffness C alone (C) most; and C changes it
    more than all constants together (A)."""
    d = ff.case_sweep(PAPER)
    change = dict(zip(d["cases"], np.abs(d["E_max"] - d["E_r"]).max(axis=1)))
    assert min(change, key=change.get) == "B"
    assert max((c for c in change if c in "CDEFG"), key=change.get) == "C"
    assert change["C"] > change["A"] > 5 * change["B"]
    assert d["liouville_error"].max() < 1e-8


# -- Figs. 15-17: the unbalanced wheel ------------------------------------------------------

def test_unbalanced_wheel_adds_a_narrow_unstable_band_on_the_parametric_resonance():
    """Fig. 15: with e1 = 0.25 in, points where the reference case is stable
    (E_r < 0) become unstable (E_max > 0) only along omega_c = 2 omega_s,
    where E_r is slightly negative: T from about 4.22 to 4.40 in."""
    (v_lo, v_hi, _), (t_lo, t_hi, _) = ff.FIG15_ZOOM
    d = ff.unbalanced_diagram(PAPER, np.linspace(v_lo, v_hi, 71), np.linspace(t_lo, t_hi, 45))
    V0, T = np.meshgrid(d["V0"], d["T"])
    ratio = V0 / PAPER.R_e / (2.0 * d["omega_s"])
    new = (d["E_max"] > 0) & (d["E_r"] < 0)
    band = new & (d["E_r"] < -0.05)          # beyond the slight shift of the whole boundary
    assert band.sum() >= 10
    assert np.all(np.abs(ratio[band] - 1.0) < 0.01)
    assert 4.15 < T[band].min() < 4.3 and 4.3 < T[band].max() < 4.45
    assert np.all(d["E_r"][new] > -0.65)      # only where the reference margin is small
    assert d["liouville_error"].max() < 1e-8
    # off the band the diagram is the reference one, up to a small shift
    off = np.abs(ratio - 1.0) > 0.03
    assert np.all(np.abs(d["E_max"] - d["E_r"])[off] < 0.05)


def test_loss_of_stability_all_along_the_resonance_curve():
    """Fig. 16 (Floquet curves): E_max > E_r + 0.15 1/s along all of
    omega_c = 2 omega_s (the smallest gap, 0.2 1/s, near T = 2 in)."""
    d = ff.resonance_line(PAPER, trails=np.linspace(0.0, 8.0, 17), simulate=False)
    assert np.all(d["E_max"] - d["E_r"] > 0.15)
    assert d["liouville_error"].max() < 1e-8


def test_constant_trail_section():
    """Fig. 17 (T = 4.3 in): E_max exceeds E_r appreciably only near the
    omega_c = 2 omega_s speed, and turns positive there."""
    d = ff.trail_section(PAPER)
    resonance = d["resonance"][2]
    near = np.abs(d["V0"] - resonance) < 30.0
    assert d["E_max"][near].max() > 0.3 and d["E_r"][near].max() < 0
    assert np.all(np.abs(d["E_max"] - d["E_r"])[~near] < 0.1)
    assert d["liouville_error"].max() < 1e-8


# -- Fig. 16: Floquet against simulation -----------------------------------------------------

@pytest.fixture(scope="module")
def simulated():
    trails = np.array(ff.FIG16_SIMULATED)
    V0 = np.array([resonance_speed(PAPER, T, 2) for T in trails])
    E_r = np.array([shimmy_mode(PAPER, v, T).E_r for v, T in zip(V0, trails)])
    e_max = ff.unbalanced_exponents(PAPER, V0, trails)[0]
    full = [orbit_exponents(ff.unbalanced(PAPER).replace(V0=v, T=T)) for v, T in zip(V0, trails)]
    e_full = np.array([r.e_max for r in full])
    references = [PAPER.replace(V0=v, T=T) for v, T in zip(V0, trails)]
    return {"T": trails, "E_r": E_r, "E_max": e_max, "E_max_full": e_full,
            "sim_unbalanced": ff.simulated_rates([r.orbit.params for r in full], e_full,
                                                 [r.orbit.x0 for r in full]),
            "sim_reference": ff.simulated_rates(references, E_r)}


def test_reference_case_simulation_agrees_with_e_r(simulated):
    for rate, E_r in zip(simulated["sim_reference"], simulated["E_r"]):
        assert abs(rate - E_r) < 0.01 * abs(E_r) + 0.01


def test_simulation_agrees_with_full_model_floquet_to_5_percent_plus_0_1(simulated):
    """Fig. 16's simulation points: the unbalanced wheel's simulated growth
    rates against the Floquet E_max of the full model along its rolling orbit
    (`orbit`): the 5 % + 0.1 1/s asked for; in fact within 0.07 1/s for
    T >= 3 in and 0.11 1/s at T = 1-2 in, where psi grows by e^7 per second
    and the fitted record is short."""
    for T, rate, e_max in zip(simulated["T"], simulated["sim_unbalanced"],
                              simulated["E_max_full"]):
        assert abs(rate - e_max) < min(tolerance(e_max), 0.07 if T >= 3.0 else 0.12)


def test_simulation_and_eq24_floquet_show_the_same_loss_of_stability(simulated):
    """Both routes put the unbalanced wheel well above the reference case
    along omega_c = 2 omega_s; Eq. 24 underestimates the loss by up to
    ~0.45 1/s (what it leaves out: tests/test_orbit.py)."""
    sim, floquet, E_r = simulated["sim_unbalanced"], simulated["E_max"], simulated["E_r"]
    assert np.all(sim - E_r > 0.15) and np.all(floquet - E_r > 0.15)
    assert np.all(np.abs(sim - floquet) < 0.05 * np.abs(floquet) + 0.5)
