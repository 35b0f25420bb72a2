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
Both records time each side once, after a warm-up that loads the compiled
kernels (``cold``, ``warmup``: the branch is too long to run twice).

strong baseline (issue 15, item 3; ``bench/cycles_shooting.py``): what a
numerics-savvy SciPy user would write for the same branch -- single
shooting with ``solve_ivp(DOP853, rtol = atol = 1e-10)`` on the generated
compiled rhs and Jacobian extended by the variational equations in one numba
kernel, the phase condition, Newton with the exact Jacobian, pseudo-arclength
in V0 with ours' scaling, step and step rule; the same number of cycles
(200), with multipliers and amplitudes, timed on the whole branch (no
``scale``).  Its module docstring says why single shooting and not
``solve_bvp``, and why not AUTO-07p.  Measured on single cycles of the branch
(one period with the 48-state variational system, rtol 1e-10, loaded 2-core
machine): DOP853 0.13-0.33 s, LSODA 0.06-0.20 s but with a 3-5x larger
trivial-multiplier error (equal accuracy needs rtol 1e-11: 0.12-0.29 s),
BDF 1.4-1.9 s and Radau 3.5-5.8 s (block-diagonal Jacobian given; their
Python-level Newton on 48 states).  The note compares the two branches:
the baseline's V0 and period against ours' interpolated at the baseline's
amplitude (a cubic spline in the amplitude, which grows monotonically along
the branch; the note gives the spline's own error, measured from every
other point of ours' branch), the folds (ours located by Brent's method;
the baseline's from the extremes of its own spline of V0 over the
amplitude), and both sides' worst trivial-multiplier error and the
baseline's worst shooting residual.  A second record runs the baseline at
equal accuracy: the loosest rtol of ``RTOL_SCAN`` whose worst
trivial-multiplier error is at most ours' (the scan is setup, not timed).
The baseline does not check the
validity domain (ours cuts the branch where the load cycle leaves it).
Measured (the full make bench of 2026-12-22, quiet 2-core AMD EPYC): ours
22.9 s; the shooting baseline 19.5 s at equal tolerance (ours 0.85x; 600
integrations, 3 Newton iterations per point) with a trivial-multiplier
error up to 1.0e-6 against ours' 6.4e-8 (at the lower fold; medians 8e-10
and 2e-10), and 30.2-31.2 s at equal accuracy (rtol 1e-12, worst 5.8e-9;
ours 1.35-1.42x in two runs); at equal amplitude the branches agree to 1.6e-5 in/s in V0 and
1.4e-8 in the period, the folds (2469.5882 and 1718.2919 in/s) to the
printed digits.  (An earlier run on a loaded machine: ours 85 s, the
baseline 136 s at equal tolerance.)
"""
import numpy as np
from scipy.interpolate import CubicSpline

import cycles_shooting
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
    _state["simulated"] = [_steady_amplitude(v) for v in branch.parameter[pick]]
    return _state["simulated"]


def note():
    branch, pick = _sample()
    sim = np.array(_state.get("simulated") or baseline())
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


def shooting():
    _state["shooting"] = cycles_shooting.branch(_hopf(), PARAMS, POINTS)
    _state["shooting_rtol"] = 1e-10
    return _state["shooting"]


RTOL_SCAN = (1e-11, 1e-12, 1e-13)
"""The baseline's tolerances tried for equal accuracy (loosest first)."""


def _ours_trivial_error():
    branch = _state.get("branch") or ours()
    return float(branch.trivial_error[branch.label == ""].max())


def matched_warmup():
    """The loosest rtol of ``RTOL_SCAN`` at which the baseline's worst
    trivial-multiplier error is at most ours' (setup, not timed)."""
    shooting_warmup()
    target = _ours_trivial_error()
    for rtol in RTOL_SCAN:
        scan = cycles_shooting.branch(_hopf(), PARAMS, POINTS, rtol=rtol)
        if scan.trivial_error.max() <= target:
            _state["matched_rtol"] = rtol
            return
    raise RuntimeError(f"the shooting baseline reaches ours' trivial-multiplier error {target:.2g} "
                       f"at no rtol in {RTOL_SCAN}")


def shooting_matched():
    _state["shooting"] = cycles_shooting.branch(_hopf(), PARAMS, POINTS,
                                                rtol=_state["matched_rtol"])
    _state["shooting_rtol"] = _state["matched_rtol"]
    return _state["shooting"]


