"""Parameters: paper values, derived geometry, validation, TOML files.

Expected values are typed from the paper or computed here from the
physics, never copied from the code's output.
"""
import dataclasses
import math
import re
from pathlib import Path

import numpy as np
import pytest

from wheelshimmy import ParameterError, Parameters
from wheelshimmy.params import FIELD_INFO

REPO = Path(__file__).resolve().parents[1]

# Table 1 and Table 2 of the paper, typed from the text.
TABLE_1 = dict(m_f=0.07, m_w=0.145, I_YYf=0.4, I_XYf=0.0, I_XXw=6.5, I_YYw=6.5,
               I_ZZw=11.0, L1=15.0, L2=15.0, e=0.0, R0=13.5, K_s=750.0,
               C_s=45.0, C_D=0.0)
TABLE_2 = dict(K_T=1350.0, C_f=.75e-4, C_v=.33548e-7, C1f=0.0, C1v=-.86021e-7,
               C1fv=.11e-5, C1vv=.12473e-8, C2f=.1, C2v=0.0, mu1v=.12129e2,
               K1f=1615.0, K1v=-.10753, CLf=8.9, CLv=.15914e-2)
MU1F_PRINTED = 8.9

POSITIVE = ["m_f", "m_w", "I_YYf", "I_XXw", "I_YYw", "I_ZZw", "L1", "L2", "R0",
            "K_s", "K_T", "C_f", "K1f", "N_ref", "V0", "N0", "lam", "g"]
NONNEGATIVE = ["C_s", "C_D", "CLf"]


# -- paper values ----------------------------------------------------------

def test_defaults_are_tables_1_and_2():
    p = Parameters()
    for name, value in {**TABLE_1, **TABLE_2}.items():
        assert getattr(p, name) == value, name
    assert p.nu == pytest.approx(27.0 * math.pi / 180.0, rel=1e-15)
    assert p.N0 == 3100.0 and p.N_ref == 3100.0
    assert p.g == 386.088


def test_paper_reads_mu1f_with_exponent_and_as_printed_keeps_it():
    assert Parameters.paper() == Parameters()
    assert Parameters.paper().mu1f == 0.89e4
    printed = Parameters.paper_as_printed()
    assert printed.mu1f == MU1F_PRINTED
    assert printed == Parameters.paper().replace(mu1f=MU1F_PRINTED)


def test_as_printed_mu1_is_negative_below_3099_3_lb():
    printed = Parameters.paper_as_printed()
    threshold = 3100.0 - MU1F_PRINTED / TABLE_2["mu1v"]      # mu1 = 0 here
    assert 3099.2 < threshold < 3099.3
    loads = np.linspace(0.0, 3099.26, 1000)
    mu1 = printed.tire_constants(loads).mu1
    np.testing.assert_allclose(mu1, MU1F_PRINTED + TABLE_2["mu1v"] * (loads - 3100.0), rtol=1e-12)
    assert np.all(mu1 < 0)
    assert printed.tire_constants(3099.27).mu1 > 0
    # the corrected reading gives a restoring aligning torque at the reference load
    assert Parameters.paper().tire_constants().mu1 == 0.89e4


def test_tire_constants_follow_eq_22():
    p = Parameters.paper()
    N, V = 2500.0, 600.0
    dN = N - 3100.0
    c = p.tire_constants(N, V)
    assert c.C == pytest.approx(.75e-4 + .33548e-7 * dN, rel=1e-14)
    assert c.C1 == pytest.approx(-.86021e-7 * dN + (.11e-5 + .12473e-8 * dN) * V, rel=1e-14)
    assert c.C2 == pytest.approx(.1, rel=1e-14)
    assert c.K1 == pytest.approx(1615.0 - .10753 * dN, rel=1e-14)
    assert c.C_L == pytest.approx(8.9 + .15914e-2 * dN, rel=1e-14)


# -- derived geometry -------------------------------------------------------

@pytest.mark.parametrize("T", [-2.0, 0.0, 4.0, 9.5])
def test_d_satisfies_eq_25(T):
    p = Parameters.paper().replace(T=T)
    trail = ((p.R0 - p.N0 / p.K_T) * math.sin(p.nu) - p.d) / math.cos(p.nu)   # Eq. 25
    assert trail == pytest.approx(T, abs=1e-12)


