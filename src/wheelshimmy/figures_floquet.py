"""Figures 12-17: normal-load oscillations and Floquet theory (Eqs. 28-31).

All growth-decay rates E_max come from `floquet.floquet_points` (Eq. 24 with
N(t) = N0 + delta_N cos(omega t), Eq. 31); the reference-case E_r and
omega_s from `linear`.  Each figure writes a PNG and a CSV of the plotted
data, both through a temporary file moved into place.  Every monodromy
behind a figure passed the Liouville check (relative error <= 1e-8; the
Floquet layer raises otherwise) and the CSVs list each point's error.

Our choices (the paper does not print them):

* ``DELTA_RATIO = 0.1`` (delta_N/N0) for Figs. 12 and 14: about twice the
  load oscillation of the paper's unbalanced wheel (e1 = 0.25 in gives
  delta_N = 0.023-0.051 N0 along omega_c = 2 omega_s, 0.046 N0 = 144 lb
  where that curve crosses the reference stability boundary), so the
  resonance is clear, and well inside the range where the tire law stays
  meaningful (mu1 of Table 2 changes sign at delta_N/N0 = 0.237, C1 at
  0.28-0.33).  Fig. 13 runs delta_N/N0 from 0 to 0.2 for the same reason.
* ``POINTS``: three stable reference-case points with different margins,
  E_r = -1.38, -2.26 and -7.89 1/s (see the constant).
* ``CASE_POINT`` for Fig. 14: the large-margin point (500 in/s, 6.5 in).
  The ranking of the cases depends on the point: near T = tan(nu)/|K1v| =
  4.7 in the K1 variation cancels the direct N term of B41 (N sin(nu) +
  K1 T cos(nu)), so at (2000 in/s, 5 in) case G changes E_max less (0.10
  1/s) than case B (0.13 1/s); at (500, 6.5) B is clearly the smallest.
* Figs. 15-17 use the reference diagram's ranges (`figures_linear.V0_RANGE`,
  `T_RANGE`); Fig. 15 uses a 200 x 200 grid (the instability band along
  omega_c = 2 omega_s is only ~+-1.5 % of V0 wide, a coarser grid misses
  parts of it) and a zoom of that band on its own 121 x 111 grid.
* ``FIG17_TRAIL = 4.3`` in: the reference case is only slightly stable on
  omega_c = 2 omega_s there (E_r = -0.22 1/s), so the imbalance makes it unstable.

Fig. 16 beyond the paper: the full model along omega_c = 2 omega_s
(`orbit`).  The unbalanced wheel's periodic rolling orbit of the full model
(heave and spin driven by the imbalance, psi = 0) is found by shooting,
together with the constant contact-point force F_x (about -1.3 to -7.2 lb, a
rolling resistance) that holds the mean spin at V0/R_e -- the full model has
no longitudinal tire law, and without it the damper C_s would drain the spin
and carry omega_c out of the narrow resonance band within a fraction of a
second.  Two full-model routes then give the unbalanced wheel's growth rate:
the Floquet exponents of the lateral variational equation along the orbit
(`orbit.orbit_exponents`, a dashed curve) and simulations started on the
orbit with psi perturbed (points), the rate fitted on psi(t).  They agree to
0.06 1/s at T >= 3 in (0.07-0.11 1/s at T = 1-2 in, where the growth is
fastest), and the reference-case simulations agree with E_r to 0.007 1/s.
Eq. 24's Floquet E_max lies up to 0.46 1/s below them at T = 2-5 in (0.05 1/s
above at T = 7 in), and at T = 4.5 in it calls stable (-0.38 1/s) what the full
model finds neutral (+0.004 1/s): Eq. 24 keeps the trail at its mean-load
value and omits the eccentric-mass terms of Eq. 12 (see `orbit`).  Fig. 17
adds the full model's curve near omega_c = 2 omega_s: at T = 4.3 in its peak
is 0.77 1/s at 2210 in/s (Eq. 24: 0.36 1/s at 2212 in/s) and the band where
the imbalance makes the wheel unstable ends at 2238 in/s (Eq. 24: 2227).

Fig. 16's second full-model curve (dotted, added beside the dashed one, not
replacing it) is the model variant ``rolling`` (issue 12): the spin held by
the tire's longitudinal slip force F_x = -C_kappa kappa and its rolling
resistance f_r, so the orbit is found with no calibrated F_x (its period
is the fourth unknown of the shooting, `orbit`).  Its E_max lies 0.15-0.23
1/s below the calibrated free wheel's at T = 0.4-8 in (0.34 1/s at T = 0),
measured at FIG16_ROLLING_TRAILS; the mean slip force is about -f_r N0
plus the free wheel's calibrated F_x.  Most of the change is the slip
force's response to the shimmy itself, not the rolling resistance: with
f_r = 0 the rolling curve is still 0.11 (T = 2 in) and 0.16 1/s (T = 4 in)
below, the slip kappa following the steering motion and F_x acting on it
like a damper.
"""
from __future__ import annotations

import math
from pathlib import Path

import numpy as np

from .figures import figure, save_csv, save_png
from .figures_linear import T_RANGE, V0_RANGE, _resonance_curve
from .floquet import CASE_DESCRIPTIONS, CASES, floquet_points, source_load
from .linear import shimmy_mode, stability_map
from .params import Parameters

DELTA_RATIO = 0.1
"""delta_N/N0 of Figs. 12 and 14 (see the module docstring)."""

POINTS = ((2000.0, 5.0), (1000.0, 6.0), (500.0, 6.5))
"""(V0 in/s, T in) of Figs. 12-13: stable reference points with E_r = -1.38,
-2.26 and -7.89 1/s (small, moderate and large margin)."""

CASE_POINT = (500.0, 6.5)
"""(V0, T) of Fig. 14."""

IMBALANCE = {"e1": 0.25, "e2": 0.0}
"""The paper's statically unbalanced wheel (Fig. 15), in."""

