"""Benchmark: Floquet maps against strong baselines (issue 15).

Two problems on the Fig. 9/15 plane V0 in [50, 3000] in/s x T in [0, 8] in,
grids 100 x 100 and 200 x 200, E_max (Eq. 31) of Eq. 24 with
N(t) = N0 + delta_N cos(omega t):

* "2ws": omega = 2 omega_s(V0, T) (the parametric resonance, omega_s of
  [B] at the mean load), delta_N = 0.1 N0;
* "imbalance": the unbalanced wheel, e1 = 0.25 in, omega = omega_c = V0/R_e
  and delta_N from `loads.normal_load` (Fig. 15).

Sides, each timed best of ``REPEAT`` in the same process, alternating:

* ours: ``floquet.floquet_points(..., kernel="switched")`` (the public
  call, rows built and load range checked inside the timing);
* RK4, global rule and RK4, per-point step doubling: ``bench/floquet_rk4.py``
  (compiled, ``prange``, generated ``reduced_model.matrix``);
* the project's Magnus kernel (``kernel="magnus"``, the figures' kernel).

Accuracy, every side, every point: |E_max - E_ref| against the reference
E_ref = Magnus at 8 times its a-priori step counts (which agrees with
RK4 and the switched kernel to ~1e-9; the note gives the worst point of
each side).  The note also gives per-speed fine step counts (median over
the trails) of ours and of the RK4 rule.
"""
from __future__ import annotations

import math

import numpy as np

V0_RANGE, T_RANGE = (50.0, 3000.0), (0.0, 8.0)
REPEAT = 3
SPEEDS = (50.0, 100.0, 200.0, 500.0, 1000.0, 2000.0, 3000.0)


def _grid(problem, size):
    from wheelshimmy import Parameters
    from wheelshimmy.linear import stability_map
    from wheelshimmy.loads import normal_load

    params = Parameters.paper()
    V0 = np.linspace(*V0_RANGE, size)
    T = np.linspace(*T_RANGE, size)
    VV, TT = np.meshgrid(V0, T)
    if problem == "2ws":
        omega = 2.0 * stability_map(params, V0, T)["omega_s"].values
        delta_N = np.full(VV.shape, 0.1 * params.N0)
    else:
        params = params.replace(e1=0.25, e2=0.0)
        loads = [normal_load(params.replace(V0=v), "imbalance") for v in V0]
        omega = np.broadcast_to([ld.omega for ld in loads], VV.shape).copy()
        delta_N = np.broadcast_to([ld.delta_N for ld in loads], VV.shape).copy()
    return params, V0, VV, TT, delta_N, omega


def _rows(params, VV, TT, delta_N, omega):
    from wheelshimmy.generated import reduced_model

    p = params.vector(reduced_model.PARAM_NAMES)
    rows = np.empty((VV.size, 5 + p.size))
    rows[:, 0], rows[:, 1], rows[:, 2] = VV.ravel(), TT.ravel(), params.N0
    rows[:, 3], rows[:, 4], rows[:, 5:] = delta_N.ravel(), omega.ravel(), p
    return rows


def _per_speed(V0, steps):
    columns = [int(np.argmin(np.abs(V0 - v))) for v in SPEEDS]
    return ", ".join(f"{V0[i]:.0f}: {int(np.median(steps[:, i]))}" for i in columns)


