"""The parameter files shipped in parameters/: each loads, says what it is
in a header comment, and does what its header claims."""
import math
from pathlib import Path

import pytest

from wheelshimmy import Parameters
from wheelshimmy.check import design_check
from wheelshimmy.linear import shimmy_mode
from wheelshimmy.loads import normal_load

PARAMETERS = Path(__file__).resolve().parents[1] / "parameters"
FILES = sorted(PARAMETERS.glob("*.toml"))
LBF = 0.45359237 * 9.80665     # N, exact
INCH = 0.0254                  # m, exact


def test_the_examples_are_there():
    names = {path.name for path in FILES}
    assert {"paper.toml", "paper-as-printed.toml", "out-of-round.toml", "rough-road.toml",
            "heavy-gear-si.toml"} <= names


@pytest.mark.parametrize("path", FILES, ids=[p.name for p in FILES])
def test_each_file_loads_and_has_a_header(path):
    params = Parameters.from_toml(path)
    assert params.name
    assert path.read_text().startswith("# "), "a header comment says what the file is"


def test_paper_files_are_the_papers_sets():
    assert Parameters.from_toml(PARAMETERS / "paper.toml") == Parameters.paper()
    assert Parameters.from_toml(PARAMETERS / "paper.toml").is_paper
    assert Parameters.from_toml(PARAMETERS / "paper-as-printed.toml") == Parameters.paper_as_printed()


def test_out_of_round_matches_the_papers_imbalance_load():
    params = Parameters.from_toml(PARAMETERS / "out-of-round.toml")
    load = normal_load(params, "out_of_round")
    imbalance = normal_load(params.replace(e3=0.0, e1=0.25), "imbalance")
    assert load.delta_N == pytest.approx(imbalance.delta_N, rel=0.01)
    assert load.omega == pytest.approx(params.V0 / params.R_e, rel=1e-12)     # omega_c, Eq. 26
    # close to omega_c = 2 omega_s (within 1 %)
    assert load.omega / shimmy_mode(params, params.V0, params.T).omega_s == pytest.approx(2.0, rel=0.01)


def test_rough_road_at_twice_the_shimmy_frequency():
    params = Parameters.from_toml(PARAMETERS / "rough-road.toml")
    load = normal_load(params, "road")
    assert load.omega == pytest.approx(2 * math.pi * params.V0 / params.lam, rel=1e-12)
    assert load.omega / shimmy_mode(params, params.V0, params.T).omega_s == pytest.approx(2.0, rel=0.005)
    assert load.delta_N == pytest.approx(144.0, rel=0.01)


def test_heavy_si_gear_converted_and_stable():
    params = Parameters.from_toml(PARAMETERS / "heavy-gear-si.toml")
    assert params.N0 == pytest.approx(50e3 / LBF, rel=1e-14)
    assert params.K_s == pytest.approx(500e3 * INCH / LBF, rel=1e-14)
    assert params.m_w == pytest.approx(60.0 * INCH / LBF, rel=1e-14)
    assert params.T == pytest.approx(0.08 / INCH, rel=1e-14)
    assert params.nu == pytest.approx(math.radians(10.0), rel=1e-15)
    assert params.g == pytest.approx(386.0886, rel=1e-6)
    result = design_check(params, points=150)
    assert result.margin.stable                     # as its header says
