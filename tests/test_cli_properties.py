"""Property-based tests (Hypothesis, the derandomized "ci" profile of
conftest.py) of parameter files and of the command line:

* random valid parameter sets round-trip through TOML exactly;
* random command lines -- commands, options, numbers (negative, huge, NaN,
  infinite), strings, paths (missing parents, directories, files) -- end
  with status 0, 1 (a computation that failed) or 2 (bad input, one line on
  stderr naming it), never an exception, and write nothing when they fail.

The command lines run in this process (`cli.main`) in a fresh temporary
folder each, on cheap commands and tiny grids.
"""
import contextlib
import io
import math
import os
import tempfile
from pathlib import Path

from hypothesis import assume, event, given, settings
from hypothesis import strategies as st

from wheelshimmy import Parameters, ParameterError, cli
from wheelshimmy.params import FIELD_INFO, NONNEGATIVE, POSITIVE

PAPER = Parameters.paper()
COMPILING = "wheelshimmy: note: numba is compiling"


# -- parameter files --------------------------------------------------------------

def _field_value(name: str):
    info, paper = FIELD_INFO[name], getattr(PAPER, name)
    if name == "nu":
        return st.floats(0.01, math.pi / 2 - 0.01)
    if name == "beta":
        return st.floats(-1.5, 1.5)
    if info.group.startswith("tire"):                 # Eq. 22 must stay valid: near the paper
        return st.floats(0.5, 2.0).map(lambda f: paper * f)
    if info.rule is POSITIVE:
        return st.one_of(st.just(paper), st.floats(0.5, 2.0).map(lambda f: paper * f))
    if info.rule is NONNEGATIVE:
        return st.one_of(st.just(0.0), st.floats(0.0, 1e4))
    return st.one_of(st.just(paper), st.floats(-1e3, 1e3), st.floats(allow_nan=False, allow_infinity=False,
                                                                       min_value=-1e300, max_value=1e300))


@st.composite
def parameter_sets(draw):
    names = list(FIELD_INFO)                          # the labels (name, tire_source) aside
    values = {name: draw(_field_value(name)) for name in names}
    for name in ("V0", "N0", "T"):                    # the operating point: plausible gears
        values[name] = draw({"V0": st.floats(1.0, 4000.0), "N0": st.floats(2000.0, 5000.0),
                             "T": st.floats(-5.0, 10.0)}[name])
    try:
        return Parameters(**values)
    except ParameterError:
        assume(False)


@settings(max_examples=150)
@given(parameter_sets())
def test_valid_parameter_sets_round_trip_through_toml_exactly(params):
    with tempfile.TemporaryDirectory() as folder:
        path = Path(folder) / "p.toml"
        params.to_toml(path)
        back = Parameters.from_toml(path)
    for name in FIELD_INFO:                                       # bit for bit, -0.0 included
        assert repr(getattr(back, name)) == repr(getattr(params, name)), name
    assert back == params


# -- command lines ----------------------------------------------------------------

FAIR = st.sampled_from(["1000", "4", "2000", "0.5", "300", "6", "-2", "2500"])
"""Values that are fine for most options, so that many lines also run."""
NUMBERS = st.one_of(
    FAIR, FAIR,
    st.sampled_from(["0", "-0", "nan", "-nan", "inf", "-inf", "1e9", "-1e3", "1e308", "-5", ".5",
                     "-.5", "1000", "4", "abc", "", "-", "--", "1,2", "1:2:3", "1e-300", "0x10"]),
    st.floats(allow_nan=True, allow_infinity=True).map(repr),
    st.integers(-10**6, 10**6).map(str),
)
SMALL = st.one_of(st.sampled_from(["0", "1", "2", "3"]), st.integers(-2, 4).map(str), st.just("x"))
COUNTS = st.sampled_from(["2", "5", "9", "1", "0", "-3", "x", ""])
"""Grid sizes of ``check --speeds`` (small: the damper search runs on the grid)."""
GRIDS = st.one_of(
    st.lists(NUMBERS, min_size=1, max_size=3).map(",".join),
    st.tuples(NUMBERS, NUMBERS, SMALL).map(":".join),
    st.tuples(NUMBERS, NUMBERS).map(":".join),
)
PATHS = st.sampled_from(["out.nc", "missing/x.nc", "folder", "folder/", "folder/new.nc", "afile/x",
                         "afile", "", ".", "missing/deeper/x"])
PARAM_FILES = st.sampled_from(["good.toml", "good.toml", "unbalanced.toml", "bad.toml", "missing.toml",
                               "folder"])


def _prepare(folder: Path) -> None:
    (folder / "folder").mkdir()
    (folder / "afile").write_text("a file\n")
    (folder / "good.toml").write_text(PAPER.toml_text())
    (folder / "bad.toml").write_text(PAPER.toml_text().replace("K_s = 750.0", "K_s = -1.0"))
    (folder / "unbalanced.toml").write_text(PAPER.replace(e1=0.25).toml_text())


def _listing(folder: Path):
    return sorted((str(p.relative_to(folder)), p.stat().st_size) for p in folder.rglob("*"))


def _option(name, values):
    return st.tuples(st.just(name), values).map(list)


