"""The validity domain (issue 11, sections 1-2 without the simulation, and
the sweeps of section 3): N > 0 and the tire constants of Eq. 22 > 0,
verdicts from every eigenvalue, one-line refusals that write nothing.

Expected values are computed here from Eq. 22 and Table 2 directly (closed
forms of where each constant vanishes), from LAPACK on the generated [B],
or from the physics (a negative trail diverges statically), never copied
from the code's own output.  The Hypothesis properties at the end draw
random valid parameters with the derandomized "ci" profile (conftest.py).
"""
import math
import subprocess
import sys
from types import SimpleNamespace

import numpy as np
import pytest
import xarray as xr
from hypothesis import event, given, settings
from hypothesis import strategies as st

from wheelshimmy import Parameters, floquet, validity
from wheelshimmy.floquet import LiouvilleError, shimmy_exponents
from wheelshimmy.generated import reduced_model
from wheelshimmy.linear import (EigenstructureError, Instability, shimmy_mode, stability_map)
from wheelshimmy.loads import normal_load
from wheelshimmy.orbit import rolling_orbit
from wheelshimmy.params import ParameterError

PAPER = Parameters.paper()
# Table 2 retyped (the independent route to Eq. 22)
TABLE_2 = dict(C_f=.75e-4, C_v=.33548e-7, C1f=0.0, C1v=-.86021e-7, C1fv=.11e-5, C1vv=.12473e-8,
               mu1f=.89e4, mu1v=12.129, K1f=1615.0, K1v=-.10753, CLf=8.9, CLv=.15914e-2)


def eq22(p, N, V):
    """C, C1, K1, C_L, mu1 of Eq. 22 from the fields of p at load N, speed V."""
    dN = N - 3100.0
    return {"C": p.C_f + p.C_v * dN,
            "C1": p.C1f + p.C1v * dN + (p.C1fv + p.C1vv * dN) * V,
            "K1": p.K1f + p.K1v * dN,
            "C_L": p.CLf + p.CLv * dN,
            "mu1": p.mu1f + p.mu1v * dN}


def eigenvalues_of_B(params, V0, T):
    B = np.empty((4, 4))
    reduced_model.matrix(V0, T, params.N0, params.vector(reduced_model.PARAM_NAMES), B)
    return np.linalg.eigvals(B)


def run(*args, cwd=None):
    return subprocess.run([sys.executable, "-m", "wheelshimmy", *map(str, args)],
                          capture_output=True, text=True, timeout=300, cwd=cwd)


def refused(result, *words):
    """Exit status 2, one line on stderr containing ``words``, no traceback."""
    assert result.returncode == 2, (result.returncode, result.stdout, result.stderr)
    lines = result.stderr.splitlines()
    assert len(lines) == 1, result.stderr
    assert "Traceback" not in result.stderr
    for word in words:
        assert word in lines[0], (word, lines[0])
    return lines[0]


def write_params(path, **changes):
    """A parameter file of PAPER with ``changes`` written into its text
    (so that values Parameters would refuse can be written too)."""
    text = PAPER.toml_text()
    for name, value in changes.items():
        old = f"{name} = {getattr(PAPER, name)!r}"
        assert old in text, old
        text = text.replace(old, f"{name} = {value!r}", 1)
    path.write_text(text)
    return path


# -- the domain of Table 2, in closed form ---------------------------------------------------

