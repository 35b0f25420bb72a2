"""Bad input through the command line: exit status 2, exactly one line on
stderr naming the field, option or file and what is wrong, no traceback,
nothing on stdout, and nothing written (the folder the command runs in,
which also holds its output paths, lists the same files before and after).

Most cases run in this process through `cli.main` (fast); the cases marked
``SUBPROCESS`` run as a user would, ``python -m wheelshimmy``, two at a time
in a module fixture, together with ``--help`` of every command."""
import subprocess
import sys
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path

import pytest

from wheelshimmy import Parameters, cli
from wheelshimmy.cli import COMMANDS, build_parser

build_parser()                                   # registers every command module's commands
GOOD = Parameters.paper().toml_text(nu_deg=True)
COMPILING = "wheelshimmy: note: numba is compiling"
"""The compile notice (a cold numba cache) is a progress line, not part of the message."""


def replace(old: str, new: str, text: str = GOOD) -> str:
    assert old in text, old
    return text.replace(old, new)


def without(key: str) -> str:
    lines = [line for line in GOOD.splitlines() if not line.startswith(f"{key} =")]
    assert len(lines) == len(GOOD.splitlines()) - 1
    return "\n".join(lines) + "\n"


UNBALANCED = replace("e1 = 0.0 ", "e1 = 0.25")
ROAD_AND_IMBALANCE = replace("delta_p = 0.0 ", "delta_p = 0.5", UNBALANCED)