@pytest.mark.parametrize("changes", [{}, {"N0": 2500.0, "T": 1.0}, {"nu": 0.2, "K_s": 300.0}])
def test_h_gives_static_load_n0(changes):
    p = Parameters.paper().replace(**changes)
    axle_height = p.h - (p.L1 + p.L2 - p.eta0) * math.cos(p.nu) + p.d * math.sin(p.nu)
    N = p.K_T * (p.R0 - axle_height)                       # Eq. 4, upright wheel
    assert N == pytest.approx(p.N0, rel=1e-12)
    unsprung_weight = (p.m_f + p.m_w) * p.g
    assert p.K_s * p.eta0 == pytest.approx((N - unsprung_weight) * math.cos(p.nu), rel=1e-12)


def test_h_matches_eq_29_when_unsprung_weight_is_neglected():
    p = Parameters.paper().replace(g=1e-12)                 # (m_f + m_w) g -> 0
    c2 = math.cos(p.nu) ** 2
    N0 = (p.K_s * p.K_T * (p.R0 - p.h - p.d * math.sin(p.nu) + p.L_f * math.cos(p.nu))
          / (p.K_s + c2 * p.K_T))                           # Eq. 29
    assert N0 == pytest.approx(p.N0, rel=1e-12)


def test_fork_length_and_rolling_radius():
    p = Parameters.paper()
    assert p.L_f == 30.0
    assert p.R_e == pytest.approx(13.5 - 3100.0 / (3 * 1350.0), rel=1e-15)


# -- validation -------------------------------------------------------------

def _raises(match, **changes):
    with pytest.raises(ParameterError, match=match) as info:
        Parameters(**changes)
    assert "\n" not in str(info.value)
    return str(info.value)


@pytest.mark.parametrize("name", POSITIVE)
@pytest.mark.parametrize("value", [0.0, -1.0])
def test_positive_fields(name, value):
    message = _raises(rf"^{name} = ", **{name: value})
    assert "out of range: must be > 0" in message
    assert FIELD_INFO[name].units in message


@pytest.mark.parametrize("name", NONNEGATIVE)
def test_nonnegative_fields(name):
    assert "must be >= 0" in _raises(rf"^{name} = -1.0 ", **{name: -1.0})
    if name == "CLf":   # C_L = CLf at N0 = N_ref: the validity domain needs C_L > 0
        _raises(r"^tire constant C_L = 0 lb s/in", CLf=0.0)
    else:
        Parameters(**{name: 0.0})


def test_example_message():
    assert _raises("K_s", K_s=-1.0) == ("K_s = -1.0 is out of range: must be > 0 (lb/in); K_s is the "
                                        f"{FIELD_INFO['K_s'].meaning}")


@pytest.mark.parametrize("nu", [0.0, -0.1, math.pi / 2, 2.0])
def test_caster_angle_range(nu):
    _raises(r"^nu = .*0 < nu < pi/2", nu=nu)


@pytest.mark.parametrize("beta", [math.pi / 2, -math.pi / 2, 3.0])
def test_wobble_range(beta):
    _raises(r"^beta = .*\|beta\| < pi/2", beta=beta)
    Parameters(beta=-1.5)


@pytest.mark.parametrize("value", [True, "750", None, [1.0], 1j])
def test_wrong_type(value):
    _raises(r"^K_s = .* has the wrong type", K_s=value)


@pytest.mark.parametrize("value", [math.nan, math.inf, -math.inf])
@pytest.mark.parametrize("name", ["T", "C_v", "K_s"])
def test_not_finite(name, value):
    _raises(rf"^{name} = .* is not finite", **{name: value})


def test_integers_and_numpy_scalars_become_floats():
    p = Parameters(K_s=750, T=np.float64(3.0), N0=np.int64(3000))
    assert type(p.K_s) is float and type(p.T) is float and type(p.N0) is float
    assert p.K_s == 750.0 and p.N0 == 3000.0