def test_load_intervals_are_where_eq_22_vanishes():
    """Each constant of Eq. 22 is X_f + X_v (N - 3100): positive above or
    below N = 3100 - X_f / X_v; C1 at speed V has X_f = C1fv V, X_v = C1v + C1vv V."""
    t = TABLE_2
    assert validity.load_interval(PAPER, "C") == pytest.approx((3100 - t["C_f"] / t["C_v"], math.inf))
    assert validity.load_interval(PAPER, "mu1") == pytest.approx((3100 - t["mu1f"] / t["mu1v"], math.inf))
    assert validity.load_interval(PAPER, "K1") == pytest.approx((0.0, 3100 - t["K1f"] / t["K1v"]))
    assert validity.load_interval(PAPER, "C_L") == (0.0, math.inf)        # CLf / CLv > 3100 lb
    V = 1000.0
    zero = 3100 - t["C1fv"] * V / (t["C1v"] + t["C1vv"] * V)
    assert 2152 < zero < 2153
    assert validity.load_interval(PAPER, "C1", V) == pytest.approx((zero, math.inf))
    # a 5000 lb gear: C1 = C1v dN + (C1fv + C1vv dN) V > 0 above V = -C1v dN / (C1fv + C1vv dN)
    dN = 1900.0
    low = -t["C1v"] * dN / (t["C1fv"] + t["C1vv"] * dN)
    assert 47.0 < low < 47.2
    assert validity.speed_interval(PAPER, "C1", 5000.0) == pytest.approx((low, math.inf))
    # below V = C1v / -C1vv = 69 in/s the load slope of C1 changes sign: C1 > 0 below a load
    assert validity.load_interval(PAPER, "C1", 10.0)[0] == 0.0
    assert [name for name in validity.CHECKED_CONSTANTS] == ["C", "C1", "K1", "C_L", "mu1"]


def test_domain_loads_intersect_every_constant():
    """At 1000 in/s the domain of Table 2 is mu1 > 0 (N > 2366.2 lb) up to
    K1 > 0 (N < 18119 lb); without mu1 the lower end is C1's 2152.8 lb."""
    t = TABLE_2
    low, high, low_name, high_name = validity.domain_loads(PAPER, 1000.0)
    assert (low_name, high_name) == ("mu1", "K1")
    assert low == pytest.approx(3100 - t["mu1f"] / t["mu1v"])
    assert high == pytest.approx(3100 - t["K1f"] / t["K1v"])
    low, _, low_name, _ = validity.domain_loads(PAPER, 1000.0, allow_mu1=True)
    assert low_name == "C1" and low == pytest.approx(
        3100 - t["C1fv"] * 1000 / (t["C1v"] + t["C1vv"] * 1000))
    # at 10 in/s C1 > 0 only below 3100 - C1fv V / (C1v + C1vv V) = 3249.6 lb
    low, high, _, high_name = validity.domain_loads(PAPER, 10.0)
    assert high_name == "C1" and high == pytest.approx(3100 - t["C1fv"] * 10 / (t["C1v"] + t["C1vv"] * 10))
    assert low == pytest.approx(3100 - t["mu1f"] / t["mu1v"])


def test_reference_case_and_paper_as_printed_are_inside_the_domain():
    """The paper's reference case and Table 2 as printed (mu1 = 8.9 in lb/rad
    > 0 at exactly N0 = 3100 lb) are valid; every constant is positive there."""
    for params in (PAPER, Parameters.paper_as_printed()):
        validity.check_operating_point(params)
        assert all(v > 0 for v in eq22(params, params.N0, params.V0).values())
    assert Parameters.paper_as_printed().tire_constants().mu1 == 8.9


def test_default_N_min_keeps_every_constant_at_half_its_N_ref_value():
    """The default light-load threshold of the unilateral contact (2800 lb):
    with Table 2 retyped, every constant of Eq. 22 at N_min is > 0 and at
    least half its value at N_ref for every speed up to 3000 in/s (and
    beyond: C1's load terms keep their sign for any V > 0); mu1 sets it,
    mu1 = mu1f / 2 at 3100 - mu1f / (2 mu1v) = 2733 lb."""
    t = SimpleNamespace(**TABLE_2)
    N_min = Parameters().N_min
    assert 3100 - t.mu1f / (2 * t.mu1v) < N_min < PAPER.N0
    for V in np.linspace(0.0, 3000.0, 31):
        at_min, at_ref = eq22(t, N_min, V), eq22(t, 3100.0, V)
        for name, value in at_min.items():
            if name == "C1" and V == 0.0:
                assert value > 0 == at_ref[name]           # C1 = C1v (N - 3100) at rest
            elif name != "C2":
                assert value >= 0.5 * at_ref[name], (name, V)