FIG15_GRID = (200, 200)
"""(V0 points, T points) of Fig. 15's full diagram."""
FIG15_ZOOM = ((1950.0, 2650.0, 121), (3.9, 5.0, 111))
"""(V0 low, high, points), (T low, high, points) of Fig. 15's zoom."""

FIG16_TRAILS = np.linspace(T_RANGE[0], T_RANGE[1], 81)
"""Trails (in) at which omega_c = 2 omega_s is followed in Fig. 16."""
FIG16_SIMULATED = (1.0, 2.0, 3.0, 4.0, 4.25, 4.5, 5.0, 6.0, 7.0)
"""Trails (in) of Fig. 16's simulation points."""
FIG16_FULL_TRAILS = np.linspace(T_RANGE[0], T_RANGE[1], 41)
"""Trails (in) of Fig. 16's full-model Floquet curve (`orbit.orbit_exponents`)."""
FIG16_ROLLING_TRAILS = FIG16_FULL_TRAILS[::2]
"""Trails (in) of Fig. 16's second full-model curve, the rolling wheel's
(model variant ``rolling``: its spin held by the tire's slip force, no
calibrated F_x)."""

FIG17_TRAIL = 4.3
"""Trail (in) of Fig. 17."""
FIG17_FULL_SPEEDS = 49
"""Speeds of Fig. 17's full-model curve near omega_c = 2 omega_s."""

_COLOURS = ("tab:blue", "tab:orange", "tab:green", "tab:red", "tab:purple", "tab:brown",
            "tab:gray")


def _subplots(*args, **kwargs):
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    return plt.subplots(*args, layout="constrained", **kwargs)


def _point_label(V0: float, T: float, E_r: float) -> str:
    return f"$V_0$ = {V0:g} in/s, $T$ = {T:g} in ($E_r$ = {E_r:.2f} 1/s)"


# -- data -------------------------------------------------------------------------

def _ratio_grid() -> np.ndarray:
    """omega/omega_s from 0.5 to 3, dense across the band at 2 and across the
    much narrower second-order resonance just above 1 (width ~0.002)."""
    return np.unique(np.concatenate([np.linspace(0.5, 3.0, 251), np.linspace(1.95, 2.05, 201),
                                     np.linspace(0.995, 1.005, 101)]))


def frequency_sweep(params: Parameters, points=POINTS, delta_ratio: float = DELTA_RATIO,
                    ratios=None, case: str = "A") -> dict:
    """Fig. 12 data: E_max against omega/omega_s at fixed delta_N/N0 for each point.

    Returns a dict with ``ratio`` (m,), and per point (arrays of shape
    (k,) or (k, m)): ``V0``, ``T``, ``E_r``, ``omega_s``, ``E_max``,
    ``liouville_error``, ``n_steps``.
    """
    ratios = _ratio_grid() if ratios is None else np.asarray(ratios, dtype=float)
    modes = [shimmy_mode(params, V0, T) for V0, T in points]
    V0 = np.array([m.V0 for m in modes])
    T = np.array([m.T for m in modes])
    omega_s = np.array([m.omega_s for m in modes])
    e_max, error, steps = floquet_points(params, V0[:, None], T[:, None],
                                         delta_ratio * params.N0,
                                         omega_s[:, None] * ratios[None, :], case)
    return {"ratio": ratios, "V0": V0, "T": T, "E_r": np.array([m.E_r for m in modes]),
            "omega_s": omega_s, "E_max": e_max, "liouville_error": error, "n_steps": steps,
            "delta_ratio": delta_ratio, "case": case}


def amplitude_sweep(params: Parameters, points=POINTS, deltas=None, ratio: float = 2.0,
                    case: str = "A") -> dict:
    """Fig. 13 data: E_max against delta_N/N0 at omega = ratio * omega_s."""
    deltas = np.linspace(0.0, 0.2, 41) if deltas is None else np.asarray(deltas, dtype=float)
    modes = [shimmy_mode(params, V0, T) for V0, T in points]
    V0 = np.array([m.V0 for m in modes])
    T = np.array([m.T for m in modes])
    omega_s = np.array([m.omega_s for m in modes])
    e_max, error, steps = floquet_points(params, V0[:, None], T[:, None],
                                         deltas[None, :] * params.N0,
                                         ratio * omega_s[:, None], case)
    return {"delta_ratio": deltas, "V0": V0, "T": T, "E_r": np.array([m.E_r for m in modes]),
            "omega_s": omega_s, "E_max": e_max, "liouville_error": error, "n_steps": steps,
            "ratio": ratio, "case": case}


def case_sweep(params: Parameters, point=CASE_POINT, delta_ratio: float = DELTA_RATIO,
               ratios=None, cases=tuple(CASES)) -> dict:
    """Fig. 14 data: E_max against omega for the tire-constant cases A-G."""
    ratios = np.linspace(1.95, 2.05, 401) if ratios is None else np.asarray(ratios, dtype=float)
    mode = shimmy_mode(params, *point)
    omega = ratios * mode.omega_s
    results = [floquet_points(params, mode.V0, mode.T, delta_ratio * params.N0, omega, case)
               for case in cases]
    return {"cases": tuple(cases), "ratio": ratios, "omega": omega, "V0": mode.V0,
            "T": mode.T, "E_r": mode.E_r, "omega_s": mode.omega_s,
            "E_max": np.array([r[0] for r in results]),
            "liouville_error": np.array([r[1] for r in results]),
            "n_steps": np.array([r[2] for r in results]), "delta_ratio": delta_ratio}


def unbalanced(params: Parameters) -> Parameters:
    """``params`` with the paper's static imbalance e1 = 0.25 in, e2 = 0."""
    return params.replace(**IMBALANCE)


