"""The nonlinear Fig. 10: the steady wobble shimmy of the friction-limited
variant continued in V0 (`forced_cycles.forced_branch`) against the linear
curves of Fig. 10 (`forced.wobble_response`), beyond the paper.

``|psi_1| / beta`` (the first harmonic of psi at omega_c per unit wobble)
against V0 for the wobbles ``BETAS`` at the trail ``TRAIL``: at the small
wobble of the project's Fig. 10 simulations (`forced.DEFAULT_BETA`) the
curve is the linear one; at larger wobbles the peak near the resonance
(Eq. 27) is lower (the response saturates) and leans towards lower speed
until the curve folds back: between its two folds three responses coexist
(the middle one unstable) and the steady shimmy jumps there as the speed
is swept.  Stable responses are drawn solid, unstable dashed, folds marked.

`amplitude_map_figure` draws the amplitude map of `shimmy_map` (a sweep
Dataset of the quantity ``amplitude``) with the linear boundary of Fig. 9.

The report's figure ``10-nonlinear`` (registered with ``beyond=True``,
`fig10_nonlinear_figure`) draws the two finite wobbles ``REPORT_BETAS``
only, against the linear curve (the small-wobble branch is that curve to
~1e-4 and costs as much as the others, about 30 s a branch on an idle
2-core machine).  All three: call `nonlinear_fig10` directly, or ``python
-m wheelshimmy.figures_forced_nonlinear OUT_DIR``.  The amplitude map is not
registered (a 9 x 12 map took 97 s on the loaded machine): call
`amplitude_map_figure` on a sweep.
"""
from __future__ import annotations

import json
import sys
from pathlib import Path

import numpy as np

from . import forced, forced_cycles
from .figures import figure, save_csv, write_atomically
from .params import Parameters

MODEL = "friction"
"""The variant: friction-limited tire, the paper's otherwise."""
TRAIL = 6.0
"""Trail (in): the least damped of Fig. 10's trails, the highest resonance peak."""
BETAS = (forced.DEFAULT_BETA, 1e-2, 3e-2)
"""Wobbles (rad): the project's Fig. 10 value (linear regime) and two
finite ones (0.57 and 1.7 degrees) where the peak saturates and folds."""
REPORT_BETAS = BETAS[1:]
"""Wobbles (rad) of the report's figure: the two finite ones."""


