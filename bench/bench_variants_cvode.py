"""Benchmark: the event-located simulation of the unilateral variant against
CVODE with root finding (issue 15, item 3: the strong baseline of
bench_variants.py's road run).

The run: the issue's road case (delta_p = 5 in, lam = 200 in, V0 = 2000
in/s; a load-independent tire, C_v = C1v = C1vv = mu1v = K1v = CLv = 0, so
that the motion stays in the domain), contact = unilateral, from steady
rolling with psi = 0.01 rad, 0.2 s, outputs every millisecond: two flights,
eight phase events (light load, lift-off, touchdown, full load, twice).

* ours: `wheelshimmy.simulate.simulate(model="unilateral")` -- compiled
  Radau IIA, rtol 1e-8, atol 1e-10 (the default), the phase events located
  on the collocation polynomial and the run restarted at each, inside one
  compiled call.
* strong baseline: CVODE (BDF, dense direct solver) through scikit-sundae
  (``sksundae.cvode.CVODE``) with the variant's generated, compiled
  ``full_model.rhs`` (which picks its phase from the state), its analytic
  ``full_model.jacobian`` and ``full_model.event`` (the tire deflection
  delta and the load K_T delta - N_min, the variant's phase events) as
  terminal root functions, each watched towards its other sign; at each
  root the solver is
  restarted from the located state (a new CVODE on the rest of the output
  times), so that no BDF step and no history straddles the change of law.
  (a) at the same rtol/atol, (b) at equal accuracy: the loosest rtol in
  1e-8 ... 1e-12 (atol = rtol / 100) whose error is not above ours.
* accuracy, both sides: max over the samples of |psi - psi_ref| / max|psi_ref|
  and the worst |t_event - t_event,ref| over the eight events, against
  `simulate` at rtol 1e-12, atol 1e-14 (itself checked against CVODE at
  rtol 1e-12: the note gives their difference).

Measured on 2026-12-22 (quiet 2-core AMD EPYC, best of 5): ours 4.0 ms
against CVODE 18.2 ms at equal tolerance (4.5x; CVODE's psi error 2.1e-7
against ours' 1.1e-9, its event times within 3.1e-11 s of the reference
against ours' 1.3e-12 s) and 38.9 ms at equal accuracy (rtol 1e-11: psi
error 5.5e-10, events within 1.4e-13 s; 9.7x).  (Before the light-load
phase, with delta the only phase event, on a loaded machine: 4.6-5.1x and
10-12x.)

Without scikit-sundae the record says so instead of a time.
"""
from __future__ import annotations

import numpy as np

ROAD = dict(delta_p=5.0, lam=200.0, V0=2000.0)
LOAD_FREE_TIRE = dict(C_v=0.0, C1v=0.0, C1vv=0.0, mu1v=0.0, K1v=0.0, CLv=0.0)
T_END = 0.2
RTOL, ATOL = 1e-8, 1e-10
RTOL_SCAN = (1e-8, 3e-9, 1e-9, 3e-10, 1e-10, 3e-11, 1e-11, 3e-12, 1e-12)