def unbalanced_exponents(params: Parameters, V0, T):
    """E_max of the unbalanced wheel at points (V0, T): omega = omega_c = V0/R_e,
    delta_N from `loads.normal_load` (Eq. 29-30).  Returns
    (e_max, liouville_error, n_steps, delta_N, omega) arrays."""
    wheel = unbalanced(params)
    delta_N, omega = source_load(wheel, "imbalance")
    V0, T = np.broadcast_arrays(np.asarray(V0, dtype=float), np.asarray(T, dtype=float))
    dN = np.array([delta_N(v, t) for v, t in zip(V0.ravel(), T.ravel())]).reshape(V0.shape)
    om = np.array([omega(v, t) for v, t in zip(V0.ravel(), T.ravel())]).reshape(V0.shape)
    e_max, error, steps = floquet_points(wheel, V0, T, dN, om)
    return e_max, error, steps, dN, om


def unbalanced_diagram(params: Parameters, V0_grid, T_grid) -> dict:
    """Fig. 15 data: E_max of the unbalanced wheel and E_r of the reference
    case over a (T, V0) grid."""
    V0_grid = np.asarray(V0_grid, dtype=float)
    T_grid = np.asarray(T_grid, dtype=float)
    V0, T = np.meshgrid(V0_grid, T_grid)
    e_max, error, steps, dN, om = unbalanced_exponents(params, V0, T)
    reference = stability_map(params, V0_grid, T_grid)
    return {"V0": V0_grid, "T": T_grid, "E_max": e_max, "E_r": reference["E_r"].values,
            "E_max_reference": reference["E_max"].values,
            "omega_s": reference["omega_s"].values, "liouville_error": error,
            "n_steps": steps, "delta_N": dN, "omega": om}


def simulated_rates(runs: list[Parameters], expected, starts=None) -> np.ndarray:
    """Growth rates (1/s) of psi(t) from full-model simulations (`simulate`).

    ``expected`` (1/s, one per run, e.g. the Floquet E_max) sets only the
    record: growing runs start at psi = 1e-6 rad and end before psi reaches
    ~1e-2 rad (linear range); decaying ones start at 1e-3 rad and stop
    before psi falls to ~1e-9 rad.  ``starts`` (runs, 8): the states psi is
    added to, by default steady rolling (e.g. ``RollingOrbit.x0`` for an
    unbalanced wheel).  The rate is fitted (`growth_rate`) on the second
    half of the record, after the faster Floquet mode has died out.
    """
    from .simulate import STATE_NAMES, growth_rate, simulate_batch, steady_rolling

    expected = np.asarray(expected, dtype=float)
    psi0 = np.where(expected > 0, 1e-6, 1e-3)
    t_end = np.clip(np.where(expected > 0, 9.0, 13.0) / np.maximum(np.abs(expected), 1e-3),
                    1.5, 6.0)
    n_out = 4001
    t_eval = np.array([np.linspace(0.0, te, n_out) for te in t_end])
    if starts is None:
        x0 = np.array([steady_rolling(r, a) for r, a in zip(runs, psi0)])
    else:
        x0 = np.array(starts, dtype=float)
        x0[:, STATE_NAMES.index("psi")] += psi0
    atol = np.full(8, 1e-10)
    atol[[0, 1, 2, 5]] = 1e-15        # lateral states: Delta, psi_t, psi, psi'
    results = simulate_batch(runs, t_end, x0, t_eval=t_eval, atol=atol)
    rates = np.empty(len(runs))
    for k, result in enumerate(results):
        if not result.success:
            raise RuntimeError(f"simulation {k} of Fig. 16 failed: {result.message}")
        rates[k] = growth_rate(result, t_skip=0.5 * t_end[k]).rate
    return rates


def resonance_line(params: Parameters, trails=FIG16_TRAILS, simulated=FIG16_SIMULATED,
                   full_trails=FIG16_FULL_TRAILS, simulate: bool = True,
                   rolling_trails=FIG16_ROLLING_TRAILS) -> dict:
    """Fig. 16 data along omega_c = 2 omega_s: E_r (reference) and Eq. 24's
    Floquet E_max of the unbalanced wheel at ``trails``; with ``simulate``
    also the full model's (module docstring): Floquet E_max along its rolling
    orbit at ``full_trails`` (spin held by a calibrated F_x) and at
    ``rolling_trails`` of the variant ``rolling`` (spin held by the tire's
    slip force), and, at ``simulated``, the first again and the simulated
    growth rates of the unbalanced wheel and of the reference case."""
    from .orbit import orbit_exponents

    trails = np.asarray(trails, dtype=float)
    V0 = _resonance_curve(params, trails, 2)
    ok = np.isfinite(V0)
    trails, V0 = trails[ok], V0[ok]
    E_r = np.array([shimmy_mode(params, v, t).E_r for v, t in zip(V0, trails)])
    e_max, error, steps, dN, om = unbalanced_exponents(params, V0, trails)
    data = {"T": trails, "V0": V0, "E_r": E_r, "E_max": e_max, "liouville_error": error,
            "n_steps": steps, "delta_N": dN, "omega": om}
    if not simulate:
        return data

    def on_curve(values):
        values = np.asarray(values, dtype=float)
        speeds = _resonance_curve(params, values, 2)
        return values[np.isfinite(speeds)], speeds[np.isfinite(speeds)]

    orbits = {}                        # by (T, V0): the curve and the points share trails

    def full_model(T_points, V_points):
        for point in zip(T_points, V_points):
            if point not in orbits:
                orbits[point] = orbit_exponents(unbalanced(params).replace(T=point[0], V0=point[1]))
        return [orbits[point] for point in zip(T_points, V_points)]

    T_full, V_full = on_curve(full_trails)
    curve = full_model(T_full, V_full)
    data.update({"T_full": T_full, "V0_full": V_full,
                 "E_max_full": np.array([r.e_max for r in curve]),
                 "F_x_full": np.array([r.orbit.F_x for r in curve]),
                 "liouville_error_full": np.array([r.floquet.liouville_error for r in curve])})
    T_roll, V_roll = on_curve(rolling_trails)
    rolling = [orbit_exponents(unbalanced(params).replace(T=T, V0=v), model="rolling")
               for T, v in zip(T_roll, V_roll)]
    data.update({"T_rolling": T_roll, "V0_rolling": V_roll,
                 "E_max_rolling": np.array([r.e_max for r in rolling]),
                 "F_x_rolling": np.array([r.orbit.F_x for r in rolling]),
                 "period_rolling": np.array([r.orbit.period for r in rolling]),
                 "liouville_error_rolling": np.array([r.floquet.liouville_error for r in rolling])})
    T_sim, V_sim = on_curve(simulated)
    E_r_sim = np.array([shimmy_mode(params, v, t).E_r for v, t in zip(V_sim, T_sim)])
    e_sim, *_ = unbalanced_exponents(params, V_sim, T_sim)
    points = full_model(T_sim, V_sim)
    e_full = np.array([r.e_max for r in points])
    references = [params.replace(V0=v, T=t) for v, t in zip(V_sim, T_sim)]
    data.update({"T_sim": T_sim, "V0_sim": V_sim, "E_r_at_sim": E_r_sim,
                 "E_max_at_sim": e_sim, "E_max_full_at_sim": e_full,
                 "F_x_sim": np.array([r.orbit.F_x for r in points]),
                 "rate_unbalanced_sim": simulated_rates([r.orbit.params for r in points], e_full,
                                                        [r.orbit.x0 for r in points]),
                 "rate_reference_sim": simulated_rates(references, E_r_sim)})
    return data


