"""The command line of the model variants (issue 12): ``wheelshimmy models``,
``--model NAME`` (and the ``[model]`` table of a parameter file) reaching
every analysis, and ``--json`` on every analysis command, checked against
the Python API called independently (or against a second route)."""
import argparse
import json
import math
from pathlib import Path

import numpy as np
import pytest

from derivation.variants import REGISTERED
from wheelshimmy import Parameters, cli, models
from wheelshimmy.cli import ANALYSIS, COMMANDS, build_parser

build_parser()                                   # registers every command module's commands
COMPILING = "wheelshimmy: note: numba is compiling"


def main(*argv, capsys):
    """``cli.main(argv)``: (status, stdout, stderr without the compile notice)."""
    capsys.readouterr()
    try:
        status = cli.main([str(a) for a in argv])
    except SystemExit as stop:
        status = stop.code
    out, err = capsys.readouterr()
    return status, out, "".join(line + "\n" for line in err.splitlines() if not line.startswith(COMPILING))


def document(*argv, capsys):
    """The JSON document of a ``--json`` command line (status 0, stdout only JSON)."""
    status, out, err = main(*argv, "--json", capsys=capsys)
    assert status == 0, err
    return json.loads(out), err


# -- wheelshimmy models ---------------------------------------------------------

def test_models_lists_the_variants_the_derivation_registers(capsys):
    """One line per variant, the derivation's own description of its spec
    (derivation/variants.py, a second source beside the generated banners)."""
    status, out, err = main("models", capsys=capsys)
    assert status == 0 and err == ""
    assert out.splitlines() == [spec.describe() for spec in REGISTERED]
    listed, _ = document("models", capsys=capsys)
    assert listed == [{"name": spec.name, "options": spec.options(), "description": spec.describe()}
                      for spec in REGISTERED]


def test_every_analysis_command_takes_model_and_json():
    analyses = {"stability", "check", "simulate", "floquet", "longitudinal", "sweep", "continue"}
    assert {name for name, cmd in COMMANDS.items() if cmd.model == ANALYSIS} == analyses | {"params"}
    assert {name for name, cmd in COMMANDS.items() if cmd.json} == analyses | {"models"}
    assert COMMANDS["reproduce"].model == COMMANDS["figures"].model == cli.PAPER_ONLY


def test_model_kwargs_is_empty_for_the_papers_model_only():
    assert cli.model_kwargs(None) == {} and cli.model_kwargs(models.get("paper")) == {}
    for name in models.names()[1:]:
        assert cli.model_kwargs(models.get(name)) == {"model": models.get(name)}


# -- --model reaches the analyses ---------------------------------------------------

class Reached(Exception):
    """Raised by a stand-in analysis with the keyword arguments it got."""


def _stand_in(monkeypatch, module, name):
    def analysis(*args, **kwargs):
        raise Reached(kwargs)
    monkeypatch.setattr(f"{module}.{name}", analysis)


ENTRY_POINTS = [
    # command line, (module of the command, the analysis it calls first)
    (("stability",), "wheelshimmy.linear_cli", "eigenstability"),
    (("check", "--speeds", "0:3000:11"), "wheelshimmy.check", "design_check"),
    (("simulate", "--t-end", "0.01", "--out", "{tmp}/s.csv"), "wheelshimmy.simulate_cli", "simulate"),
    (("floquet", "--delta-N", "100"), "wheelshimmy.floquet_cli", "shimmy_mode"),
    (("floquet", "--delta-N", "100"), "wheelshimmy.floquet_cli", "shimmy_exponents"),
    (("floquet", "--full-model"), "wheelshimmy.orbit", "orbit_exponents"),
    (("floquet", "--params", Path(__file__).resolve().parents[1] / "parameters" / "unbalanced.toml"),
     "wheelshimmy.floquet_cli", "normal_load"),
    (("longitudinal", "--only", "acceleration"), "wheelshimmy.longitudinal_cli", "acceleration_run"),
    (("longitudinal", "--only", "braking"), "wheelshimmy.longitudinal_cli", "braking_grid"),
    (("sweep", "shimmy", "--V0", "1000", "--T", "4", "--out", "{tmp}/s.nc"),
     "wheelshimmy.sweep_cli", "run_sweep"),
]


@pytest.mark.parametrize("argv, module, name", ENTRY_POINTS,
                         ids=[f"{e[0][0]}-{e[2]}" for e in ENTRY_POINTS])