def test_tire_must_not_be_flattened():
    # 3100 lb on a 200 lb/in tire: 15.5 in of deflection on a 13.5 in radius
    _raises(r"N0/K_T = 15.5 in .* R0 = 13.5", K_T=200.0)


def test_load_dependent_tire_constants_must_be_positive():
    # C = .75e-4 + .33548e-7 (800 - 3100) < 0
    # C = .75e-4 + .33548e-7 (N - 3100) > 0 for N > 3100 - .75e-4/.33548e-7 = 864.397 lb
    _raises(r"^tire constant C = -2.1604e-06 rad/lb \(Eq. 22\) at N0 = 800 lb, V0 = 1000 in/s "
            r"is out of range: must be > 0; Eq. 22 keeps C > 0 for N0 > 864.397 lb at every speed$", N0=800.0)
    # C1 = C1fv V0 < 0
    _raises(r"^tire constant C1 = .* N0 = 3100 lb, V0 = 1000", C1fv=-1e-6)
    # K1 = 1615 - 1 (5000 - 3100) < 0
    _raises(r"^tire constant K1 = .* N0 = 5000 lb.* for N0 < 4715 lb at every speed$", K1v=-1.0, N0=5000.0)
    # C_L = 8.9 + 0.02 (N - 3100) < 0 below N = 2655 lb (with CLv = 0.02 for Table 2's 0.0015914)
    _raises(r"^tire constant C_L = -5.1 lb s/in .* for N0 > 2655 lb at every speed$", CLv=0.02, N0=2400.0)


def test_mu1_sign_is_checked_at_the_operating_point():
    """mu1 = mu1f + mu1v (N0 - 3100) = 8900 - 12.129 x 800 = -803.2 in lb/rad
    at N0 = 2300 lb: refused, with the load where Eq. 22 makes it > 0."""
    zero = 3100.0 - 0.89e4 / 12.129
    _raises(rf"^tire constant mu1 = -803.2 in lb/rad .* N0 = 2300 lb.* "
            rf"for N0 > {zero:.6g} lb at every speed$", N0=2300.0)
    _raises(r"^tire constant mu1 = -1e\+06", mu1f=-1e6)
    # Table 2 as printed: mu1 = 8.9 in lb/rad at exactly N0 = 3100 lb is valid, 2500 lb is not
    assert Parameters.paper_as_printed().tire_constants().mu1 == 8.9
    _raises(r"^tire constant mu1 = .* N0 = 2500 lb.* for N0 > 3099.27 lb at every speed$",
            mu1f=8.9, N0=2500.0)


def test_replace_validates_and_names_unknown_keys():
    assert Parameters.paper().replace(T=2.5).T == 2.5
    with pytest.raises(ParameterError, match="'K_ss'"):
        Parameters.paper().replace(K_ss=1.0)
    with pytest.raises(ParameterError, match="^K_s = -5.0 is out of range"):
        Parameters.paper().replace(K_s=-5.0)


def test_parameters_are_frozen():
    with pytest.raises(dataclasses.FrozenInstanceError):
        Parameters.paper().K_s = 1.0


def test_vector():
    p = Parameters.paper()
    v = p.vector(["K_s", "d", "h", "R_e", "nu"])
    assert v.dtype == np.float64 and v.shape == (5,)
    assert list(v) == [750.0, p.d, p.h, p.R_e, p.nu]
    with pytest.raises(ParameterError, match="'bogus'"):
        p.vector(["K_s", "bogus"])


# -- TOML ---------------------------------------------------------------------

def _awkward():
    """Floats whose decimal forms are long or extreme."""
    return Parameters.paper().replace(
        T=0.1 + 0.2, e=1.0 / 3.0, nu=1.0, C_v=-5e-324, e3=1e300,
        C1vv=2.0 ** -60, V0=123456789.123456789, beta=-1e-17)


@pytest.mark.parametrize("params", [Parameters.paper(), Parameters.paper_as_printed(), _awkward()],
                         ids=["paper", "printed", "awkward"])
def test_toml_round_trip_is_exact(tmp_path, params):
    path = tmp_path / "p.toml"
    params.to_toml(path)
    back = Parameters.from_toml(path)
    assert back == params
    for name in FIELD_INFO:
        assert getattr(back, name).hex() == getattr(params, name).hex(), name