def trail_section(params: Parameters, T: float = FIG17_TRAIL, V0=None,
                  full_speeds: int = FIG17_FULL_SPEEDS) -> dict:
    """Fig. 17 data: E_r (reference) and Eq. 24's E_max (unbalanced) against
    V0 at trail T; and the full model's E_max along its rolling orbit
    (`orbit`) at ``full_speeds`` speeds within +-80 in/s of omega_c = 2 omega_s
    (none if 0 or off the plotted range)."""
    from .orbit import orbit_exponents

    resonance = {h: _resonance_curve(params, [T], h)[0] for h in (1, 2)}
    if V0 is None:
        V0 = np.linspace(V0_RANGE[0], V0_RANGE[1], 296)
        if np.isfinite(resonance[2]):
            V0 = np.union1d(V0, np.linspace(resonance[2] - 80.0, resonance[2] + 80.0, 161))
    V0 = np.asarray(V0, dtype=float)
    E_r = stability_map(params, V0, [T])["E_r"].values[0]
    e_max, error, steps, dN, om = unbalanced_exponents(params, V0, np.full(V0.shape, T))
    V_full = (np.linspace(resonance[2] - 80.0, resonance[2] + 80.0, full_speeds)
              if full_speeds and np.isfinite(resonance[2]) else np.empty(0))
    full = [orbit_exponents(unbalanced(params).replace(V0=v, T=T)) for v in V_full]
    return {"T": T, "V0": V0, "E_r": E_r, "E_max": e_max, "liouville_error": error,
            "n_steps": steps, "delta_N": dN, "omega": om, "resonance": resonance,
            "V0_full": V_full, "E_max_full": np.array([r.e_max for r in full]),
            "liouville_error_full": np.array([r.floquet.liouville_error for r in full])}


# -- figures --------------------------------------------------------------------------

def _finish(fig, ax_list, title: str, note: str) -> None:
    for ax in ax_list:
        limits = ax.get_ylim()
        ax.axhline(0.0, color="black", lw=0.8)     # E_max = 0: the stability limit,
        ax.set_ylim(limits)                         # drawn only where it is in range
        ax.grid(True, lw=0.4, alpha=0.5)
    fig.suptitle(title)
    fig.supxlabel(note, fontsize=7.5)


@figure("12")
def fig12(params: Parameters, out_dir: Path) -> list[Path]:
    """Fig. 12: E_max against omega/omega_s at delta_N/N0 = 0.1, three points."""
    d = frequency_sweep(params)
    fig, (ax, zoom) = _subplots(1, 2, figsize=(12.0, 5.0), width_ratios=(3, 2))
    for k in range(len(d["V0"])):
        label = _point_label(d["V0"][k], d["T"][k], d["E_r"][k])
        for a in (ax, zoom):
            a.plot(d["ratio"], d["E_max"][k], color=_COLOURS[k], lw=1.6,
                   label=label if a is ax else None)
            a.axhline(d["E_r"][k], color=_COLOURS[k], lw=0.9, ls="--")
    ax.set_xlim(0.5, 3.0)
    zoom.set_xlim(1.95, 2.05)
    for a in (ax, zoom):
        a.set_xlabel(r"$\omega / \omega_s$")
        a.set_ylabel(r"$E_{max}$ (1/s)")
    ax.set_title("0.5 to 3", fontsize=10)
    zoom.set_title("zoom near 2", fontsize=10)
    ax.legend(fontsize=8.5, loc="center", title="solid: $E_{max}$; dashed: $E_r$ "
              "(constant load, $\\delta_N$ = 0)", title_fontsize=8.5)
    _finish(fig, (ax, zoom),
            f"Fig. 12  Effect of normal load oscillation frequency on stability "
            f"($\\delta_N/N_0$ = {d['delta_ratio']:g}, case A)",
            f"Eq. 24 with $N(t) = N_0 + \\delta_N \\cos\\omega t$, Floquet (Eq. 31); "
            f"$N_0$ = {params.N0:g} lb; points and $\\delta_N/N_0$ are our choice")
    header = (f"Fig. 12: E_max (Eq. 31) of Eq. 24 with N(t) = N0 + delta_N cos(omega t), "
              f"delta_N/N0 = {d['delta_ratio']!r}, N0 = {params.N0!r} lb, case A\n"
              "columns: V0 (in/s), T (in), E_r (1/s, reference), omega_s (rad/s), "
              "omega/omega_s, omega (rad/s), E_max (1/s), Liouville error, Magnus steps")
    n = d["ratio"].size
    rep = lambda key: np.repeat(d[key], n)  # noqa: E731
    columns = {"V0_in_per_s": rep("V0"), "T_in": rep("T"), "E_r_per_s": rep("E_r"),
               "omega_s_rad_per_s": rep("omega_s"), "omega_ratio": np.tile(d["ratio"], len(d["V0"])),
               "omega_rad_per_s": d["omega_s"][:, None] * d["ratio"][None, :],
               "E_max_per_s": d["E_max"], "liouville_error": d["liouville_error"],
               "n_steps": d["n_steps"]}
    return [save_png(fig, out_dir / "fig12_load_frequency.png"),
            save_csv(out_dir / "fig12_load_frequency.csv", header, columns)]