def test_model_reaches_the_analysis(argv, module, name, tmp_path, capsys, monkeypatch):
    """--model friction arrives as model=<the friction Model>; --model paper
    (the default) passes no model argument (the analyses' default)."""
    argv = [str(a).format(tmp=tmp_path) for a in argv]
    if name in ("shimmy_exponents", "orbit_exponents", "normal_load"):
        from wheelshimmy.linear import shimmy_mode
        monkeypatch.setattr("wheelshimmy.floquet_cli.shimmy_mode",
                            lambda params, V0, T, **kwargs: shimmy_mode(params, V0, T))
    _stand_in(monkeypatch, module, name)
    for option, expected in (("friction", {"model": models.get("friction")}), ("paper", {})):
        with pytest.raises(Reached) as reached:
            cli.main([*argv, "--model", option])
        assert reached.value.args[0].get("model") is expected.get("model"), option
    with pytest.raises(Reached) as reached:
        cli.main(argv)
    assert "model" not in reached.value.args[0]


def test_the_files_model_table_is_the_default_and_model_overrides_it(tmp_path, capsys, monkeypatch):
    path = tmp_path / "rolling.toml"
    top = [line for line in Parameters.paper().toml_text().splitlines() if not line.startswith("M_b ")]
    path.write_text("\n".join(top) + '\n[model]\nspin = "rolling"\nM_b = 100.0\n')
    assert Parameters.from_toml(path).M_b == 100.0
    _stand_in(monkeypatch, "wheelshimmy.linear_cli", "eigenstability")
    with pytest.raises(Reached) as reached:
        cli.main(["stability", "--params", str(path)])
    assert reached.value.args[0] == {"model": models.get("rolling")}
    with pytest.raises(Reached) as reached:
        cli.main(["stability", "--params", str(path), "--model", "paper"])
    assert reached.value.args[0] == {}


def test_params_writes_the_model_table_of_model(tmp_path, capsys):
    status, out, err = main("params", "--model", "friction", capsys=capsys)
    assert status == 0 and err == ""
    path = tmp_path / "friction.toml"
    path.write_text(out)
    back = Parameters.from_toml(path)
    assert back.model == "friction" and back == Parameters.paper().replace(model="friction")


def test_the_header_names_a_variant_model():
    assert Parameters.paper().header == "parameter set: paper reference case; tire: Table 2"
    assert Parameters.paper().replace(model="rolling").header.endswith("; tire: Table 2; model: rolling")


def test_a_variant_parameter_the_model_does_not_read_is_noted(tmp_path, capsys):
    path = tmp_path / "mu.toml"
    path.write_text(Parameters.paper().toml_text().replace("mu = 0.8 ", "mu = 0.5 "))
    status, _, err = main("stability", "--params", path, capsys=capsys)
    assert status == 0
    (line,) = err.splitlines()
    assert line.startswith("wheelshimmy: note: mu = 0.5 is not used: the model 'paper'")
    assert "lateral_force = friction" in line
    # the friction variant reads mu: no note (reaches its analysis)
    assert "mu" in models.get("friction").full_model.PARAM_NAMES


# -- --json against the Python API -----------------------------------------------

def _meta(doc, command, model="paper", name="paper reference case"):
    assert doc["command"] == command
    assert doc["model"]["name"] == model
    assert doc["model"]["options"] == dict(models.get(model).options)
    assert doc["parameters"]["name"] == name
    assert isinstance(doc["units"], dict) and doc["units"]


def test_stability_json_holds_the_eigenvalues_of_b(capsys):
    """E_r, omega_s, E_max and the eigenvalues are those of [B] (Eq. 24)
    computed here from the generated matrix with numpy (a second route)."""
    from wheelshimmy.generated import reduced_model

    doc, err = document("stability", "--V0", "1500", "--T", "3", "--model", "paper", capsys=capsys)
    _meta(doc, "stability")
    assert err == ""
    P = Parameters.paper()
    B = np.empty((4, 4))
    reduced_model.matrix(1500.0, 3.0, P.N0, P.vector(reduced_model.PARAM_NAMES), B)
    eigenvalues = np.linalg.eigvals(B)
    pair = eigenvalues[eigenvalues.imag > 0][0]
    assert doc["shimmy_mode"]["E_r_per_s"] == pytest.approx(pair.real, rel=1e-10)
    assert doc["shimmy_mode"]["omega_s_rad_per_s"] == pytest.approx(pair.imag, rel=1e-10)
    assert doc["E_max_per_s"] == pytest.approx(eigenvalues.real.max(), rel=1e-10)
    got = np.sort_complex([complex(z["real"], z["imag"]) for z in doc["eigenvalues_per_s"]])
    assert np.allclose(got, np.sort_complex(eigenvalues), rtol=1e-10)
    assert doc["stable"] is bool(eigenvalues.real.max() < 0)
    assert doc["units"]["E_r_per_s"] == "1/s" and doc["nulls"] == {}


