"""Benchmark: a 200-point branch of the full model's shimmy cycles
(friction-limited variant, reference gear at T = 4 in, in V0 from the
subcritical Hopf point at 2345 in/s, past the fold at 2469.6 in/s and back
along the stable branch), against what a user would otherwise do:
simulate to steady state at each speed.

ours:     `hopf.cycle_branch` with the compiled flow (Radau IIA on the
          6-state rolling system and its variational equation, rtol 1e-10):
          200 points with multipliers, fold / period-doubling / torus
          detection and the amplitudes (warm: kernels loaded from the cache).
baseline: at the branch's stable cycles (the unstable ones cannot be reached
          by simulation at all), the free 8-state model integrated by the same
          compiled Radau IIA (`hopf.long_simulation`, rtol 1e-9) from a small
          disturbance of straight rolling (psi = 0.3 rad offset: rolling is
          stable in the bistable range, so the start must be beyond the
          unstable cycle) in pieces of 4 s, until the amplitude over the last
          10 periods of a piece has converged to 0.05 % by the geometric
          estimate of the remaining change (d_k r / (1 - r), r = d_k / d_(k-1)
          the ratio of the last two changes; 0.1 % accuracy with margin); timed on 10 stable
          points spread evenly along the branch and scaled to 200 points
          (``scale``).  The note gives
          both sides' accuracy: the worst relative difference of the
          simulated steady amplitudes from the branch's, and the branch's
          worst trivial-multiplier error.
Goal (issue 13): ours < 30 s, baseline / ours >= 10.
"""
import numpy as np

from wheelshimmy import Parameters, hopf, models

MODEL = models.get("friction")
PARAMS = Parameters.paper().replace(V0=1000.0, T=4.0)
POINTS = 200
SAMPLES = 10
"""Stable points the baseline is timed at (evenly spread; scaled to POINTS)."""
_state = {}


def _hopf():
    if "hopf" not in _state:
        _state["hopf"] = hopf.hopf_points(PARAMS, "V0", np.linspace(50.0, 3000.0, 60), MODEL)[1]
    return _state["hopf"]


def ours():
    h = _hopf()
    flow = h.system.flow(rtol=1e-10)
    branch = hopf.cycle_branch(h, max_points=POINTS, flow=flow, rtol=1e-10, ds=0.03, ds_max=0.03,
                               max_amplitude=0.9)
    _state["branch"] = branch
    return branch


def _steady_amplitude(V0):
    rs = _hopf().system
    s = np.array([V0 / rs.scale[0]])
    u = hopf.steady_rolling(rs.parameters(s), MODEL)
    psi = rs.states.index("psi")
    u[psi] += 0.3
    history, t_total = [], 0.0
    x0 = rs.full_state(u, s)
    while t_total < 400.0:
        t, x = _piece(rs, s, x0, 4.0)
        t_total += 4.0
        history.append(hopf.oscillation(t, x[:, 2], 10)[0])
        x0 = x[-1]
        if len(history) >= 3:
            d1, d2 = abs(history[-2] - history[-3]), abs(history[-1] - history[-2])
            rate = d2 / d1 if d1 > 0 else 0.0
            if rate < 1 and d2 * rate / (1 - rate) < 5e-4 * history[-1]:
                return history[-1]
    raise RuntimeError(f"no steady state at V0 = {V0} in 400 s")


def _piece(rs, s, x0, t_end, dt=2e-4):
    from wheelshimmy.numerics import radau

    flows = MODEL.module("flows")
    p = rs._at(s)[1]
    t = np.arange(0.0, t_end + 0.5 * dt, dt)
    x = np.empty((len(t), 8))
    counts = np.zeros(radau.N_COUNTS, dtype=np.int64)
    status = flows.full_states(p, x0, t, 1e-9, 1e-11, 10_000_000, x, counts)
    assert status == radau.SUCCESS, status
    return t, x


def _sample():
    branch = _state.get("branch") or ours()
    stable = np.flatnonzero(branch.stable & (branch.label == ""))
    pick = stable[np.unique(np.linspace(0, len(stable) - 1, SAMPLES).round().astype(int))]
    return branch, pick


def baseline():
    branch, pick = _sample()
    return [_steady_amplitude(v) for v in branch.parameter[pick]]


def note():
    branch, pick = _sample()
    sim = np.array(baseline())
    err = np.abs(sim / branch.amplitude[pick] - 1).max()
    ordinary = branch.label == ""
    return (f"{len(branch.parameter)} points, V0 {branch.parameter.min():.1f}-"
            f"{branch.parameter.max():.1f} in/s, max |psi| up to {branch.amplitude.max():.3f} "
            f"rad; {branch.stable.sum()} stable; special: "
            f"{', '.join(f'{sp.kind} {sp.parameter:.4f}' for sp in branch.special) or 'none'}; "
            f"baseline timed at {len(pick)} stable points, scaled x{POINTS / len(pick):.1f}; "
            f"simulated steady amplitudes vs branch: worst {err:.1e} relative; "
            f"branch trivial-multiplier error <= {branch.trivial_error[ordinary].max():.1e}; "
            f"stop: {branch.stop_reason}")


def benchmarks():
    return [dict(name="cycle branch (friction, 200 points) vs simulation to steady state",
                 ours=ours, baseline=baseline, repeat=1, scale=POINTS / SAMPLES, note=note,
                 max_s=30.0, min_ratio=10.0)]


if __name__ == "__main__":
    import time

    t0 = time.perf_counter()
    ours()
    t1 = time.perf_counter()
    print(f"branch {t1 - t0:.1f} s", flush=True)
    b = baseline()
    t2 = time.perf_counter()
    print(f"branch {t1 - t0:.1f} s; baseline {t2 - t1:.1f} s at {len(b)} points, "
          f"scaled to {POINTS}: {(t2 - t1) * POINTS / len(b):.1f} s; ratio "
          f"{(t2 - t1) * POINTS / len(b) / (t1 - t0):.2f}")
    print(note())
