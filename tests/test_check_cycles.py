"""``check --cycles``: the Hopf points, bistable ranges and largest shimmy
cycle of the design check, against independent routes:

* the friction-limited variant with a steering damper (C_D = 10 in lb s,
  T = 4 in, 2190-2260 in/s: a subcritical Hopf point and a fold of cycles,
  a stable cycle and a damper torque that is not zero): the Hopf point
  against the eigenvalue crossing of the generated 8 x 8 Jacobian and the
  defining system from another guess (`hopf.hopf_point`); the bistable
  interval's ends against that Hopf point and against the fold located by
  ``wheelshimmy continue cycles`` on another path (its first cycle at 0.3 %
  from the Hopf point instead of 1 %, so other branch points), both to
  1e-6 (measured: 2e-15 and 4e-13); the
  largest amplitude, its period and max |psi'| (so the damper torque)
  against a long simulation of the free 8-state model started near the
  cycle, within 0.5 % (measured: 7e-6, 1e-6, 5e-6);
* the paper's linear tire through the command line: its subcritical Hopf
  point at 118 in/s gives only unstable cycles, which grow until the load
  cycle leaves the validity domain, and the check says where its branch
  stops and why instead of an amplitude.
"""
import json
import subprocess
import sys

import numpy as np
import pytest
import xarray as xr
from scipy.optimize import brentq

from wheelshimmy import Parameters, hopf, models
from wheelshimmy.check import design_check, format_check

FRICTION = models.get("friction")
FM = FRICTION.full_model
GEAR = Parameters.paper().replace(C_D=10.0, T=4.0)
WINDOW = (2190.0, 2260.0)


def run(*args):
    return subprocess.run([sys.executable, "-m", "wheelshimmy", *map(str, args)],
                          capture_output=True, text=True, timeout=600)


@pytest.fixture(scope="module")
def cycles():
    return design_check(GEAR, WINDOW, points=15, model=FRICTION, cycles=True).cycles


def _shimmy_real_part(V0):
    """Largest real part of the complex eigenvalues of the 8 x 8 Jacobian at
    steady rolling (theta' = -V0/R_e; the spin's zero eigenvalues are real)."""
    par = GEAR.replace(V0=V0)
    x = np.zeros(8)
    x[FM.STATE_NAMES.index("eta")] = par.eta0
    x[FM.STATE_NAMES.index("theta_dot")] = -par.V0 / par.R_e
    J = np.empty((8, 8))
    FM.jacobian(0.0, x, par.vector(FM.PARAM_NAMES), J)
    lam = np.linalg.eigvals(J)
    return lam[np.abs(lam.imag) > 1.0].real.max()


def test_hopf_point_and_its_criticality(cycles):
    (h,) = cycles.hopf
    crossing = brentq(_shimmy_real_part, WINDOW[0], WINDOW[1], xtol=1e-12 * h.V0)
    assert h.V0 == pytest.approx(crossing, rel=1e-6)
    assert h.criticality == "subcritical" and h.l1 > 0
    # subcritical: rolling is stable above the Hopf speed, where the branch starts unstable
    assert _shimmy_real_part(1.001 * h.V0) < 0 < _shimmy_real_part(0.999 * h.V0)


def test_bistable_interval_ends_at_the_hopf_point_and_the_fold(cycles, tmp_path):
    (a, b), = cycles.bistable
    defining = hopf.hopf_point(GEAR, "V0", 1.02 * a, FRICTION)
    assert a == pytest.approx(defining.value, rel=1e-6)
    out = tmp_path / "cycles.nc"
    done = run("continue", "cycles", "--model", "friction", "--set", "C_D=10", "--set", "T=4",
               "--range", f"{WINDOW[0]:g}:{WINDOW[1]:g}:15", "--distance", "0.003",
               "--simulate", "0", "--out", out)
    assert done.returncode == 0, done.stderr
    with xr.open_dataset(out) as data:
        folds = data.V0.values[data.label.values == "fold"]
    (fold,) = folds
    assert b == pytest.approx(fold, rel=1e-6)
    (branch,) = cycles.branches
    assert branch.folds == [pytest.approx(b, rel=1e-12)] and branch.end == "speed range"


