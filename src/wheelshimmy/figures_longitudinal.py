"""Figures of the paper's ref. [15] results (Section 3, "The Effect of
Accelerations and Braking-Traction Forces on Wheel Shimmy"); the paper
prints no figure for them, so the keys are names, not numbers:

* ``"acceleration"``: psi(t) of full-model runs along the take-off and
  landing paths (`longitudinal.TAKE_OFF`, `LANDING`) with the predicted
  envelope psi0 exp(int E_r dt), the windowed growth rate against E_r at
  the instantaneous speed, and what separates them (adiabatic lag, load
  shift) within the tolerance.
* ``"braking"``: the stability boundary E_r = 0 for F_x = 0 and braking and
  traction forces of 10 % and 20 % of N0, and the map of the change of E_r
  for the 20 % braking force.

Each writes a PNG, CSVs of the plotted data and a markdown fragment of
"Results of ref. [15] reproduced" (``ref15_acceleration.md``,
``ref15_braking.md``), all atomically.
"""
from __future__ import annotations

from pathlib import Path

import numpy as np

from .figures import figure, save_csv, save_png, write_atomically
from .longitudinal import (NEGLIGIBLE_RATE, REPORT_TITLE, acceleration_report, braking_grid,
                           braking_report, standard_runs)
from .params import Parameters

_STABLE, _UNSTABLE = "#cfe3f5", "#f7d0c8"
_CASE_COLOURS = {-0.2: "#08519c", -0.1: "#6baed6", 0.1: "#fc9272", 0.2: "#cb181d"}


def _pyplot():
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    return plt


def _write_markdown(path: Path, text: str) -> Path:
    return write_atomically(path, lambda tmp: tmp.write_text(f"{REPORT_TITLE}\n\n{text}\n"))


def _shade_stability(ax, t, E_r) -> None:
    """Shade the times where the reference case is stable / unstable."""
    ax.fill_between(t, 0, 1, where=E_r < 0, color=_STABLE, transform=ax.get_xaxis_transform(), lw=0)
    ax.fill_between(t, 0, 1, where=E_r >= 0, color=_UNSTABLE, transform=ax.get_xaxis_transform(), lw=0)


