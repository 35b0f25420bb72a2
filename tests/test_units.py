"""Parameter files in SI units and with quantities (pint): round trips,
conversions against the exact definitions of the inch and the pound-force,
equal results for `stability` and `check`, and unit errors through the
command line (status 2, one line naming the field)."""
import json
import math
import re
from pathlib import Path

import pytest

from wheelshimmy import Parameters
from wheelshimmy.check import design_check, format_check
from wheelshimmy.cli import main
from wheelshimmy.params import FIELD_INFO, ParameterError

PAPER_FILE = Path(__file__).resolve().parents[1] / "parameters" / "paper.toml"
INCH = 0.0254                 # m, exact by definition (1959)
LBF = 0.45359237 * 9.80665    # N, exact: the pound (kg) times standard gravity


def _write(tmp_path, text, name="gear.toml"):
    path = tmp_path / name
    path.write_text(text)
    return path


def _close(a: Parameters, b: Parameters, rel=1e-12):
    for name in FIELD_INFO:
        x, y = getattr(a, name), getattr(b, name)
        assert x == pytest.approx(y, rel=rel, abs=0.0 if y else 1e-300), name


def test_si_file_round_trip(tmp_path):
    paper = Parameters.paper()
    path = _write(tmp_path, paper.toml_text(units="SI"))
    back = Parameters.from_toml(path)
    _close(back, paper)
    assert 'units = "SI"' in path.read_text()


def test_si_values_against_exact_unit_definitions(tmp_path):
    text = Parameters.paper().toml_text(units="SI")
    values = dict(re.findall(r"^(\w+) = ([-+0-9.e]+)", text, flags=re.M))
    # a spring rate, a mass, an inertia, a length, compound tire units
    assert float(values["K_s"]) == pytest.approx(750.0 * LBF / INCH, rel=1e-14)
    assert float(values["m_w"]) == pytest.approx(0.145 * LBF / INCH, rel=1e-14)
    assert float(values["I_ZZw"]) == pytest.approx(11.0 * LBF * INCH, rel=1e-14)
    assert float(values["R0"]) == pytest.approx(13.5 * INCH, rel=1e-14)
    assert float(values["C_f"]) == pytest.approx(0.75e-4 / LBF, rel=1e-14)
    assert float(values["C1vv"]) == pytest.approx(0.12473e-8 / (INCH * LBF), rel=1e-14)
    assert float(values["mu1f"]) == pytest.approx(0.89e4 * INCH * LBF, rel=1e-14)
    assert float(values["g"]) == pytest.approx(386.088 * INCH, rel=1e-14)


def test_quantities_in_any_units(tmp_path):
    text = Parameters.paper().toml_text(nu_deg=True)
    for key, quantity in [("K_s", f'"{750.0 * LBF / INCH / 1000} kN/m"'),
                          ("m_w", f'"{0.145 * LBF / INCH} kg"'),
                          ("R0", f'"{13.5 * 25.4} mm"'),
                          ("nu_deg", '"27 deg"'),
                          ("C_f", f'"{0.75e-4 / LBF} 1/N"'),      # the radian may be left out
                          ("N0", '"3100 lbf"'),
                          ("V0", f'"{1000 * INCH * 3.6} km/h"')]:
        text = re.sub(rf"^{key} = \S+", f"{key} = {quantity}", text, flags=re.M)
    _close(Parameters.from_toml(_write(tmp_path, text)), Parameters.paper())


def test_tire_table_and_name(tmp_path):
    lines = Parameters.paper().replace(name="").toml_text().splitlines()
    tire = [line for line in lines if line.split(" =")[0] in {
        n for n, i in FIELD_INFO.items() if i.group.startswith("tire")}]
    rest = [line for line in lines if line not in tire]
    path = _write(tmp_path, "\n".join(['name = "my gear"'] + rest + ["[tire]"] + tire) + "\n", "mine.toml")
    params = Parameters.from_toml(path)
    assert params == Parameters.paper()
    assert params.name == "my gear" and params.tire_source == "mine.toml [tire]"
    assert not params.is_paper and params.perfect_case == "perfect wheel, flat road"
    assert Parameters.from_toml(_write(tmp_path, "\n".join(lines) + "\n", "x.toml")).name == "x"


def test_stability_and_check_agree(tmp_path, capsys):
    gear = Parameters.paper().replace(name="gear")
    (tmp_path / "paper").mkdir()
    (tmp_path / "si").mkdir()
    # the same name in both labels, "tire: gear.toml"
    paper_file = _write(tmp_path / "paper", gear.toml_text())
    si_file = _write(tmp_path / "si", gear.toml_text(units="SI"))
    outputs = []
    for path in (paper_file, si_file):
        assert main(["stability", "--params", str(path), "--V0", "1500", "--T", "3"]) == 0
        outputs.append(capsys.readouterr().out)
    assert outputs[0].startswith("parameter set: gear; tire: gear.toml\n")
    assert outputs[0] == outputs[1]
    a = design_check(Parameters.from_toml(paper_file))
    b = design_check(Parameters.from_toml(si_file))
    assert format_check(a) == format_check(b)
    _same_numbers(json.loads(a.to_json()), json.loads(b.to_json()))


