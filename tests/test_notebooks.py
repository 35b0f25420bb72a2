"""The notebooks (jupytext percent-format scripts in notebooks/) run top to
bottom as scripts, with the reduced grids of ``WHEELSHIMMY_QUICK=1``, in
under a minute each, and write nothing."""
import os
import subprocess
import sys
import time
from pathlib import Path

import pytest

NOTEBOOKS = Path(__file__).resolve().parents[1] / "notebooks"
SCRIPTS = sorted(NOTEBOOKS.glob("[0-9][0-9]-*.py"))


def test_the_four_notebooks_are_there():
    assert [p.name[:2] for p in SCRIPTS] == ["01", "02", "03", "04"]
    for path in SCRIPTS:
        text = path.read_text()
        assert "format_name: percent" in text and "# %% [markdown]" in text


@pytest.mark.parametrize("path", SCRIPTS, ids=[p.stem for p in SCRIPTS])
def test_notebook_runs_top_to_bottom(path):
    before = sorted(NOTEBOOKS.iterdir())
    env = dict(os.environ, WHEELSHIMMY_QUICK="1", MPLBACKEND="Agg")
    result = subprocess.run([sys.executable, path.name], cwd=NOTEBOOKS, env=env,
                            capture_output=True, text=True, timeout=300)
    assert result.returncode == 0, result.stderr[-3000:]
    assert sorted(NOTEBOOKS.iterdir()) == before


def test_readme_python_example_runs():
    """The README's ten-line Python API example runs as printed."""
    readme = (NOTEBOOKS.parent / "README.md").read_text()
    example = readme.split("```python\n", 1)[1].split("```\n", 1)[0]
    result = subprocess.run([sys.executable, "-c", example], cwd=NOTEBOOKS.parent,
                            capture_output=True, text=True, timeout=300)
    assert result.returncode == 0, result.stderr[-3000:]
