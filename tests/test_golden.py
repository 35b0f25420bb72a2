"""Golden-file check: the committed generated/ is exactly what derivation/
produces now, for every registered model variant.

``python -m derivation.regenerate --out TMPDIR`` (PYTHONHASHSEED=0, as
``make regenerate``) runs in a subprocess (a few minutes) and every file
(``generated/__init__.py`` and each variant's package ``generated/<name>/``)
must match the committed one byte for byte; the set of files must match too.
Each committed file's banner must name the SymPy version in use and the
inputs hash of the current derivation/*.py, so an edit to the derivation
that was not followed by ``make regenerate`` fails here even when the
emitted code happens not to change.
"""
import difflib
import os
import re
import signal
import subprocess
import sys
from pathlib import Path

import pytest

sp = pytest.importorskip("sympy")

from derivation import codegen, regenerate, variants  # noqa: E402

ROOT = Path(__file__).resolve().parents[1]
GENERATED = ROOT / "generated"
COMMITTED = sorted(p.relative_to(GENERATED).as_posix() for p in GENERATED.rglob("*.py"))
BANNER = re.compile(r"^# SymPy (\S+); inputs sha256 ([0-9a-f]{64})$")


@pytest.fixture(scope="module")
def regenerated(tmp_path_factory):
    out = tmp_path_factory.mktemp("regenerated")
    env = {**os.environ, "PYTHONHASHSEED": "0"}
    # its own session, so that a timeout kills the derivation's worker processes too
    with subprocess.Popen([sys.executable, "-m", "derivation.regenerate", "--out", str(out)],
                          cwd=ROOT, env=env, stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                          text=True, start_new_session=True) as done:
        try:
            _, stderr = done.communicate(timeout=1800)
        except subprocess.TimeoutExpired:
            os.killpg(done.pid, signal.SIGKILL)
            raise
    assert done.returncode == 0, stderr
    return out


def _diff(committed: Path, fresh: Path, lines=40):
    diff = difflib.unified_diff(committed.read_text().splitlines(), fresh.read_text().splitlines(),
                                str(committed), str(fresh), lineterm="")
    return "\n".join(list(diff)[:lines])


def test_regenerate_writes_the_committed_files(regenerated):
    assert sorted(p.relative_to(regenerated).as_posix() for p in regenerated.rglob("*.py")) == COMMITTED


@pytest.mark.parametrize("name", COMMITTED)
def test_committed_file_is_what_derivation_produces(regenerated, name):
    fresh = regenerated / name
    assert fresh.exists(), f"regenerate no longer writes {name}"
    assert (GENERATED / name).read_bytes() == fresh.read_bytes(), \
        f"generated/{name} is stale; run `make regenerate`:\n" + _diff(GENERATED / name, fresh)


def test_every_registered_variant_has_a_package():
    names = [spec.name for spec in variants.REGISTERED]
    assert names[0] == "paper" and len(set(names)) == len(names)
    for name in names:
        assert {f"{name}/{module}.py" for module in ("__init__",) + regenerate.MODULES} <= set(COMMITTED)


@pytest.mark.parametrize("name", COMMITTED)
def test_banner_names_current_inputs_hash(name):
    lines = (GENERATED / name).read_text(encoding="utf-8").splitlines()
    assert lines[0] == f"# {codegen.BANNER}."
    match = BANNER.match(lines[1])
    assert match, lines[1]
    version, digest = match.groups()
    assert version == sp.__version__
    assert digest == codegen.inputs_hash(regenerate.INPUTS), (
        f"generated/{name} was made from other derivation/ sources "
        f"({', '.join(p.name for p in regenerate.INPUTS)}); run `make regenerate`")
    if "/" in name:                     # a variant's module names the variant and its options
        spec = next(s_ for s_ in variants.REGISTERED if s_.name == name.split("/")[0])
        assert lines[2] == f"# Variant {spec.name}: " + ", ".join(
            f"{k} = {v}" for k, v in spec.options().items())


@pytest.mark.parametrize("spec", variants.REGISTERED, ids=lambda spec: spec.name)
def test_rendered_templates_are_committed(spec):
    """The template modules (derivation/templates/) are cheap to render: this
    catches a template or a bound numerics source edited without
    ``python -m derivation.regenerate --templates-only`` in seconds."""
    digest = codegen.inputs_hash(regenerate.INPUTS)
    for name, text in regenerate.template_sources(spec, digest).items():
        committed = GENERATED / name
        assert committed.exists(), f"generated/{name} is missing; run `make regenerate`"
        assert committed.read_text(encoding="utf-8") == text, (
            f"generated/{name} is stale (its template or a source it binds changed); run "
            "`python -m derivation.regenerate --templates-only`")
