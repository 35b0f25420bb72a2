"""Bad input through the command line, run as a user would (subprocess):
exit status 2, exactly one line on stderr naming the field (or file) and
what is wrong, no traceback, and nothing written.  Also ``--help`` of every
command.

The cases run concurrently (two at a time) in a module fixture; each test
checks one case's result."""
import subprocess
import sys
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path

import pytest

from wheelshimmy import Parameters
from wheelshimmy.cli import COMMANDS, build_parser

build_parser()                                   # registers every command module's commands
GOOD = Parameters.paper().toml_text(nu_deg=True)


def replace(old: str, new: str) -> str:
    assert old in GOOD, old
    return GOOD.replace(old, new)


def without(key: str) -> str:
    lines = [line for line in GOOD.splitlines() if not line.startswith(f"{key} =")]
    assert len(lines) == len(GOOD.splitlines()) - 1
    return "\n".join(lines) + "\n"


# (id, parameter file content (None: no file; bytes: raw), extra arguments, text that must appear)
# ``{file}`` in the arguments is the parameter file, ``{out}`` the output directory.
REPRODUCE = ("reproduce", "--params", "{file}", "--out", "{out}", "--no-progress")
CHECK = ("check", "--params", "{file}", "--speeds", "0:3000")
CASES = [
    # parameter files, through the command that writes (reproduce) and through check
    ("negative", replace("K_s = 750.0", "K_s = -750.0"), REPRODUCE, "K_s = -750.0 is out of range"),
    ("zero", replace("m_f = 0.07", "m_f = 0.0"), REPRODUCE, "m_f = 0.0 is out of range"),
    ("zero-radius", replace("R0 = 13.5", "R0 = 0"), CHECK, "R0"),
    ("nan", replace("K_T = 1350.0", "K_T = nan"), REPRODUCE, "K_T = nan is not finite"),
    ("inf", replace("R0 = 13.5", "R0 = inf"), REPRODUCE, "R0 = inf is not finite"),
    ("minus-inf", replace("C_s = 45.0", "C_s = -inf"), CHECK, "C_s = -inf is not finite"),
    ("wrong-type-string", replace("I_ZZw = 11.0", 'I_ZZw = "heavy"'), REPRODUCE, "I_ZZw = 'heavy' has the wrong type"),
    ("wrong-type-bool", replace("C_D = 0.0", "C_D = true"), REPRODUCE, "C_D = True has the wrong type"),
    ("wrong-type-array", replace("L1 = 15.0", "L1 = [15.0]"), CHECK, "L1 = [15.0] has the wrong type"),
    ("wrong-type-table", replace("e = 0.0", "e = {x = 1}"), REPRODUCE, "has the wrong type"),
    ("unknown-key", GOOD + "K_spring = 1.0\n", REPRODUCE, "unknown parameter 'K_spring'"),
    ("missing-key", without("CLf"), REPRODUCE, "missing parameter 'CLf'"),
    ("missing-caster", without("nu_deg"), CHECK, "missing parameter 'nu' (or nu_deg)"),
    ("empty-file", "", REPRODUCE, "missing parameter 'm_f'"),
    ("broken-toml", "K_s = = 750\n", REPRODUCE, "params.toml: invalid TOML"),
    ("duplicate-key", GOOD + "K_s = 700.0\n", CHECK, "params.toml: invalid TOML"),
    ("not-utf8", b"\xff\xfe K_s = 1\n", REPRODUCE, "params.toml: invalid TOML"),
    ("missing-file", None, REPRODUCE, "absent.toml: no such parameter file"),
    ("directory-as-file", "dir", REPRODUCE, "cannot read"),
    ("conflicting-caster", GOOD + "nu = 0.5\n", REPRODUCE, "both nu and nu_deg are given"),
    ("caster-out-of-range", replace("nu_deg = 27.0", "nu_deg = 95.0"), REPRODUCE, "nu_deg = 95.0 is out of range"),
    ("wobble-out-of-range", replace("beta = 0.0", "beta = 2.0"), REPRODUCE, "beta = 2.0 is out of range"),
    ("tire-flattened", replace("N0 = 3100.0", "N0 = 30000.0"), REPRODUCE, "N0/K_T"),
    ("wavelength-zero", replace("lam = 1000.0", "lam = 0.0"), CHECK, "lam = 0.0 is out of range"),
    # command-line options
    ("speeds-nan", GOOD, ("check", "--params", "{file}", "--speeds", "0:nan"), "--speeds"),
    ("speeds-reversed", GOOD, ("check", "--params", "{file}", "--speeds", "3000:0"), "--speeds"),
    ("speeds-negative", GOOD, ("check", "--params", "{file}", "--speeds", "-10:3000"), "--speeds"),
    ("speeds-words", GOOD, ("check", "--params", "{file}", "--speeds", "slow:fast"), "--speeds"),
    ("speeds-empty", GOOD, ("check", "--params", "{file}", "--speeds", "100:100"), "--speeds"),
    ("speeds-one-point", GOOD, ("check", "--params", "{file}", "--speeds", "0:3000:1"), "--speeds"),
    ("road-negative", GOOD, CHECK + ("--road-wavelength", "-100"), "--road-wavelength"),
    ("margin-inf", GOOD, CHECK + ("--margin", "inf"), "--margin"),
    ("trail-nan", GOOD, CHECK + ("--trail", "nan"), "--trail"),
    ("out-is-a-file", GOOD, ("reproduce", "--params", "{file}", "--out", "{file}"), "--out"),
    ("unknown-figure", GOOD, REPRODUCE + ("--only", "9,99"), "unknown figure '99'"),
    ("speed-zero", GOOD, ("stability", "--params", "{file}", "--V0", "0"), "V0 = 0.0"),
    ("unknown-option", GOOD, REPRODUCE + ("--fast",), "--fast"),
]


