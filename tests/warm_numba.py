"""Compile the numba kernels of every model variant once, before the test run
(``make test`` runs it ahead of pytest).

The kernels are ``cache=True``: compiled on first use and stored next to
their module in ``__pycache__``.  On a fresh clone the cache is empty, and
the two pytest-xdist workers (``-n 2 --dist loadfile``) each compile the
same kernels of the four variants, because most test files use several
variants and every worker meets every variant.  Here each variant is
compiled in its own process, two at a time (the CI machine's two cores),
through the public entry points the tests call, so that the workers load
the kernels from the disk cache instead.  The calls are tiny (a few
milliseconds of model time); nothing is checked here, the tests check.  A
kernel this misses (or a call that fails: one line on stderr) is compiled by
the tests as before: the warm-up changes only when compilation happens,
never what is tested.
"""
import sys
import time
from concurrent.futures import ProcessPoolExecutor

import numpy as np


def warm(name: str) -> str:
    """Compile the kernels of variant ``name``; one line with the CPU time each took (s)."""
    from wheelshimmy import Parameters, floquet, forced_cycles, linear, models, simulate
    model = models.get(name)
    params = Parameters.paper().replace(model=name)
    times = []

    def step(label, call):
        start = time.process_time()
        try:
            call()
        except Exception as error:  # noqa: BLE001  (the tests then compile it, and check it)
            print(f"warm_numba: {name} {label} not warmed: {error}", file=sys.stderr, flush=True)
        times.append(f"{label} {time.process_time() - start:.0f}")

    fm, rm = model.full_model, model.reduced_model
    p = params.vector(fm.PARAM_NAMES)
    x = simulate.steady_rolling(params, 0.01)

    def full_model():
        for kernel, size in ((fm.mass_matrix, (8, 8)), (fm.forcing, 8), (fm.rhs, 8),
                             (fm.jacobian, (8, 8)), (fm.outputs, len(fm.OUTPUT_NAMES))):
            kernel(0.0, x, p, np.empty(size))
        if fm.EVENT_NAMES:
            fm.event(0.0, x, p, np.empty(len(fm.EVENT_NAMES)))

    def reduced_model():
        q = params.vector(rm.PARAM_NAMES)
        rm.matrix(params.V0, params.T, params.N0, q, np.empty((4, 4)))
        rm.matrix_undropped(params.V0, params.T, params.N0, q, np.empty((4, 4)))
        linear.shimmy_mode(params, params.V0, params.T, model=model)

    step("full_model", full_model)
    step("reduced_model", reduced_model)
    step("linear_kernels", lambda: linear.stability_map(params, np.array([500.0, 1000.0]),
                                                        np.array([2.0, 4.0]), model=model))
    step("integrators", lambda: simulate.simulate(params, 0.01, model=model))
    step("floquet_kernels", lambda: floquet.floquet_points(
        params, np.array([1000.0]), np.array([4.0]), np.array([100.0]),
        np.array([1000.0 / params.R_e]), model=model))
    # off resonance and where steady rolling is stable (test_forced_cycles' point)
    step("forced_flow", lambda: forced_cycles.forced_response(
        params.replace(T=8.0, V0=800.0, beta=1e-4), model))
    return f"{name}: " + ", ".join(times)


def main() -> int:
    from wheelshimmy import models
    start = time.perf_counter()
    with ProcessPoolExecutor(max_workers=2) as pool:
        for line in pool.map(warm, models.names()):
            print(f"warm_numba: {line} s of CPU", flush=True)
    print(f"warm_numba: {time.perf_counter() - start:.0f} s wall", flush=True)
    return 0


if __name__ == "__main__":
    sys.exit(main())