def _same_numbers(a, b):
    """Equal structures; floats to 1e-6: the files agree to 1e-16,
    but the root finders of `check` stop at about 1e-7 relative."""
    if isinstance(a, dict):
        assert a.keys() == b.keys()
        for key in a:
            _same_numbers(a[key], b[key])
    elif isinstance(a, list):
        assert len(a) == len(b)
        for x, y in zip(a, b):
            _same_numbers(x, y)
    elif isinstance(a, float):
        assert a == pytest.approx(b, rel=1e-6, abs=1e-12)
    else:
        assert a == b


def test_params_units_si_writes_an_si_file(tmp_path, capsys):
    assert main(["params", "--units", "SI"]) == 0
    path = _write(tmp_path, capsys.readouterr().out)
    _close(Parameters.from_toml(path), Parameters.paper())


GOOD = Parameters.paper().toml_text(nu_deg=True)
assert 'name = "paper reference case"' in GOOD


def _set(key, value):
    text, n = re.subn(rf"^{key} = \S+", f"{key} = {value}", GOOD, flags=re.M)
    assert n == 1, key
    return text


# (id, file text, words the one-line message must contain)
UNIT_ERRORS = [
    ("mass-for-spring", _set("K_s", '"35 kg"'), "K_s = '35 kg': expects force/length (lb/in), got kg"),
    ("lb-is-mass", _set("N0", '"3100 lb"'), "N0 = '3100 lb': expects force (lb), got lb (lb is a pound of mass"),
    ("force-for-mass", _set("m_w", '"250 N"'), "m_w = '250 N': expects mass (lb s^2/in), got N"),
    ("time-for-length", _set("L1", '"15 s"'), "L1 = '15 s': expects length (in), got s"),
    ("area-for-length", _set("R0", '"13.5 in^2"'), "R0 = '13.5 in^2': expects length (in), got in ** 2"),
    ("length-for-angle", _set("nu_deg", '"27 m"'), "nu_deg = '27 m': expects an angle or a plain number"),
    ("compliance-inverted", _set("C_f", '"13000 N/rad"'), "C_f = '13000 N/rad': expects 1/force (rad/lb), got N / rad"),
    ("inertia-as-mass", _set("I_ZZw", '"11 kg"'), "I_ZZw = '11 kg': expects mass length^2"),
    ("speed-as-acceleration", _set("V0", '"25 m/s^2"'), "V0 = '25 m/s^2': expects length/time (in/s)"),
    ("no-units-in-string", _set("K_s", '"750"'), "K_s = '750' has the wrong type: a number in a string needs its units"),
    ("unknown-unit", _set("K_s", '"750 furlong_per_blip"'), "K_s = '750 furlong_per_blip' has the wrong type"),
    ("unknown-unit-system", 'units = "imperial"\n' + GOOD, "units = 'imperial' is not one of 'paper', 'SI'"),
    ("si-out-of-range", 'units = "SI"\n' + _set("K_s", "-5.0"), "K_s = '-5.0 N/m' (= -0.0285"),
    ("quantity-out-of-range", _set("m_f", '"-3 kg"'), "m_f = '-3 kg' (= -0.0171"),
    ("not-finite", _set("L2", '"1e999 m"'), "L2 = '1e999 m' is not a finite quantity"),
    ("tire-table-stray-key", GOOD + "[tire]\nK_s = 750.0\n", "[tire] 'K_s' is not a tire constant"),
    ("name-not-a-string", GOOD.replace('name = "paper reference case"', "name = 3"), "name = 3 has the wrong type"),
]


@pytest.mark.parametrize("case", UNIT_ERRORS, ids=[c[0] for c in UNIT_ERRORS])
def test_unit_errors_exit_2_with_one_line(tmp_path, capsys, case):
    _, text, words = case
    path = _write(tmp_path, text)
    assert main(["stability", "--params", str(path)]) == 2
    captured = capsys.readouterr()
    assert captured.out == ""
    lines = captured.err.splitlines()
    assert len(lines) == 1, captured.err
    assert words in lines[0], lines[0]
    assert str(path) in lines[0]


def test_si_units_have_the_dimension_of_the_paper_units():
    from wheelshimmy.units import pint_units, registry
    ureg = registry()
    for name, info in FIELD_INFO.items():
        assert ureg.Unit(info.si_units).dimensionality == ureg.Unit(pint_units(info.units)).dimensionality, name
        assert math.isfinite(ureg.Quantity(1.0, info.si_units).to(pint_units(info.units)).magnitude)


def test_pint_is_loaded_only_for_files_with_units(tmp_path):
    """Paper-unit files keep the runtime imports of design.md (numpy,
    scipy, numba); pint comes in with the first quantity."""
    import subprocess
    import sys
    si = _write(tmp_path, Parameters.paper().toml_text(units="SI"), "si.toml")
    code = ("import sys; from wheelshimmy import Parameters; "
            "Parameters.from_toml(sys.argv[1]); print('pint' in sys.modules)")
    for path, loaded in ((PAPER_FILE, "False"), (si, "True")):
        result = subprocess.run([sys.executable, "-c", code, str(path)], capture_output=True,
                                text=True, timeout=120)
        assert result.stdout.strip() == loaded, (path, result.stderr)