@figure("13")
def fig13(params: Parameters, out_dir: Path) -> list[Path]:
    """Fig. 13: E_max against delta_N/N0 at omega = 2 omega_s, same points."""
    d = amplitude_sweep(params)
    fig, ax = _subplots(figsize=(9.0, 5.2))
    for k in range(len(d["V0"])):
        ax.plot(d["delta_ratio"], d["E_max"][k], color=_COLOURS[k], lw=1.8,
                label=_point_label(d["V0"][k], d["T"][k], d["E_r"][k]))
        ax.axhline(d["E_r"][k], color=_COLOURS[k], lw=0.9, ls="--")
    ax.set_xlim(d["delta_ratio"][0], d["delta_ratio"][-1])
    ax.set_xlabel(r"$\delta_N / N_0$")
    ax.set_ylabel(r"$E_{max}$ (1/s)")
    ax.legend(fontsize=9, loc="lower right", title="solid: $E_{max}$; dashed: $E_r$",
              title_fontsize=9)
    _finish(fig, (ax,),
            r"Fig. 13  Effect of normal load oscillation magnitude on stability "
            r"($\omega = 2\,\omega_s$, case A)",
            f"Eq. 24 with $N(t) = N_0 + \\delta_N \\cos\\omega t$, Floquet (Eq. 31); "
            f"$N_0$ = {params.N0:g} lb; range of $\\delta_N/N_0$ our choice "
            + _mu1_sign_change(params))
    n = d["delta_ratio"].size
    rep = lambda key: np.repeat(d[key], n)  # noqa: E731
    header = (f"Fig. 13: E_max (Eq. 31) at omega = {d['ratio']!r} omega_s, N0 = {params.N0!r} lb, "
              "case A\ncolumns: V0 (in/s), T (in), E_r (1/s), omega_s (rad/s), delta_N/N0, "
              "E_max (1/s), Liouville error, Magnus steps")
    columns = {"V0_in_per_s": rep("V0"), "T_in": rep("T"), "E_r_per_s": rep("E_r"),
               "omega_s_rad_per_s": rep("omega_s"),
               "delta_N_over_N0": np.tile(d["delta_ratio"], len(d["V0"])),
               "E_max_per_s": d["E_max"], "liouville_error": d["liouville_error"],
               "n_steps": d["n_steps"]}
    return [save_png(fig, out_dir / "fig13_load_magnitude.png"),
            save_csv(out_dir / "fig13_load_magnitude.csv", header, columns)]


@figure("14")
def fig14(params: Parameters, out_dir: Path) -> list[Path]:
    """Fig. 14: E_max against omega for the tire-constant cases A-G."""
    d = case_sweep(params)
    fig, ax = _subplots(figsize=(10.5, 5.8))
    styles = ("-", "-", "--", "-.", ":", "--", "-.")
    for k, case in enumerate(d["cases"]):
        ax.plot(d["omega"], d["E_max"][k], color=_COLOURS[k], ls=styles[k],
                lw=2.2 if case in "AB" else 1.6, label=f"{case}: {CASE_DESCRIPTIONS[case]}")
    ax.axhline(d["E_r"], color="black", lw=1.0, ls=(0, (1, 1)),
               label=f"$E_r$ (constant load) = {d['E_r']:.2f} 1/s")
    ax.set_xlim(d["omega"][0], d["omega"][-1])
    ax.set_xlabel(r"$\omega$ (rad/s)")
    ax.set_ylabel(r"$E_{max}$ (1/s)")
    top = ax.secondary_xaxis("top", functions=(lambda w: w / d["omega_s"],
                                                lambda r: r * d["omega_s"]))
    top.set_xlabel(r"$\omega / \omega_s$")
    ax.legend(fontsize=8.5, loc="upper left", bbox_to_anchor=(1.01, 1.0), borderaxespad=0.0)
    _finish(fig, (ax,),
            f"Fig. 14  Effect of tire constant assumptions on stability "
            f"($V_0$ = {d['V0']:g} in/s, $T$ = {d['T']:g} in, $\\delta_N/N_0$ = {d['delta_ratio']:g})",
            f"cases as the paper lists them (Eq. 22 load coefficients set to zero); "
            f"$\\omega_s$ = {d['omega_s']:.2f} rad/s, $N_0$ = {params.N0:g} lb")
    n = d["omega"].size
    header = (f"Fig. 14: E_max (Eq. 31) at V0 = {d['V0']!r} in/s, T = {d['T']!r} in, "
              f"delta_N/N0 = {d['delta_ratio']!r}, N0 = {params.N0!r} lb; E_r = {d['E_r']!r} 1/s, "
              f"omega_s = {d['omega_s']!r} rad/s\n"
              "cases: " + "; ".join(f"{c} = {CASE_DESCRIPTIONS[c]} (zero: {', '.join(CASES[c]) or '-'})"
                                    for c in d["cases"]) + "\n"
              "columns: case (0 = A ... 6 = G), omega (rad/s), omega/omega_s, E_max (1/s), "
              "Liouville error, Magnus steps")
    columns = {"case_index": np.repeat(np.arange(len(d["cases"])), n),
               "omega_rad_per_s": np.tile(d["omega"], len(d["cases"])),
               "omega_ratio": np.tile(d["ratio"], len(d["cases"])),
               "E_max_per_s": d["E_max"], "liouville_error": d["liouville_error"],
               "n_steps": d["n_steps"]}
    return [save_png(fig, out_dir / "fig14_tire_cases.png"),
            save_csv(out_dir / "fig14_tire_cases.csv", header, columns)]