def nonlinear_fig10(params: Parameters, out_dir: Path, *, trail: float = TRAIL,
                    betas=BETAS, V0_range=forced.V0_RANGE, model: str = MODEL) -> list[Path]:
    """Write ``fig10_nonlinear.png``, ``fig10_nonlinear.csv`` (every
    branch point: beta, V0, |psi_1|/beta, stability, fold; the folds are
    listed in its header) and ``fig10_nonlinear.json`` (`forced_summary`)
    and return their paths."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    out_dir = Path(out_dir)
    base = params.replace(T=trail)
    branches = [forced_cycles.forced_branch(base.replace(beta=b), model, V0_range)
                for b in betas]
    speeds = np.linspace(float(V0_range[0]), float(V0_range[1]), 461)
    linear = np.array([forced.wobble_response(base, V0, trail) for V0 in speeds])

    fig, ax = plt.subplots(figsize=(9.0, 5.6), layout="constrained")
    ax.plot(speeds, linear, color="0.2", lw=2.6, alpha=0.35, label="linear theory (Fig. 10)")
    colours = ("tab:blue", "tab:orange", "tab:red", "tab:green", "tab:purple")
    for k, br in enumerate(branches):
        c = colours[k % len(colours)]
        _plot_branch(ax, br, c, f"beta = {br.params.beta:g} rad, {model} tire")
        for v in br.folds:
            i = int(np.argmin(np.abs(br.V0 - v) + np.where(br.label == "fold", 0, np.inf)))
            ax.plot(br.V0[i], br.response[i], "o", color=c, ms=6, mfc="white", mew=1.5)
    ax.plot([], [], "o", color="0.3", mfc="white", label="fold (jump)")
    ax.plot([], [], color="0.3", ls="--", label="unstable response")
    ax.set_xlim(*V0_range)
    ax.set_ylim(0, None)
    ax.set_xlabel("forward speed $V_0$ (in/s)")
    ax.set_ylabel(r"$|\psi_1|\,/\,\beta$ (rad/rad)")
    ax.set_title(f"Fig. 10, nonlinear: out-of-true wheel, T = {trail:g} in, {model} tire")
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8.5, loc="upper right")
    fig.text(0.5, 0.005, f"$N_0$ = {params.N0:g} lb, $\\mu$ = {params.mu:g}; spin held at "
             "$\\theta' = -V_0/R_e$ (Eq. 23); periodic orbits by shooting and continuation",
             ha="center", va="bottom", fontsize=7.5)
    fig.get_layout_engine().set(h_pad=0.25)
    png = out_dir / "fig10_nonlinear.png"
    try:
        write_atomically(png, lambda tmp: fig.savefig(tmp, format="png", dpi=150))
    finally:
        plt.close(fig)
    rows = np.vstack([np.column_stack([np.full(len(br.V0), br.params.beta), br.V0, br.response,
                                       br.stable.astype(float), (br.label == "fold")])
                      for br in branches])
    header = (f"nonlinear Fig. 10, model {model}, T = {trail!r} in, N0 = {params.N0!r} lb\n"
              "columns: beta (rad), V0 (in/s), |psi_1|/beta (rad/rad), stable (1/0), fold (1/0)\n"
              + "\n".join(f"beta = {br.params.beta:g}: folds at V0 = "
                          f"{', '.join(f'{v:.6g}' for v in br.folds) or 'none'} in/s; "
                          f"{len(br.V0)} points in {br.seconds:.0f} s; end: {br.stop_reason}"
                          for br in branches))
    csv = save_csv(out_dir / "fig10_nonlinear.csv", header,
                   ["beta_rad", "V0_in_per_s", "response", "stable", "fold"], rows)
    summary = forced_summary(branches, speeds, linear)
    summary.update({"model": model, "T": trail, "V0_range": [float(v) for v in V0_range]})
    text = json.dumps(summary, indent=2) + "\n"
    js = write_atomically(out_dir / "fig10_nonlinear.json",
                          lambda tmp: tmp.write_text(text, encoding="utf-8"))
    return [png, csv, js]


def forced_summary(branches, speeds, linear) -> dict:
    """The numbers of a nonlinear Fig. 10: the linear curve's peak
    (``linear_peak``: |Y_psi| and V0 in/s, on the grid ``speeds``) and per
    branch (`forced_cycles.forced_branch`) its wobble beta (rad), the peak
    |psi_1|/beta over its stable responses and its V0, the folds (V0 in/s),
    the number of points, seconds and why it ended."""
    i = int(np.nanargmax(linear))
    rows = []
    for br in branches:
        stable = np.flatnonzero(br.stable)
        j = stable[np.argmax(br.response[stable])] if len(stable) else None
        rows.append({"beta": float(br.params.beta),
                     "peak": None if j is None else float(br.response[j]),
                     "peak_V0": None if j is None else float(br.V0[j]),
                     "folds": [float(v) for v in br.folds], "points": int(len(br.V0)),
                     "seconds": float(br.seconds), "stop_reason": str(br.stop_reason)})
    return {"linear_peak": {"response": float(linear[i]), "V0": float(speeds[i])},
            "branches": rows}


@figure("10-nonlinear", beyond=True)
def fig10_nonlinear_figure(params: Parameters, out_dir: Path) -> list[Path]:
    """The nonlinear Fig. 10: |psi_1|/beta of the out-of-true wheel's steady
    shimmy with the friction-limited tire at T = 6 in, continued in V0 for
    two finite wobbles (`REPORT_BETAS`; `forced_cycles.forced_branch`; stable solid,
    unstable dashed, folds circled), against the linear curve of Fig. 10
    (`forced.wobble_response`)."""
    return nonlinear_fig10(params, out_dir, betas=REPORT_BETAS)


def _plot_branch(ax, br, colour, label):
    """Stable pieces solid, unstable dashed (segments joined at the changes)."""
    first = True
    start = 0
    for i in range(1, len(br.V0) + 1):
        if i == len(br.V0) or br.stable[i] != br.stable[start]:
            j = min(i + 1, len(br.V0))
            ax.plot(br.V0[start:j], br.response[start:j], color=colour, lw=1.5,
                    ls="-" if br.stable[start] else "--", label=label if first else None)
            first, start = False, i


if __name__ == "__main__":
    for path in nonlinear_fig10(Parameters.paper(), Path(sys.argv[1] if len(sys.argv) > 1
                                                          else ".")):
        print(path)


def amplitude_map_figure(ds, params: Parameters, out_dir: Path) -> list[Path]:
    """The amplitude map (a Dataset of the sweep quantity ``amplitude``,
    `shimmy_map`) as ``amplitude_map.png`` and ``amplitude_map.csv``: the
    stable cycle's steer amplitude over (V0, T), 0 where the gear rolls
    straight, bistable points framed, points without a settled answer
    marked by their outcome, and the linear stability boundary E_max = 0 of
    [B] (Eq. 24, Fig. 9) for comparison."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from . import linear, shimmy_map

    out_dir = Path(out_dir)
    V0, T = ds.V0.values, ds.T.values
    amplitude = ds.amplitude.values
    fig, ax = plt.subplots(figsize=(9.0, 5.6), layout="constrained")
    mesh = ax.pcolormesh(V0, T, np.ma.masked_invalid(amplitude), shading="nearest",
                         cmap="viridis")
    fig.colorbar(mesh, ax=ax, label="stable shimmy amplitude (half peak-to-peak of psi, rad)")
    j, i = np.nonzero(ds.bistable.values == 1)
    if j.size:
        ax.plot(V0[i], T[j], "s", ms=11, mfc="none", mec="w", mew=2.0,
                label="bistable: rolling straight and the cycle")
    for code, marker in ((2, "^"), (3, "x"), (4, "v")):
        j, i = np.nonzero(ds.outcome.values == code)
        if j.size:
            ax.plot(V0[i], T[j], marker, color="tab:red", ms=6,
                    label=shimmy_map.OUTCOMES[code])
    stab = linear.stability_map(params, np.linspace(V0[0], V0[-1], 200),
                                np.linspace(T[0], T[-1], 120))
    ax.contour(stab.V0, stab.T, stab.E_max, levels=[0.0], colors="w", linewidths=1.2,
               linestyles="--")
    ax.plot([], [], "--", color="0.4", label="linear boundary E_max = 0 ([B], Fig. 9)")
    ax.set_xlabel("forward speed $V_0$ (in/s)")
    ax.set_ylabel("trail $T$ (in)")
    ax.set_title(f"Shimmy amplitude, perfect wheel, model {ds.attrs.get('model_variant', '')}")
    ax.legend(fontsize=8, loc="upper right")
    png = out_dir / "amplitude_map.png"
    try:
        write_atomically(png, lambda tmp: fig.savefig(tmp, format="png", dpi=150))
    finally:
        plt.close(fig)
    Tg, Vg = np.meshgrid(T, V0, indexing="ij")
    header = ("amplitude map: stable shimmy amplitude by simulation to steady state "
              f"(shimmy_map), model {ds.attrs.get('model_variant', '')}\n"
              "columns: T (in), V0 (in/s), amplitude from psi_large (rad), from psi_small "
              "(rad), bistable (1/0), outcome from psi_large ("
              + ", ".join(f"{k}: {o}" for k, o in enumerate(shimmy_map.OUTCOMES)) + ")")
    csv = save_csv(out_dir / "amplitude_map.csv", header,
                   ["T_in", "V0_in_per_s", "amplitude", "amplitude_small", "bistable", "outcome"],
                   np.column_stack([Tg.ravel(), Vg.ravel(), amplitude.ravel(),
                                    ds.amplitude_small.values.ravel(),
                                    ds.bistable.values.ravel(), ds.outcome.values.ravel()]))
    return [png, csv]