@figure("acceleration")
def acceleration_figure(params: Parameters, out_dir: Path) -> list[Path]:
    """psi(t) with the predicted envelope, and the growth rates, along the
    take-off and landing paths (ref. [15]: the effect of a constant
    acceleration is negligible)."""
    plt = _pyplot()
    runs = standard_runs(params)
    fig, axes = plt.subplots(3, 2, figsize=(13.0, 10.0), layout="constrained",
                             gridspec_kw={"height_ratios": [1.3, 1.0, 0.8]})
    for col, run in enumerate(runs):
        p, t = run.path, run.t
        top, mid, bottom = axes[:, col]
        for ax in (top, mid, bottom):
            _shade_stability(ax, t, run.E_r)
            ax.set_xlim(t[0], t[-1])
            ax.grid(alpha=0.3)
        # psi(t) on a symmetric log scale, so decay and growth show alike
        decades = np.arange(np.floor(np.log10(run.envelope.min())),
                            np.ceil(np.log10(max(run.envelope.max(), np.abs(run.psi).max()))) + 1)
        floor = 10.0 ** (decades[0] - 1)
        top.plot(t, run.psi, color="0.25", lw=0.5, label=r"$\psi(t)$, full model (Eq. 21)")
        top.plot(t, run.envelope, color="tab:green", lw=2.0, ls="--",
                 label=r"predicted envelope $\pm\psi_0\,\exp\int E_r\,dt$")
        top.plot(t, -run.envelope, color="tab:green", lw=2.0, ls="--")
        top.set_yscale("symlog", linthresh=floor, linscale=0.25)
        top.set_yticks(np.concatenate([-10.0 ** decades[::-1], [0.0], 10.0 ** decades]))
        top.yaxis.set_minor_locator(plt.NullLocator())
        top.set_ylabel(r"steer angle $\psi$ (rad)")
        top.set_title(f"{p.name}: $T$ = {p.T:g} in, $V_0$ = {p.V_start:g} $\\to$ {p.V_end:g} in/s, "
                      f"$a$ = {p.a:+g} in/s$^2$ ({p.a / params.g:+.2f} g)", fontsize=11)
        top.legend(loc="lower left", fontsize=8.5, framealpha=0.9)
        secondary = top.secondary_xaxis("top", functions=(lambda s, p=p: p.V_start + p.a * s,
                                                          lambda v, p=p: (v - p.V_start) / p.a))
        secondary.set_xlabel("instantaneous speed $V_0 + a t$ (in/s)")
        # growth rates
        w = run.windows
        mid.axhline(0.0, color="black", lw=0.8)
        mid.plot(t, run.E_r, color="tab:blue", lw=2.0, label=r"$E_r$ of [B] at $V_0 + a t$ (quasi-static)")
        mid.plot(w.t, w.rate, "o", ms=3.5, color="tab:red",
                 label=f"simulated, {w.window:g} s windows")
        mid.set_ylabel("growth rate (1/s)")
        mid.legend(loc="best", fontsize=8.5, framealpha=0.9)
        # what separates them
        bottom.axhline(0.0, color="black", lw=0.8)
        bottom.fill_between(w.t, -run.tolerance, run.tolerance, color="0.85", label="tolerance")
        bottom.plot(w.t, run.deviation, "o", ms=3.5, color="tab:red", label="simulated $-$ $E_r$")
        bottom.plot(w.t, run.adiabatic + run.quasi_static - run.E_r_windows, color="black", lw=1.2,
                    label="adiabatic lag + quasi-static shift")
        bottom.plot(w.t, run.adiabatic, color="tab:purple", lw=1.0, ls="--", label="adiabatic lag $a\\kappa$")
        bottom.plot(w.t, run.load_shift, color="tab:orange", lw=1.0, ls=":",
                    label=f"load shift ($N$ = {run.N_accelerated:.1f} lb)")
        bottom.set_ylabel("difference (1/s)")
        bottom.set_xlabel("time $t$ (s)")
        bottom.legend(loc="best", fontsize=7.5, ncol=2, framealpha=0.9)
    fig.suptitle("Ref. [15]: constant acceleration -- shimmy follows $E_r$ of Fig. 9 at the "
                 "instantaneous speed (blue: stable, red: unstable)", fontsize=12)
    header_lines = [f"ref. [15], constant acceleration; full model (Eq. 21), N0 = {params.N0!r} lb"]
    blocks, columns = [], []
    for run in runs:
        tag = run.path.name.split()[0].replace("-", "")
        w = run.windows
        header_lines.append(f"{tag}: T = {run.path.T!r} in, V0 {run.path.V_start!r} -> "
                            f"{run.path.V_end!r} in/s, a = {run.path.a!r} in/s^2, psi0 = {run.psi0!r} rad")
        blocks += [w.t, run.path.V_start + run.path.a * w.t, w.rate, run.E_r_windows, run.adiabatic,
                   run.quasi_static, run.load_shift, run.tolerance, w.amplitude,
                   np.interp(w.t, run.t, run.envelope)]
        columns += [f"{tag}_{c}" for c in ("t_s", "V_in_per_s", "rate_sim_per_s", "E_r_per_s",
                                           "adiabatic_per_s", "quasi_static_E_r_per_s",
                                           "load_shift_per_s", "tolerance_per_s",
                                           "envelope_sim_rad", "envelope_pred_rad")]
    series, series_columns = [], []
    for run in runs:
        tag = run.path.name.split()[0].replace("-", "")
        every = slice(None, None, _SERIES_STRIDE)
        series += [run.t[every], run.V[every], run.psi[every], run.E_r[every], run.envelope[every]]
        series_columns += [f"{tag}_{c}" for c in ("t_s", "V_in_per_s", "psi_rad", "E_r_per_s",
                                                  "envelope_pred_rad")]
    header = "\n".join(header_lines)
    report = acceleration_report(params, runs)
    return [save_png(fig, out_dir / "ref15_acceleration.png"),
            save_csv(out_dir / "ref15_acceleration.csv",
                     header + "\none row per growth-rate window (nan: the shorter run has no more)",
                     columns, _padded(blocks)),
            save_csv(out_dir / "ref15_acceleration_psi.csv",
                     header + f"\npsi(t) every {_SERIES_STRIDE} output samples (nan: the shorter run "
                     "has ended)", series_columns, _padded(series)),
            _write_markdown(out_dir / "ref15_acceleration.md", report)]


_SERIES_STRIDE = 2
"""psi(t) is written every second output sample (1 ms; 70-130 per shimmy period)."""


def _padded(columns: list[np.ndarray]) -> np.ndarray:
    """Columns of different lengths side by side, the short ones padded with NaN."""
    n = max(c.size for c in columns)
    return np.column_stack([np.pad(c.astype(float), (0, n - c.size), constant_values=np.nan)
                            for c in columns])


