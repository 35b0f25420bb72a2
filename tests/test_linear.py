"""Linear stability of the reference case (Eq. 24, Figs. 9 and 11).

Every expected value is computed here independently (LAPACK on the
generated [B], a physical limit, the defining equation), never copied
from the code's own output.
"""
import math
import subprocess
import sys

import numpy as np
import pytest

from wheelshimmy import Parameters
from wheelshimmy.generated import reduced_model
from wheelshimmy.linear import (EigenstructureError, Instability, NoResonanceError,
                                eigenstability, resonance_speed, shimmy_mode, stability_map)

PAPER = Parameters.paper()
V0_PLANE = np.linspace(50.0, 3000.0, 60)
T_PLANE = np.linspace(0.0, 8.0, 41)


def eigenvalues_of_B(params, V0, T):
    """All eigenvalues of the generated [B] (Eq. 24) at N0, by LAPACK."""
    B = np.empty((4, 4))
    reduced_model.matrix(V0, T, params.N0, params.vector(reduced_model.PARAM_NAMES), B)
    return np.linalg.eigvals(B)


# (a) -------------------------------------------------------------------------

def test_two_negative_real_eigenvalues_and_one_complex_pair_everywhere():
    """The paper, under Fig. 8: at every point of the V0-T plane [B] has two
    real, negative eigenvalues and one complex-conjugate pair."""
    for V0 in V0_PLANE:
        for T in T_PLANE:
            z = eigenvalues_of_B(PAPER, V0, T)
            real = z[z.imag == 0].real
            pair = z[z.imag != 0]
            assert real.size == 2 and np.all(real < 0), (V0, T, z)
            assert pair.size == 2 and pair[0] == np.conj(pair[1]), (V0, T, z)
    ds = stability_map(PAPER, np.linspace(50.0, 3000.0, 300), np.linspace(0.0, 8.0, 200))
    assert np.isfinite(ds["omega_s"].values).all()       # NaN where there is no such pair


# (b) -------------------------------------------------------------------------

def test_omega_s_increases_with_trail_everywhere():
    omega = stability_map(PAPER, V0_PLANE, np.linspace(0.0, 8.0, 161))["omega_s"].values
    assert np.all(np.diff(omega, axis=0) > 0)


def test_omega_s_increases_with_speed_above_the_low_speed_dip():
    """The paper says omega_s increases monotonically with V0.  With the
    paper's parameters it does for V0 >= 411 in/s on the whole plotted
    plane, but not below: for trails T > 4.92 in omega_s first falls from
    V0 = 50 in/s to a minimum, at V0 = 85 in/s for T = 5.5 in, 250 in/s for
    T = 7 in and 410.8 in/s for T = 8 in, where it is 4.97 rad/s (4.9 %)
    below omega_s(50 in/s) = 102.0 rad/s."""
    V0 = np.linspace(50.0, 3000.0, 2951)
    T = np.linspace(0.0, 8.0, 81)
    omega = stability_map(PAPER, V0, T)["omega_s"].values
    rising = np.diff(omega, axis=1) > 0
    assert np.all(rising[:, V0[:-1] >= 411.0])
    assert np.all(rising[T <= 4.9])            # no dip at small trail
    falling = ~rising
    assert falling[np.isclose(T, 8.0)].any() and falling[np.isclose(T, 5.0)].any()
    last_fall = V0[:-1][falling[-1]].max()     # T = 8 in
    assert 405.0 <= last_fall <= 411.0


# (c) -------------------------------------------------------------------------

@pytest.mark.parametrize("harmonic", [1, 2])
def test_resonance_speed_solves_eq_27_and_rises_with_trail(harmonic):
    trails = np.linspace(0.0, 8.0, 9)
    speeds = []
    for T in trails:
        V0 = resonance_speed(PAPER, T, harmonic)
        omega_s = eigenvalues_of_B(PAPER, V0, T).imag.max()
        omega_c = V0 / PAPER.R_e                       # Eq. 26
        assert abs(omega_c - harmonic * omega_s) <= 1e-6 * omega_c
        speeds.append(V0)
    assert np.all(np.diff(speeds) > 0)
    assert all(50.0 <= v <= 3000.0 for v in speeds)


def test_no_resonance_in_the_range_is_a_clear_error():
    with pytest.raises(NoResonanceError, match="no root"):
        resonance_speed(PAPER, 4.0, 1, V0_range=(50.0, 200.0))


# (d) -------------------------------------------------------------------------