# (id, parameter file content (None: no file; bytes: raw; "dir": a directory), arguments,
#  text that must appear in the one line).  In the arguments ``{file}`` is the parameter
# file, ``{out}`` a missing path in the case's folder, ``{here}`` the folder itself,
# ``{missing}`` a missing directory (so {missing}/x has a missing parent).
REPRODUCE = ("reproduce", "--params", "{file}", "--out", "{out}", "--no-progress")
CHECK = ("check", "--params", "{file}", "--speeds", "0:3000")
STABILITY = ("stability", "--params", "{file}")
SIMULATE = ("simulate", "--params", "{file}", "--t-end", "0.1")
FLOQUET = ("floquet", "--params", "{file}")
SWEEP = ("sweep", "shimmy", "--params", "{file}", "--V0", "1000", "--T", "4", "--out", "{out}.nc")
LONGITUDINAL = ("longitudinal", "--params", "{file}", "--only", "braking")
CASES = [
    # parameter files, through the command that writes (reproduce) and through check
    ("negative", replace("K_s = 750.0", "K_s = -750.0"), REPRODUCE, "K_s = -750.0 is out of range"),
    ("zero", replace("m_f = 0.07", "m_f = 0.0"), REPRODUCE, "m_f = 0.0 is out of range"),
    ("zero-radius", replace("R0 = 13.5", "R0 = 0"), CHECK, "R0"),
    ("zero-speed-in-file", replace("V0 = 1000.0", "V0 = 0.0"), STABILITY, "V0 = 0.0 is out of range"),
    ("negative-load-in-file", replace("N0 = 3100.0", "N0 = -1.0"), SIMULATE, "N0 = -1.0 is out of range"),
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
    # output paths: checked before anything is computed, the user's path in the message
    ("out-is-a-file", GOOD, ("reproduce", "--params", "{file}", "--out", "{file}"), "--out"),
    ("reproduce-out-missing-parent", GOOD, REPRODUCE[:4] + ("{missing}/figs", "--only", "9"),
     "--out {missing}/figs: the directory {missing} does not exist"),
    ("figures-out-missing-parent", GOOD, ("figures", "--only", "9", "--out", "{missing}/a/b"),
     "--out {missing}/a/b: the directory {missing}/a does not exist"),
    ("figures-out-is-a-file", GOOD, ("figures", "--only", "9", "--out", "{file}"),
     "--out {file}: exists and is not a directory"),
    ("simulate-plot-missing-parent", GOOD, SIMULATE + ("--out", "ok.csv", "--plot", "{missing}/p.png"),
     "--plot {missing}/p.png: the directory {missing} does not exist"),
    ("simulate-out-missing-parent", GOOD, SIMULATE + ("--out", "{missing}/s.csv"),
     "--out {missing}/s.csv: the directory {missing} does not exist"),
    ("simulate-out-is-a-directory", GOOD, SIMULATE + ("--out", "{here}"), "--out {here}: is a directory"),
    ("simulate-out-trailing-slash", GOOD, SIMULATE + ("--out", "new/"), "--out new/: is a directory"),
    ("simulate-plot-is-a-directory", GOOD, SIMULATE + ("--out", "ok.csv", "--plot", "{here}"),
     "--plot {here}: is a directory"),
    ("simulate-out-below-a-file", GOOD, SIMULATE + ("--out", "{file}/s.csv"), "is not a directory"),
    ("longitudinal-out-missing-parent", GOOD, LONGITUDINAL + ("--out", "{missing}/x/r.md"),
     "--out {missing}/x/r.md: the directory {missing}/x does not exist"),
    ("longitudinal-out-is-a-directory", GOOD, LONGITUDINAL + ("--out", "{here}"), "--out {here}: is a directory"),
    ("sweep-out-missing-parent", GOOD, SWEEP[:-1] + ("{missing}/parent/dir",),
     "--out {missing}/parent/dir: the directory {missing}/parent does not exist"),
    ("sweep-out-is-a-directory", GOOD, SWEEP[:-1] + ("{here}",), "--out {here}: is a directory"),
    ("sweep-store-is-a-file", GOOD, SWEEP[:-1] + ("{file}",), ".chunks exists and is not a directory"),
    # option values, negative numbers as typed
    ("speeds-nan", GOOD, ("check", "--params", "{file}", "--speeds", "0:nan"), "--speeds"),
    ("speeds-reversed", GOOD, ("check", "--params", "{file}", "--speeds", "3000:0"), "--speeds"),
    ("speeds-negative", GOOD, ("check", "--params", "{file}", "--speeds", "-100:3000"), "--speeds"),
    ("speeds-negative-with-count", GOOD, ("check", "--params", "{file}", "--speeds", "-100:3000:5"), "-100"),
    ("speeds-words", GOOD, ("check", "--params", "{file}", "--speeds", "slow:fast"), "--speeds"),
    ("speeds-count-words", GOOD, ("check", "--params", "{file}", "--speeds", "0:3000:many"), "--speeds"),
    ("speeds-empty", GOOD, ("check", "--params", "{file}", "--speeds", "100:100"), "--speeds"),
    ("speeds-one-point", GOOD, ("check", "--params", "{file}", "--speeds", "0:3000:1"), "--speeds"),
    ("road-negative", GOOD, CHECK + ("--road-wavelength", "-100"), "--road-wavelength = -100.0"),
    ("road-zero", GOOD, CHECK + ("--road-wavelength", "0"), "--road-wavelength = 0.0"),
    ("margin-inf", GOOD, CHECK + ("--margin", "inf"), "--margin"),
    ("margin-negative", GOOD, CHECK + ("--margin", "-1e3"), "--margin = -1000.0"),
    ("trail-nan", GOOD, CHECK + ("--trail", "nan"), "--trail"),
    ("check-max-psi-zero", GOOD, CHECK + ("--cycles", "--max-psi", "0"), "--max-psi = 0.0"),
    ("check-max-psi-nan", GOOD, CHECK + ("--cycles", "--max-psi", "nan"), "--max-psi"),
    ("check-max-psi-without-cycles", GOOD, CHECK + ("--max-psi", "0.5"), "--max-psi: applies with --cycles only"),
    ("unknown-figure", GOOD, REPRODUCE + ("--only", "9,99"), "unknown figure '99'"),
    ("figures-unknown-figure", GOOD, ("figures", "--only", "99", "--out", "{out}"), "unknown figure '99'"),
    ("figures-empty-key", GOOD, ("figures", "--only", "9,,10", "--out", "{out}"), "--only"),
    ("speed-zero", GOOD, STABILITY + ("--V0", "0"), "V0 = 0.0"),
    ("speed-negative", GOOD, STABILITY + ("--V0", "-100"), "V0 = -100.0"),
    ("speed-words", GOOD, STABILITY + ("--V0", "fast"), "--V0"),
    ("speed-nan", GOOD, STABILITY + ("--V0", "nan"), "V0"),
    ("trail-minus-inf", GOOD, STABILITY + ("--T=-inf",), "T"),
    ("value-with-minus-not-a-number", GOOD, STABILITY + ("--T", "-x"), "--T=VALUE"),
    ("option-without-value", GOOD, ("stability", "--params", "{file}", "--V0"), "--V0"),
    ("params-without-value", GOOD, ("check", "--params"), "--params"),
    ("t-end-negative", GOOD, ("simulate", "--t-end", "-1", "--out", "{out}.csv"), "--t-end = -1.0"),
    ("t-end-missing", GOOD, ("simulate", "--out", "{out}.csv"), "--t-end"),
    ("dt-zero", GOOD, SIMULATE + ("--dt", "0", "--out", "{out}.csv"), "--dt = 0.0"),
    ("max-psi-nan", GOOD, SIMULATE + ("--max-psi", "nan", "--out", "{out}.csv"), "--max-psi"),
    ("psi0-inf", GOOD, SIMULATE + ("--psi0", "-inf", "--out", "{out}.csv"), "--psi0 = -inf"),
    ("beta-out-of-range", GOOD, SIMULATE + ("--beta", "2", "--out", "{out}.csv"), "beta = 2.0"),
    ("e-tol-zero", GOOD, FLOQUET + ("--e-tol", "0"), "--e-tol = 0.0"),
    ("omega-ratio-negative", GOOD, FLOQUET + ("--delta-N", "100", "--omega-ratio", "-2"), "--omega-ratio = -2.0"),
    ("omega-and-ratio", GOOD, FLOQUET + ("--omega", "100", "--omega-ratio", "2"), "--omega-ratio"),
    ("full-model-with-delta-N", GOOD, FLOQUET + ("--full-model", "--delta-N", "100"), "--delta-N"),
    ("unknown-case", GOOD, FLOQUET + ("--case", "Z"), "--case"),
    ("floquet-omega-with-file-load", UNBALANCED, FLOQUET + ("--omega", "100"), "--omega"),
    ("floquet-road-and-imbalance", ROAD_AND_IMBALANCE, FLOQUET, "--params"),
    ("sweep-count-zero", GOOD, SWEEP + ("--set", "C_D=0:1:0"), "COUNT"),
    ("sweep-unknown-field", GOOD, SWEEP + ("--set", "bogus=1"), "bogus"),
    ("sweep-field-twice", GOOD, SWEEP + ("--set", "C_D=1", "--set", "C_D=2"), "--set C_D"),
    ("sweep-point-axis-as-set", GOOD, SWEEP + ("--set", "T=1,2"), "give it as --T"),
    ("sweep-workers-zero", GOOD, SWEEP + ("--workers", "0"), "--workers"),
    ("sweep-option-of-other-quantity", GOOD, SWEEP + ("--case", "A"), "--case"),
    ("sweep-e-tol-negative", GOOD, SWEEP[:2] + ("--e-tol", "-1", "--out", "{out}.nc"), "--e-tol"),
    ("sweep-grid-words", GOOD, ("sweep", "shimmy", "--V0", "1:2:x", "--out", "{out}.nc"), "--V0"),
    ("sweep-speed-negative", GOOD, ("sweep", "shimmy", "--V0", "-100,3000", "--out", "{out}.nc"), "V0 = -100 in/s"),
    ("sweep-unknown-quantity", GOOD, ("sweep", "everything", "--out", "{out}.nc"), "everything"),
    ("sweep-load-above-N0", GOOD, ("sweep", "floquet", "--V0", "1000", "--T", "4", "--delta-N", "-5000",
                                   "--omega", "100", "--out", "{out}.nc"), "delta_N"),
    ("longitudinal-partial-path", GOOD, ("longitudinal", "--T", "4"), "--V-start"),
    ("longitudinal-zero-fraction", GOOD, ("longitudinal", "--fractions", "-0.2,0"), "--fractions"),
    ("longitudinal-unknown-part", GOOD, ("longitudinal", "--only", "cruise"), "--only"),
    ("unknown-option", GOOD, REPRODUCE + ("--fast",), "--fast"),
    ("unknown-command", GOOD, ("nonsense",), "nonsense"),
    ("no-command", GOOD, (), "COMMAND"),
    ("params-unknown-option", GOOD, ("params", "--bogus"), "--bogus"),
    # model variants: --model, the [model] table, --json with bad other arguments
    ("unknown-model", GOOD, STABILITY + ("--model", "bogus"),
     "--model: model 'bogus' is not a registered variant: one of paper, unilateral, friction, rolling"),
    ("model-option-without-value", GOOD, CHECK + ("--model",), "--model"),
    ("model-table-bad-option-value", GOOD + '[model]\ncontact = "sticky"\n', STABILITY,
     "[model] contact = 'sticky' is not one of paper, unilateral"),
    ("model-table-unknown-key", GOOD + "[model]\ngrip = 1.0\n", CHECK,
     "[model] 'grip' is not a model option or a variant's parameter"),
    ("model-table-unregistered-options", GOOD + '[model]\ncontact = "unilateral"\nspin = "rolling"\n',
     SIMULATE, "contact = unilateral, lateral_force = linear, spin = rolling is not a registered "
     "variant: the registered ones are paper (contact = paper, lateral_force = linear, spin = free)"),
    ("model-table-wrong-type", GOOD + "model = 1\n", FLOQUET, "model = 1 has the wrong type"),
    ("model-table-option-wrong-type", GOOD + "[model]\nspin = true\n", FLOQUET,
     "[model] spin = True has the wrong type"),
    ("model-table-name-and-options-disagree", GOOD + '[model]\nname = "friction"\nspin = "rolling"\n',
     SWEEP, "[model] name = 'friction' has spin = free, not 'rolling'"),
    ("model-table-unknown-name", GOOD + '[model]\nname = "sticky"\n', LONGITUDINAL,
     "[model] name = 'sticky' is not a registered variant"),
    ("model-parameter-given-twice", GOOD + '[model]\nlateral_force = "friction"\nmu = 0.5\n', CHECK,
     "mu is given twice: at the top and in [model]"),
    ("model-parameter-negative", replace("mu = 0.8", "mu = -0.8"), STABILITY, "mu = -0.8 is out of range"),
    ("model-table-steering-stiffness", GOOD + "[model]\nK_psi = 1.0\n", STABILITY,
     "[model] K_psi belongs at the top level"),
    ("reproduce-with-a-variant", GOOD + '[model]\nname = "friction"\n', REPRODUCE,
     "reproduce computes the paper's model only (the paper's figures and claims), but --params"),
    ("figures-with-a-variant", GOOD + '[model]\nspin = "rolling"\n',
     ("figures", "--params", "{file}", "--only", "9", "--out", "{out}"), "names the model 'rolling'"),
    ("json-with-a-bad-speed", GOOD, STABILITY + ("--json", "--V0", "-100"), "V0 = -100.0"),
    ("json-with-a-bad-t-end", GOOD, ("simulate", "--params", "{file}", "--t-end", "0", "--json",
                                     "--out", "{out}.csv"), "--t-end = 0.0"),
    ("json-with-an-unknown-model", GOOD, CHECK + ("--json", "--model", "fast"), "--model"),
    ("json-with-a-bad-margin", GOOD, CHECK + ("--json", "--margin", "-1"), "--margin = -1.0"),
    ("json-with-a-bad-grid", GOOD, ("sweep", "shimmy", "--json", "--V0", "1:2:x", "--out", "{out}.nc"),
     "--V0"),
    ("json-floquet-full-model-with-delta-N", GOOD, FLOQUET + ("--json", "--full-model", "--delta-N", "1"),
     "--delta-N"),
    ("json-longitudinal-partial-path", GOOD, LONGITUDINAL + ("--json", "--T", "4"), "--V-start"),
    ("json-on-a-command-without-it", GOOD, ("params", "--params", "{file}", "--json"), "--json"),
    ("model-on-a-command-without-it", GOOD, ("reproduce", "--model", "friction", "--out", "{out}"),
     "--model"),
]