def test_toml_comments_carry_units_and_source(tmp_path):
    path = tmp_path / "p.toml"
    Parameters.paper().to_toml(path, header="my header")
    text = path.read_text()
    assert text.startswith("# my header\n")
    assert "lb/in; Table 1" in next(line for line in text.splitlines() if line.startswith("K_s "))
    assert "Table 2" in next(line for line in text.splitlines() if line.startswith("K_T "))


def test_toml_in_degrees(tmp_path):
    path = tmp_path / "p.toml"
    Parameters.paper().to_toml(path, nu_deg=True)
    assert "nu_deg = 27.0 " in path.read_text()
    assert Parameters.from_toml(path) == Parameters.paper()


def test_toml_in_degrees_refuses_an_inexact_angle(tmp_path):
    nu = next(x for x in (i / 1000 for i in range(1, 1500))
              if math.radians(math.degrees(x)) != x)
    with pytest.raises(ParameterError, match="^nu = .*degrees"):
        Parameters.paper().replace(nu=nu).to_toml(tmp_path / "p.toml", nu_deg=True)


def test_shipped_parameter_files():
    paper = Parameters.from_toml(REPO / "parameters" / "paper.toml")
    assert paper == Parameters.paper()
    printed = Parameters.from_toml(REPO / "parameters" / "paper-as-printed.toml")
    assert printed == Parameters.paper_as_printed()


def _paper_lines():
    return Parameters.paper().toml_text().splitlines()


def _write(tmp_path, lines):
    path = tmp_path / "bad.toml"
    path.write_text("\n".join(lines) + "\n")
    return path


def _set(lines, key, value_text):
    return [f"{key} = {value_text}" if line.startswith(f"{key} ") else line for line in lines]


def _toml_error(path):
    with pytest.raises(ParameterError) as info:
        Parameters.from_toml(path)
    message = str(info.value)
    assert "\n" not in message
    assert message.startswith(f"{path}: ")
    return message


@pytest.mark.parametrize("value_text, match", [
    ('"750"', "K_s = '750' has the wrong type"),
    ("true", "K_s = True has the wrong type"),
    ("[750.0]", r"K_s = \[750.0\] has the wrong type"),
    ("{ x = 1 }", "K_s = .* has the wrong type"),
    ("nan", "K_s = nan is not finite"),
    ("inf", "K_s = inf is not finite"),
    ("-inf", "K_s = -inf is not finite"),
    ("-750.0", r"K_s = -750.0 is out of range: must be > 0 \(lb/in\)"),
])
def test_toml_bad_value(tmp_path, value_text, match):
    path = _write(tmp_path, _set(_paper_lines(), "K_s", value_text))
    assert re.search(match, _toml_error(path))


def test_toml_integer_is_accepted(tmp_path):
    path = _write(tmp_path, _set(_paper_lines(), "K_s", "750"))
    assert Parameters.from_toml(path) == Parameters.paper()


def test_toml_unknown_key(tmp_path):
    path = _write(tmp_path, _paper_lines() + ["K_ss = 1.0"])
    assert "unknown parameter 'K_ss'" in _toml_error(path)


def test_toml_table_is_an_unknown_key(tmp_path):
    path = _write(tmp_path, _paper_lines() + ["[fork]", "m_f = 0.07"])
    assert "unknown parameter 'fork'" in _toml_error(path)


@pytest.mark.parametrize("name", ["m_f", "g", "N_ref", "lam"])
def test_toml_missing_key(tmp_path, name):
    lines = [line for line in _paper_lines() if not line.startswith(f"{name} ")]
    assert f"missing parameter '{name}'" in _toml_error(_write(tmp_path, lines))


def test_toml_without_the_fields_beyond_the_paper_is_the_papers_model(tmp_path):
    """A file written for the paper's model (before K_psi and the variants'
    laws existed) reads with their defaults: K_psi = 0, the paper's model."""
    beyond = ("K_psi", "C_kappa", "f_r", "M_b", "mu", "N_min")
    lines = [line for line in _paper_lines() if not line.startswith(tuple(f"{n} " for n in beyond))]
    params = Parameters.from_toml(_write(tmp_path, lines))
    assert params == Parameters.paper() and params.K_psi == 0.0