@pytest.mark.parametrize("V0, T", [(200.0, 1.0), (1000.0, 4.0), (2000.0, 6.0), (3000.0, 8.0)])
def test_nonholonomic_caster_limit(V0, T):
    """A rigid tire that cannot slip (K1 -> infinity, C -> 0, C2 = 0) makes
    the contact point roll without lateral velocity: V0 psi + T psi' = 0
    (Eq. 18 with Delta = psi_t = 0), so psi decays at the rate V0/T."""
    caster = PAPER.replace(K1f=1e9, C_f=1e-14, C2f=0.0, C2v=0.0)
    eigenvalues = shimmy_mode(caster, V0, T).eigenvalues
    closest = eigenvalues[np.argmin(abs(eigenvalues + V0 / T))]
    assert abs(closest + V0 / T) <= 0.01 * V0 / T


# (e) -------------------------------------------------------------------------

def test_stability_map_at_crawling_speeds_matches_lapack():
    """As V0 -> 0 C1 of Eq. 22 vanishes and [B] gets an eigenvalue of
    order 1/V0 (-9e8 1/s at 1e-3 in/s, 1e12 times the slow real one), where
    Ferrari's roots lost every digit (E_max +292 1/s against LAPACK's
    -3e-4); the compiled map must give LAPACK's E_max, E_r, omega_s and
    mode there, at T = 4 in (stable) and T = -5 in (static divergence)."""
    V0 = np.array([1e-3, 1e-2, 0.1, 1.0])
    T = np.array([-5.0, 4.0])
    ds = stability_map(PAPER, V0, T)
    for j, t in enumerate(T):
        for i, v in enumerate(V0):
            mode = shimmy_mode(PAPER, v, t)
            scale = max(abs(z) for z in mode.eigenvalues if z.imag != 0)
            assert abs(ds["E_max"].values[j, i] - mode.E_max) <= 1e-6 * abs(mode.E_max)
            assert abs(ds["E_r"].values[j, i] - mode.E_r) <= 1e-9 * scale
            assert abs(ds["omega_s"].values[j, i] - mode.omega_s) <= 1e-9 * scale
            assert Instability(int(ds["instability"].values[j, i])) == mode.instability


def test_stability_map_equals_shimmy_mode_pointwise():
    """The compiled map (roots of the characteristic polynomial) against
    LAPACK, to 1e-12 relative to the modulus of the shimmy eigenvalue
    (E_r itself passes through zero on the grid)."""
    V0 = np.array([50.0, 75.0, 400.0, 1000.0, 1777.0, 3000.0])
    T = np.array([0.0, 0.5, 3.3, 5.5, 8.0])
    ds = stability_map(PAPER, V0, T)
    assert ds["E_r"].dims == ("T", "V0")
    assert ds["E_r"].attrs["units"] == "1/s" and ds["omega_s"].attrs["units"] == "rad/s"
    assert ds["V0"].attrs["units"] == "in/s" and ds["T"].attrs["units"] == "in"
    for j, t in enumerate(T):
        for i, v in enumerate(V0):
            mode = shimmy_mode(PAPER, v, t)
            scale = math.hypot(mode.E_r, mode.omega_s)
            assert abs(ds["E_r"].values[j, i] - mode.E_r) <= 1e-12 * scale
            assert abs(ds["omega_s"].values[j, i] - mode.omega_s) <= 1e-12 * scale
            assert ds["E_r"].sel(V0=v, T=t).item() == ds["E_r"].values[j, i]


def test_shimmy_mode_reference_point():
    """LAPACK directly on the generated matrix; stable is E_r < 0."""
    z = eigenvalues_of_B(PAPER, 1000.0, 4.0)
    mode = shimmy_mode(PAPER, 1000.0, 4.0)
    pair = z[z.imag > 0][0]
    assert mode.E_r == pytest.approx(pair.real, rel=1e-12)
    assert mode.omega_s == pytest.approx(pair.imag, rel=1e-12)
    assert np.allclose(np.sort_complex(mode.eigenvalues), np.sort_complex(z), rtol=1e-12)
    assert mode.eigenvalues[0].real < mode.eigenvalues[1].real < 0 and mode.eigenvalues[2].imag > 0
    assert mode.stable == (pair.real < 0)


# (f) -------------------------------------------------------------------------

@pytest.mark.parametrize("V0, T, name", [
    (0.0, 4.0, "V0"), (-10.0, 4.0, "V0"), (math.nan, 4.0, "V0"),
    (1000.0, math.nan, "T"), (1000.0, math.inf, "T"), (1000.0, "x", "T")])