def _cases(problem, size):
    from floquet_rk4 import rk4_doubling_map, rk4_fixed_map, rk4_rule_map
    from wheelshimmy import floquet as fq

    params, V0, VV, TT, delta_N, omega = _grid(problem, size)
    rows = _rows(params, VV, TT, delta_N, omega)
    shape = VV.shape
    state = {}

    def ours():
        state["ours"] = fq.floquet_points(params, VV, TT, delta_N, omega, kernel="switched")

    def rule():
        state["rule"] = rk4_rule_map(rows)

    def doubling():
        state["doubling"] = rk4_doubling_map(rows)

    def magnus():
        state["magnus"] = fq.floquet_points(params, VV, TT, delta_N, omega)

    def reference():
        if "reference" not in state:
            steps = fq.floquet_points(params, VV, TT, delta_N, omega)[2]
            state["reference"] = fq.floquet_points(params, VV, TT, delta_N, omega,
                                                   n_steps=8 * steps)[0]
            rk4_at_8x = rk4_fixed_map(rows, 8 * steps.ravel()).reshape(shape)
            state["reference_check"] = float(np.abs(rk4_at_8x - state["reference"]).max())
        return state["reference"]

    def error(e):
        return float(np.abs(np.asarray(e).reshape(shape) - reference()).max())

    def warmup():
        small = (slice(0, 2), slice(0, None, max(1, size // 8)))
        fq.floquet_points(params, VV[small], TT[small], delta_N[small], omega[small],
                          kernel="switched")
        rk4_rule_map(rows[:4])
        rk4_doubling_map(rows[:4])
        rk4_fixed_map(rows[:4], np.full(4, 16))

    def head():
        e, _, steps = state["ours"]
        switched = fq.switched_points(params, VV[:, ::max(1, size // 20)],
                                      TT[:, ::max(1, size // 20)],
                                      delta_N[:, ::max(1, size // 20)],
                                      omega[:, ::max(1, size // 20)])
        shares = ", ".join(f"{name} {100 * float(np.mean(switched['method'] == name)):.0f} %"
                           for name in ("rk4", "exprk", "magnus"))
        return (f"{problem} {size}x{size}: ours (switched) |E - E_ref| <= {error(e):.1e} 1/s "
                f"(a-posteriori estimate <= {float(switched['estimate'].max()):.1e} on every "
                f"{max(1, size // 20)}th column; methods there {shares}), "
                f"{int(steps.sum())} fine steps; reference Magnus x8 steps (RK4 at those "
                f"counts within {state['reference_check']:.1e})")

    def note_rule():
        e, steps = state["rule"]
        return (head() + f"; RK4 rule |E - E_ref| <= {error(e):.1e}, {int(steps.sum())} steps; "
                f"steps per period by speed (median over T) ours {_per_speed(V0, state['ours'][2])}"
                f" | RK4 rule {_per_speed(V0, steps.reshape(shape))}")

    def note_doubling():
        e, steps = state["doubling"]
        finite = np.isfinite(e)
        return (head() + f"; RK4 doubling |E - E_ref| <= {error(np.where(finite, e, np.inf)):.1e}, "
                f"accepted runs {int(steps.sum())} steps (work 2x that, all runs), "
                f"by speed {_per_speed(V0, steps.reshape(shape))}")

    def note_magnus():
        e, liouville, steps = state["magnus"]
        return (head() + f"; Magnus kernel |E - E_ref| <= {error(e):.1e}, {int(steps.sum())} "
                f"steps, Liouville <= {float(liouville.max()):.1e}; by speed "
                f"{_per_speed(V0, steps)}")

    name = f"floquet {problem} {size}x{size}"
    return [dict(name=f"{name}: switched vs RK4 global rule", ours=ours, baseline=rule,
                 repeat=REPEAT, warmup=warmup, note=note_rule, min_ratio=2.0),
            dict(name=f"{name}: switched vs RK4 step doubling", ours=ours, baseline=doubling,
                 repeat=REPEAT, note=note_doubling, min_ratio=2.0),
            dict(name=f"{name}: switched vs Magnus kernel", ours=ours, baseline=magnus,
                 repeat=REPEAT, note=note_magnus)]


def benchmarks():
    cases = []
    for size in (100, 200):
        for problem in ("2ws", "imbalance"):
            cases += _cases(problem, size)
    return cases


if __name__ == "__main__":
    import sys
    from pathlib import Path

    sys.path.insert(0, str(Path(__file__).resolve().parent))
    from run import run_case, table

    only = sys.argv[1:]
    print(table([run_case(case) for case in benchmarks()
                 if not only or any(word in case["name"] for word in only)]))