@pytest.mark.parametrize("N_min, match", [
    (2300.0, r"^N_min = 2300 lb is out of range: the tire constant mu1 \(Eq. 22\) is -?[0-9.e+-]+ "
             r"in lb/rad at N_min, V0 = 1000 in/s and must be > 0 .*Eq. 22 keeps mu1 > 0 for "
             r"N_min > 2366"),
    (3200.0, r"^N_min = 3200 lb is out of range: must be <= N0 = 3100 lb"),
])
def test_unilateral_refuses_an_N_min_outside_the_tire_law(N_min, match):
    """One line naming N_min and the constant; the paper's model does not
    read N_min and accepts it."""
    PAPER.replace(N_min=N_min)
    with pytest.raises(ParameterError, match=match) as caught:
        PAPER.replace(model="unilateral", N_min=N_min)
    assert "\n" not in str(caught.value)
    if N_min < PAPER.N0:
        assert caught.value.quantity == "mu1"
    assert PAPER.replace(model="unilateral", N_min=2400.0).N_min == 2400.0


@pytest.mark.parametrize("changes, name", [
    (dict(N0=2300.0), "mu1"), (dict(N0=800.0), "C"), (dict(N0=5000.0, V0=10.0), "C1"),
    (dict(K1v=-1.0, N0=5000.0), "K1"), (dict(CLv=0.02, N0=2400.0), "C_L")])
def test_parameters_refuse_each_constant_with_its_range(changes, name):
    """Parameters refuses (N0, V0) where a constant is <= 0 (Eq. 22 here),
    naming it, its value and where it is valid."""
    values = eq22(_fields(changes), changes.get("N0", 3100.0), changes.get("V0", 1000.0))
    assert values[name] <= 0
    with pytest.raises(validity.OutOfDomainError) as info:
        PAPER.replace(**changes)
    message = str(info.value)
    assert info.value.quantity == name and "\n" not in message
    assert message.startswith(f"tire constant {name} = {values[name]:.6g} ")
    assert "Eq. 22 keeps" in message and "np.float64" not in message


def _fields(changes):
    """An object with PAPER's tire fields and ``changes`` (no validation)."""
    class Fields:
        pass
    fields = Fields()
    for key in TABLE_2:
        setattr(fields, key, changes.get(key, getattr(PAPER, key)))
    return fields


def test_analyses_at_a_speed_outside_the_domain_are_refused():
    """A 5000 lb gear: C1 < 0 below 47.1 in/s (Eq. 22), so [B] at 20 in/s is
    refused by every analysis that evaluates it there."""
    from wheelshimmy.forced import wobble_response
    from wheelshimmy.linear import eigenstability

    heavy = PAPER.replace(N0=5000.0)
    for analysis in (shimmy_mode, eigenstability, wobble_response):
        with pytest.raises(validity.OutOfDomainError, match=r"^V0 = 20 in/s .*C1.*V0 > 47.1026 in/s"):
            analysis(heavy, 20.0, 4.0)
    with pytest.raises(validity.OutOfDomainError, match="C1"):
        stability_map(heavy, [20.0, 100.0], [4.0])


def test_stability_command_refuses_n0_2300(tmp_path):
    """N0 = 2300 lb: mu1 = 8900 + 12.129 (2300 - 3100) = -803.2 in lb/rad."""
    path = write_params(tmp_path / "p.toml", N0=2300.0)
    line = refused(run("stability", "--params", path, cwd=tmp_path), "mu1 = -803.2 in lb/rad",
                   "N0 = 2300 lb", f"N0 > {3100 - 8900 / 12.129:.6g} lb")
    assert str(path) in line
    assert sorted(p.name for p in tmp_path.iterdir()) == ["p.toml"]


