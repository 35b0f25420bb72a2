"""Benchmark: a 200 x 200 Floquet map of the unbalanced wheel (Fig. 15).

The problem: Eq. 24 with N(t) = N0 + delta_N cos(omega t), omega = omega_c =
V0/R_e, delta_N of the paper's unbalanced wheel (e1 = 0.25 in, from
`loads.normal_load`), E_max (Eq. 31) at every point of V0 in [50, 3000] in/s
x T in [0, 8] in (the Fig. 9/15 plane), E_max to ~1e-6 1/s.

* ours: `wheelshimmy.floquet.floquet_map` -- 4th-order Gauss-Magnus steps
  with the generated matrix inside a compiled A, points in ``prange``
  (a-priori step count, Liouville check on every point).
* baseline: what a SciPy user would write: per point,
  ``scipy.integrate.solve_ivp(method="DOP853", rtol=1e-10, atol=1e-12)`` on the
  16-state variational system W' = B(t) W, W(0) = I, over one period, with
  the generated ``reduced_model.matrix`` (compiled) for B(t) and
  E_max = ln(max |eig W(P)|) / P.  Timed on 200 points, one in every speed
  column of the grid (the trail cycling through the rows), and scaled by
  40000 / 200.  The speed sets the cost -- DOP853 is held to steps
  h |lambda_f| < ~4 by the stiff tire mode, lambda_f ~ -1/C1 ~ -2e4 1/s at
  50 in/s, over periods up to 1.6 s: 0.5 s per point at 50 in/s, 5 ms at
  2000 in/s -- so every column must be in the sample; the trail hardly
  matters.

The note also reports how close the kernel comes to the bound set by its
own operation count: the floating-point operations it executes (Magnus
steps by ``floquet.magnus_step_flops`` with each step's actual number of
squarings, plus the generated-matrix evaluations of the steps, the
Liouville quadrature, the balancing and the step rule, counted from the
generated source), divided by the time, against the machine's scalar
peak (2 FMA ports x 2 flops x clock x cores).
"""
from __future__ import annotations

import ast
import inspect
import math
import os
import time

import numpy as np

V0_RANGE, T_RANGE, POINTS = (50.0, 3000.0), (0.0, 8.0), 200
ROW_STRIDE = 37
"""The baseline's point in speed column i is in trail row (37 i) mod 200."""


def _matrix_flops() -> int:
    """+, -, *, / and unary minus in one generated ``reduced_model.matrix``
    call (``x**2`` counts as one multiplication; cos/sin of nu as one each)."""
    from wheelshimmy.generated import reduced_model

    tree = ast.parse(inspect.getsource(reduced_model.matrix.py_func))
    count = 0
    for node in ast.walk(tree):
        if isinstance(node, ast.BinOp):
            count += 1
        elif isinstance(node, ast.UnaryOp) and isinstance(node.op, ast.USub):
            count += 1
        elif isinstance(node, ast.Call):
            count += 1
    return count + 2                        # N(t) = N0 + delta_N cos(omega t): cos, * , +


def _problem():
    from wheelshimmy import Parameters
    from wheelshimmy.loads import normal_load

    params = Parameters.paper()
    wheel = params.replace(e1=0.25, e2=0.0)
    V0 = np.linspace(*V0_RANGE, POINTS)
    T = np.linspace(*T_RANGE, POINTS)
    loads = [normal_load(wheel.replace(V0=v), "imbalance") for v in V0]
    delta_N = np.broadcast_to([load.delta_N for load in loads], (T.size, V0.size))
    omega = np.broadcast_to([load.omega for load in loads], (T.size, V0.size))
    return wheel, V0, T, np.ascontiguousarray(delta_N), np.ascontiguousarray(omega)


def _baseline_point(p, V0, T, N0, delta_N, omega):
    from scipy.integrate import solve_ivp

    from wheelshimmy.generated import reduced_model

    B = np.empty((4, 4))

    def rhs(t, y):
        reduced_model.matrix(V0, T, N0 + delta_N * math.cos(omega * t), p, B)
        return (B @ y.reshape(4, 4)).ravel()

    period = 2.0 * math.pi / omega
    sol = solve_ivp(rhs, (0.0, period), np.eye(4).ravel(), method="DOP853",
                    rtol=1e-10, atol=1e-12)
    W = sol.y[:, -1].reshape(4, 4)
    return math.log(np.max(np.abs(np.linalg.eigvals(W)))) / period


