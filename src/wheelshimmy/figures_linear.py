"""Figures 9 and 11: the reference-case stability diagram in the V0-T plane
and the resonance curves over it.

The plotted ranges, V0 in [50, 3000] in/s and T in [0, 8] in, are our
choice (the paper's axes are not recoverable from the OCR'd copy) and are
stated on the figures.  Each figure writes a PNG and a CSV of the plotted
data; both are written to a temporary file first and moved into place, so
a reader never sees a half-written file.
"""
from __future__ import annotations

from pathlib import Path

import numpy as np

from .figures import figure, save_csv, save_png
from .linear import NoResonanceError, resonance_speed, stability_map
from .params import Parameters

V0_RANGE = (50.0, 3000.0)
"""Plotted forward speeds (in/s), our choice."""
T_RANGE = (0.0, 8.0)
"""Plotted trails (in), our choice."""

_V0_POINTS, _T_POINTS = 201, 161
_RESONANCE_TRAILS = 81
_E_R_LEVELS = (-30, -20, -10, -5, 5, 10)
_OMEGA_LEVELS = (20, 30, 40, 50, 60, 70, 80, 90, 100)
_STABLE, _UNSTABLE = "#cfe3f5", "#f7d0c8"


def _grid(params: Parameters):
    V0 = np.linspace(*V0_RANGE, _V0_POINTS)
    T = np.linspace(*T_RANGE, _T_POINTS)
    return stability_map(params, V0, T)


def _stability_diagram(ax, ds, *, contours: bool) -> list:
    """Shade the stable (E_max < 0: every eigenvalue of [B] decays) and
    unstable regions, draw E_r = 0 and, with ``contours``, labelled contours
    of E_r and omega_s; the legend handles.  (On the paper's plane the real
    eigenvalues are negative, so E_max and E_r have the same sign and the
    E_r = 0 line bounds the regions: tests/test_validity.py.)"""
    from matplotlib.lines import Line2D
    from matplotlib.patches import Patch

    V0, T = ds["V0"].values, ds["T"].values
    E_r, omega_s = ds["E_r"].values, ds["omega_s"].values
    ax.contourf(V0, T, ds["E_max"].values, levels=[-np.inf, 0.0, np.inf], colors=[_STABLE, _UNSTABLE])
    ax.contour(V0, T, E_r, levels=[0.0], colors="black", linewidths=2.2)
    handles = [Patch(color=_STABLE, label="stable ($E_{max} < 0$)"),
               Patch(color=_UNSTABLE, label="unstable ($E_{max} > 0$)"),
               Line2D([], [], color="black", lw=2.2, label="$E_r = 0$")]
    if contours:
        er = ax.contour(V0, T, E_r, levels=_E_R_LEVELS, colors="0.3", linewidths=0.9,
                        linestyles="solid", negative_linestyles="solid")
        ax.clabel(er, fmt="%g", fontsize=8, inline_spacing=3)
        om = ax.contour(V0, T, omega_s, levels=_OMEGA_LEVELS, colors="tab:blue",
                        linewidths=0.9, linestyles="--")
        ax.clabel(om, fmt="%g", fontsize=8, inline_spacing=3)
        handles += [Line2D([], [], color="0.3", lw=0.9, label="$E_r$ (1/s)"),
                    Line2D([], [], color="tab:blue", lw=0.9, ls="--", label=r"$\omega_s$ (rad/s)")]
    ax.set_xlim(*V0_RANGE)
    ax.set_ylim(*T_RANGE)
    ax.set_xlabel("forward speed $V_0$ (in/s)")
    ax.set_ylabel("trail $T$ (in)")
    return handles


def _new_figure():
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    return plt.subplots(figsize=(10.0, 6.0), layout="constrained")


def _note(params: Parameters) -> str:
    return (f"{params.perfect_case}, [B] of Eq. 24, $N_0$ = {params.N0:g} lb; "
            f"plotted ranges $V_0$ in [{V0_RANGE[0]:g}, {V0_RANGE[1]:g}] in/s, "
            f"$T$ in [{T_RANGE[0]:g}, {T_RANGE[1]:g}] in (our choice)")