def _simulated(extreme):
    """max |psi| (rad), the period (s) and max |psi'| (rad/s) of a long
    simulation of the free 8-state model started 0.1 % off the cycle."""
    rs = hopf.RollingSystem(GEAR, ("V0",), FRICTION)
    s = np.array([extreme.V0 / rs.scale[0]])
    eq = hopf.steady_rolling(rs.parameters(s), FRICTION)
    u0 = np.array(extreme.x0)
    t, x = hopf.long_simulation(rs, s, u0 + 1e-3 * (u0 - eq), 6.0)
    amplitude, period = hopf.oscillation(t, x[:, FM.STATE_NAMES.index("psi")], 20)
    rate, _ = hopf.oscillation(t, x[:, FM.STATE_NAMES.index("psi_dot")], 20)
    return amplitude, period, rate


def test_largest_cycle_and_damper_torque_against_a_long_simulation(cycles):
    largest, torque = cycles.max_psi, cycles.max_damper_torque
    assert largest.complete and torque.complete and cycles.note == ""
    assert WINDOW[0] <= largest.V0 <= WINDOW[1] and WINDOW[0] <= torque.V0 <= WINDOW[1]
    amplitude, period, rate = _simulated(largest)
    assert largest.value == pytest.approx(amplitude, rel=5e-3)
    assert largest.period == pytest.approx(period, rel=5e-3)
    if torque.V0 != largest.V0:
        rate = _simulated(torque)[2]
    assert torque.value == pytest.approx(GEAR.C_D * rate, rel=5e-3)
    assert torque.value > 0


def test_text_section(cycles):
    from wheelshimmy.check import _cycle_lines

    text = "\n".join(_cycle_lines(cycles, "friction", 4.0))
    (a, b), = cycles.bistable
    for piece in ("subcritical", f"{a:.7g}-{b:.7g} in/s", f"fold at {b:.7g} in/s",
                  f"max |psi| = {cycles.max_psi.value:.4g} rad",
                  f"C_D max |psi'| = {cycles.max_damper_torque.value:.4g} in lb"):
        assert piece in text, piece
    plain = design_check(GEAR, WINDOW, points=3, model=FRICTION)      # opt-in
    assert plain.cycles is None and "shimmy cycles" not in format_check(plain)


def test_paper_model_reports_its_unbounded_branch():
    """The paper's linear tire at T = 4 in: the Hopf point at 118 in/s is
    subcritical and its cycles are unstable, growing as V0 falls until the
    load cycle leaves the validity domain (mu1 of Eq. 22 reaches 0); the
    check names that stop and gives no amplitude."""
    done = run("check", "--model", "paper", "--trail", "4", "--speeds", "40:130:19", "--cycles",
               "--json")
    assert done.returncode == 0, done.stderr
    assert "check --cycles: continuing" in done.stderr
    report = json.loads(done.stdout)
    c = report["cycles"]
    (h,) = c["hopf"]
    assert h["criticality"] == "subcritical" and h["l1"] > 0
    (branch,) = c["branches"]
    assert branch["stable"] == 0 and branch["folds"] == [] and branch["end"] == "validity domain"
    assert "mu1" in branch["stop_reason"] and branch["end_stable"] is False
    assert 40.0 < branch["end_V0"] < branch["V0_max"] < h["V0"]   # below it, where rolling is stable
    assert branch["end_max_psi"] > 0.5
    assert c["bistable"] == [] and c["max_psi"] is None and c["max_damper_torque"] is None
    assert "no stable cycle" in report["nulls"]["cycles.max_psi"]
    assert f"stopped at V0 = {branch['end_V0']:.6g} in/s" in c["note"]
    assert "all unstable" in c["note"] and "left the validity domain" in c["note"]
    assert report["units"]["cycles.max_damper_torque.value"] == "in lb"