def _options(*choices):
    """A random subset of the options (each ``[--name, value]`` or ``[--flag]``), shuffled."""
    return st.lists(st.one_of(*choices), max_size=4).map(lambda groups: [a for g in groups for a in g])


JUNK = st.one_of(st.just(["--bogus"]), st.just(["extra"]), st.just(["--T"]),
                 st.tuples(st.just("--V0="), NUMBERS).map(lambda t: ["".join(t)]))

COMMAND_LINES = st.one_of(
    st.tuples(st.just(["params"]), _options(_option("--params", PARAM_FILES), JUNK)),
    st.tuples(st.just(["stability"]), _options(_option("--V0", NUMBERS), _option("--T", NUMBERS),
                                               _option("--params", PARAM_FILES), JUNK)),
    st.tuples(st.tuples(st.just("check"), st.just("--speeds"),
                        st.tuples(NUMBERS, NUMBERS, COUNTS).map(":".join)).map(list),
              _options(_option("--trail", NUMBERS), _option("--margin", NUMBERS),
                       _option("--road-wavelength", NUMBERS), st.just(["--json"]),
                       _option("--params", PARAM_FILES), JUNK)),
    st.tuples(st.just(["sweep", "shimmy"]),
              _options(_option("--V0", GRIDS), _option("--T", GRIDS), _option("--out", PATHS),
                       _option("--set", st.tuples(st.sampled_from(["C_D", "N0", "e1", "bogus", "V0"]),
                                                  GRIDS).map("=".join)),
                       _option("--chunk-points", SMALL), st.just(["--restart"]),
                       _option("--params", PARAM_FILES), JUNK)),
).map(lambda parts: [*parts[0], *parts[1]])


def run_in_fresh_folder(argv):
    """``cli.main(argv)`` in a new folder: (status, stdout, stderr, before, after)."""
    here = os.getcwd()
    with tempfile.TemporaryDirectory() as name:
        folder = Path(name)
        _prepare(folder)
        before = _listing(folder)
        out, err = io.StringIO(), io.StringIO()
        os.chdir(folder)
        try:
            with contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
                try:
                    status = cli.main(argv)
                except SystemExit as stop:          # argparse's usage errors
                    status = stop.code
        finally:
            os.chdir(here)
        return status, out.getvalue(), err.getvalue(), before, _listing(folder)


def assert_documented_outcome(argv, status, stdout, stderr, before, after):
    event(f"{argv[0]}: status {status}")
    lines = [line for line in stderr.splitlines() if not line.startswith(COMPILING)]
    assert status in (0, 1, 2), (argv, status, stderr)
    assert "Traceback" not in stderr
    assert "np.float64" not in stderr and ".tmp" not in stderr, stderr
    if status == 2:
        assert len(lines) == 1 and lines[0].startswith("wheelshimmy"), (argv, stderr)
        assert stdout == "", argv
    if status != 0:
        assert after == before, (argv, "written although it failed")
    else:
        assert all(line.startswith(("wheelshimmy: note:", "wheelshimmy: warning:")) for line in lines), \
            (argv, stderr)


@settings(max_examples=200)
@given(COMMAND_LINES)
def test_random_command_lines_end_with_a_documented_status(argv):
    assert_documented_outcome(argv, *run_in_fresh_folder(argv))


SIMULATE_LINES = st.tuples(
    st.sampled_from(["0.01", "0.01", "0.02", "-1", "0", "nan", "x"]).map(lambda t: ["simulate", "--t-end", t]),
    _options(_option("--V0", st.sampled_from(["1000", "2000", "-100", "0", "nan"])),
             _option("--T", st.sampled_from(["4", "-5", "inf"])),
             _option("--out", st.sampled_from(["s.csv", "missing/s.csv", "folder", "folder/s.csv", "afile/s"])),
             _option("--plot", st.sampled_from(["p.png", "missing/p.png", "folder", "folder/"])),
             _option("--dt", st.sampled_from(["0.001", "0", "-1e-3"])),
             _option("--params", PARAM_FILES)),
).map(lambda parts: [*parts[0], *parts[1]])

FLOQUET_LINES = st.tuples(
    st.just(["floquet"]),
    _options(_option("--V0", st.sampled_from(["1000", "2000", "-100", "0", "nan", "1e9", "abc"])),
             _option("--T", st.sampled_from(["4", "-5", "inf", "1e3"])),
             _option("--delta-N", st.sampled_from(["300", "-300", "0", "5000", "nan"])),
             _option("--omega-ratio", st.sampled_from(["2", "-2", "0", "1e-3"])),
             _option("--omega", st.sampled_from(["150", "-1", "inf"])),
             _option("--case", st.sampled_from(["A", "C", "Z"])),
             _option("--e-tol", st.sampled_from(["1e-4", "0", "-1", "nan"])),
             _option("--params", PARAM_FILES))
).map(lambda parts: [*parts[0], *parts[1]])


@settings(max_examples=40)
@given(st.one_of(FLOQUET_LINES, SIMULATE_LINES))
def test_random_floquet_and_simulate_command_lines_end_with_a_documented_status(argv):
    assert_documented_outcome(argv, *run_in_fresh_folder(argv))
