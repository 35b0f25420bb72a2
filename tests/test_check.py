"""``wheelshimmy check``: resonance speeds equal to `linear.resonance_speed`,
the margin against a dense scan, and a recommended steering damper that
makes every speed of the range stable (checked point by point with
`linear.shimmy_mode`)."""
import json
import math
import subprocess
import sys

import numpy as np
import pytest

from wheelshimmy import Parameters
from wheelshimmy.check import design_check, road_resonance_speed, speed_grid
from wheelshimmy.generated import reduced_model
from wheelshimmy.linear import resonance_speed, shimmy_mode

PAPER = Parameters.paper()
DENSE = np.linspace(5.0, 3000.0, 2996)          # every 1 in/s of the checked range


def run(*args):
    return subprocess.run([sys.executable, "-m", "wheelshimmy", *map(str, args)],
                          capture_output=True, text=True, timeout=300)


@pytest.fixture(scope="module")
def report():
    result = run("check", "--speeds", "0:3000", "--json")
    assert result.returncode == 0, result.stderr
    return json.loads(result.stdout)


def test_resonance_speeds_are_those_of_linear_resonance_speed(report):
    low, high, _ = report["speeds_evaluated"]
    speeds = {r["source"]: r["V0"] for r in report["resonances"]}
    first = resonance_speed(PAPER, PAPER.T, 1, (low, high))
    second = resonance_speed(PAPER, PAPER.T, 2, (low, high))
    assert speeds["wobble (out-of-true wheel)"] == pytest.approx(first, rel=1e-12)
    assert speeds["imbalance"] == pytest.approx(second, rel=1e-12)
    assert speeds["out-of-round tire"] == pytest.approx(second, rel=1e-12)
    assert resonance_speed(PAPER, PAPER.T, 1) == pytest.approx(first, rel=1e-9)


def test_recommended_damper_makes_every_speed_stable_with_the_margin(report):
    damper = report["damper"]
    damped = PAPER.replace(C_D=damper["C_D"])
    E_r = np.array([shimmy_mode(damped, V0, PAPER.T).E_r for V0 in DENSE])
    assert np.all(E_r < 0)
    assert E_r.max() <= -damper["margin"] + 1e-9
    assert damper["max_E_max"] == pytest.approx(E_r.max(), abs=1e-4)


def test_recommended_damper_is_the_smallest(report):
    """One percent less damping misses the margin somewhere."""
    lighter = PAPER.replace(C_D=0.99 * report["damper"]["C_D"])
    E_r = max(shimmy_mode(lighter, V0, PAPER.T).E_r for V0 in DENSE)
    assert E_r > -report["damper"]["margin"]


def test_margin_against_a_dense_scan(report):
    margin = report["margin"]
    E_r = np.array([shimmy_mode(PAPER, V0, PAPER.T).E_r for V0 in DENSE])
    assert margin["max_E_max"] >= E_r.max() - 1e-12
    assert margin["max_E_max"] == pytest.approx(E_r.max(), abs=1e-4)
    assert abs(margin["V0"] - DENSE[np.argmax(E_r)]) <= 1.0
    assert margin["stable"] is False
    (start, end, modes), = margin["unstable"]
    assert modes == "shimmy oscillation"
    assert np.all(E_r[(DENSE > start + 0.5) & (DENSE < end - 0.5)] > 0)
    assert np.all(E_r[(DENSE < start - 0.5) | (DENSE > end + 0.5)] < 0)
    for edge in (start, end):
        assert abs(shimmy_mode(PAPER, edge, PAPER.T).E_r) < 1e-6


def test_road_resonance_solves_its_equation():
    """2 pi V0/lam = 2 omega_s(V0, T), omega_s from LAPACK on the generated [B]."""
    lam = 60.0
    V0 = road_resonance_speed(PAPER, 4.0, lam, (5.0, 3000.0))
    B = np.empty((4, 4))
    reduced_model.matrix(V0, 4.0, PAPER.N0, PAPER.vector(reduced_model.PARAM_NAMES), B)
    omega_s = np.linalg.eigvals(B).imag.max()
    assert 2 * math.pi * V0 / lam == pytest.approx(2 * omega_s, rel=1e-9)
    result = design_check(PAPER, (0.0, 3000.0), road_wavelength=lam)
    assert result.resonances[-1].V0 == pytest.approx(V0, rel=1e-12)


def test_stable_gear_needs_no_damper():
    result = design_check(PAPER, (200.0, 2500.0), points=231, trail=7.0)
    assert result.margin.stable and result.margin.unstable == []
    assert result.damper.C_D == 0.0


def test_speed_grid_leaves_out_zero():
    grid = speed_grid(0.0, 3000.0, 601)
    assert grid[0] == 5.0 and grid[-1] == 3000.0 and grid.size == 600
    assert speed_grid(100.0, 200.0, 3).tolist() == [100.0, 150.0, 200.0]
    for bad in [(-1.0, 10.0, 5), (10.0, 10.0, 5), (0.0, math.inf, 5), (0.0, 10.0, 1), (0.0, 10.0, 2)]:
        with pytest.raises(ValueError):
            speed_grid(*bad)


def test_table_output():
    result = run("check", "--speeds", "0:3000:301", "--road-wavelength", "60", "--margin", "1")
    assert result.returncode == 0, result.stderr
    out = result.stdout
    for text in ("omega_c = omega_s", "omega_c = 2 omega_s", "2 pi V0/lam = 2 omega_s",
                 "max E_max", "C_D =", "-1 1/s", "V0 = 0 excluded"):
        assert text in out, text