def _run_case(case, root: Path):
    name, content, arguments, _ = case
    folder = root / name
    folder.mkdir()
    file = folder / ("absent.toml" if content is None else "params.toml")
    if content == "dir":
        file.mkdir()
    elif isinstance(content, bytes):
        file.write_bytes(content)
    elif content is not None:
        file.write_text(content)
    before = sorted(folder.rglob("*"))
    args = [a.format(file=file, out=folder / "out") for a in arguments]
    result = subprocess.run([sys.executable, "-m", "wheelshimmy", *args], capture_output=True,
                            text=True, cwd=folder, timeout=300)
    return result, before, sorted(folder.rglob("*"))


def _run_help(name):
    args = [name, "--help"] if name else ["--help"]
    return subprocess.run([sys.executable, "-m", "wheelshimmy", *args], capture_output=True,
                          text=True, timeout=300)


@pytest.fixture(scope="module")
def outcomes(tmp_path_factory):
    root = tmp_path_factory.mktemp("bad-input")
    with ThreadPoolExecutor(max_workers=2) as pool:
        cases = {case[0]: pool.submit(_run_case, case, root) for case in CASES}
        helps = {name: pool.submit(_run_help, name) for name in [None, *sorted(COMMANDS)]}
        return ({name: future.result() for name, future in cases.items()},
                {name: future.result() for name, future in helps.items()})


def test_the_corpus_is_large_and_covers_every_class():
    assert len(CASES) >= 20
    names = " ".join(case[0] for case in CASES)
    for kind in ("negative", "zero", "nan", "inf", "wrong-type", "unknown-key", "missing-key",
                 "broken-toml", "missing-file", "conflicting"):
        assert kind in names, kind


@pytest.mark.parametrize("case", CASES, ids=[case[0] for case in CASES])
def test_bad_input_is_one_line_with_status_2_and_writes_nothing(outcomes, case):
    result, before, after = outcomes[0][case[0]]
    assert result.returncode == 2, (result.stdout, result.stderr)
    assert "Traceback" not in result.stderr
    lines = result.stderr.splitlines()
    assert len(lines) == 1, result.stderr
    assert lines[0].startswith("wheelshimmy")
    assert case[3] in lines[0], lines[0]
    assert after == before, "something was written"
    assert result.stdout == ""


@pytest.mark.parametrize("name", [None, *sorted(COMMANDS)])
def test_help_of_every_command(outcomes, name):
    result = outcomes[1][name]
    assert result.returncode == 0, result.stderr
    assert result.stderr == ""
    assert result.stdout.startswith("usage: wheelshimmy")
    if name:
        assert "--params" in result.stdout
    else:
        for command in COMMANDS:
            assert command in result.stdout