def _setup():
    from wheelshimmy import Parameters, models
    from wheelshimmy.simulate import simulate, steady_rolling

    params = Parameters.paper().replace(**ROAD, **LOAD_FREE_TIRE)
    fm = models.get("unilateral").full_model
    p = params.vector(fm.PARAM_NAMES)
    x0 = steady_rolling(params, 0.01)
    t_eval = np.linspace(0.0, T_END, int(round(T_END * 1000)) + 1)
    psi = fm.STATE_NAMES.index("psi")
    reference = simulate(params, T_END, x0, rtol=1e-12, atol=1e-14, t_eval=t_eval,
                         model="unilateral")
    assert reference.success, reference.message
    ref_events = np.array([e.t for e in reference.events])

    def error(x, events):
        events = np.asarray(events)
        if events.shape != ref_events.shape:
            raise RuntimeError(f"{events.size} events, the reference has {ref_events.size}")
        return (float(np.abs(x[:, psi] - reference.x[:, psi]).max()
                      / np.abs(reference.x[:, psi]).max()),
                float(np.abs(events - ref_events).max()))

    def ours():
        result = simulate(params, T_END, x0, rtol=RTOL, atol=ATOL, t_eval=t_eval,
                          model="unilateral")
        assert result.success, result.message
        return result.x, [e.t for e in result.events]

    def rhs(t, y, yp):
        fm.rhs(t, y, p, yp)

    def jac(t, y, yp, JJ):
        fm.jacobian(t, y, p, JJ)

    def cvode(rtol, atol):
        """(x at t_eval, event times): CVODE phase by phase, restarted at each root."""
        import sksundae

        n_events = len(fm.EVENT_NAMES)
        g = np.empty(n_events)
        fm.event(0.0, x0, p, g)
        direction = [-1 if value > 0 else 1 for value in g]
        t0, y0, pieces, events = 0.0, x0, [], []
        while True:
            def phase_events(t, y, out):
                fm.event(t, y, p, out)
            phase_events.terminal, phase_events.direction = [True] * n_events, list(direction)
            solver = sksundae.cvode.CVODE(rhs, method="BDF", rtol=rtol, atol=atol, jacfn=jac,
                                          eventsfn=phase_events, num_events=n_events,
                                          max_num_steps=1_000_000)
            later = t_eval[t_eval > t0]
            sol = solver.solve(np.concatenate([[t0], later]) if t0 > 0 else t_eval, y0)
            if not sol.success:
                raise RuntimeError(f"CVODE failed at rtol {rtol:g}: {sol.message}")
            inside = (sol.t > t0) if t0 > 0 else (sol.t >= 0)
            if sol.t_events is None:
                pieces.append(sol.y[inside])
                break
            t_root = float(sol.t_events[0])
            pieces.append(sol.y[inside & (sol.t < t_root)])
            events.append(t_root)
            t0, y0 = t_root, sol.y_events[0].copy()
            for i in np.flatnonzero(sol.i_events[0]):      # the crossed ones turn round
                direction[i] = -direction[i]
        x = np.vstack(pieces)
        if x.shape[0] != t_eval.size:
            raise RuntimeError(f"CVODE gave {x.shape[0]} of {t_eval.size} outputs")
        return x, events

    return ours, cvode, error, reference


def benchmarks():
    ours, cvode, error, reference = _setup()
    ours_error = error(*ours())
    try:
        import sksundae  # noqa: F401
    except ImportError:
        return [dict(name="variants: unilateral road run vs CVODE with roots (equal tolerance)",
                     ours=ours, baseline=None, repeat=5,
                     note="scikit-sundae is not installed (pip install -e '.[bench]'): "
                          "no CVODE baseline")]
    reference_check = error(*cvode(1e-12, 1e-14))
    same_tol_error = error(*cvode(RTOL, ATOL))
    matched = next((r for r in RTOL_SCAN if error(*cvode(r, r / 100))[0] <= ours_error[0]), None)
    if matched is None:
        raise RuntimeError(f"CVODE reaches ours' accuracy {ours_error[0]:.2g} at no rtol in "
                           f"{RTOL_SCAN}")
    matched_error = error(*cvode(matched, matched / 100))
    events = ", ".join(f"{e.kind} {e.t:.7f}" for e in reference.events)
    common = (f"road case delta_p 5 in, lam 200 in, V0 2000 in/s, load-independent tire, "
              f"{T_END:g} s, events {events} s; ours compiled Radau IIA rtol {RTOL:g} atol "
              f"{ATOL:g}: psi error {ours_error[0]:.1e}, event times within {ours_error[1]:.1e} s; "
              f"baseline CVODE BDF (scikit-sundae), generated rhs, jacobian and the phase events as "
              f"terminal roots, restarted at each root")
    tail = (f"; error = max|psi - psi_ref| / max|psi_ref|, reference simulate rtol 1e-12 "
            f"(CVODE rtol 1e-12 differs from it by {reference_check[0]:.1e}, its events by "
            f"{reference_check[1]:.1e} s)")
    return [
        dict(name="variants: unilateral road run vs CVODE with roots (equal tolerance)",
             ours=ours, baseline=lambda: cvode(RTOL, ATOL), repeat=5,
             note=common + f", at rtol {RTOL:g} atol {ATOL:g}: psi error {same_tol_error[0]:.1e}, "
                  f"events within {same_tol_error[1]:.1e} s" + tail),
        dict(name="variants: unilateral road run vs CVODE with roots (equal accuracy)",
             ours=ours, baseline=lambda: cvode(matched, matched / 100), repeat=5, min_ratio=1.0,
             note=common + f", at rtol {matched:g} atol {matched / 100:g} (loosest of the scan "
                  f"as accurate as ours): psi error {matched_error[0]:.1e}, events within "
                  f"{matched_error[1]:.1e} s" + tail),
    ]


if __name__ == "__main__":
    import sys
    from pathlib import Path

    sys.path.insert(0, str(Path(__file__).resolve().parent))
    from run import run_case, table

    print(table([run_case(case) for case in benchmarks()]))