# -- section 1: verdicts from every eigenvalue ----------------------------------------------

def test_stability_command_says_divergence_for_a_negative_trail(tmp_path):
    z = eigenvalues_of_B(PAPER, 1000.0, -5.0)
    top = z[np.argmax(z.real)]
    assert top.imag == 0 and 32.87 < top.real < 32.89         # the +32.88 1/s of the issue
    result = run("stability", "--V0", 1000, "--T", -5, cwd=tmp_path)
    assert result.returncode == 0, result.stderr
    assert f"E_max   = {top.real:.6g} 1/s" in result.stdout
    verdict = result.stdout.splitlines()[-1]
    assert verdict.startswith("verdict: unstable: static divergence"), verdict
    # four real eigenvalues at 2000 in/s: no shimmy mode, still a verdict
    result = run("stability", "--V0", 2000, "--T", -5, cwd=tmp_path)
    assert result.returncode == 0, result.stderr
    assert "shimmy mode: none" in result.stdout and "static divergence" in result.stdout
    assert list(tmp_path.iterdir()) == []


def test_check_reports_divergence_for_a_negative_trail(tmp_path):
    result = run("check", "--trail", -5, "--speeds", "0:3000:121", cwd=tmp_path)
    assert result.returncode == 0, result.stderr
    assert "no single shimmy mode" not in result.stdout
    assert "unstable (E_max > 0) from 25.0 to 3000.0 in/s: static divergence" in result.stdout
    z = eigenvalues_of_B(PAPER, 3000.0, -5.0)
    assert f"max E_max = {z.real.max():.4f} 1/s at V0 = 3000.0 in/s" in result.stdout


def test_verdicts_agree_with_the_rightmost_eigenvalue_on_the_paper_plane():
    """On Fig. 9's plane the real eigenvalues are negative, so E_max and
    E_r have the same sign everywhere: the figures' E_r shading is the
    E_max verdict; E_max = E_r wherever the pair is the rightmost."""
    V0, T = np.linspace(50.0, 3000.0, 201), np.linspace(0.0, 8.0, 161)
    ds = stability_map(PAPER, V0, T)
    E_r, E_max = ds["E_r"].values, ds["E_max"].values
    assert np.all(np.sign(E_r) == np.sign(E_max))
    assert np.all(E_max >= E_r)
    pair_rightmost = ds["instability"].values != Instability.DIVERGENCE
    for j in range(0, T.size, 40):
        for i in range(0, V0.size, 50):
            z = eigenvalues_of_B(PAPER, V0[i], T[j])
            assert E_max[j, i] == pytest.approx(z.real.max(), rel=1e-9, abs=1e-9)
    assert np.all(E_max[(E_r > 0) & pair_rightmost] == E_r[(E_r > 0) & pair_rightmost])


def test_claim_points_have_the_shimmy_pair_rightmost():
    """Where the claims compare a Floquet E_max with the reference case (the
    points of Figs. 12-14, the resonance curves omega_c = omega_s, 2 omega_s
    and 10-50 % off them), the reference E_max over all eigenvalues of [B]
    (LAPACK here) is E_r exactly: the claims are unchanged by deciding with it."""
    from wheelshimmy.linear import resonance_speed

    points = [(2000.0, 5.0), (1000.0, 6.0), (500.0, 6.5)]
    for T in np.linspace(0.0, 8.0, 9):
        second = resonance_speed(PAPER, T, 2)
        points += [(f * second, T) for f in (0.5, 0.7, 0.9, 1.0, 1.1, 1.3) if 50 <= f * second <= 3000]
        points.append((resonance_speed(PAPER, T, 1), T))
    for V0, T in points:
        z = eigenvalues_of_B(PAPER, V0, T)
        top = z[np.argmax(z.real)]
        assert top.imag != 0, (V0, T)
        mode = shimmy_mode(PAPER, V0, T)
        assert mode.E_max == mode.E_r


# -- section 2: the tire on the ground, the constants in range --------------------------------

