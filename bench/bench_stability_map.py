"""Benchmark: the Fig. 9 stability map on a 400 x 400 V0-T grid.

ours:     `wheelshimmy.linear.stability_map` (compiled, parallel kernel).
naive baseline: what a newcomer would write -- a Python double loop that
          builds [B] (Eq. 24) with the generated `reduced_model.matrix` at
          each point and takes numpy.linalg.eigvals, keeping the complex
          pair's real part E_r and imaginary part omega_s.
strong baseline: what a numba user would write -- one compiled loop fills
          an (N, 4, 4) array with [B] at all N = 160000 points, one call of
          ``np.linalg.eigvals`` on the stack (LAPACK geev per matrix, no
          Python per point), the pair of largest imaginary part picked with
          array operations.  Both baselines are checked against ours
          (max |difference| of E_r and omega_s, in the note).
Measured against the stacked eigvals (best of 5-7, shared 2-core machine):
18x with ours on 2 threads (issue 15, a quieter machine); 10.1x at load
average 8.8 (ours' two threads compete with the load) and 10.2x with one
thread on each side (NUMBA_NUM_THREADS=1) at load 9.8: the goal (10x) holds
with no margin under that load.
"""
import numba
import numpy as np

from wheelshimmy import Parameters
from wheelshimmy.generated import reduced_model
from wheelshimmy.linear import stability_map

PARAMS = Parameters.paper()
V0_GRID = np.linspace(50.0, 3000.0, 400)
T_GRID = np.linspace(0.0, 8.0, 400)


def ours():
    return stability_map(PARAMS, V0_GRID, T_GRID)


def baseline():
    p = PARAMS.vector(reduced_model.PARAM_NAMES)
    E_r = np.empty((T_GRID.size, V0_GRID.size))
    omega_s = np.empty_like(E_r)
    for j, T in enumerate(T_GRID):
        for i, V0 in enumerate(V0_GRID):
            B = np.empty((4, 4))
            reduced_model.matrix(V0, T, PARAMS.N0, p, B)
            z = np.linalg.eigvals(B)
            pair = z[np.argmax(z.imag)]
            E_r[j, i], omega_s[j, i] = pair.real, pair.imag
    return E_r, omega_s


@numba.njit(cache=True)
def _stack(V0_grid, T_grid, N0, p):
    """[B] at every grid point, (len(T) * len(V0), 4, 4), row-major over (T, V0)."""
    out = np.empty((T_grid.size * V0_grid.size, 4, 4))
    for j in range(T_grid.size):
        for i in range(V0_grid.size):
            reduced_model.matrix(V0_grid[i], T_grid[j], N0, p, out[j * V0_grid.size + i])
    return out


def stacked_eigvals():
    p = PARAMS.vector(reduced_model.PARAM_NAMES)
    z = np.linalg.eigvals(_stack(V0_GRID, T_GRID, PARAMS.N0, p))
    pair = np.take_along_axis(z, np.argmax(z.imag, axis=1)[:, None], axis=1)[:, 0]
    shape = (T_GRID.size, V0_GRID.size)
    return pair.real.reshape(shape), pair.imag.reshape(shape)


def _accuracy(baseline_fn):
    def note():
        ds = ours()
        E_r, omega_s = baseline_fn()
        return (f"400x400 grid; max |E_r ours - baseline| {np.abs(ds['E_r'].values - E_r).max():.1e} 1/s, "
                f"max |omega_s ours - baseline| {np.abs(ds['omega_s'].values - omega_s).max():.1e} rad/s "
                f"(both LAPACK in the baseline, roots of the characteristic polynomial in ours)")
    return note


def benchmarks():
    return [dict(name="stability_map", ours=ours, baseline=baseline, repeat=3,
                 note=_accuracy(baseline)),
            dict(name="stability_map vs stacked eigvals", ours=ours, baseline=stacked_eigvals,
                 repeat=5, min_ratio=10, note=_accuracy(stacked_eigvals))]


if __name__ == "__main__":
    import sys
    from pathlib import Path

    sys.path.insert(0, str(Path(__file__).resolve().parent))
    from run import run_case, table

    print(table([run_case(case) for case in benchmarks()]))
