"""Benchmark: the model variants' compiled simulation (issue 12), side by side.

* ``variants: unilateral road run vs paper``: the issue's road case
  (delta_p = 5 in, lam = 200 in, V0 = 2000 in/s; a load-independent tire, so
  that the motion stays in the domain: see `wheelshimmy.simulate`), 0.2 s,
  with contact = unilateral: its phase events (N = N_min, lift-off,
  touchdown, N = N_min) and the restarts at each, in each phase on that
  phase's own kernels.  Baseline: the paper's model on the same run, its
  validity domain unchecked (it flies on with N < 0), through its own
  compiled integrator.  Goal: at most 2x the paper's time (min_ratio 0.5).
* ``variants: friction shimmy vs paper``: V0 = 1000 in/s, T = 4 in (unstable),
  0.6 s from psi = 0.01 rad, lateral_force = friction against the paper's
  model on the same run (both within |psi| < 0.5 rad).  Goal as above.
* ``variants: warm import + first call (<name>)``: a fresh interpreter that
  imports wheelshimmy and simulates 0.05 s with the variant, with a warm
  numba cache (the warm-up run fills it); goal < 2 s.
* ``variants: regenerate --templates-only``: the wall time of rendering the
  templates for every variant (a subprocess into a temporary folder).  With
  ``BENCH_FULL_REGENERATE=1`` also the full ``make regenerate`` (SymPy
  derivation of every variant, minutes).

The rhs of every variant against ``sympy.lambdify`` is bench_rhs.py's.
"""
import os
import subprocess
import sys
import tempfile
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
ROAD = dict(delta_p=5.0, lam=200.0, V0=2000.0)
LOAD_FREE_TIRE = dict(C_v=0.0, C1v=0.0, C1vv=0.0, mu1v=0.0, K1v=0.0, CLv=0.0)


def _paper_unchecked(params, t_end, t_eval):
    """The paper variant's compiled integrator with the validity domain unchecked."""
    from wheelshimmy import models
    from wheelshimmy import simulate as sim

    model = models.get("paper")
    p, q = sim._vectors(params, model, check=False)
    x0 = sim.steady_rolling(params, 0.01)
    rtol, atol = sim._checked_tolerances(sim.DEFAULT_RTOL, sim.DEFAULT_ATOL)
    x_out, x_stop = np.empty((t_eval.size, 8)), np.empty(8)
    ev_t, ev_x, ev_which = np.empty(8), np.empty((8, 8)), np.empty(8, dtype=np.int64)
    counts = np.zeros(sim.N_COUNTS, dtype=np.int64)

    def run():
        status, *_ = model.module("integrators").radau5(
            p, q, x0, 0.0, t_end, t_eval, rtol, atol, 0.5, np.inf, 0.0, 10_000_000, x_out,
            x_stop, ev_t, ev_x, ev_which, counts)
        assert status == sim.SUCCESS, status
        return int(counts[sim.STEPS]), int(counts[sim.REJECTED])
    return run


def _road():
    from wheelshimmy import Parameters
    from wheelshimmy.simulate import simulate

    params = Parameters.paper().replace(**ROAD, **LOAD_FREE_TIRE)
    t_eval = np.linspace(0.0, 0.2, 201)
    facts = {}

    def ours():
        result = simulate(params, 0.2, t_eval=t_eval, model="unilateral")
        assert result.success, result.message
        facts.update(phases=len(result.phases), events=len(result.events),
                     steps=result.stats["steps"], rejected=result.stats["rejected"])

    paper = _paper_unchecked(params, 0.2, t_eval)

    def baseline():
        facts["paper_steps"] = paper()

    return {"name": "variants: unilateral road run vs paper", "ours": ours,
            "baseline": baseline, "repeat": 5, "min_ratio": 0.5,
            "note": lambda: (f"{facts['phases']} flight phases, {facts['events']} located "
                             f"events (each a restart), {facts['steps']} steps, "
                             f"{facts['rejected']} rejected (paper unchecked: "
                             f"{facts['paper_steps'][0]} steps, {facts['paper_steps'][1]} "
                             "rejected)")}


def _friction():
    from wheelshimmy import Parameters
    from wheelshimmy.simulate import simulate

    params = Parameters.paper().replace(V0=1000.0, T=4.0)
    t_eval = np.linspace(0.0, 0.6, 601)
    facts = {}

    def run(model):
        result = simulate(params, 0.6, t_eval=t_eval, model=model)
        assert result.success, result.message
        facts[model] = result.stats["steps"]

    return {"name": "variants: friction shimmy vs paper", "ours": lambda: run("friction"),
            "baseline": lambda: run("paper"), "repeat": 5, "min_ratio": 0.5,
            "note": lambda: f"steps: friction {facts['friction']}, paper {facts['paper']}"}


FIRST_CALL = ("from wheelshimmy import Parameters; from wheelshimmy.simulate import simulate; "
              "r = simulate(Parameters.paper(), 0.05, model={name!r}); r.all_outputs(); "
              "assert r.success, r.message")


def _first_call(name):
    code = FIRST_CALL.format(name=name)

    def run():
        subprocess.run([sys.executable, "-c", code], check=True, cwd=ROOT)

    return {"name": f"variants: warm import + first call ({name})", "ours": run,
            "baseline": None, "repeat": 3, "warmup": run, "max_s": 2.0,
            "note": "fresh interpreter, warm numba cache: import wheelshimmy, simulate 0.05 s"}


def _regenerate(full):
    def run():
        with tempfile.TemporaryDirectory() as out:
            args = [] if full else ["--templates-only"]
            subprocess.run([sys.executable, "-m", "derivation.regenerate", "--out", out, *args],
                           check=True, cwd=ROOT, capture_output=True,
                           env={**os.environ, "PYTHONHASHSEED": "0"})

    name = "variants: regenerate (full)" if full else "variants: regenerate --templates-only"
    return {"name": name, "ours": run, "baseline": None, "repeat": 1, "cold": True,
            "max_s": 240.0 if full else None,
            "note": "every registered variant, into a temporary folder"}


def benchmarks():
    from wheelshimmy import models

    cases = [_road(), _friction()] + [_first_call(name) for name in models.names()]
    cases.append(_regenerate(full=False))
    if os.environ.get("BENCH_FULL_REGENERATE") == "1":
        cases.append(_regenerate(full=True))
    return [{k: v for k, v in case.items() if v is not None or k == "baseline"}
            for case in cases]