def test_shimmy_mode_rejects_bad_point(V0, T, name):
    with pytest.raises(ValueError, match=rf"^{name} ="):
        shimmy_mode(PAPER, V0, T)


@pytest.mark.parametrize("V0_grid, T_grid, name", [
    ([], [1.0], "V0_grid"), ([100.0], [], "T_grid"),
    ([100.0, 100.0], [1.0], "V0_grid"), ([100.0], [2.0, 1.0], "T_grid"),
    ([0.0, 100.0], [1.0], r"V0_grid\[0\]"), ([-5.0, 100.0], [1.0], r"V0_grid\[0\]"),
    ([100.0, math.inf], [1.0], "V0_grid"), ([100.0], [1.0, math.nan], "T_grid"),
    ([[100.0, 200.0]], [1.0], "V0_grid")])
def test_stability_map_rejects_bad_grid(V0_grid, T_grid, name):
    with pytest.raises(ValueError, match=rf"^{name}"):
        stability_map(PAPER, V0_grid, T_grid)


def test_nonpositive_creep_coefficient_names_the_speed():
    """At N0 = 5000 lb, C1 = C1v (N0 - 3100) + (C1fv + C1vv (N0 - 3100)) V0
    (Eq. 22) is negative below V0 = 46.9 in/s."""
    heavy = PAPER.replace(N0=5000.0)
    dN = 5000.0 - 3100.0
    V0_zero = -heavy.C1v * dN / (heavy.C1fv + heavy.C1vv * dN)
    assert 40.0 < V0_zero < 50.0
    with pytest.raises(ValueError, match=r"^V0 = 20 in/s .*C1.* for V0 > 47.1026 in/s$"):
        shimmy_mode(heavy, 20.0, 4.0)
    with pytest.raises(ValueError, match=r"^V0_grid from 30 to 60 in/s .*C1 .* at V0 = 30 in/s"):
        stability_map(heavy, [30.0, 60.0], [4.0])
    shimmy_mode(heavy, 60.0, 4.0)


def test_other_eigenstructure_is_a_clear_error_and_the_map_still_gives_E_max():
    """A heavily damped steering (C_D = 1e4 in lb s) makes all four
    eigenvalues real: there is no shimmy mode, but E_max (the largest of
    them, from LAPACK here) still decides stability."""
    damped = PAPER.replace(C_D=1e4)
    z = eigenvalues_of_B(damped, 1000.0, 4.0)
    assert np.all(z.imag == 0)
    with pytest.raises(EigenstructureError, match=r"V0 = 1000 in/s, T = 4 in"):
        shimmy_mode(damped, 1000.0, 4.0)
    ds = stability_map(damped, [500.0, 1000.0], [2.0, 4.0])
    assert np.isnan(ds["E_r"].values[1, 1]) and np.isnan(ds["omega_s"].values[1, 1])
    assert ds["E_max"].values[1, 1] == pytest.approx(z.real.max(), rel=1e-9)
    assert eigenstability(damped, 1000.0, 4.0).E_max == pytest.approx(z.real.max(), rel=1e-12)


def test_negative_trail_diverges_statically():
    """T = -5 in: a real eigenvalue of [B] is positive (+32.88 1/s at
    1000 in/s, LAPACK here) while the shimmy pair decays: the verdict is
    unstable, static divergence -- from E_max, not E_r."""
    z = eigenvalues_of_B(PAPER, 1000.0, -5.0)
    top = z[np.argmax(z.real)]
    assert top.imag == 0 and 32.8 < top.real < 32.9
    mode = shimmy_mode(PAPER, 1000.0, -5.0)
    assert mode.E_r < 0 and mode.E_max == pytest.approx(top.real, rel=1e-12)
    assert not mode.stable and mode.instability is Instability.DIVERGENCE
    ds = stability_map(PAPER, [1000.0, 2000.0], [-5.0, 4.0])
    assert ds["E_max"].values[0, 0] == pytest.approx(top.real, rel=1e-9)
    assert ds["instability"].values[0].tolist() == [Instability.DIVERGENCE] * 2   # 4 real at 2000
    assert ds["instability"].values[1].tolist() == [Instability.SHIMMY] * 2
    assert "static divergence" in ds["instability"].attrs["description"]
    assert shimmy_mode(PAPER, 1000.0, 4.0).instability is Instability.SHIMMY