def test_normal_load_refuses_a_road_that_lifts_the_tire():
    """delta_p = 5 in, lam = 200 in at 2000 in/s: delta_N = 6387 lb > N0."""
    with pytest.raises(validity.LoadRangeError) as info:
        normal_load(PAPER.replace(delta_p=5.0, lam=200.0, V0=2000.0), "road")
    message = str(info.value)
    assert info.value.quantity == "N" and "\n" not in message
    assert "tire leaves the road" in message and "delta_p, lam" in message
    assert "3100 +- 6386.56 lb" in message and validity.status_of(info.value) == validity.Status.LIFT_OFF


def test_normal_load_inside_the_domain_and_mu1_reported():
    load = normal_load(PAPER.replace(e1=0.25, V0=2000.0), "imbalance")
    assert math.isnan(load.mu1_zero)
    # a load cycle reaching below mu1 = 0 (2366 lb) but above C1 = 0 is reported, not refused
    e1 = 0.25 * 760.0 / load.delta_N          # delta_N is linear in e1: 760 lb
    load = normal_load(PAPER.replace(e1=e1, V0=2000.0), "imbalance")
    assert load.delta_N == pytest.approx(760.0, rel=1e-9)
    assert load.mu1_zero == pytest.approx(3100 - 8900 / 12.129, rel=1e-12)


def test_rolling_orbit_refuses_an_orbit_that_leaves_the_road():
    """e1 = 5 in at 2260 in/s: the orbit's load would go down to -442 lb.
    The shooting's runs stop where they leave the domain (the simulation's
    domain events), so the orbit is refused by the load cycle of Eqs. 28-30,
    whose lower end (176.7 lb) lies below C = 0 (864.4 lb)."""
    with pytest.raises(validity.LoadRangeError) as info:
        rolling_orbit(PAPER.replace(e1=5.0, V0=2260.0))
    message = str(info.value)
    assert "imbalance load" in message and "e1" in message and "Eqs. 28-30" in message
    assert "C = -2.307" in message and "\n" not in message


def test_floquet_full_model_refuses_an_orbit_below_the_c1_zero_load(tmp_path):
    """e1 = 2 in at 2260 in/s: the orbit's N_min (1829 lb) is below the load
    where C1 vanishes at that speed (2190 lb); the shooting's runs stop
    there, and the load cycle of Eqs. 28-30 (down to 1930.7 lb) is refused:
    the load-cycle refusal, not a Liouville failure."""
    zero = 3100 - TABLE_2["C1fv"] * 2260 / (TABLE_2["C1v"] + TABLE_2["C1vv"] * 2260)
    path = write_params(tmp_path / "p.toml", e1=2.0, V0=2260.0)
    line = refused(run("floquet", "--params", path, "--full-model", cwd=tmp_path),
                   "tire constant C1 = ", "N = 1930.68", f"for N > {zero:.6g} lb", "Eqs. 28-30")
    assert "Liouville" not in line
    path = write_params(tmp_path / "p.toml", e1=5.0)
    refused(run("floquet", "--params", path, "--full-model", cwd=tmp_path), "C1", "N = 1592.98", "Eqs. 28-30")
    assert sorted(p.name for p in tmp_path.iterdir()) == ["p.toml"]


def test_floquet_reports_mu1_changing_sign_in_the_cycle(capsys):
    """delta_N = 800 lb about 3100 lb reaches below mu1 = 0 at
    3100 - 8900/12.129 = 2366.2 lb (allowed by Eq. 24, reported)."""
    from wheelshimmy.cli import main

    result = shimmy_exponents(PAPER, 2000.0, 4.0, 800.0, 200.0, n_steps=256)
    assert result.mu1_zero == pytest.approx(3100 - 8900 / 12.129, rel=1e-12)
    assert math.isnan(shimmy_exponents(PAPER, 2000.0, 4.0, 300.0, 200.0, n_steps=256).mu1_zero)
    assert main(["floquet", "--V0", "2000", "--T", "4", "--delta-N", "800", "--omega", "200",
                 "--e-tol", "1e-3"]) == 0
    assert f"note: mu1 (Eq. 22) changes sign at N = {3100 - 8900 / 12.129:.6g} lb" in capsys.readouterr().out