def test_json_keeps_stdout_for_the_document_and_notes_on_stderr(capsys):
    unbalanced = Path(__file__).resolve().parents[1] / "parameters" / "unbalanced.toml"
    doc, err = document("stability", "--params", unbalanced, capsys=capsys)
    _meta(doc, "stability", name="unbalanced")
    assert doc["parameters"]["file"].endswith("unbalanced.toml")
    (line,) = err.splitlines()
    assert line.startswith("wheelshimmy: note: stability") and "e1 = 0.25 in" in line


def test_check_json_names_model_and_units(capsys):
    from wheelshimmy.check import design_check

    doc, _ = document("check", "--speeds", "0:3000:31", capsys=capsys)
    _meta(doc, "check")
    result = design_check(Parameters.paper(), (0.0, 3000.0), points=31)
    assert doc["margin"]["max_E_max"] == pytest.approx(result.margin.max_E_max, rel=1e-12)
    assert doc["damper"]["C_D"] == result.damper.C_D
    assert doc["units"]["damper.C_D"] == "in lb s"


def test_simulate_json_describes_the_run_and_its_csv(tmp_path, capsys):
    """The growth rate of psi is E_r of [B] (the full model's shimmy, to
    the terms [B] drops), the final state is the CSV's last row."""
    from wheelshimmy.linear import shimmy_mode

    out = tmp_path / "run.csv"
    doc, _ = document("simulate", "--t-end", "0.4", "--out", out, capsys=capsys)
    _meta(doc, "simulate")
    assert doc["outcome"] == "reached t_end" and doc["status"] == 0
    assert doc["files"] == {"csv": str(out), "plot": None} and "files.plot" in doc["nulls"]
    rows = np.loadtxt(out, delimiter=",", comments="#", skiprows=4)
    assert rows.shape[0] == doc["samples"]
    header = out.read_text().splitlines()[3].split(",")
    assert [doc["final_state"][name] for name in header[1:9]] == pytest.approx(rows[-1, 1:9], rel=1e-11)
    E_r = shimmy_mode(Parameters.paper(), 1000.0, 4.0).E_r
    assert doc["growth_of_psi"]["rate_per_s"] == pytest.approx(E_r, abs=0.1)


def test_floquet_json_matches_shimmy_exponents(capsys):
    from wheelshimmy.floquet import shimmy_exponents
    from wheelshimmy.linear import shimmy_mode

    doc, _ = document("floquet", "--V0", "2000", "--T", "5", "--delta-N", "310", capsys=capsys)
    _meta(doc, "floquet")
    P = Parameters.paper()
    omega = 2.0 * shimmy_mode(P, 2000.0, 5.0).omega_s
    result = shimmy_exponents(P, 2000.0, 5.0, 310.0, omega)
    assert doc["omega_rad_per_s"] == pytest.approx(omega, rel=1e-12)
    assert doc["E_max_per_s"] == pytest.approx(result.floquet.e_max, abs=1e-9)
    assert doc["stable"] is bool(result.floquet.e_max < 0)
    assert doc["nulls"]["mu1_sign_change_N_lb"].startswith("mu1 (Eq. 22) keeps its sign")


def test_sweep_json_holds_the_grid_of_the_netcdf_file(tmp_path, capsys):
    import xarray as xr

    from wheelshimmy.linear import shimmy_mode

    out = tmp_path / "s.nc"
    doc, _ = document("sweep", "shimmy", "--V0", "800,1600", "--T", "2,6", "--out", out, capsys=capsys)
    _meta(doc, "sweep shimmy")
    assert doc["out_file"] == str(out) and doc["coords"] == {"T": [2.0, 6.0], "V0": [800.0, 1600.0]}
    stored = xr.load_dataset(out, engine="scipy")
    assert np.array_equal(doc["variables"]["E_r"]["values"], stored["E_r"].values)
    for i, T in enumerate((2.0, 6.0)):
        for j, V0 in enumerate((800.0, 1600.0)):
            assert doc["variables"]["E_r"]["values"][i][j] == pytest.approx(
                shimmy_mode(Parameters.paper(), V0, T).E_r, rel=1e-9)
    assert doc["units"]["E_r"] == "1/s" and doc["status_codes"]["0"] == "ok"


