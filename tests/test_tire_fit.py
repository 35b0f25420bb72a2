"""fit-tire: Eq. 22 recovered from data made with known coefficients
(exactly without noise; within the reported standard errors with noise,
whose size is checked against the covariance of the known noise), the
extrapolation warning, the written parameter file, bad data refused."""
import re
from pathlib import Path

import numpy as np
import pytest

from wheelshimmy import Parameters
from wheelshimmy.cli import main
from wheelshimmy.tire_fit import (COEFFICIENTS, CONSTANTS, _design, fit_tire,
                                  operating_loads, read_tire_data)

REPO = Path(__file__).resolve().parents[1]
N_REF = 2800.0
TRUE = {"C_f": 6.1e-5, "C_v": 2.2e-8, "C1f": 1.5e-4, "C1v": -4.0e-8, "C1fv": 9.0e-7,
        "C1vv": 8.0e-10, "C2f": 0.12, "C2v": 1.5e-5, "mu1f": 7400.0, "mu1v": 3.1,
        "K1f": 1800.0, "K1v": -0.09, "CLf": 7.5, "CLv": 1.2e-3}
"""A tire that is not the paper's (all constants positive over the loads below)."""

LOADS = np.array([1900.0, 2400.0, 2800.0, 3300.0, 3800.0])
SPEEDS = np.array([400.0, 1200.0, 2400.0])


def _truth(name, N, V):
    coefficients = [TRUE[c] for c in COEFFICIENTS[name]]
    return _design(name, N - N_REF, V) @ np.array(coefficients)


def _write_data(path, N, V, values):
    lines = ["# made by the test", "N,V," + ",".join(values)]
    for i in range(len(N)):
        lines.append(",".join(repr(float(x)) for x in (N[i], V[i], *(values[c][i] for c in values))))
    path.write_text("\n".join(lines) + "\n")
    return path


def _grid(repeat=1):
    N, V = np.meshgrid(LOADS, SPEEDS, indexing="ij")
    return np.tile(N.ravel(), repeat), np.tile(V.ravel(), repeat)


def test_noise_free_data_recovers_the_coefficients(tmp_path):
    N, V = _grid()
    path = _write_data(tmp_path / "d.csv", N, V, {c: _truth(c, N, V) for c in CONSTANTS})
    fit = fit_tire(read_tire_data(path), N_REF)
    for name, value in fit.coefficients().items():
        expected = N_REF if name == "N_ref" else TRUE[name]
        assert value == pytest.approx(expected, rel=1e-10), name


def test_noisy_data_within_reported_standard_errors(tmp_path):
    rng = np.random.default_rng(20261215)
    N, V = _grid(repeat=4)                             # 60 rows
    noise = {c: 0.01 * float(np.mean(np.abs(_truth(c, N, V)))) for c in CONSTANTS}
    values = {c: _truth(c, N, V) + rng.normal(0.0, noise[c], N.size) for c in CONSTANTS}
    path = _write_data(tmp_path / "d.csv", N, V, values)
    fit = fit_tire(read_tire_data(path), N_REF)
    for constant, constant_fit in fit.fits.items():
        X = _design(constant, N - N_REF, V)
        exact = noise[constant] * np.sqrt(np.diag(np.linalg.inv(X.T @ X)))   # known-noise errors
        for k, name in enumerate(COEFFICIENTS[constant]):
            error = constant_fit.standard_errors[name]
            assert 0.7 < error / exact[k] < 1.4, name           # estimated sigma close to the true one
            assert abs(constant_fit.coefficients[name] - TRUE[name]) < 3 * error, name
        assert constant_fit.rms_residual == pytest.approx(noise[constant], rel=0.3)


def test_example_file_gives_table_2(tmp_path):
    fit = fit_tire(read_tire_data(REPO / "parameters" / "tire-example.csv"), 3100.0)
    paper = Parameters.paper()
    for name, value in fit.coefficients().items():
        if getattr(paper, name) == 0.0:
            assert abs(value) < 1e-7, name
        else:
            assert value == pytest.approx(getattr(paper, name), rel=2e-4), name
    text = (REPO / "parameters" / "tire-example.csv").read_text()
    assert "NOT measured data" in text and "Table 2" in text


def test_write_gives_a_parameter_file_with_a_tire_table(tmp_path, capsys):
    N, V = _grid()
    data = _write_data(tmp_path / "d.csv", N, V, {c: _truth(c, N, V) for c in CONSTANTS})
    out = tmp_path / "mine.toml"
    assert main(["fit-tire", str(data), "--N-ref", str(N_REF), "--write", str(out)]) == 0
    report = capsys.readouterr().out
    assert "std. error" in report and "residuals" in report
    params = Parameters.from_toml(out)
    assert params.tire_source == "mine.toml [tire]" and params.name == "mine"
    for name, value in TRUE.items():
        assert getattr(params, name) == pytest.approx(value, rel=1e-10), name
    assert "\n[tire]\n" in out.read_text()


