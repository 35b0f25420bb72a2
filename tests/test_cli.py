"""The command line, run as a user would: a subprocess, exit status, stderr."""
import subprocess
import sys
from pathlib import Path

import pytest

from wheelshimmy import Parameters
from wheelshimmy.cli import COMMANDS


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


@pytest.mark.parametrize("name", sorted(COMMANDS))
def test_help_of_every_command(name):
    result = run(name, "--help")
    assert result.returncode == 0, result.stderr
    assert "--params" in result.stdout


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
def test_missing_params_file(tmp_path, name):
    message = assert_one_line_error(run(name, "--params", tmp_path / "absent.toml"))
    assert "absent.toml" in message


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


def test_reproduce_with_no_figures_registered_succeeds(tmp_path):
    result = run("reproduce", "--out", tmp_path / "figs", "--params",
                 Path(__file__).resolve().parents[1] / "parameters" / "paper.toml")
    assert result.returncode == 0, result.stderr
    assert "Traceback" not in result.stderr
