"""Sphinx configuration of the wheelshimmy documentation (``make docs``).

Pages made from the code at build time go to ``docs/_generated/`` (not
committed): the glossary (`wheelshimmy.glossary.glossary_rst`), the claims
table (`wheelshimmy.claims`), the API reference of every module and the
notebooks (copied from ``notebooks/``, run by myst-nb through jupytext with
``WHEELSHIMMY_QUICK=1``).
"""
from __future__ import annotations

import io
import os
import re
import pkgutil
import shutil
import subprocess
import sys
from pathlib import Path

DOCS = Path(__file__).resolve().parent
ROOT = DOCS.parent
GENERATED = DOCS / "_generated"
sys.path.insert(0, str(ROOT))           # derivation/ for the walk-through
sys.path.insert(0, str(DOCS))           # cli_parser for the command-line reference
os.environ.setdefault("WHEELSHIMMY_QUICK", "1")   # the notebooks' coarse grids
# The notebooks' kernels draw their figures inline (an Agg MPLBACKEND from the
# environment would drop them from the pages).
os.environ["MPLBACKEND"] = "module://matplotlib_inline.backend_inline"

import wheelshimmy  # noqa: E402
import wheelshimmy.generated  # noqa: E402

project = "wheelshimmy"
author = "the wheelshimmy engineers"
copyright = "2026, the wheelshimmy engineers"
release = "0.1.0"

extensions = [
    "sphinx.ext.autodoc",
    "sphinx.ext.napoleon",
    "sphinx.ext.mathjax",
    "sphinxarg.ext",
    "myst_nb",
]
html_theme = "furo"
html_title = "wheelshimmy"
default_role = "py:obj"          # `name` in docstrings: a cross-reference where one exists
autodoc_member_order = "bysource"
autodoc_default_options = {"members": True, "undoc-members": False, "show-inheritance": False}
autodoc_typehints = "none"
napoleon_numpy_docstring = True
napoleon_google_docstring = False
exclude_patterns = ["_build", "**/.ipynb_checkpoints", "conf.py", "check_built.py", "cli_parser.py"]
myst_enable_extensions = ["dollarmath"]
myst_heading_anchors = 3
nb_custom_formats = {".py": ["jupytext.reads", {"fmt": "py:percent"}]}
nb_execution_mode = "force"
nb_execution_timeout = 300
nb_execution_raise_on_error = True
nb_merge_streams = True
suppress_warnings = ["myst.header"]   # AUDIT.md is a generated file with its own heading levels


def _public_modules() -> list[str]:
    """Every module of the package (and of wheelshimmy.generated), except
    ``__main__``: the API reference lists each."""
    names = set()
    for package in (wheelshimmy, wheelshimmy.generated):
        for info in pkgutil.walk_packages(package.__path__, package.__name__ + "."):
            if not info.name.endswith("__main__") and not info.name.split(".")[-1].startswith("_"):
                names.add(info.name)
    return sorted(names)


def _api_page() -> str:
    lines = ["API reference", "=============", "",
             "Every module of the package, with its docstrings (paper units: in, lb, s, rad). "
             "The generated modules (``wheelshimmy.generated``) are written by "
             "``make regenerate`` from ``derivation/``.", ""]
    for name in _public_modules():
        lines += [f"``{name}``", "-" * (len(name) + 4), "", f".. automodule:: {name}", ""]
    return "\n".join(lines)


def _claims_page() -> str:
    from wheelshimmy.claims import load_claim_modules

    def cell(text) -> str:
        return " ".join(str(text or "--").split()).replace("|", r"\|")

    lines = ["# The claims table", "",
             "Every statement of the paper that the reproduction checks, registered in "
             "`wheelshimmy.claims` (and the modules it loads). `wheelshimmy reproduce` evaluates "
             "each with the same functions the tests call and writes the measured value, the "
             "criterion and PASS/FAIL into `report.md`; a claim our reproduction does not confirm "
             "is marked as an expected deviation with the reason.", "",
             "| id | figure | the paper says | source | reproduced |", "|---|---|---|---|---|"]
    for claim_id, spec in load_claim_modules().items():
        verdict = "yes" if spec.expected else f"no: {cell(spec.deviation)}"
        lines.append(f"| `{claim_id}` | {cell(spec.figure)} | {cell(spec.text)} | {cell(spec.source)} "
                     f"| {verdict} |")
    return "\n".join(lines) + "\n"