def _kernel_flops(wheel, V0, T, delta_N, omega, n_steps):
    """Operations the compiled kernel executes at one point (see the module docstring)."""
    from wheelshimmy import models
    from wheelshimmy.generated import reduced_model
    from wheelshimmy.numerics import magnus

    kernels = models.get().module("floquet_kernels")
    a = _matrix_flops()
    p = wheel.vector(reduced_model.PARAM_NAMES)
    row = np.concatenate(([V0, T, wheel.N0, delta_N, omega], p))
    period = 2.0 * math.pi / omega

    def A(t):
        out = np.empty((4, 4))
        kernels.shimmy_matrix(t, row, out)
        return out

    ratio = magnus.balance(np.array([A(k * period / 8) for k in range(8)]))
    h = period / n_steps
    c1, c2, weight = magnus.GAUSS_C1, magnus.GAUSS_C2, magnus._COMMUTATOR_WEIGHT
    flops = 0
    for k in range(n_steps):
        a1, a2 = A((k + c1) * h), A((k + c2) * h)
        omega_k = ratio * (0.5 * h * (a1 + a2) + weight * h * h * (a2 @ a1 - a1 @ a2))
        degree, squarings = magnus.expm_degree(omega_k)
        flops += magnus.magnus_step_flops(4, squarings, degree) + 2 * a
    # Liouville quadrature: trapezoid nodes 64, 128, ... until two estimates agree
    m, total = 64, sum(np.trace(A(j * period / 64)) for j in range(64))
    estimate, nodes = total * period / m, 64
    while m < 1 << 16:
        total += sum(np.trace(A((2 * j + 1) * period / (2 * m))) for j in range(m))
        nodes += m
        m *= 2
        refined = total * period / m
        if abs(refined - estimate) <= 1e-13 * max(abs(refined), 1.0):
            break
        estimate = refined
    flops += nodes * (a + 4)
    flops += 16 * a                          # balancing (8) and step rule (8) samples
    return flops


def _scalar_peak() -> float:
    """flop/s: 2 FMA ports x 2 flops per FMA x clock x cores (scalar double code)."""
    mhz = 0.0
    try:
        for line in open("/proc/cpuinfo"):
            if line.startswith("cpu MHz"):
                mhz = max(mhz, float(line.split(":")[1]))
    except OSError:
        pass
    return 4.0 * (mhz or 2600.0) * 1e6 * (os.cpu_count() or 1)


def benchmarks():
    from wheelshimmy import floquet as fq
    from wheelshimmy.generated import reduced_model

    wheel, V0, T, delta_N, omega = _problem()
    p = wheel.vector(reduced_model.PARAM_NAMES)
    sub = [((ROW_STRIDE * i) % T.size, i) for i in range(V0.size)]
    state = {}

    def warmup():
        fq.floquet_map(wheel, V0[::50], T[:2], delta_N[:2, ::50], omega[:2, ::50])

    def ours():
        start = time.perf_counter()
        state["map"] = fq.floquet_map(wheel, V0, T, delta_N, omega)
        state["elapsed"] = min(state.get("elapsed", math.inf), time.perf_counter() - start)

    def baseline():
        state["baseline"] = [_baseline_point(p, V0[i], T[j], wheel.N0, delta_N[j, i], omega[j, i])
                             for j, i in sub]

    def note():
        ds = state["map"]
        e_map = np.array([ds["E_max"].values[j, i] for j, i in sub])
        difference = np.abs(e_map - np.array(state["baseline"]))
        steps = ds["n_steps"].values
        sample = [(j, i) for j in range(0, T.size, 40) for i in range(5, V0.size, 10)]
        flops_sample = np.mean([_kernel_flops(wheel, V0[i], T[j], delta_N[j, i], omega[j, i],
                                              int(steps[j, i])) for j, i in sample])
        steps_sample = np.mean([steps[j, i] for j, i in sample])
        flops = flops_sample / steps_sample * steps.sum()
        elapsed = state["elapsed"]
        rate = flops / elapsed
        return (f"200x200 map, {int(steps.sum())} Magnus steps ({steps.mean():.0f}/point), max "
                f"Liouville error {float(ds['liouville_error'].max()):.1e}; baseline solve_ivp DOP853 "
                f"rtol 1e-10 on W' = B W, {len(sub)} points, scaled x{V0.size * T.size / len(sub):g}; "
                f"|E_max ours - baseline| <= {difference.max():.1e} 1/s; kernel {flops / 1e9:.2f} Gflop "
                f"(Magnus step {fq.magnus_step_flops(4, 0, 7)}-{fq.magnus_step_flops(4, 0)} + 112 s flops, matrix "
                f"{_matrix_flops()} flops) in {elapsed:.2f} s = {rate / 1e9:.2f} Gflop/s, "
                f"{100 * rate / _scalar_peak():.0f} % of the scalar peak "
                f"{_scalar_peak() / 1e9:.1f} Gflop/s (bound {flops / _scalar_peak():.2f} s)")

    return [dict(name="floquet_map", ours=ours, baseline=baseline, repeat=1,
                 scale=V0.size * T.size / len(sub), warmup=warmup, note=note, min_ratio=100)]


if __name__ == "__main__":
    for case in benchmarks():
        case["warmup"]()
        times = {}
        for side in ("ours", "baseline"):
            start = time.perf_counter()
            case[side]()
            times[side] = time.perf_counter() - start
        print(f"{case['name']}: ours {times['ours']:.3f} s, baseline {times['baseline']:.3f} s "
              f"x {case['scale']:g} = {times['baseline'] * case['scale']:.1f} s, ratio "
              f"{times['baseline'] * case['scale'] / times['ours']:.0f}")
        print(case["note"]())