def _mu1_sign_change(params: Parameters) -> str:
    """Where mu1 of Eq. 22 changes sign as N = N0 (1 - delta_N/N0) falls,
    as a note for Fig. 13 ('' when it does not fall with N)."""
    if not params.mu1v > 0:
        return ""
    ratio = (params.mu1f + params.mu1v * (params.N0 - params.N_ref)) / (params.mu1v * params.N0)
    return f"($\\mu_1$ of Eq. 22 changes sign at {ratio:.3g})"


def _diagram(ax, d, first, second, trails) -> list:
    """Shade the reference (its E_max over all eigenvalues of [B], of the
    sign of E_r on this plane) and unbalanced-wheel (E_max) regions; the
    legend handles."""
    from matplotlib.lines import Line2D
    from matplotlib.patches import Patch

    V0, T = d["V0"], d["T"]
    ref_unstable = d["E_max_reference"] > 0
    new_unstable = (d["E_max"] > 0) & ~ref_unstable
    ax.contourf(V0, T, ref_unstable.astype(float), levels=[-0.5, 0.5, 1.5],
                colors=["#cfe3f5", "#f7d0c8"])
    ax.contourf(V0, T, new_unstable.astype(float), levels=[0.5, 1.5], colors=["#d62728"])
    ax.contour(V0, T, d["E_r"], levels=[0.0], colors="black", linewidths=1.8)
    ax.contour(V0, T, d["E_max"], levels=[0.0], colors="#8b0000", linewidths=1.0)
    ax.plot(first, trails, color="tab:purple", lw=1.4, ls=":")
    ax.plot(second, trails, color="tab:green", lw=1.6, ls="-.")
    ax.set_xlim(V0[0], V0[-1])
    ax.set_ylim(T[0], T[-1])
    ax.set_xlabel("forward speed $V_0$ (in/s)")
    ax.set_ylabel("trail $T$ (in)")
    return [Patch(color="#cfe3f5", label="stable"),
            Patch(color="#f7d0c8", label="unstable without the imbalance ($E_r > 0$)"),
            Patch(color="#d62728", label="unstable only with the imbalance ($E_{max} > 0$)"),
            Line2D([], [], color="black", lw=1.8, label="$E_r = 0$ (reference, Fig. 9)"),
            Line2D([], [], color="#8b0000", lw=1.0, label="$E_{max} = 0$ (unbalanced wheel)"),
            Line2D([], [], color="tab:green", lw=1.6, ls="-.", label=r"$\omega_c = 2\,\omega_s$"),
            Line2D([], [], color="tab:purple", lw=1.4, ls=":", label=r"$\omega_c = \omega_s$")]


@figure("15")
def fig15(params: Parameters, out_dir: Path) -> list[Path]:
    """Fig. 15: stability diagram of the unbalanced wheel (e1 = 0.25 in) by
    Floquet theory over the reference diagram, with omega_c = 2 omega_s."""
    from matplotlib.patches import Rectangle

    n_V0, n_T = FIG15_GRID
    full = unbalanced_diagram(params, np.linspace(*V0_RANGE, n_V0), np.linspace(*T_RANGE, n_T))
    (v_lo, v_hi, v_n), (t_lo, t_hi, t_n) = FIG15_ZOOM
    zoom = unbalanced_diagram(params, np.linspace(v_lo, v_hi, v_n), np.linspace(t_lo, t_hi, t_n))
    trails = np.linspace(*T_RANGE, 161)
    first, second = _resonance_curve(params, trails, 1), _resonance_curve(params, trails, 2)
    fig, (ax, ax_zoom) = _subplots(1, 2, figsize=(14.0, 6.0), width_ratios=(1.35, 1))
    handles = _diagram(ax, full, first, second, trails)
    _diagram(ax_zoom, zoom, first, second, trails)
    ax.add_patch(Rectangle((v_lo, t_lo), v_hi - v_lo, t_hi - t_lo, fill=False, ec="0.2",
                           lw=0.9, ls="--"))
    ax.set_title(f"full diagram ({n_V0} x {n_T} grid)", fontsize=10)
    ax_zoom.set_title(f"zoom on the band along $\\omega_c = 2\\,\\omega_s$ ({v_n} x {t_n} grid)",
                      fontsize=10)
    fig.legend(handles=handles, loc="outside lower center", ncol=4, fontsize=8.5)
    fig.suptitle("Fig. 15  Stability diagram, unbalanced wheel ($e_1$ = 0.25 in, $e_2$ = 0), "
                 "Floquet theory")
    header = (f"Fig. 15: unbalanced wheel e1 = 0.25 in, e2 = 0: omega = omega_c = V0/R_e "
              f"(R_e = {params.R_e!r} in), delta_N from loads.normal_load (Eq. 29-30), E_max by "
              f"Floquet (Eq. 31) of Eq. 24; E_r of the {params.perfect_case} (Eq. 24, N0 = {params.N0!r} lb)\n"
              "rows: the full diagram, then the zoom (column 'zoom' = 1)\n"
              "columns: zoom, V0 (in/s), T (in), E_r (1/s), E_max (1/s), delta_N (lb), "
              "omega (rad/s), Liouville error, Magnus steps")
    parts = []
    for flag, d in ((0, full), (1, zoom)):
        V0, T = np.meshgrid(d["V0"], d["T"])
        parts.append({"zoom": np.full(V0.size, flag), "V0_in_per_s": V0, "T_in": T,
                      "E_r_per_s": d["E_r"], "E_max_per_s": d["E_max"],
                      "delta_N_lb": d["delta_N"], "omega_rad_per_s": d["omega"],
                      "liouville_error": d["liouville_error"], "n_steps": d["n_steps"]})
    columns = {k: np.concatenate([np.ravel(p[k]) for p in parts]) for k in parts[0]}
    return [save_png(fig, out_dir / "fig15_unbalanced_diagram.png"),
            save_csv(out_dir / "fig15_unbalanced_diagram.csv", header, columns)]