def test_load_range_error_lives_in_validity_and_stays_importable_from_floquet():
    assert floquet.LoadRangeError is validity.LoadRangeError
    assert issubclass(validity.LoadRangeError, ParameterError)


def test_status_codes_name_what_stopped_a_point():
    from wheelshimmy.linear import EigenstructureError

    cases = [(validity.LoadRangeError("x", "N"), validity.Status.LIFT_OFF),
             (validity.LoadRangeError("x", "C1"), validity.Status.TIRE_CONSTANT),
             (LiouvilleError("x"), validity.Status.LIOUVILLE),
             (EigenstructureError("x"), validity.Status.EIGENSTRUCTURE),
             (FloatingPointError("x"), validity.Status.NOT_FINITE),
             (RuntimeError("rolling orbit not found"), validity.Status.NO_ORBIT)]
    for error, status in cases:
        assert validity.status_of(error) is status
    attrs = validity.status_attrs()
    assert attrs["flag_values"].tolist() == list(range(len(validity.Status)))
    assert len(attrs["flag_meanings"].split()) == len(validity.Status)
    assert all(s.description for s in validity.Status)


def test_liouville_advice_names_an_option_the_command_has(capsys):
    from wheelshimmy.floquet_cli import _failed

    assert _failed(LiouvilleError("Liouville check failed: ... with 64 steps per period; "
                                  "increase n_steps")) == 1
    err = capsys.readouterr().err
    assert "n_steps" not in err and "--e-tol" in err and len(err.splitlines()) == 1


# -- section 4: messages in the user's words ----------------------------------------------------

def test_check_speeds_on_a_heavy_gear_says_where_c1_becomes_valid(tmp_path):
    path = write_params(tmp_path / "p.toml", N0=5000.0)
    line = refused(run("check", "--params", path, "--speeds", "0:3000", cwd=tmp_path),
                   "--speeds 0:3000", "C1", "for V0 > 47.1026 in/s")
    assert "np.float64" not in line and "V0_grid" not in line


def test_check_speeds_with_one_speed_left_names_the_option(tmp_path):
    line = refused(run("check", "--speeds", "0:3000:2", cwd=tmp_path), "--speeds", "N >= 3")
    assert "V0_range" not in line


# -- section 3: sweeps go on, with a status per point ------------------------------------------

def test_orbit_sweep_marks_points_outside_the_domain(tmp_path):
    """e1 = 5 in: at 1000 and 2000 in/s the orbit's load cycle (Eqs. 28-30;
    the shooting's runs stop where they leave the domain) reaches below the
    C1 = 0 and the C = 0 loads: both NaN with their status, the sweep
    completes."""
    result = run("sweep", "orbit", "--V0", "1000,2000", "--T", 4, "--set", "e1=5", "--out", "o.nc",
                 cwd=tmp_path)
    assert result.returncode == 0, result.stderr
    assert "Traceback" not in result.stderr
    assert sorted(p.name for p in tmp_path.iterdir()) == ["o.nc"]
    ds = xr.load_dataset(tmp_path / "o.nc", engine="scipy")
    assert np.isnan(ds["E_max"].values).all()
    assert ds["status"].values.ravel().tolist() == [validity.Status.TIRE_CONSTANT] * 2
    assert "tire_constant" in ds["status"].attrs["flag_meanings"]
    assert "2 tire_constant" in result.stdout


def test_shimmy_sweep_outside_the_domain_writes_nothing(tmp_path):
    path = write_params(tmp_path / "p.toml", N0=5000.0)
    refused(run("sweep", "shimmy", "--params", path, "--V0", "10:3000:5", "--out", "s.nc",
                cwd=tmp_path), "C1", "V0 > 47.1026 in/s")
    assert sorted(p.name for p in tmp_path.iterdir()) == ["p.toml"]