def test_longitudinal_json_matches_braking_summary(tmp_path, capsys):
    from wheelshimmy.longitudinal import braking_grid, braking_summary

    out = tmp_path / "r.md"
    doc, _ = document("longitudinal", "--only", "braking", "--fractions", "0.1", "--out", out,
                      capsys=capsys)
    _meta(doc, "longitudinal")
    assert doc["acceleration"] is None and doc["nulls"]["acceleration"] == "--only braking"
    assert doc["report_file"] == str(out) and out.read_text().startswith("#")
    (expected,) = braking_summary(braking_grid(Parameters.paper(), (0.1,)))
    (summary,) = doc["braking"]["summaries"]
    assert summary["F_x"] == pytest.approx(0.1 * 3100.0, rel=1e-12)
    assert summary["max_change"] == pytest.approx(expected.max_change, rel=1e-12)


def test_print_json_turns_nan_and_inf_into_null_with_reasons(capsys):
    args = argparse.Namespace(command="x", model=models.get("unilateral"), params=None)
    cli.print_json(args, Parameters.paper(), {
        "rates": np.array([1.5, -np.inf]), "E_r": math.nan, "count": np.int64(3),
        "pair": complex(1.0, math.inf), "nested": [{"value": math.nan}], "none": None},
        units={"rates": "1/s"}, reasons={"rates": "underflowed", "nested.value": "no value here",
                                         "none": "not asked for"})
    doc = json.loads(capsys.readouterr().out)
    assert doc["rates"] == [1.5, None] and doc["E_r"] is None and doc["count"] == 3
    assert doc["pair"] == {"real": 1.0, "imag": None} and doc["nested"] == [{"value": None}]
    assert doc["nulls"] == {"rates[1]": "underflowed", "E_r": "nan (not a JSON number)",
                            "pair.imag": "inf (not a JSON number)",
                            "nested[0].value": "no value here", "none": "not asked for"}
    assert doc["model"]["name"] == "unilateral" and doc["parameters"]["file"] is None
    with pytest.raises(ValueError, match="units"):
        cli.print_json(args, Parameters.paper(), {"units": 1}, units={})


def test_simulate_json_of_a_run_that_leaves_the_domain(tmp_path, capsys):
    """Status 3 still prints the document (the CSV is written): where the
    motion left the domain is the domain_exit of the Python API's run."""
    from wheelshimmy.simulate import simulate, steady_rolling

    P = Parameters.paper().replace(V0=2000.0, delta_p=5.0, lam=200.0, name="road")
    path = tmp_path / "road.toml"
    P.to_toml(path)
    status, out, _ = main("simulate", "--params", path, "--t-end", "0.05", "--out", tmp_path / "r.csv",
                          "--json", capsys=capsys)
    assert status == 3
    doc = json.loads(out)
    assert doc["outcome"] == "left the validity domain" and doc["status"] == 3
    run = simulate(P, 0.05, steady_rolling(P, 0.01), n_out=51)
    assert doc["domain_exit"]["quantity"] == run.domain_exit.quantity
    assert doc["domain_exit"]["t"] == pytest.approx(run.domain_exit.t, rel=1e-9)
    assert doc["nulls"]["growth_of_psi"].endswith("the run did not reach --t-end")


def test_sweep_json_gives_null_where_a_point_has_no_shimmy_pair(tmp_path, capsys):
    from wheelshimmy.linear import eigenstability
    from wheelshimmy.validity import Status

    doc, _ = document("sweep", "shimmy", "--V0", "2000", "--T", "-5", "--out", tmp_path / "n.nc",
                      capsys=capsys)
    assert doc["variables"]["E_r"]["values"] == [[None]]
    assert doc["variables"]["status"]["values"] == [[int(Status.EIGENSTRUCTURE)]]
    assert "status" in doc["nulls"]["variables.E_r.values[0][0]"]
    E_max = eigenstability(Parameters.paper(), 2000.0, -5.0).E_max
    assert doc["variables"]["E_max"]["values"][0][0] == pytest.approx(E_max, rel=1e-12)


def test_fit_tire_keeps_the_files_model_table(tmp_path, capsys):
    """fit-tire fits Eq. 22 (the same in every variant) and writes the file
    back with its [model] table and the parameters of its laws."""
    gear = tmp_path / "gear.toml"
    Parameters.paper().replace(model="friction", mu=0.55, name="gear").to_toml(gear)
    written = tmp_path / "fitted.toml"
    data = Path(__file__).resolve().parents[1] / "parameters" / "tire-example.csv"
    status, _, err = main("fit-tire", data, "--params", gear, "--write", written, capsys=capsys)
    assert status == 0, err
    back = Parameters.from_toml(written)
    assert back.model == "friction" and back.mu == 0.55
    assert back.C_f == pytest.approx(Parameters.paper().C_f, rel=1e-9)   # the example is the paper's tire