SUBPROCESS = {"broken-toml", "missing-file", "out-is-a-file", "simulate-plot-missing-parent",
              "speeds-negative", "unknown-option", "sweep-out-missing-parent", "no-command",
              "unknown-model", "json-with-a-bad-speed"}
"""Cases run as a user would (``python -m wheelshimmy``); the others run in-process."""


def _prepare(case, root: Path):
    """The case's folder with its parameter file; (folder, arguments)."""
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
    if name == "sweep-store-is-a-file":
        Path(f"{file}.chunks").write_text("not a store")
    words = {"file": file, "out": folder / "out", "here": folder, "missing": folder / "missing"}
    return folder, [a.format(**words) for a in arguments], words


def _listing(folder: Path):
    return sorted((str(p), p.stat().st_size) for p in folder.rglob("*"))


def _run_subprocess(case, root: Path):
    folder, args, words = _prepare(case, root)
    before = _listing(folder)
    result = subprocess.run([sys.executable, "-m", "wheelshimmy", *args], capture_output=True,
                            text=True, cwd=folder, timeout=300)
    return (result.returncode, result.stdout, result.stderr, before, _listing(folder), words)


def _run_help(name):
    args = [name, "--help"] if name else ["--help"]
    return subprocess.run([sys.executable, "-m", "wheelshimmy", *args], capture_output=True,
                          text=True, timeout=300)