def test_a_sweep_that_fails_before_its_first_chunk_leaves_nothing(tmp_path, monkeypatch):
    from wheelshimmy import sweep as sweep_module

    def broken(definition, index, numba_threads=None):
        raise RuntimeError("chunk failed")

    monkeypatch.setattr(sweep_module, "compute_chunk", broken)
    with pytest.raises(RuntimeError, match="chunk failed"):
        sweep_module.run_sweep("shimmy", {"V0": [1000.0], "T": [4.0]}, out=tmp_path / "s.nc")
    assert list(tmp_path.iterdir()) == []


def test_shimmy_sweep_gives_E_max_and_status_where_there_is_no_pair():
    from wheelshimmy.sweep import sweep

    ds = sweep("shimmy", {"V0": [1000.0, 2000.0], "T": [-5.0, 4.0]})
    assert ds["status"].values.tolist() == [[validity.Status.OK, validity.Status.EIGENSTRUCTURE],
                                            [validity.Status.OK, validity.Status.OK]]
    assert np.isnan(ds["E_r"].values[0, 1])
    z = eigenvalues_of_B(PAPER, 2000.0, -5.0)
    assert ds["E_max"].values[0, 1] == pytest.approx(z.real.max(), rel=1e-9)
    assert ds["instability"].values[0].tolist() == [Instability.DIVERGENCE] * 2


# -- properties (Hypothesis, derandomized "ci" profile) -------------------------------------------

gears = st.fixed_dictionaries({
    "N0": st.floats(700.0, 7000.0), "V0": st.floats(2.0, 3500.0),
    "C_D": st.floats(0.0, 300.0), "K1v": st.floats(-0.4, 0.2), "mu1f": st.floats(2e3, 2e4),
    "C1fv": st.floats(2e-7, 3e-6), "K_s": st.floats(200.0, 3000.0)})


@settings(max_examples=60)
@given(gear=gears, T=st.floats(-8.0, 10.0))
def test_property_linear_analyses_are_refused_or_finite_and_agree(gear, T):
    """Parameters refuses exactly the points where Eq. 22 makes a constant
    <= 0; otherwise shimmy_mode either raises its documented error or gives
    finite numbers whose verdict is that of every eigenvalue (LAPACK here),
    and stability_map agrees."""
    values = eq22(_fields(gear), gear["N0"], gear["V0"])
    try:
        params = PAPER.replace(**gear)
    except validity.OutOfDomainError as err:
        event(f"refused: {err.quantity}")
        assert values[err.quantity] <= 0 and "\n" not in str(err)
        assert all(values[n] > 0 for n in list(values)[:list(values).index(err.quantity)])
        return
    assert all(v > 0 for v in values.values())
    z = eigenvalues_of_B(params, gear["V0"], T)
    top = z[np.argmax(z.real)]
    try:
        mode = shimmy_mode(params, gear["V0"], T)
    except EigenstructureError:
        event("no shimmy pair")
        assert np.count_nonzero(z.imag > 0) != 1 or np.count_nonzero(z.imag == 0) != 2
    else:
        event(f"shimmy mode, {mode.instability.name.lower()}")
        assert np.isfinite([mode.E_r, mode.omega_s, mode.E_max]).all()
        assert mode.E_max == pytest.approx(top.real, rel=1e-9, abs=1e-9)
        assert mode.stable == (top.real < 0) or abs(top.real) < 1e-9
    ds = stability_map(params, [gear["V0"]], [T])
    E_max = float(ds["E_max"].values[0, 0])
    assert math.isfinite(E_max)
    assert abs(E_max - top.real) <= 1e-8 * abs(z).max()
    mode_code = Instability(int(ds["instability"].values[0, 0]))
    if abs(top.real) > 1e-8 * abs(z).max():
        assert (mode_code == Instability.NONE) == (top.real < 0)