def matched_note():
    return (f"equal accuracy: the baseline at rtol = atol = {_state['matched_rtol']:g}, the "
            f"loosest of {', '.join(f'{r:g}' for r in RTOL_SCAN)} whose worst trivial-multiplier "
            f"error is at most ours' ({_ours_trivial_error():.1e}); " + shooting_note())


def _ours_warmup():
    h = _hopf()
    hopf.cycle_branch(h, max_points=3, flow=h.system.flow(rtol=1e-10), rtol=1e-10, ds=0.03,
                      ds_max=0.03, max_amplitude=0.9)


def simulation_warmup():
    """Load ours' kernels (3 points) and the simulation's (0.1 s)."""
    _ours_warmup()
    rs = _hopf().system
    s = np.array([2000.0 / rs.scale[0]])
    _piece(rs, s, rs.full_state(hopf.steady_rolling(rs.parameters(s), MODEL), s), 0.1)


def shooting_warmup():
    """Load ours' kernels and compile the baseline's (3 points each)."""
    _ours_warmup()
    cycles_shooting.branch(_hopf(), PARAMS, 3)


def shooting_note():
    ours_b = _state.get("branch") or ours()
    base = _state.get("shooting") or shooting()
    a_o, a_b = ours_b.amplitude, base.amplitude
    V0_of, P_of = CubicSpline(a_o, ours_b.parameter), CubicSpline(a_o, ours_b.period)
    inside = (a_b >= a_o[0]) & (a_b <= a_o[-1])
    dV0 = np.abs(base.parameter[inside] - V0_of(a_b[inside])).max()
    dP = np.abs(base.period[inside] / P_of(a_b[inside]) - 1).max()
    half_V0, half_P = CubicSpline(a_o[::2], ours_b.parameter[::2]), CubicSpline(a_o[::2], ours_b.period[::2])
    floor_V0 = np.abs(half_V0(a_o[1::2]) - ours_b.parameter[1::2]).max()
    floor_P = np.abs(half_P(a_o[1::2]) / ours_b.period[1::2] - 1).max()
    spline_b = CubicSpline(a_b, base.parameter)
    folds_b = spline_b(spline_b.derivative().roots(extrapolate=False))
    ordinary = ours_b.label == ""
    return (f"ours {len(ours_b.parameter)} points (V0 {ours_b.parameter.min():.1f}-"
            f"{ours_b.parameter.max():.1f} in/s, amplitude {a_o[0]:.4f}-{a_o[-1]:.4f} rad), folds "
            f"{', '.join(f'{sp.parameter:.4f}' for sp in ours_b.special if sp.kind == 'fold')} in/s, "
            f"trivial-multiplier error <= {ours_b.trivial_error[ordinary].max():.1e} (median "
            f"{np.median(ours_b.trivial_error):.1e}); baseline single "
            f"shooting solve_ivp DOP853 rtol {_state.get('shooting_rtol', 1e-10):g} + numba "
            f"variational rhs, Newton, pseudo-arclength: "
            f"{len(base.parameter)} points (V0 {base.parameter.min():.1f}-{base.parameter.max():.1f} "
            f"in/s, amplitude {a_b[0]:.4f}-{a_b[-1]:.4f} rad), {base.iterations} Newton iterations, "
            f"{base.integrations} integrations, folds {', '.join(f'{v:.4f}' for v in folds_b)} in/s, "
            f"trivial-multiplier error <= {base.trivial_error.max():.1e} (median "
            f"{np.median(base.trivial_error):.1e}), shooting residual <= "
            f"{base.residual.max():.1e}; at equal amplitude ({inside.sum()} points) |V0 baseline - "
            f"ours| <= {dV0:.1e} in/s, |period ratio - 1| <= {dP:.1e} (ours' spline error "
            f"{floor_V0:.1e} in/s, {floor_P:.1e}); whole branch timed, not scaled")


def benchmarks():
    return [dict(name="cycle branch (friction, 200 points) vs simulation to steady state",
                 ours=ours, baseline=baseline, repeat=1, scale=POINTS / SAMPLES, note=note,
                 cold=True, warmup=simulation_warmup, max_s=30.0, min_ratio=10.0),
            dict(name="cycle branch (friction, 200 points) vs SciPy shooting continuation",
                 ours=ours, baseline=shooting, repeat=1, cold=True, warmup=shooting_warmup,
                 note=shooting_note, min_ratio=1.0),
            dict(name="cycle branch (friction, 200 points) vs SciPy shooting continuation "
                      "(equal accuracy)",
                 ours=ours, baseline=shooting_matched, repeat=1, cold=True,
                 warmup=matched_warmup, note=matched_note, min_ratio=1.0)]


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