def run_in_process(argv, folder: Path, capsys, monkeypatch):
    """``cli.main(argv)`` in ``folder``: (status, stdout, stderr)."""
    monkeypatch.chdir(folder)
    capsys.readouterr()
    try:
        status = cli.main([str(a) for a in argv])
    except SystemExit as stop:                  # argparse's usage errors
        status = stop.code
    out, err = capsys.readouterr()
    return status, out, err


@pytest.fixture(scope="module")
def outcomes(tmp_path_factory):
    root = tmp_path_factory.mktemp("bad-input")
    with ThreadPoolExecutor(max_workers=2) as pool:
        cases = {case[0]: pool.submit(_run_subprocess, case, root)
                 for case in CASES if case[0] in SUBPROCESS}
        helps = {name: pool.submit(_run_help, name) for name in [None, *sorted(COMMANDS)]}
        return ({name: future.result() for name, future in cases.items()},
                {name: future.result() for name, future in helps.items()})


def test_the_corpus_is_large_and_covers_every_class():
    assert len(CASES) >= 60
    assert len({case[0] for case in CASES}) == len(CASES)
    assert SUBPROCESS <= {case[0] for case in CASES}
    names = " ".join(case[0] for case in CASES)
    for kind in ("negative", "zero", "nan", "inf", "wrong-type", "unknown-key", "missing-key",
                 "broken-toml", "missing-file", "conflicting", "missing-parent", "is-a-directory",
                 "is-a-file", "with-minus"):
        assert kind in names, kind
    written = {case[2][0] for case in CASES if case[2]}
    for name in ("reproduce", "figures", "simulate", "longitudinal", "sweep"):
        assert name in written, name


def assert_one_line_status_2(status, stdout, stderr, before, after, expected):
    lines = [line for line in stderr.splitlines() if not line.startswith(COMPILING)]
    assert status == 2, (stdout, stderr)
    assert "Traceback" not in stderr
    assert len(lines) == 1, stderr
    assert lines[0].startswith("wheelshimmy")
    assert expected in lines[0], lines[0]
    assert "np.float64" not in lines[0] and ".tmp" not in lines[0], lines[0]
    assert after == before, "something was written"
    assert stdout == ""


@pytest.mark.parametrize("case", CASES, ids=[case[0] for case in CASES])
def test_bad_input_is_one_line_with_status_2_and_writes_nothing(outcomes, case, tmp_path,
                                                                capsys, monkeypatch):
    expected = case[3]
    if case[0] in SUBPROCESS:
        status, stdout, stderr, before, after, words = outcomes[0][case[0]]
    else:
        folder, args, words = _prepare(case, tmp_path)
        before = _listing(folder)
        status, stdout, stderr = run_in_process(args, folder, capsys, monkeypatch)
        after = _listing(folder)
    assert_one_line_status_2(status, stdout, stderr, before, after, expected.format(**words))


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