@settings(max_examples=40)
@given(e1=st.floats(0.0, 6.0), e3=st.floats(0.0, 0.5), delta_p=st.floats(0.0, 6.0),
       lam=st.floats(50.0, 2000.0), V0=st.floats(5.0, 3000.0),
       source=st.sampled_from(["imbalance", "out_of_round", "road"]))
def test_property_normal_load_is_refused_or_inside_the_domain(e1, e3, delta_p, lam, V0, source):
    params = PAPER.replace(e1=e1, e3=e3, delta_p=delta_p, lam=lam, V0=V0)
    try:
        load = normal_load(params, source)
    except validity.LoadRangeError as err:
        event(f"refused: {err.quantity}")
        assert err.quantity in ("N", "C", "C1", "K1", "C_L") and "\n" not in str(err)
        return
    event("inside")
    assert np.isfinite([load.delta_N, load.omega, load.phase]).all()
    assert load.delta_N >= 0 and load.omega > 0
    low, high = PAPER.N0 - load.delta_N, PAPER.N0 + load.delta_N
    assert low > 0
    for N in (low, high):
        values = eq22(PAPER, N, V0)
        assert all(values[n] > 0 for n in ("C", "C1", "K1", "C_L"))
    assert math.isnan(load.mu1_zero) == (eq22(PAPER, low, V0)["mu1"] > 0)


@settings(max_examples=12)
@given(V0=st.floats(300.0, 3000.0), T=st.floats(0.0, 8.0), ratio=st.floats(0.5, 3.0),
       fraction=st.floats(0.0, 0.45))
def test_property_floquet_exponents_are_refused_or_finite_and_agree(V0, T, ratio, fraction):
    """shimmy_exponents raises LoadRangeError exactly when Eq. 22 (here)
    makes N or C, C1, K1, C_L <= 0 over the cycle; otherwise E_max is finite,
    the largest of the exponents, ln of the largest |multiplier| of the
    reported monodromy over the period, and decides the verdict."""
    omega = ratio * shimmy_mode(PAPER, V0, T).omega_s
    delta_N = fraction * PAPER.N0
    ends = [eq22(PAPER, N, V0) for N in (PAPER.N0 - delta_N, PAPER.N0 + delta_N)]
    inside = all(v[n] > 0 for v in ends for n in ("C", "C1", "K1", "C_L"))
    try:
        result = shimmy_exponents(PAPER, V0, T, delta_N, omega)
    except validity.LoadRangeError as err:
        event(f"refused: {err.quantity}")
        assert not inside
        return
    event("computed")
    assert inside
    assert math.isfinite(result.e_max) and result.e_max == max(result.exponents)
    xi = np.abs(np.linalg.eigvals(result.floquet.W)).max()
    assert result.e_max == pytest.approx(math.log(xi) / result.period, abs=1e-9)
    assert result.stable == (result.e_max < 0)


def test_floquet_batches_report_mu1_changing_sign():
    """delta_N = 800 lb about 3100 lb reaches below mu1 = 0 at
    3100 - 8900/12.129 = 2366.2 lb: floquet_map records the load and warns,
    as shimmy_exponents reports it for one point; a cycle that keeps mu1 > 0
    (delta_N = 300 lb) is NaN there and silent."""
    import warnings

    from wheelshimmy.floquet import floquet_map

    zero = 3100 - 8900 / 12.129
    with pytest.warns(validity.Mu1SignChange, match="N = 2366.2"):
        ds = floquet_map(PAPER, [2000.0], [4.0, 5.0], 800.0, 200.0, n_steps=256)
    assert ds["mu1_zero"].values == pytest.approx(np.full((2, 1), zero), rel=1e-12)
    with warnings.catch_warnings():
        warnings.simplefilter("error", validity.Mu1SignChange)
        ds = floquet_map(PAPER, [2000.0], [4.0], 300.0, 200.0, n_steps=256)
    assert np.isnan(ds["mu1_zero"].values).all()
