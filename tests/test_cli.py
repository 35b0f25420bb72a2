"""The command line: run as a user would (a subprocess: exit status,
stderr) and in this process (`cli.main`): negative values, notes and
warnings, output-path rules, the compile notice, the load floquet derives
from a parameter file."""
import argparse
import math
import os
import re
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from wheelshimmy import Parameters, cli
from wheelshimmy.cli import COMMANDS, UsageError, build_parser, output_dir, output_file
from wheelshimmy.figures import write_atomically
from wheelshimmy.loads import normal_load

build_parser()                                   # registers every command module's commands


def run(*args, cwd=None):
    return subprocess.run([sys.executable, "-m", "wheelshimmy", *map(str, args)],
                          capture_output=True, text=True, cwd=cwd, timeout=120)


def assert_one_line_error(result):
    assert result.returncode == 2
    assert "Traceback" not in result.stderr
    assert len(result.stderr.splitlines()) == 1, result.stderr
    return result.stderr


def test_help():
    result = run("--help")
    assert result.returncode == 0
    for name in ("reproduce", "figures", "params"):
        assert name in result.stdout


def test_a_reader_that_stops_early_is_not_an_error():
    """``wheelshimmy params | head -1``: the reader closes the pipe
    (here before the command writes, so that the write surely fails); no
    error message (was 'error: [Errno 32] Broken pipe', status 2 as for bad
    input), status 141 (128 + SIGPIPE, as the shell's tools)."""
    process = subprocess.Popen([sys.executable, "-m", "wheelshimmy", "params"],
                               stdout=subprocess.PIPE, stderr=subprocess.PIPE)
    process.stdout.close()
    status = process.wait(timeout=120)
    stderr = process.stderr.read().decode()
    process.stderr.close()
    assert status == 141 and stderr == "", (status, stderr)


def test_console_script():
    script = Path(sys.executable).parent / "wheelshimmy"
    if not script.exists():
        pytest.skip("console script not installed next to this interpreter")
    result = subprocess.run([str(script), "--help"], capture_output=True, text=True, timeout=120)
    assert result.returncode == 0


def test_params_prints_fields_and_derived_quantities():
    result = run("params")
    assert result.returncode == 0, result.stderr
    lines = result.stdout.splitlines()
    assert "K_s = 750.0" in result.stdout
    for name in ("d", "h", "R_e", "eta0"):
        assert any(line.startswith(f"# {name} = ") for line in lines), name


def test_params_output_is_a_parameter_file(tmp_path):
    path = tmp_path / "out.toml"
    path.write_text(run("params").stdout)
    assert Parameters.from_toml(path) == Parameters.paper()


@pytest.mark.parametrize("name", sorted(COMMANDS))
def test_missing_params_file(tmp_path, name, capsys, monkeypatch):
    """In-process; --help of every command runs as a subprocess in test_bad_input."""
    monkeypatch.chdir(tmp_path)
    status, out, err = main(name, "--params", tmp_path / "absent.toml", capsys=capsys)
    assert status == 2 and out == "" and len(err.splitlines()) == 1
    assert "absent.toml" in err
    assert list(tmp_path.iterdir()) == []


def test_broken_params_file(tmp_path):
    path = tmp_path / "broken.toml"
    path.write_text("K_s = = 1\n")
    assert "broken.toml: invalid TOML" in assert_one_line_error(run("params", "--params", path))


def test_bad_value_in_params_file(tmp_path):
    path = tmp_path / "bad.toml"
    text = Parameters.paper().toml_text().replace("K_s = 750.0", "K_s = -1.0")
    path.write_text(text)
    message = assert_one_line_error(run("params", "--params", path))
    assert "K_s = -1.0 is out of range: must be > 0 (lb/in)" in message


def test_usage_errors_are_one_line():
    assert_one_line_error(run())
    assert_one_line_error(run("nonsense"))
    assert_one_line_error(run("params", "--bogus"))
    assert_one_line_error(run("figures", "--only", "9,,10"))


# -- in-process: cli.main -------------------------------------------------------

PARAMETERS = Path(__file__).resolve().parents[1] / "parameters"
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


def parse(*argv):
    return build_parser().parse_args([str(a) for a in argv])


