"""Benchmark: the Fig. 10 sweep of full-model simulations (3 trails x 40
speeds, each run until the start-up transient has decayed to 1e-6).

* ours: `wheelshimmy.forced.wobble_sweep` -- the compiled Radau IIA
  integrator of `wheelshimmy.simulate` on the generated numba kernels,
  batched over the sweep points with ``prange``.
* baseline: the same runs (same parameters, end times, output windows,
  rtol = 1e-8, atol = 1e-10) with ``scipy.integrate.solve_ivp`` on a
  right-hand side made with ``sympy.lambdify`` (``cse=True``) from
  ``derivation.model.full_model()``: the explicit part, the mass matrix and
  the forcing, with ``numpy.linalg.solve`` of the 3x3 mass matrix at every
  call.  Method LSODA: at these tolerances it was the fastest of SciPy's
  stiff solvers on this problem (BDF 1.6x and Radau 4.4x slower on a 1 s
  run), so the baseline is the best a SciPy user would get.
* The baseline is timed on every 5th run of the sweep (24 runs spread over
  the three trails and the speed range) and scaled to the whole sweep by the
  ratio of simulated time (whole sweep / subsample): ``scale``.

Setup (building and lambdifying the SymPy model, ~40 s; compiling or
loading the numba kernels) happens in `benchmarks`, outside the timings.
"""
from __future__ import annotations

import numpy as np

from lambdified import lambdified_rhs

SUBSAMPLE = 5
"""The baseline runs every SUBSAMPLE-th point of the sweep."""


def benchmarks():
    from scipy.integrate import solve_ivp

    from wheelshimmy import Parameters
    from wheelshimmy import forced
    from wheelshimmy import simulate as sim

    params = Parameters.paper()
    speeds = np.linspace(*forced.V0_RANGE, forced.SIMULATED_SPEEDS)
    runs = [forced._plan(params, V0, T, forced.DEFAULT_BETA) for T in forced.TRAILS for V0 in speeds]
    subsample = runs[SUBSAMPLE // 2::SUBSAMPLE]
    scale = sum(run.t_end for run in runs) / sum(run.t_end for run in subsample)
    make_rhs = lambdified_rhs()
    rhs = [make_rhs(run.params) for run in subsample]

    def warmup():
        """Compile or load the numba kernels (a two-speed sweep)."""
        forced.wobble_sweep(params, speeds=speeds[:2], progress=False)

    state = {}
    picked = np.arange(len(runs))[SUBSAMPLE // 2::SUBSAMPLE]

    def ours():
        state["ours"] = forced.wobble_sweep(params, progress=False).simulated.ravel()
        return state["ours"]

    def reference():
        """|psi_ss| / beta of the subsample by the compiled integrator at rtol 1e-12."""
        results = sim.simulate_batch([run.params for run in subsample],
                                     [run.t_end for run in subsample],
                                     np.array([sim.steady_rolling(run.params) for run in subsample]),
                                     t_eval=np.array([run.t_eval for run in subsample]),
                                     rtol=1e-12, atol=1e-14)
        return np.array([forced._steady_amplitude(r) / r.params.beta for r in results])

    def accuracy():
        ref = reference()
        ours_err = np.abs(state["ours"][picked] / ref - 1).max()
        base_err = np.abs(state["baseline"] / ref - 1).max()
        return (f"; |psi_ss| relative error on the {len(subsample)} runs against the compiled "
                f"integrator at rtol 1e-12: ours {ours_err:.1e}, baseline {base_err:.1e}")

    def baseline():
        amplitudes = []
        for run, fun in zip(subsample, rhs):
            sol = solve_ivp(fun, (0.0, run.t_end), sim.steady_rolling(run.params), method="LSODA",
                            t_eval=run.t_eval, rtol=sim.DEFAULT_RTOL, atol=sim.DEFAULT_ATOL)
            result = sim.SimulationResult(t=sol.t, x=sol.y.T, params=run.params, status=sol.status,
                                          message=sol.message, t_end=run.t_end, stats={})
            amplitudes.append(forced._steady_amplitude(result) / run.params.beta)
        state["baseline"] = np.array(amplitudes)
        return state["baseline"]

    simulated = sum(run.t_end for run in runs)
    return [dict(name="simulation_sweep", ours=ours, baseline=baseline, repeat=1, scale=scale,
                 warmup=warmup, min_ratio=20.0,
                 note=lambda: (f"Fig. 10 sweep: {len(runs)} full-model runs, {simulated:.0f} s simulated, "
                       f"rtol {sim.DEFAULT_RTOL:g}, atol {sim.DEFAULT_ATOL:g}; ours compiled "
                       f"Radau IIA (prange); baseline solve_ivp(LSODA) + sympy.lambdify rhs, timed "
                       f"on {len(subsample)} of the runs, scaled by simulated time x{scale:.3f}" + accuracy()))]