def test_toml_missing_caster_angle(tmp_path):
    lines = [line for line in _paper_lines() if not line.startswith("nu ")]
    assert "missing parameter 'nu' (or nu_deg)" in _toml_error(_write(tmp_path, lines))


def test_toml_both_caster_angles(tmp_path):
    path = _write(tmp_path, _paper_lines() + ["nu_deg = 27.0"])
    assert "both nu and nu_deg" in _toml_error(path)


@pytest.mark.parametrize("value_text, match", [
    ("90.0", "nu_deg = 90.0 is out of range: must satisfy 0 < nu_deg < 90"),
    ("0", "nu_deg = 0.0 is out of range"),
    ('"27"', "nu_deg = '27' has the wrong type"),
    ("nan", "nu_deg = nan is not finite"),
])
def test_toml_bad_degrees(tmp_path, value_text, match):
    lines = [line for line in _paper_lines() if not line.startswith("nu ")]
    assert match in _toml_error(_write(tmp_path, lines + [f"nu_deg = {value_text}"]))


def test_toml_broken_syntax(tmp_path):
    path = _write(tmp_path, _paper_lines() + ["K_s 750"])
    assert "invalid TOML" in _toml_error(path)


def test_toml_duplicate_key_is_broken_toml(tmp_path):
    path = _write(tmp_path, _paper_lines() + ["K_s = 1.0"])
    assert "invalid TOML" in _toml_error(path)


def test_toml_not_utf8(tmp_path):
    path = tmp_path / "bad.toml"
    path.write_bytes(b"K_s = 1.0 # \xff\xfe\n")
    assert "invalid TOML" in _toml_error(path)


def test_toml_missing_file(tmp_path):
    assert "no such parameter file" in _toml_error(tmp_path / "absent.toml")


def test_toml_directory_is_not_a_file(tmp_path):
    assert "cannot read" in _toml_error(tmp_path)


def test_toml_derived_check_names_file(tmp_path):
    path = _write(tmp_path, _set(_paper_lines(), "N0", "800.0"))
    assert "tire constant C = " in _toml_error(path)


def test_c1_vanishes_near_2153_lb_at_1000_in_per_s():
    # Eq. 22: C1 = C1v dN + (C1fv + C1vv dN) V0 = 0  ->  dN = -C1fv V0 / (C1v + C1vv V0)
    V0 = 1000.0
    root = 3100.0 - TABLE_2["C1fv"] * V0 / (TABLE_2["C1v"] + TABLE_2["C1vv"] * V0)
    assert 2150.0 < root < 2155.0
    # mu1 of Table 2 changes sign at 2366 lb already: a larger mu1f isolates C1
    Parameters(N0=root + 1.0, V0=V0, mu1f=2e4)
    _raises(rf"^tire constant C1 = .* for N0 > {root:.6g} lb", N0=root - 1.0, V0=V0, mu1f=2e4)
    _raises("^tire constant mu1 = ", N0=root + 1.0, V0=V0)


# -- the [model] table (issue 12) -------------------------------------------------

from wheelshimmy import models  # noqa: E402
from wheelshimmy.params import MODEL_PARAMETERS, PAPER_MODEL  # noqa: E402


def _with_model_table(tmp_path, table_lines, top=None):
    lines = [line for line in _paper_lines()
             if not (top is None and line.startswith(tuple(f"{n} " for n in MODEL_PARAMETERS)))]
    return _write(tmp_path, lines + ["", "[model]", *table_lines])


def test_the_papers_model_is_the_default_and_has_no_table():
    assert PAPER_MODEL == models.DEFAULT and Parameters.paper().model == PAPER_MODEL
    assert "\n[model]\n" not in Parameters.paper().toml_text()


def test_model_parameters_are_those_the_variants_read():
    """Each option's parameters (MODEL_PARAMETERS) are read by exactly the
    variants whose option has that value (the generated PARAM_NAMES)."""
    for name in models.names():
        model = models.get(name)
        for field, (option, value) in MODEL_PARAMETERS.items():
            assert (field in model.full_model.PARAM_NAMES) == (model.options[option] == value), \
                (name, field)