@pytest.mark.parametrize("argv, dest, value", [
    (("stability", "--T", "-5"), "T", -5.0),
    (("stability", "--V0", "-1e3"), "V0", -1000.0),
    (("stability", "--T", "-.5"), "T", -0.5),
    (("stability", "--T", "-inf"), "T", -math.inf),
    (("check", "--speeds", "-100:3000"), "speeds", (-100.0, 3000.0, 601)),
    (("check", "--speeds", "-100:3000:5"), "speeds", (-100.0, 3000.0, 5)),
    (("check", "--margin", "-1"), "margin", -1.0),
    (("longitudinal", "--fractions", "-0.2,0.1"), "fractions", (-0.2, 0.1)),
    (("floquet", "--omega-ratio", "-2"), "omega_ratio", -2.0),
])
def test_negative_values_parse_as_typed(argv, dest, value):
    assert getattr(parse(*argv), dest) == value
    option = argv[1]
    assert getattr(parse(argv[0], f"{option}={argv[2]}"), dest) == value   # the = form agrees


def test_negative_grids_parse_as_typed():
    args = parse("sweep", "shimmy", "--T", "-5,4", "--V0", "-100:3000:5", "--set", "C_D=-1,2")
    assert list(args.T) == [-5.0, 4.0]
    assert np.array_equal(args.V0, np.linspace(-100.0, 3000.0, 5))
    assert args.settings[0][0] == "C_D" and list(args.settings[0][1]) == [-1.0, 2.0]


def test_a_negative_trail_runs_and_matches_the_api(capsys):
    from wheelshimmy.linear import shimmy_mode

    status, out, err = main("stability", "--V0", "1000", "--T", "-5", capsys=capsys)
    assert status == 0, err
    mode = shimmy_mode(Parameters.paper(), 1000.0, -5.0)
    assert f"E_r     = {mode.E_r:.6g} 1/s" in out
    assert "--T = -5 in is far outside any real nose gear" in err        # a warning, not an error


def test_sweep_with_a_negative_trail_writes_its_file(tmp_path, capsys):
    out = tmp_path / "neg.nc"
    status, stdout, err = main("sweep", "shimmy", "--V0", "1000", "--T", "-5,4", "--out", out,
                               capsys=capsys)
    assert status == 0, err
    import xarray as xr

    from wheelshimmy.linear import shimmy_mode
    E_r = xr.load_dataset(out, engine="scipy")["E_r"].sel(V0=1000.0)
    for T in (-5.0, 4.0):
        assert E_r.sel(T=T).item() == pytest.approx(shimmy_mode(Parameters.paper(), 1000.0, T).E_r,
                                                    rel=1e-9, abs=1e-9)


def test_unused_values_of_the_file_are_named_in_one_note(capsys):
    status, paper_out, paper_err = main("stability", "--V0", "1500", capsys=capsys)
    assert status == 0 and paper_err == ""
    status, out, err = main("stability", "--params", PARAMETERS / "unbalanced.toml", "--V0", "1500",
                            capsys=capsys)
    assert status == 0
    # [B] does not read e1: the same numbers (below the lines naming the set)
    assert out.splitlines()[2:] == paper_out.splitlines()[2:]
    lines = err.splitlines()
    assert len(lines) == 1 and lines[0].startswith("wheelshimmy: note: stability")
    assert "e1 = 0.25 in" in lines[0] and "not used" in lines[0]


def test_check_names_the_unused_values_too(tmp_path, capsys):
    path = tmp_path / "road.toml"
    Parameters.paper().replace(delta_p=1.0, beta=0.01).to_toml(path)
    status, out, err = main("check", "--params", path, "--speeds", "0:3000:41", capsys=capsys)
    assert status == 0
    assert len(err.splitlines()) == 1
    assert "beta = 0.01 rad" in err
    # delta_p is read: with lam it adds the road's resonance (2 pi V0/lam = 2 omega_s)
    assert "delta_p" not in err
    status, flat_out, _ = main("check", "--speeds", "0:3000:41", capsys=capsys)
    assert len(out.splitlines()) > len(flat_out.splitlines())


def test_floquet_derives_the_load_from_the_file(capsys):
    """With a file's imbalance and no --delta-N, floquet runs Eq. 24 with the
    load of loads.normal_load: the same numbers as giving that load by hand."""
    P = Parameters.from_toml(PARAMETERS / "unbalanced.toml").replace(V0=2000.0)
    load = normal_load(P, "imbalance")
    assert 100.0 < load.delta_N < 200.0 and load.omega == pytest.approx(2000.0 / P.R_e)
    status, derived, err = main("floquet", "--params", PARAMETERS / "unbalanced.toml", "--V0", "2000",
                                "--T", "5", capsys=capsys)
    assert status == 0, err
    header, first, *rest = derived.splitlines()
    assert header == "parameter set: unbalanced; tire: unbalanced.toml"
    assert first.startswith("load from the irregularities of --params: e1 = 0.25 in")
    assert f"delta_N = {load.delta_N:.6g} lb" in first
    status, by_hand, _ = main("floquet", "--params", PARAMETERS / "unbalanced.toml", "--V0", "2000",
                              "--T", "5", "--delta-N", repr(load.delta_N), "--omega", repr(load.omega),
                              capsys=capsys)
    assert status == 0
    assert [header, *rest] == by_hand.splitlines()
    assert err == ""                             # everything in the file is used