EXAMPLE_GEAR = "parameters/heavy-gear-si.toml"
CLI_OUTPUTS = {
    "explain": ["params", "--explain", "--params", EXAMPLE_GEAR],
    "stability": ["stability", "--params", EXAMPLE_GEAR],
    "check": ["check", "--params", EXAMPLE_GEAR],
    "fit-tire": ["fit-tire", "parameters/tire-example.csv"],
}
"""Outputs of the commands shown in the tutorials, made at build time."""


def _cli_output(name: str, args: list[str]) -> str:
    result = subprocess.run([sys.executable, "-m", "wheelshimmy", *args], cwd=ROOT,
                            capture_output=True, text=True, timeout=600)
    if result.returncode != 0 and name != "bad-unit":
        raise RuntimeError(f"wheelshimmy {' '.join(args)} failed: {result.stderr}")
    return f"$ wheelshimmy {' '.join(args)}\n{result.stdout}{result.stderr}"


def _bad_unit_output() -> str:
    import tempfile

    text = (ROOT / EXAMPLE_GEAR).read_text().replace("K_s = 500e3", 'K_s = "35 kg"')
    with tempfile.TemporaryDirectory() as tmp:
        path = Path(tmp) / "mygear.toml"
        path.write_text(text)
        output = _cli_output("bad-unit", ["check", "--params", str(path)])
    return output.replace(str(path), "mygear.toml")


def _write_generated(app) -> None:
    from wheelshimmy.glossary import glossary_rst

    GENERATED.mkdir(exist_ok=True)
    pages = {"glossary.rst": glossary_rst(), "api.rst": _api_page(), "claims.md": _claims_page(),
             "cli-bad-unit.txt": _bad_unit_output()}
    pages.update({f"cli-{name}.txt": _cli_output(name, args) for name, args in CLI_OUTPUTS.items()})
    for name, text in pages.items():
        path = GENERATED / name
        if not path.exists() or path.read_text() != text:      # unchanged pages stay fresh
            path.write_text(text)
    notebooks = GENERATED / "notebooks"
    notebooks.mkdir(exist_ok=True)
    for script in sorted((ROOT / "notebooks").glob("[0-9][0-9]-*.py")):
        target = notebooks / script.name
        if not target.exists() or target.read_bytes() != script.read_bytes():
            shutil.copyfile(script, target)


_ROLE = re.compile(r":[a-z]+(?::[a-z]+)?:`")


def _unpatched(function, attribute: str):
    """The docutils lookup function under Sphinx's dispatchers."""
    while hasattr(getattr(function, "__self__", None), attribute):
        function = getattr(function.__self__, attribute)
    return function


def _rst_problems(text: str) -> bool:
    """True when ``text`` is not clean reStructuredText (docutils reports a
    warning or an error on it).  Sphinx roles are read as plain references."""
    from docutils import nodes
    from docutils.core import publish_doctree
    from docutils.parsers.rst import directives, roles

    # Plain docutils, without the roles and directives Sphinx patches in
    # while it reads (they need Sphinx's environment).
    saved = roles.role, directives.directive, roles._roles, directives._directives
    roles.role, directives.directive = _unpatched(saved[0], "role_func"), _unpatched(saved[1], "directive_func")
    roles._roles, directives._directives = {}, {}
    try:
        doctree = publish_doctree(_ROLE.sub("`", text), settings_overrides={
            "report_level": 2, "halt_level": 5, "warning_stream": io.StringIO()})
    finally:
        roles.role, directives.directive, roles._roles, directives._directives = saved
    return (any(node["level"] >= 2 for node in doctree.findall(nodes.system_message))
            or any(True for _ in doctree.findall(nodes.problematic)))


def _docstring_as_rst_or_text(app, what, name, obj, options, lines) -> None:
    """Show a docstring as reStructuredText when it is clean RST, else
    verbatim (a literal block): most docstrings here are plain text with
    formulas such as |psi| that RST would misread."""
    text = "\n".join(lines)
    if text.strip() and _rst_problems(text):
        lines[:] = ["::", ""] + [f"    {line}" for line in lines] + [""]


def setup(app):
    app.connect("builder-inited", _write_generated)
    app.connect("autodoc-process-docstring", _docstring_as_rst_or_text)