@pytest.mark.parametrize("table, expected", [
    (['lateral_force = "friction"', "mu = 0.5"], ("friction", {"mu": 0.5})),
    (['name = "rolling"', "M_b = 200.0", 'C_kappa = "100 kN"'],
     ("rolling", {"M_b": 200.0, "C_kappa": 100e3 / 4.4482216152605})),
    (['contact = "unilateral"', 'name = "unilateral"', 'spin = "free"'], ("unilateral", {})),
    (['contact = "unilateral"', 'N_min = "12 kN"'], ("unilateral", {"N_min": 12e3 / 4.4482216152605})),
    (['contact = "paper"'], ("paper", {})),
    ([], ("paper", {})),
])
def test_model_table_names_a_variant(tmp_path, table, expected):
    params = Parameters.from_toml(_with_model_table(tmp_path, table))
    name, values = expected
    assert params.model == name
    for field, value in values.items():
        assert getattr(params, field) == pytest.approx(value, rel=1e-12)
    defaults = Parameters()
    for field in MODEL_PARAMETERS:
        if field not in values:
            assert getattr(params, field) == getattr(defaults, field)


@pytest.mark.parametrize("table, match", [
    (['contact = "sticky"'], r"\[model\] contact = 'sticky' is not one of paper, unilateral"),
    (['name = "bogus"'], r"\[model\] name = 'bogus' is not a registered variant: one of paper, "),
    (["spin = 1"], r"\[model\] spin = 1 has the wrong type: expected a string"),
    (['name = "friction"', 'spin = "rolling"'], r"name = 'friction' has spin = free, not 'rolling'"),
    (['contact = "unilateral"', 'lateral_force = "friction"'],
     r"contact = unilateral, lateral_force = friction, spin = free is not a registered variant: "
     r"the registered ones are paper \(contact = paper, lateral_force = linear, spin = free\)"),
    (["stiffness = 1.0"], r"\[model\] 'stiffness' is not a model option or a variant's parameter"),
    (["K_psi = 10.0"], r"\[model\] K_psi belongs at the top level"),
    (["mu = -0.5"], r"mu = -0.5 is out of range: must be > 0"),
])
def test_bad_model_table(tmp_path, table, match):
    assert re.search(match, _toml_error(_with_model_table(tmp_path, table)))


def test_a_variant_parameter_is_given_once(tmp_path):
    path = _with_model_table(tmp_path, ['lateral_force = "friction"', "mu = 0.5"], top=True)
    assert "mu is given twice: at the top and in [model]" in _toml_error(path)
    path = _write(tmp_path, _paper_lines() + ["model = 3"])
    assert "model = 3 has the wrong type: expected the table [model]" in _toml_error(path)


@pytest.mark.parametrize("name", models.names())
@pytest.mark.parametrize("units", ["paper", "SI"])
def test_model_table_round_trips(tmp_path, name, units):
    params = Parameters.paper().replace(model=name, mu=0.6, C_kappa=3e4, f_r=0.015, M_b=-50.0,
                                        N_min=2700.0, K_psi=1e3, name="gear")
    path = tmp_path / "p.toml"
    params.to_toml(path, units=units, tire_table=True)
    back = Parameters.from_toml(path)
    assert back.model == name
    if units == "paper":
        assert back == params
    else:
        for field in ("mu", "C_kappa", "f_r", "M_b", "N_min", "K_psi"):
            assert getattr(back, field) == pytest.approx(getattr(params, field), rel=1e-14)
    text = path.read_text()
    assert ("\n[model]\n" in text) == (name != PAPER_MODEL)
    if name != PAPER_MODEL:
        assert text.index("\n[model]\n") < text.index("\n[tire]\n")


def test_model_field_is_validated():
    with pytest.raises(ParameterError, match="model = 'bogus' is not a registered variant"):
        Parameters.paper().replace(model="bogus")
    assert Parameters.paper().replace(model="rolling") != Parameters.paper()
