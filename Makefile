# Every target runs inside .venv, which the stamp below creates from
# pyproject.toml, so a fresh clone needs only python3.
PY := .venv/bin/python
STAMP := .venv/.installed

.PHONY: test figures regenerate audit bench clean

$(STAMP): pyproject.toml
	python3 -m venv .venv
	$(PY) -m pip install -e '.[derive,plots,dev]'
	touch $@

test: $(STAMP)
	$(PY) -m pytest -q

figures: $(STAMP)
	$(PY) -m wheelshimmy reproduce --out figures

regenerate: $(STAMP)
	PYTHONHASHSEED=0 $(PY) -m derivation.regenerate

audit: $(STAMP)
	PYTHONHASHSEED=0 $(PY) -m derivation.audit

bench: $(STAMP)
	$(PY) -m pip install -q -e '.[bench]'
	$(PY) bench/run.py

# Removes build and run outputs; keeps .venv (delete it by hand to rebuild).
clean:
	rm -rf build figures .pytest_cache *.egg-info src/*.egg-info
	find . -path ./.venv -prune -o \( -name __pycache__ -o -name '*.nbi' -o -name '*.nbc' \) -print0 | xargs -0 rm -rf
