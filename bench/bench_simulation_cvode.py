"""Benchmark: one full-model simulation against CVODE (SUNDIALS).

The run: the paper's reference gear at V0 = 1000 in/s, T = 4 in (unstable,
E_r > 0), from steady rolling with psi = 0.01 rad, t_end = 0.6 s (|psi|
grows to 0.2 rad; at 0.73 s it passes 0.5 rad, where `simulate` stops),
outputs every millisecond.

* ours: `wheelshimmy.simulate.simulate` -- compiled Radau IIA, rtol 1e-8,
  atol 1e-10 (the package default).
* strong baseline: CVODE (BDF, orders 1-5, dense direct linear solver)
  through scikit-sundae (``sksundae.cvode.CVODE``), with the generated,
  compiled ``full_model.rhs`` and its analytic ``full_model.jacobian``,
  the same output times, (a) at the same rtol/atol, (b) at equal accuracy:
  the loosest rtol in 1e-8 ... 1e-12 (atol = rtol / 100) whose error is
  not above ours.
* naive baseline: ``scipy.integrate.solve_ivp(method="LSODA")`` on the
  right-hand side a newcomer would write with ``sympy.lambdify``
  (``bench/lambdified.py``, also bench_simulation_sweep.py's), at the same
  rtol/atol and output times.
* accuracy, every side: max over the samples of |psi - psi_ref| / max|psi_ref|
  against `simulate` at rtol 1e-12, atol 1e-14 (itself checked against CVODE
  at rtol 1e-12: the note gives their difference).

scikit-sundae comes from the registry (``pip install -e '.[bench]'``); if
it is missing the two CVODE records say so instead of a time.
"""
from __future__ import annotations

import numpy as np

V0, T, T_END = 1000.0, 4.0, 0.6
RTOL, ATOL = 1e-8, 1e-10
RTOL_SCAN = (1e-8, 3e-9, 1e-9, 3e-10, 1e-10, 3e-11, 1e-11, 3e-12, 1e-12)


def _setup():
    from wheelshimmy import Parameters
    from wheelshimmy.generated import full_model
    from wheelshimmy.simulate import simulate, steady_rolling

    params = Parameters.paper().replace(V0=V0, T=T)
    p = params.vector(full_model.PARAM_NAMES)
    x0 = steady_rolling(params, 0.01)
    t_eval = np.linspace(0.0, T_END, int(round(T_END * 1000)) + 1)
    psi = full_model.STATE_NAMES.index("psi")
    reference = simulate(params, T_END, x0, rtol=1e-12, atol=1e-14, t_eval=t_eval)
    assert reference.success, reference.message

    def error(x):
        return float(np.abs(x[:, psi] - reference.x[:, psi]).max()
                     / np.abs(reference.x[:, psi]).max())

    def ours():
        return simulate(params, T_END, x0, rtol=RTOL, atol=ATOL, t_eval=t_eval)

    def rhs(t, y, yp):
        full_model.rhs(t, y, p, yp)

    def jac(t, y, yp, JJ):
        full_model.jacobian(t, y, p, JJ)

    def cvode(rtol, atol):
        import sksundae

        solver = sksundae.cvode.CVODE(rhs, method="BDF", rtol=rtol, atol=atol, jacfn=jac,
                                      max_num_steps=1_000_000)
        sol = solver.solve(t_eval, x0)
        if not sol.success or sol.y.shape[0] != t_eval.size:
            raise RuntimeError(f"CVODE failed at rtol {rtol:g}: {sol.message}")
        return sol

    def naive():
        from scipy.integrate import solve_ivp

        from lambdified import lambdified_rhs

        fun = lambdified_rhs()(params)
        return lambda: solve_ivp(fun, (0.0, T_END), x0, method="LSODA", t_eval=t_eval,
                                 rtol=RTOL, atol=ATOL)

    return ours, cvode, error, reference, naive


def benchmarks():
    ours, cvode, error, reference, naive = _setup()
    ours_error = error(ours().x)
    lsoda = naive()
    naive_error = error(lsoda().y.T)
    naive_case = dict(name="simulate vs lambdify + solve_ivp (naive)", ours=ours, baseline=lsoda,
                      repeat=3,
                      note=(f"V0 = {V0:g} in/s, T = {T:g} in, t_end = {T_END:g} s; ours compiled "
                            f"Radau IIA rtol {RTOL:g} atol {ATOL:g}, psi error {ours_error:.1e}; "
                            f"baseline solve_ivp LSODA + sympy.lambdify rhs (numpy.linalg.solve of "
                            f"the mass matrix per call) at the same tolerances, psi error "
                            f"{naive_error:.1e} (error as in the CVODE records)"))
    try:
        import sksundae  # noqa: F401
    except ImportError:
        missing = "scikit-sundae is not installed (pip install -e '.[bench]'): no CVODE baseline"
        return [naive_case, dict(name="simulate vs CVODE (equal tolerance)", ours=ours,
                                 baseline=None, repeat=5, note=missing)]
    reference_check = error(cvode(1e-12, 1e-14).y)
    same_tol_error = error(cvode(RTOL, ATOL).y)
    matched = next((r for r in RTOL_SCAN if error(cvode(r, r / 100).y) <= ours_error), None)
    if matched is None:
        raise RuntimeError(f"CVODE reaches ours' accuracy {ours_error:.2g} at no rtol in {RTOL_SCAN}")
    matched_error = error(cvode(matched, matched / 100).y)
    common = (f"V0 = {V0:g} in/s, T = {T:g} in, t_end = {T_END:g} s, {int(T_END * 1000) + 1} "
              f"outputs; ours compiled Radau IIA rtol {RTOL:g} atol {ATOL:g}, psi error "
              f"{ours_error:.1e}; baseline CVODE BDF (scikit-sundae) with the generated rhs "
              f"and jacobian")
    tail = (f"; error = max|psi - psi_ref| / max|psi_ref|, reference simulate rtol 1e-12 "
            f"(CVODE rtol 1e-12 differs from it by {reference_check:.1e})")
    return [
        naive_case,
        dict(name="simulate vs CVODE (equal tolerance)", ours=ours,
             baseline=lambda: cvode(RTOL, ATOL), repeat=5,
             note=common + f" at rtol {RTOL:g} atol {ATOL:g}, psi error {same_tol_error:.1e}" + tail),
        dict(name="simulate vs CVODE (equal accuracy)", ours=ours,
             baseline=lambda: cvode(matched, matched / 100), repeat=5, min_ratio=1.0,
             note=common + f" at rtol {matched:g} atol {matched / 100:g} (loosest of the scan "
                  f"as accurate as ours), psi error {matched_error:.1e}" + tail),
    ]


if __name__ == "__main__":
    import sys
    from pathlib import Path

    sys.path.insert(0, str(Path(__file__).resolve().parent))
    from run import run_case, table

    print(table([run_case(case) for case in benchmarks()]))