@figure("9")
def stability_diagram(params: Parameters, out_dir: Path) -> list[Path]:
    """Fig. 9: stable and unstable regions of the shimmy mode in the V0-T
    plane with contours of E_r and omega_s (`stability_map`)."""
    ds = _grid(params)
    fig, ax = _new_figure()
    handles = _stability_diagram(ax, ds, contours=True)
    ax.legend(handles=handles, loc="upper left", bbox_to_anchor=(1.01, 1.0), fontsize=9,
              borderaxespad=0.0)
    ax.set_title(f"Fig. 9  Stability diagram, {params.perfect_case}")
    fig.text(0.5, 0.005, _note(params), ha="center", va="bottom", fontsize=7.5)
    fig.get_layout_engine().set(h_pad=0.25)
    V0, T = np.meshgrid(ds["V0"].values, ds["T"].values)
    data = np.column_stack([V0.ravel(), T.ravel(), ds["E_r"].values.ravel(), ds["omega_s"].values.ravel()])
    header = (f"Fig. 9: shimmy mode E_r +- i omega_s of [B] (Eq. 24), N0 = {params.N0!r} lb\n"
              "columns: V0 (in/s), T (in), E_r (1/s; > 0 unstable), omega_s (rad/s)")
    return [save_png(fig, out_dir / "fig09_stability_diagram.png"),
            save_csv(out_dir / "fig09_stability_diagram.csv", header,
                      ["V0_in_per_s", "T_in", "E_r_per_s", "omega_s_rad_per_s"], data)]


def _resonance_curve(params: Parameters, T, harmonic: int) -> np.ndarray:
    """V0 (in/s) solving Eq. 27 at each trail; NaN where the range has no root."""
    speeds = np.full(len(T), np.nan)
    for k, trail in enumerate(T):
        try:
            speeds[k] = resonance_speed(params, trail, harmonic, V0_RANGE)
        except NoResonanceError:
            pass
    return speeds


@figure("11")
def resonance_curves(params: Parameters, out_dir: Path) -> list[Path]:
    """Fig. 11: the resonance curves omega_c = omega_s and omega_c = 2 omega_s
    (omega_c = V0/R_e, Eqs. 26-27) over the stability diagram."""
    ds = _grid(params)
    T = np.linspace(*T_RANGE, _RESONANCE_TRAILS)
    first, second = _resonance_curve(params, T, 1), _resonance_curve(params, T, 2)
    fig, ax = _new_figure()
    handles = _stability_diagram(ax, ds, contours=False)
    handles += ax.plot(first, T, color="tab:purple", lw=2.0, label=r"$\omega_c = \omega_s$ (Eq. 27)")
    handles += ax.plot(second, T, color="tab:green", lw=2.0, ls="-.", label=r"$\omega_c = 2\,\omega_s$")
    ax.legend(handles=handles, loc="upper left", bbox_to_anchor=(1.01, 1.0), fontsize=9,
              borderaxespad=0.0)
    ax.set_title("Fig. 11  Resonance curves, $\\omega_c = V_0/R_e$ (Eq. 26)")
    fig.text(0.5, 0.005, _note(params) + f"; $R_e$ = {params.R_e:.4g} in",
             ha="center", va="bottom", fontsize=7.5)
    fig.get_layout_engine().set(h_pad=0.25)
    header = (f"Fig. 11: resonance speeds, V0/R_e = harmonic * omega_s(V0, T) (Eq. 27), "
              f"N0 = {params.N0!r} lb, R_e = {params.R_e!r} in\n"
              "columns: T (in), V0 for harmonic 1 (in/s), V0 for harmonic 2 (in/s); "
              "nan: no root in the plotted range. Background: fig09_stability_diagram.csv")
    return [save_png(fig, out_dir / "fig11_resonance_curve.png"),
            save_csv(out_dir / "fig11_resonance_curve.csv", header,
                      ["T_in", "V0_omega_c_eq_omega_s", "V0_omega_c_eq_2omega_s"],
                      np.column_stack([T, first, second]))]