def test_E_max_is_the_rightmost_eigenvalue_on_a_grid():
    """E_max of the compiled map against LAPACK on the generated [B], also
    where a real eigenvalue is the rightmost (low speed, T < 0)."""
    V0 = np.array([10.0, 20.0, 50.0, 1000.0, 2500.0])
    T = np.array([-5.0, -1.0, 0.0, 4.0, 8.0])
    ds = stability_map(PAPER, V0, T)
    for j, t in enumerate(T):
        for i, v in enumerate(V0):
            z = eigenvalues_of_B(PAPER, v, t)
            assert abs(ds["E_max"].values[j, i] - z.real.max()) <= 1e-9 * abs(z).max()
            top = z[np.argmax(z.real)]
            expected = (Instability.NONE if top.real < 0 else
                        Instability.DIVERGENCE if top.imag == 0 else Instability.SHIMMY)
            assert ds["instability"].values[j, i] == expected


@pytest.mark.parametrize("kwargs, name", [
    (dict(T=math.nan), "T"), (dict(T=4.0, harmonic=0), "harmonic"),
    (dict(T=4.0, V0_range=(0.0, 100.0)), r"V0_range\[0\]"),
    (dict(T=4.0, V0_range=(300.0, 100.0)), "V0_range"),
    (dict(T=4.0, V0_range=100.0), "V0_range")])
def test_resonance_speed_rejects_bad_input(kwargs, name):
    with pytest.raises(ValueError, match=rf"^{name}"):
        resonance_speed(PAPER, **kwargs)


# (g) -------------------------------------------------------------------------

def run(*args):
    return subprocess.run([sys.executable, "-m", "wheelshimmy", *map(str, args)],
                          capture_output=True, text=True, timeout=300)


def test_stability_help():
    result = run("stability", "--help")
    assert result.returncode == 0, result.stderr
    for option in ("--V0", "--T", "--params"):
        assert option in result.stdout


@pytest.mark.parametrize("T, verdict", [(4.0, "unstable"), (7.0, "stable")])
def test_stability_command(T, verdict):
    result = run("stability", "--V0", 1000, "--T", T)
    assert result.returncode == 0, result.stderr
    values = dict((key.strip(), value) for key, value in (
        line.split("=", 1) for line in result.stdout.splitlines() if line.startswith(("E_r", "omega_s"))))
    pair = [z for z in eigenvalues_of_B(PAPER, 1000.0, T) if z.imag > 0][0]
    assert float(values["E_r"].split()[0]) == pytest.approx(pair.real, rel=1e-5)
    assert float(values["omega_s"].split()[0]) == pytest.approx(pair.imag, rel=1e-5)
    eigen_lines = result.stdout.split("eigenvalues of [B] (1/s):\n")[1].splitlines()[:4]
    assert len(eigen_lines) == 4
    last = result.stdout.splitlines()[-1]
    assert last.startswith(f"verdict: {verdict}")
    assert ("shimmy oscillation" in last) == (verdict == "unstable")


@pytest.mark.parametrize("args, name", [
    (("--V0", 0), "V0"), (("--V0", 1000, "--T", "nan"), "T"), (("--V0", "fast"), "--V0")])
def test_stability_command_bad_input(args, name):
    result = run("stability", *args)
    assert result.returncode == 2
    assert "Traceback" not in result.stderr
    assert len(result.stderr.splitlines()) == 1, result.stderr
    assert name in result.stderr


# figures ------------------------------------------------------------------------

def test_figures_9_and_11_write_png_and_csv(tmp_path):
    from wheelshimmy.figures import FIGURES, make_figures
    import wheelshimmy.figures_linear  # noqa: F401  (registers the figures)

    assert {"9", "11"} <= set(FIGURES)
    written = make_figures(["9", "11"], PAPER, tmp_path)
    assert sorted(p.suffix for p in written) == [".csv", ".csv", ".png", ".png"]
    assert sorted(tmp_path.iterdir()) == sorted(written)       # no temporary files left
    for path in written:
        if path.suffix == ".png":
            assert path.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    curve = next(p for p in written if p.name.startswith("fig11") and p.suffix == ".csv")
    lines = [line for line in curve.read_text().splitlines() if not line.startswith("#")]
    assert lines[0] == "T_in,V0_omega_c_eq_omega_s,V0_omega_c_eq_2omega_s"
    T, first, second = np.loadtxt(lines[1:], delimiter=",", unpack=True)
    k = len(T) // 2
    assert first[k] / PAPER.R_e == pytest.approx(eigenvalues_of_B(PAPER, first[k], T[k]).imag.max(), rel=1e-6)
    assert second[k] / PAPER.R_e == pytest.approx(2 * eigenvalues_of_B(PAPER, second[k], T[k]).imag.max(), rel=1e-6)
