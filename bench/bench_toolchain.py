"""Benchmarks of the toolchain itself (no baseline; goals on our time):

* regenerate: `python -m derivation.regenerate --out TMPDIR` (PYTHONHASHSEED=0,
  as `make regenerate`), a fresh subprocess, wall time; goal < 240 s for
  every registered variant (issue 12; the 120 s of the paper model alone
  held until the variants came);
* first compile: a fresh subprocess with an empty NUMBA_CACHE_DIR that
  imports the derived modules of every variant of `wheelshimmy.generated`
  (`DERIVED_MODULES`) and calls each of their kernels once, i.e. compiles
  all of them (goal < 60 s);
* warm-cache import + first call: a fresh subprocess, numba cache warm, that
  imports `full_model` and calls `rhs` once (goal < 2 s); the wall time
  includes interpreter start-up, the note gives the in-process part.
"""
import json
import os
import subprocess
import sys
import tempfile
from pathlib import Path

from derivation import regenerate

ROOT = Path(__file__).resolve().parents[1]
DERIVED_MODULES = regenerate.MODULES
"""The derived modules of each variant: the first-compile benchmark calls
their kernels.  The rendered templates (integrators, floquet_kernels,
flows, forced_flow, linear_kernels) take other arguments and are compiled
by the analyses that call them."""

COMPILE_ALL = r"""
import importlib, inspect, json, pkgutil, re, sys, time
import numpy as np
DERIVED = %r
start = time.perf_counter()
import numba
import wheelshimmy.generated as package
times = {}
for info in sorted(pkgutil.walk_packages(package.__path__, package.__name__ + "."),
                   key=lambda m: m.name):
    if info.ispkg or info.name.rpartition(".")[2] not in DERIVED:
        continue
    module = importlib.import_module(info.name)
    for name, kernel in sorted(vars(module).items()):
        if not isinstance(kernel, numba.core.registry.CPUDispatcher):
            continue
        source = inspect.getsource(kernel.py_func)
        args = []
        for arg in inspect.signature(kernel.py_func).parameters:
            if arg == "out":
                index = re.findall(r"\bout\[(\d+)(?:, (\d+))?\]", source)
                if not index:    # a phase dispatcher: the shape of its phases' kernel
                    phase = getattr(module, "PHASE_NAMES", ("",))[0]
                    index = re.findall(r"\bout\[(\d+)(?:, (\d+))?\]", inspect.getsource(
                        getattr(module, f"{name}_{phase}").py_func))
                rows = 1 + max(int(i) for i, _ in index)
                cols = [int(j) for _, j in index if j]
                args.append(np.zeros((rows, 1 + max(cols)) if cols else rows))
            elif arg in ("x", "p"):
                names = getattr(module, {"x": "STATE_NAMES", "p": "PARAM_NAMES"}[arg])
                args.append(np.ones(len(names)))
            else:
                args.append(1.0)
        begin = time.perf_counter()
        kernel(*args)
        times[f"{info.name.removeprefix(package.__name__ + '.')}.{name}"] = time.perf_counter() - begin
print(json.dumps({"total": time.perf_counter() - start, "kernels": times}))
""" % (DERIVED_MODULES,)

FIRST_CALL = r"""
import json, time
start = time.perf_counter()
import numpy as np
from wheelshimmy import Parameters
from wheelshimmy.generated import full_model
P = Parameters.paper()
out = np.empty(8)
full_model.rhs(0.0, np.array([0, 0, 0, P.eta0, 0, 0, 0, -P.V0 / P.R_e]),
               P.vector(full_model.PARAM_NAMES), out)
print(json.dumps({"total": time.perf_counter() - start}))
"""


def _python(code, env=None, timeout=900):
    done = subprocess.run([sys.executable, "-c", code], cwd=ROOT, capture_output=True,
                          text=True, env={**os.environ, **(env or {})}, timeout=timeout)
    if done.returncode:
        raise RuntimeError(done.stderr.strip().splitlines()[-1] if done.stderr else "failed")
    return json.loads(done.stdout.strip().splitlines()[-1])


def benchmarks():
    seen = {}

    def regenerate():
        with tempfile.TemporaryDirectory() as out:
            done = subprocess.run([sys.executable, "-m", "derivation.regenerate", "--out", out],
                                  cwd=ROOT, capture_output=True, text=True, timeout=900,
                                  env={**os.environ, "PYTHONHASHSEED": "0"})
            if done.returncode:
                raise RuntimeError(done.stderr.strip().splitlines()[-1])
            seen["regenerate"] = done.stdout.strip().splitlines()[-1]

    def first_compile():
        with tempfile.TemporaryDirectory() as cache:
            seen["compile"] = _python(COMPILE_ALL, {"NUMBA_CACHE_DIR": cache})

    def first_call():
        seen.setdefault("call", []).append(_python(FIRST_CALL)["total"])

    def compile_note():
        kernels = seen["compile"]["kernels"]
        slowest = sorted(kernels.items(), key=lambda kv: -kv[1])[:3]
        return (f"{len(kernels)} kernels, in-process {seen['compile']['total']:.1f} s; slowest "
                + ", ".join(f"{k} {v:.1f} s" for k, v in slowest))

    return [
        dict(name="regenerate", ours=regenerate, baseline=None, repeat=1, cold=True,
             max_s=240.0, note=lambda: f"derivation.regenerate says: {seen['regenerate']}"),
        dict(name="first compile of all generated kernels", ours=first_compile, baseline=None,
             repeat=1, cold=True, max_s=60.0, note=compile_note),
        dict(name="warm-cache import + first rhs call", ours=first_call, baseline=None,
             repeat=3, max_s=2.0,
             note=lambda: (f"fresh subprocess wall time; in-process import + call "
                           f"{min(seen['call']):.2f} s")),
    ]