def test_extrapolation_warning(tmp_path, capsys):
    gear = tmp_path / "gear.toml"
    gear.write_text(Parameters.paper().replace(e1=0.25, V0=2200.0).toml_text())
    low, high = operating_loads(Parameters.from_toml(gear))
    assert low < 3100.0 < high and high - 3100.0 > 20.0          # the imbalance swings the load
    N = np.array([low + 1, 3100.0, high - 1] * 2)
    V = np.repeat([1000.0, 3000.0], 3)
    narrow = _write_data(tmp_path / "narrow.csv", N, V, {c: _truth(c, N, V) for c in CONSTANTS})
    assert main(["fit-tire", str(narrow), "--params", str(gear)]) == 0
    err = capsys.readouterr().err
    assert "Eq. 22 is extrapolated" in err and f"{low:.6g}-{high:.6g} lb" in err
    N = np.array([low - 1, 3100.0, high + 1] * 2)
    wide = _write_data(tmp_path / "wide.csv", N, V, {c: _truth(c, N, V) for c in CONSTANTS})
    assert main(["fit-tire", str(wide), "--params", str(gear)]) == 0
    assert "extrapolated" not in capsys.readouterr().err


GOOD_HEADER = "N,V,C,C1,K1"


def _rows(*rows):
    return "\n".join([GOOD_HEADER, *rows]) + "\n"


OK = ["2500,500,5e-5,3e-4,1600", "3100,1500,7e-5,9e-4,1500", "3700,500,9e-5,8e-4,1400",
      "3700,1500,9e-5,2e-3,1400", "2500,1500,5e-5,6e-4,1600"]

BAD = [
    ("too-few-loads", _rows(*[r.replace("3700", "2500") for r in OK]), "C: too few loads (2 distinct"),
    ("non-positive", _rows(*OK[:2], "3700,500,-9e-5,8e-4,1400", *OK[3:]), "line 4, column C: -9e-05 is not positive"),
    ("zero-stiffness", _rows(*OK[:4], "2500,1500,5e-5,6e-4,0"), "line 6, column K1: 0.0 is not positive"),
    ("nan", _rows(*OK[:1], "3100,1500,nan,9e-4,1500", *OK[2:]), "line 3, column C: 'nan' is not finite"),
    ("missing-load-column", "V,C\n500,5e-5\n", "missing column 'N'"),
    ("missing-constant-columns", "N,V\n2500,500\n", "no constant columns"),
    ("unknown-column", "N,V,Cx\n2500,500,1\n", "unknown column 'Cx'"),
    ("not-a-number", _rows(*OK[:3], "3700,1500,9e-5,abc,1400", OK[4]), "line 5, column C1: 'abc' is not a number"),
    ("short-row", _rows(*OK[:4], "2500,1500,5e-5"), "line 6: 3 cells, the header has 5"),
    ("one-speed-for-C1", _rows(*[r for r in OK if ",500," in r], "3100,500,7e-5,5e-4,1500"), "C1: measured at one speed only"),
    ("empty-load", _rows(*OK[:4], ",1500,5e-5,6e-4,1600"), "line 6, column N: empty"),
    ("no-rows", GOOD_HEADER + "\n", "no data rows"),
]


@pytest.mark.parametrize("case", BAD, ids=[c[0] for c in BAD])
def test_bad_data_refused_with_row_and_reason(tmp_path, capsys, case):
    _, text, words = case
    path = tmp_path / "data.csv"
    path.write_text(text)
    out = tmp_path / "out.toml"
    assert main(["fit-tire", str(path), "--write", str(out)]) == 2
    captured = capsys.readouterr()
    lines = captured.err.splitlines()
    assert len(lines) == 1 and words in lines[0], captured.err
    assert not out.exists()


def test_fit_outside_the_domain_says_it_is_the_fit(tmp_path, capsys):
    """Positive measurements whose straight line crosses zero below N_ref:
    C = 1e-3 - 9e-7 (N - 1000) rad/lb is negative at 3100 lb (closed form
    C_f = 1e-3 - 9e-7 * 2100 = -8.9e-4), so the fitted tire is refused, the
    message says that it is the fit of that file, and nothing is written."""
    data = tmp_path / "falling.csv"
    data.write_text("N,V,C\n1000,1000,0.001\n1500,1000,0.00055\n2000,1000,0.0001\n")
    gear = tmp_path / "gear.toml"
    gear.write_text(Parameters.paper().toml_text())
    before = gear.read_text()
    assert main(["fit-tire", str(data), "--params", str(gear), "--write", str(gear)]) == 2
    lines = capsys.readouterr().err.splitlines()
    assert len(lines) == 1, lines
    assert "fit of falling.csv" in lines[0] and "measured loads 1000-2000 lb" in lines[0]
    fitted = float(re.search(r"C_f = (\S+) is out of range: must be > 0", lines[0]).group(1))
    assert fitted == pytest.approx(1e-3 - 9e-7 * 2100, rel=1e-9)
    assert gear.read_text() == before


def test_missing_data_file(capsys, tmp_path):
    assert main(["fit-tire", str(tmp_path / "none.csv")]) == 2
    assert "no such tire data file" in capsys.readouterr().err
