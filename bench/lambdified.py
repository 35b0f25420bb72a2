"""The naive baselines' right-hand side: what a newcomer would write from
the SymPy model, shared by bench_simulation_sweep.py and
bench_simulation_cvode.py (built once per process: ~40 s of SymPy)."""
from __future__ import annotations

import functools

import numpy as np


@functools.cache
def lambdified_rhs():
    """``make(parameters) -> rhs(t, x)``: x' = f(t, x, p) from
    ``derivation.model.full_model()``, the explicit part, the mass matrix and
    the forcing lambdified (``cse=True``), the 3 x 3 mass matrix solved with
    ``numpy.linalg.solve`` at each call."""
    import sympy as sp

    from derivation import symbols
    from derivation.model import full_model

    model = full_model()
    states = sp.symbols(f"x0:{len(symbols.x)}")
    plain = dict(zip(symbols.x, states))
    exprs = [e.xreplace(plain) for e in (model.explicit, model.mass_matrix, model.forcing)]
    free = set().union(*(e.free_symbols for e in exprs)) - set(states) - {symbols.t}
    params = sorted(free, key=str)
    explicit, mass, forcing = (sp.lambdify((symbols.t, states, params), e, modules="numpy", cse=True)
                               for e in exprs)

    def make(parameters):
        p = [getattr(parameters, str(s)) for s in params]

        def rhs(t, x):
            head = np.asarray(explicit(t, x, p), dtype=float).ravel()
            M = np.asarray(mass(t, x, p), dtype=float)
            f = np.asarray(forcing(t, x, p), dtype=float).ravel()
            return np.concatenate([head, np.linalg.solve(M, f)])
        return rhs
    return make