def test_floquet_adds_the_wheel_sources_of_one_frequency(tmp_path, capsys):
    """e1 and e3 load the tire at the same omega_c: the amplitude of the sum
    of the two sampled loads N(t) is the delta_N floquet uses."""
    P = Parameters.paper().replace(V0=2000.0, e1=0.25, e3=0.05)
    path = tmp_path / "both.toml"
    P.to_toml(path)
    t = np.linspace(0.0, 2 * math.pi / normal_load(P, "imbalance").omega, 20001)
    total = normal_load(P, "imbalance")(t) + normal_load(P, "out_of_round")(t) - P.N0
    amplitude = 0.5 * (total.max() - total.min())          # total = N0 + both oscillations
    status, out, err = main("floquet", "--params", path, "--T", "5", capsys=capsys)
    assert status == 0, err
    delta_N = float(re.search(r"-> delta_N = (\S+) lb", out).group(1))
    assert delta_N == pytest.approx(amplitude, rel=5e-6)     # printed to 6 digits


def test_plausibility_table_holds_the_shipped_gears():
    for name in ("paper.toml", "paper-as-printed.toml", "unbalanced.toml"):
        P = Parameters.from_toml(PARAMETERS / name)
        args = argparse.Namespace(params=PARAMETERS / name)
        assert cli.plausibility_warnings(args, P) == [], name
    for field, (low, high, words) in cli.PLAUSIBLE.items():
        assert low < high and field in cli.FIELD_INFO


def test_an_implausible_speed_is_warned_about_after_the_output(capsys):
    status, out, err = main("stability", "--V0", "1e9", capsys=capsys)
    assert status == 0
    assert out.splitlines()[1].startswith("reference case at V0 = 1e+09 in/s")
    (line,) = err.splitlines()
    assert line.startswith("wheelshimmy: warning: --V0 = 1e+09 in/s")
    assert "0-4000 in/s" in line and "100 m/s" in line


def test_the_file_value_is_warned_about_unless_an_option_replaces_it(tmp_path, capsys):
    path = tmp_path / "fast.toml"
    Parameters.paper().replace(V0=2e5, N0=3100.0).to_toml(path)
    status, _, err = main("stability", "--params", path, capsys=capsys)
    assert status == 0 and f"V0 of {path} = 200000 in/s" in err
    status, _, err = main("stability", "--params", path, "--V0", "1000", capsys=capsys)
    assert status == 0 and err == ""


def test_a_usage_error_is_the_only_line_even_with_warnings(capsys):
    status, out, err = main("stability", "--V0", "1e9", "--T", "nan", capsys=capsys)
    assert status == 2 and out == ""
    (line,) = err.splitlines()
    assert line.startswith("wheelshimmy: error:") and "T" in line


def test_output_file_rules(tmp_path):
    assert output_file("--out", tmp_path / "a.csv") == tmp_path / "a.csv"
    with pytest.raises(UsageError, match=r"^--out .*/missing/a.csv: the directory .*/missing does not exist"):
        output_file("--out", tmp_path / "missing" / "a.csv")
    with pytest.raises(UsageError, match="is a directory"):
        output_file("--plot", tmp_path)
    with pytest.raises(UsageError, match="is a directory"):
        output_file("--out", f"{tmp_path}/new/")
    assert list(tmp_path.iterdir()) == []


def test_output_dir_creates_at_most_the_last_component(tmp_path, capsys):
    assert output_dir("--out", tmp_path / "new") == tmp_path / "new"
    with pytest.raises(UsageError, match="--out .*/new/deeper: the directory .*/new does not exist"):
        output_dir("--out", tmp_path / "new" / "deeper")
    (tmp_path / "file").write_text("x")
    with pytest.raises(UsageError, match="exists and is not a directory"):
        output_dir("--out", tmp_path / "file")
    assert sorted(p.name for p in tmp_path.iterdir()) == ["file"]       # nothing created
    status, out, err = main("figures", "--only", "9", "--out", tmp_path / "figs", capsys=capsys)
    assert status == 0, err
    written = sorted(p.suffix for p in (tmp_path / "figs").iterdir() if p.name.startswith("fig09"))
    assert written == [".csv", ".png"] and len(list((tmp_path / "figs").iterdir())) == 2


