# Every target runs inside .venv, which the stamp below creates from
# pyproject.toml, so a fresh clone needs only python3.
PY := .venv/bin/python
STAMP := .venv/.installed

.PHONY: test docs figures regenerate audit bench clean

$(STAMP): pyproject.toml
	python3 -m venv .venv
	$(PY) -m pip install -e '.[derive,plots,dev,docs]'
	touch $@

# Two pytest workers (pytest-xdist; the CI machine has 2 cores), each test
# file on one worker (--dist loadfile: a file's module fixtures run once).
# tests/warm_numba.py first compiles each variant's kernels once, a variant
# per process, so that the two workers load them from numba's disk cache
# instead of each compiling the same kernels on a fresh clone.
test: $(STAMP)
	$(PY) tests/warm_numba.py
	$(PY) -m pytest -q -n 2 --dist loadfile
	$(MAKE) docs

# HTML documentation in build/docs (warnings are errors; the notebooks run
# in their quick mode, WHEELSHIMMY_QUICK=1).
docs: $(STAMP)
	WHEELSHIMMY_QUICK=1 $(PY) -m sphinx -W --keep-going -q -b html docs build/docs
	$(PY) docs/check_built.py build/docs

figures: $(STAMP)
	$(PY) -m wheelshimmy reproduce --out figures

# numba's disk cache keys a kernel on its own file only: the cached kernels
# that call the generated ones would keep the old model, so drop them all.
regenerate: $(STAMP)
	PYTHONHASHSEED=0 $(PY) -m derivation.regenerate
	find src generated \( -name '*.nbi' -o -name '*.nbc' \) -delete

audit: $(STAMP)
	PYTHONHASHSEED=0 $(PY) -m derivation.audit

bench: $(STAMP)
	$(PY) -m pip install -q -e '.[bench]'
	$(PY) bench/run.py

# Removes build and run outputs; keeps .venv (delete it by hand to rebuild).
clean:
	rm -rf build docs/_generated figures .pytest_cache *.egg-info src/*.egg-info
	find . -path ./.venv -prune -o \( -name __pycache__ -o -name '*.nbi' -o -name '*.nbc' \) -print0 | xargs -0 rm -rf
