"""Benchmark: the Fig. 9 stability map on a 400 x 400 V0-T grid.

ours:     `wheelshimmy.linear.stability_map` (compiled, parallel kernel).
baseline: what a user would write without it -- a Python double loop that
          builds [B] (Eq. 24) with the generated `reduced_model.matrix` at
          each point and takes numpy.linalg.eigvals, keeping the complex
          pair's real part E_r and imaginary part omega_s.
"""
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


def benchmarks():
    return [dict(name="stability_map", ours=ours, baseline=baseline, repeat=3)]


if __name__ == "__main__":
    import time

    for case in benchmarks():
        times = {}
        for side in ("ours", "baseline"):
            best = float("inf")
            for _ in range(case["repeat"]):
                start = time.perf_counter()
                case[side]()
                best = min(best, time.perf_counter() - start)
            times[side] = best
        print(f"{case['name']}: ours {times['ours']:.4f} s, baseline {times['baseline']:.3f} s, "
              f"ratio {times['baseline'] / times['ours']:.1f}")
    ds = ours()
    E_r, omega_s = baseline()
    print("max |difference|:", float(np.abs(ds['E_r'].values - E_r).max()),
          float(np.abs(ds['omega_s'].values - omega_s).max()))