@figure("16")
def fig16(params: Parameters, out_dir: Path) -> list[Path]:
    """Fig. 16: E_max along omega_c = 2 omega_s, reference case and unbalanced
    wheel: Eq. 24's Floquet curve, the full model's Floquet curve along its
    rolling orbit (`orbit`) and full-model simulation points; below, the
    loss of stability E_max - E_r."""
    d = resonance_line(params)
    fig, (ax, gap) = _subplots(2, 1, figsize=(10.0, 8.0), sharex=True, height_ratios=(3, 2))
    E_r_full = np.interp(d["T_full"], d["T"], d["E_r"])
    for axis, shift, shift_full, shift_sim in ((ax, 0.0, 0.0, 0.0),
                                               (gap, d["E_r"], E_r_full, d["E_r_at_sim"])):
        axis.plot(d["T"], d["E_r"] - shift, color="tab:blue", lw=1.8,
                  label=f"{params.perfect_case}, $E_r$ (Eq. 24)")
        axis.plot(d["T"], d["E_max"] - shift, color="tab:red", lw=1.8,
                  label="unbalanced wheel, $E_{max}$ (Floquet, Eq. 24)")
        axis.plot(d["T_full"], d["E_max_full"] - shift_full, color="tab:red", lw=1.5, ls="--",
                  label="unbalanced wheel, $E_{max}$ (Floquet, full model along its rolling orbit)")
        shift_rolling = shift if np.ndim(shift) == 0 else np.interp(d["T_rolling"], d["T"], d["E_r"])
        axis.plot(d["T_rolling"], d["E_max_rolling"] - shift_rolling, color="tab:purple", lw=1.5,
                  ls=":", label="unbalanced wheel, $E_{max}$ (Floquet, rolling-wheel variant: "
                                "spin held by the tire's slip force)")
        axis.plot(d["T_sim"], d["rate_reference_sim"] - shift_sim, "o", mfc="none",
                  mec="tab:blue", ms=8, mew=1.6, label=f"{params.perfect_case}, simulation (full model)")
        axis.plot(d["T_sim"], d["rate_unbalanced_sim"] - shift_sim, "s", mfc="none",
                  mec="tab:red", ms=8, mew=1.6, label="unbalanced wheel, simulation (full model)")
    ax.set_xlim(d["T"][0], d["T"][-1])
    gap.set_xlabel("trail $T$ (in) on the curve $\\omega_c = 2\\,\\omega_s$")
    ax.set_ylabel("$E_{max}$ (1/s)")
    gap.set_ylabel("$E_{max} - E_r$ (1/s)")
    T_of_V = lambda v: np.interp(v, d["V0"], d["T"])  # noqa: E731
    V_of_T = lambda t: np.interp(t, d["T"], d["V0"])  # noqa: E731
    top = ax.secondary_xaxis("top", functions=(V_of_T, T_of_V))
    ticks = np.arange(200.0 * math.ceil(d["V0"][0] / 200.0), d["V0"][-1], 200.0)
    top.set_xticks(ticks)
    top.set_xlabel("$V_0$ (in/s) on the curve")
    ax.legend(fontsize=9, loc="upper right")
    _finish(fig, (ax, gap), r"Fig. 16  Stability on $\omega_c = 2\,\omega_s$ ($e_1$ = 0.25 in, $e_2$ = 0)",
            "full model (Eq. 21) on its rolling orbit, spin held by a rolling resistance $F_x$ "
            "(dashed) or the rolling variant's slip force (dotted); simulations: $\\psi$ perturbed, "
            "rate of $\\psi(t)$ fitted")
    header = (f"Fig. 16: along V0/R_e = 2 omega_s(V0, T), N0 = {params.N0!r} lb, e1 = 0.25 in\n"
              "columns: T (in), V0 (in/s), E_r (1/s, reference), E_max (1/s, unbalanced, Floquet), "
              "delta_N (lb), omega (rad/s), Liouville error, Magnus steps")
    columns = {k: d[v] for k, v in (("T_in", "T"), ("V0_in_per_s", "V0"), ("E_r_per_s", "E_r"),
                                    ("E_max_per_s", "E_max"), ("delta_N_lb", "delta_N"),
                                    ("omega_rad_per_s", "omega"), ("liouville_error", "liouville_error"),
                                    ("n_steps", "n_steps"))}
    full_header = ("Fig. 16 full-model Floquet curve (orbit.orbit_exponents: lateral variational "
                   "equation along the unbalanced wheel's rolling orbit)\n"
                   "columns: T (in), V0 (in/s), E_max (1/s), F_x holding the spin (lb), Liouville error")
    full_columns = {k: d[v] for k, v in (("T_in", "T_full"), ("V0_in_per_s", "V0_full"),
                                         ("E_max_full_per_s", "E_max_full"), ("F_x_lb", "F_x_full"),
                                         ("liouville_error", "liouville_error_full"))}
    rolling_header = ("Fig. 16 rolling-wheel curve (model variant rolling: orbit.orbit_exponents "
                      "along its rolling orbit, spin held by the slip force, no calibrated F_x)\n"
                      "columns: T (in), V0 (in/s), E_max (1/s), mean slip force F_x (lb), "
                      "period (s), Liouville error")
    rolling_columns = {k: d[v] for k, v in (("T_in", "T_rolling"), ("V0_in_per_s", "V0_rolling"),
                                            ("E_max_rolling_per_s", "E_max_rolling"),
                                            ("F_x_mean_lb", "F_x_rolling"),
                                            ("period_s", "period_rolling"),
                                            ("liouville_error", "liouville_error_rolling"))}
    sim_header = ("Fig. 16 simulation points (full model, simulate.simulate_batch; growth_rate of psi)\n"
                  "columns: T (in), V0 (in/s), E_r (1/s), E_max Floquet of Eq. 24 (1/s), E_max "
                  "Floquet of the full model (1/s), F_x applied (lb), rate of the unbalanced wheel "
                  f"(1/s), rate of the {params.perfect_case} (1/s)")
    sim_columns = {k: d[v] for k, v in (("T_in", "T_sim"), ("V0_in_per_s", "V0_sim"),
                                        ("E_r_per_s", "E_r_at_sim"), ("E_max_per_s", "E_max_at_sim"),
                                        ("E_max_full_per_s", "E_max_full_at_sim"),
                                        ("F_x_lb", "F_x_sim"),
                                        ("rate_unbalanced_sim_per_s", "rate_unbalanced_sim"),
                                        ("rate_reference_sim_per_s", "rate_reference_sim"))}
    return [save_png(fig, out_dir / "fig16_resonance_line.png"),
            save_csv(out_dir / "fig16_resonance_line.csv", header, columns),
            save_csv(out_dir / "fig16_full_model.csv", full_header, full_columns),
            save_csv(out_dir / "fig16_rolling_wheel.csv", rolling_header, rolling_columns),
            save_csv(out_dir / "fig16_simulations.csv", sim_header, sim_columns)]


