"""Benchmark: the generated right-hand side of Eq. 21 per call, for every
registered model variant (`wheelshimmy.models`), side by side.

ours:     `model.full_model.rhs(t, x, p, out)`, called from a Python loop
          (numba dispatch included).
baseline: what a SymPy user would do with the same derived expressions:
          `sympy.lambdify(..., cse=True)` of the explicit rows, the mass
          matrix and the forcing of `derivation.model.full_model(spec)`
          (built in the setup, not timed), then `numpy.linalg.solve` per call
          for the dynamic rows.  Timed on fewer calls, scaled to the same number.
The paper variant's note adds the per-call time of rhs inside a compiled
loop (no dispatch).
"""
import time

import numba
import numpy as np
import sympy as sp

from derivation import model, variants
from derivation.symbols import ALL_PARAMS, t, x
from wheelshimmy import Parameters, models
from wheelshimmy.generated import full_model

CALLS = 20000
BASELINE_CALLS = 2000
NJIT_CALLS = 200000


def lambdified_rhs(spec, fm_module):
    """rhs(t, x, p) from sympy.lambdify of the full model of the variant
    ``spec``, numpy solve per call.

    The 5 explicit rows, the 9 mass-matrix entries and the 3 forcing rows go
    to lambdify as one flat list, so that its CSE pass sees all of them
    (given nested outputs, e.g. [list, Matrix, list], SymPy 1.14's lambdify
    silently does no CSE at all and the call is ~800x slower: not a fair
    baseline)."""
    fm = model.full_model(spec)
    plain = {s: sp.Symbol(f"state_{i}", real=True) for i, s in enumerate(x)}
    by_name = {s.name: s for s in ALL_PARAMS}
    params = [by_name[name] for name in fm_module.PARAM_NAMES]
    exprs = [sp.sympify(e).xreplace(plain)
             for e in list(fm.explicit) + list(fm.mass_matrix) + list(fm.forcing)]
    f = sp.lambdify([t, [plain[s] for s in x], params], exprs, modules="numpy", cse=True)

    def rhs(time, state, p):
        values = np.array(f(time, state, p), dtype=float)
        return np.concatenate([values[:5], np.linalg.solve(values[5:14].reshape(3, 3),
                                                           values[14:])])
    return rhs


@numba.njit   # not cached: numba's cache would not notice a regenerated rhs
def _njit_loop(x, p, out, calls):
    total = 0.0
    for i in range(calls):
        full_model.rhs(1e-7 * i, x, p, out)
        total += out[5]
    return total


def benchmarks():
    specs = {spec.name: spec for spec in variants.REGISTERED}
    return [_benchmark(m, specs[m.name]) for m in models.list()]


def _benchmark(variant, spec):
    fm = variant.full_model
    params = Parameters.paper().replace(beta=0.01, e1=0.05, e2=0.02, e3=0.03, delta_p=0.1,
                                        K_psi=1.0e4)
    p = params.vector(fm.PARAM_NAMES)
    state = np.array([0.01, 0.002, 0.02, params.eta0, 0.3, 0.5, 0.1, -params.V0 / params.R_e])
    out = np.empty(8)
    baseline_rhs = lambdified_rhs(spec, fm)
    fm.rhs(0.0, state, p, out)
    agreement = np.abs(baseline_rhs(0.0, state, p) - out).max() / np.abs(out).max()
    if not agreement < 1e-10:
        raise AssertionError(f"{variant.name}: lambdify baseline and generated rhs disagree: "
                             f"{agreement:.1e}")
    rhs = fm.rhs

    def ours():
        for i in range(CALLS):
            rhs(1e-7 * i, state, p, out)

    def baseline():
        for i in range(BASELINE_CALLS):
            baseline_rhs(1e-7 * i, state, p)

    timings = {}
    paper = variant.name == models.DEFAULT

    def warmup():
        if paper:
            _njit_loop(state, p, out, 1)

    def note():
        text = (f"{CALLS} calls from Python (baseline {BASELINE_CALLS}, scaled); "
                f"agree to {agreement:.0e}")
        if paper:
            best = min(_timed_njit(state, p, out) for _ in range(3))
            timings["njit"] = best / NJIT_CALLS
            text += f"; in-njit rhs {timings['njit'] * 1e6:.2f} us/call"
        return text

    name = "rhs (Python loop) vs lambdify+solve"
    return dict(name=name if paper else f"{name} [{variant.name}]", ours=ours,
                baseline=baseline, repeat=5, scale=CALLS / BASELINE_CALLS, warmup=warmup,
                note=note, min_ratio=50.0)


def _timed_njit(state, p, out):
    start = time.perf_counter()
    _njit_loop(state, p, out, NJIT_CALLS)
    return time.perf_counter() - start