@figure("braking")
def braking_figure(params: Parameters, out_dir: Path) -> list[Path]:
    """The stability boundary E_r = 0 with braking and traction forces, and
    the change of E_r for 20 % braking (ref. [15])."""
    from matplotlib.colors import TwoSlopeNorm
    from matplotlib.lines import Line2D
    from matplotlib.patches import Patch

    plt = _pyplot()
    ds = braking_grid(params)
    V0, T = ds["V0"].values, ds["T"].values
    E_ref = ds["E_r_ref"].values
    fig, (left, right) = plt.subplots(1, 2, figsize=(14.0, 6.2), layout="constrained")
    left.contourf(V0, T, E_ref, levels=[-np.inf, 0.0, np.inf], colors=[_STABLE, _UNSTABLE])
    handles = [Patch(color=_STABLE, label="stable, reference ($E_r < 0$)"),
               Patch(color=_UNSTABLE, label="unstable, reference")]
    for k, fraction in enumerate(ds["fraction"].values):
        colour = _CASE_COLOURS.get(round(float(fraction), 3), "tab:gray")
        style = "--" if fraction < 0 else "-."
        left.contour(V0, T, ds["E_r"].values[k], levels=[0.0], colors=[colour], linewidths=1.6,
                     linestyles=style)
        kind = "braking" if fraction < 0 else "traction"
        handles.append(Line2D([], [], color=colour, ls=style, lw=1.6,
                              label=f"{kind} $F_x$ = {fraction:+g} $N_0$ ({fraction * params.N0:+.0f} lb)"))
    left.contour(V0, T, E_ref, levels=[0.0], colors="black", linewidths=2.2)
    handles.insert(2, Line2D([], [], color="black", lw=2.2, label="$E_r = 0$, $F_x = 0$"))
    left.set_xlabel("forward speed $V_0$ (in/s)")
    left.set_ylabel("trail $T$ (in)")
    left.set_title("Stability boundary $E_r = 0$ with a force $F_x$ at the contact point", fontsize=11)
    left.legend(handles=handles, loc="lower left", fontsize=8.5, framealpha=0.9)
    # zoom on the top of the boundary
    inset = left.inset_axes([0.55, 0.71, 0.43, 0.27])
    zoom = (V0 > 500) & (V0 < 1400)
    tz = (T > 5.0) & (T < 5.9)
    for k, fraction in enumerate(ds["fraction"].values):
        colour = _CASE_COLOURS.get(round(float(fraction), 3), "tab:gray")
        inset.contour(V0[zoom], T[tz], ds["E_r"].values[k][np.ix_(tz, zoom)], levels=[0.0],
                      colors=[colour], linewidths=1.4, linestyles="--" if fraction < 0 else "-.")
    inset.contour(V0[zoom], T[tz], E_ref[np.ix_(tz, zoom)], levels=[0.0], colors="black", linewidths=1.8)
    inset.set_facecolor("white")
    inset.tick_params(labelsize=7)
    inset.grid(alpha=0.3)
    # the change of E_r for the strongest braking force
    k = int(np.argmin(ds["fraction"].values))
    fraction, delta = float(ds["fraction"].values[k]), ds["delta_E_r"].values[k]
    bound = float(np.abs(delta).max())
    image = right.pcolormesh(V0, T, delta, cmap="RdBu_r", norm=TwoSlopeNorm(0.0, -bound, bound),
                             shading="auto")
    fig.colorbar(image, ax=right, label=r"$\Delta E_r$ (1/s)")
    right.contour(V0, T, E_ref, levels=[0.0], colors="black", linewidths=2.0)
    reversed_ = np.sign(delta) != np.sign(fraction)
    if reversed_.any():
        right.contourf(V0, T, reversed_.astype(float), levels=[0.5, 1.5], colors="none", hatches=["////"])
        right.contour(V0, T, reversed_.astype(float), levels=[0.5], colors="0.2", linewidths=0.8)
    right.contour(V0, T, np.abs(delta), levels=[NEGLIGIBLE_RATE], colors="tab:green", linewidths=1.2)
    right.legend(handles=[Line2D([], [], color="black", lw=2.0, label="$E_r = 0$, reference"),
                          Patch(facecolor="white", edgecolor="0.2", hatch="////",
                                label=r"$\Delta E_r > 0$ (braking destabilises)"),
                          Line2D([], [], color="tab:green", lw=1.2,
                                 label=f"$|\\Delta E_r|$ = {NEGLIGIBLE_RATE:g} 1/s (negligible below)")],
                 loc="upper right", fontsize=8.5, framealpha=0.9)
    right.set_xlabel("forward speed $V_0$ (in/s)")
    right.set_ylabel("trail $T$ (in)")
    right.set_title(f"Change of $E_r$ for braking $F_x$ = {fraction:+g} $N_0$ "
                    f"(reference $E_r$ spans {E_ref.min():.1f} to {E_ref.max():.1f} 1/s)", fontsize=11)
    fig.suptitle("Ref. [15]: braking stabilises, traction destabilises, slightly "
                 "([B] of Eq. 24, $B_{41}$ += $F_x\\cos\\nu/I_\\psi$)", fontsize=12)
    Vg, Tg = np.meshgrid(V0, T)
    columns = ["V0_in_per_s", "T_in", "E_r_ref_per_s"] + [
        f"delta_E_r_Fx_{f:+g}N0_per_s" for f in ds["fraction"].values]
    data = np.column_stack([Vg.ravel(), Tg.ravel(), E_ref.ravel()]
                           + [ds["delta_E_r"].values[i].ravel() for i in range(ds["fraction"].size)])
    header = (f"ref. [15], braking-traction forces: E_r of [B] (Eq. 24) with F_x at the contact point, "
              f"N0 = {params.N0!r} lb\ncolumns: V0 (in/s), T (in), reference E_r (1/s), change of E_r "
              "for each F_x/N0 (1/s)")
    report = braking_report(params, ds)
    return [save_png(fig, out_dir / "ref15_braking.png"),
            save_csv(out_dir / "ref15_braking.csv", header, columns, data),
            _write_markdown(out_dir / "ref15_braking.md", report)]