def test_write_atomically_names_the_users_path(tmp_path):
    target = tmp_path / "missing" / "x.csv"
    with pytest.raises(FileNotFoundError) as raised:
        write_atomically(target, lambda tmp: np.savetxt(tmp, [1.0]))
    assert raised.value.filename == str(target) and ".tmp" not in str(raised.value)
    with pytest.raises(IsADirectoryError) as raised:
        write_atomically(tmp_path, lambda tmp: tmp.write_text("x"))
    assert raised.value.filename == str(tmp_path)
    assert list(tmp_path.iterdir()) == []


def test_figures_only_is_optional():
    assert parse("figures").only is None            # None: every registered figure
    assert parse("figures", "--only", "9,11").only == ["9", "11"]


def test_every_option_named_in_a_message_exists():
    """Advice in an error (or a help text) names options the command line has."""
    parser = build_parser()
    (subparsers,) = [a for a in parser._actions if isinstance(a, argparse._SubParsersAction)]
    options = {o for sub in subparsers.choices.values() for a in sub._actions for o in a.option_strings}
    source = Path(cli.__file__).parent
    named = {m.group() for f in source.glob("*.py")
             for m in re.finditer(r"(?<![\w-])--[A-Za-z][A-Za-z0-9-]*", f.read_text())}
    assert named and named <= options, sorted(named - options)


def test_compile_notice_is_one_line_when_numba_really_compiles(capsys):
    import numba

    @numba.njit
    def twice(x):
        return 2.0 * x

    @numba.njit
    def thrice(x):
        return 3.0 * x

    capsys.readouterr()
    with cli.compile_notice("simulate"):
        assert twice(1.5) == 3.0 and thrice(1.0) == 3.0
        assert twice(2.0) == 4.0
    err = capsys.readouterr().err
    assert err.splitlines() == [line for line in err.splitlines() if line.startswith(COMPILING)]
    assert len(err.splitlines()) == 1 and f"about {cli.COMPILE_SECONDS['simulate']} s" in err
    with cli.compile_notice("simulate"):
        assert twice(3.0) == 6.0                 # compiled already: no notice
    assert capsys.readouterr().err == ""


def test_compile_notice_on_a_cold_cache_only(tmp_path):
    """A cold numba cache (NUMBA_CACHE_DIR empty) prints the notice once;
    the next run loads the kernels from that cache and says nothing."""
    env = dict(os.environ, NUMBA_CACHE_DIR=str(tmp_path / "cache"))
    runs = [subprocess.run([sys.executable, "-m", "wheelshimmy", "stability"], capture_output=True,
                           text=True, env=env, timeout=300) for _ in range(2)]
    assert [r.returncode for r in runs] == [0, 0], runs[0].stderr
    assert runs[0].stderr.splitlines()[0].startswith(COMPILING) and len(runs[0].stderr.splitlines()) == 1
    assert runs[1].stderr == ""
    assert runs[0].stdout == runs[1].stdout


def test_grid_and_range_options_are_checked_for_plausibility_too():
    paper = Parameters.paper()
    (line,) = cli.plausibility_warnings(parse("sweep", "shimmy", "--set", "N0=3000,1e6"), paper)
    assert line.startswith("wheelshimmy: warning: --set N0 = 1e+06 lb") and "100-100000 lb" in line
    (line,) = cli.plausibility_warnings(parse("check", "--speeds", "0:1e5"), paper)
    assert line.startswith("wheelshimmy: warning: --speeds = 100000 in/s")
    (line,) = cli.plausibility_warnings(parse("sweep", "shimmy", "--T", "-30,4"), paper)
    assert "--T = -30 in" in line
    assert cli.plausibility_warnings(parse("sweep", "shimmy", "--V0", "50:3000:7", "--T", "0:8:5"),
                                     paper) == []


def test_sweep_shimmy_names_a_swept_field_it_does_not_use(tmp_path, capsys):
    out = tmp_path / "e1.nc"
    status, _, err = main("sweep", "shimmy", "--V0", "1000", "--T", "4", "--set", "e1=0,0.5",
                          "--out", out, capsys=capsys)
    assert status == 0, err
    (line,) = err.splitlines()
    assert line.startswith("wheelshimmy: note: sweep shimmy") and "--set e1" in line
    import xarray as xr
    E_r = xr.load_dataset(out, engine="scipy")["E_r"].values
    assert E_r.size == 2 and E_r.flat[0] == E_r.flat[1]      # [B] does not read e1 indeed