@figure("17")
def fig17(params: Parameters, out_dir: Path) -> list[Path]:
    """Fig. 17: E_max against V0 at constant trail, reference and unbalanced
    (Eq. 24, and the full model near omega_c = 2 omega_s)."""
    d = trail_section(params)
    fig, (ax, zoom) = _subplots(1, 2, figsize=(13.0, 5.4), width_ratios=(3, 2))
    resonance = d["resonance"][2]
    for a in (ax, zoom):
        a.plot(d["V0"], d["E_r"], color="tab:blue", lw=1.8, label=f"{params.perfect_case}, $E_r$")
        a.plot(d["V0"], d["E_max"], color="tab:red", lw=1.4,
               label="unbalanced wheel ($e_1$ = 0.25 in), $E_{max}$ (Floquet, Eq. 24)")
        a.plot(d["V0_full"], d["E_max_full"], color="tab:red", lw=1.4, ls="--",
               label="unbalanced wheel, $E_{max}$ (Floquet, full model along its rolling orbit)")
        for h, style, colour, name in ((1, ":", "tab:purple", r"$\omega_c = \omega_s$"),
                                       (2, "-.", "tab:green", r"$\omega_c = 2\,\omega_s$")):
            if np.isfinite(d["resonance"][h]):
                a.axvline(d["resonance"][h], color=colour, ls=style, lw=1.2,
                          label=f"{name} ($V_0$ = {d['resonance'][h]:.0f} in/s)")
        a.set_xlabel("forward speed $V_0$ (in/s)")
        a.set_ylabel("$E_{max}$ (1/s)")
    ax.set_xlim(d["V0"][0], d["V0"][-1])
    ax.legend(fontsize=9, loc="lower left")
    if np.isfinite(resonance):
        near = np.abs(d["V0"] - resonance) <= 80.0
        zoom.set_xlim(resonance - 80.0, resonance + 80.0)
        values = np.concatenate([d["E_r"][near], d["E_max"][near], d["E_max_full"]])
        pad = 0.1 * np.ptp(values) + 0.05
        zoom.set_ylim(values.min() - pad, values.max() + pad)
        zoom.set_title("zoom near $\\omega_c = 2\\,\\omega_s$", fontsize=10)
    _finish(fig, (ax, zoom), f"Fig. 17  Stability at constant trail, $T$ = {d['T']:g} in",
            f"$\\omega = \\omega_c = V_0/R_e$, $\\delta_N$ from Eq. 29-30 (loads.normal_load); "
            f"$N_0$ = {params.N0:g} lb; trail our choice")
    header = (f"Fig. 17: T = {d['T']!r} in, N0 = {params.N0!r} lb, unbalanced wheel e1 = 0.25 in\n"
              "columns: V0 (in/s), E_r (1/s, reference), E_max (1/s, unbalanced, Floquet), delta_N (lb), "
              "omega (rad/s), Liouville error, Magnus steps")
    columns = {"V0_in_per_s": d["V0"], "E_r_per_s": d["E_r"], "E_max_per_s": d["E_max"],
               "delta_N_lb": d["delta_N"], "omega_rad_per_s": d["omega"],
               "liouville_error": d["liouville_error"], "n_steps": d["n_steps"]}
    full_header = (f"Fig. 17 full-model curve (orbit.orbit_exponents), T = {d['T']!r} in, e1 = 0.25 in\n"
                   "columns: V0 (in/s), E_max (1/s, full model along its rolling orbit), "
                   "Liouville error")
    full_columns = {"V0_in_per_s": d["V0_full"], "E_max_full_per_s": d["E_max_full"],
                    "liouville_error": d["liouville_error_full"]}
    return [save_png(fig, out_dir / "fig17_constant_trail.png"),
            save_csv(out_dir / "fig17_constant_trail.csv", header, columns),
            save_csv(out_dir / "fig17_full_model.csv", full_header, full_columns)]
