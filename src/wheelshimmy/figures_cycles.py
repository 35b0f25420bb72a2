"""The bifurcation diagram of the shimmy cycles (issue 13, section 4): max
abs(psi) of the limit cycles against the free parameter, from the branch
datasets of `hopf.branch_dataset`.

Stable cycles are solid, unstable ones dashed; steady rolling is the line
at 0 (solid where the equilibrium is stable, dashed where it is not, from
its largest eigenvalue real part E_max if given); Hopf points are circles
on it, folds of cycles triangles, period doublings and tori squares;
long-simulation points (the amplitude the free 8-state model settles on,
`hopf.long_simulation`) are crosses.  The bistable ranges are where a
stable cycle coexists with stable rolling: they are shaded.

The report's figures ``cycles`` and ``cycles-damped`` (registered with
``beyond=True``, `cycles_figure`, `damped_cycles_figure`) are
`reference_diagram` of the reference gear at T = 4 in, without a steering
damper (with the Hopf points for the dampers `DAMPERS`) and with the damper
`DAMPED_DIAGRAM`; each diagram's numbers (`diagram_summary`) are
written as JSON beside it, and the report's caption is made from them.
"""
from __future__ import annotations

import math
from pathlib import Path

import numpy as np

from .figures import figure, save_csv, save_png, write_atomically

MARKERS = {"fold": ("^", "fold of cycles"), "period-doubling": ("s", "period doubling"),
           "torus": ("D", "torus")}


def _segments(x, y, flag, overlap=True):
    """Runs of consecutive points with the same ``flag`` (with ``overlap``
    each run shares its end point with the next, so that a curve drawn from
    them is continuous)."""
    start = 0
    for i in range(1, len(x) + 1):
        if i == len(x) or flag[i] != flag[start]:
            stop = min(i + 1, len(x)) if overlap else i
            yield x[start:stop], y[start:stop], flag[start]
            start = i


def bistable_ranges(branches, equilibrium=None) -> list[tuple[float, float]]:
    """Parameter intervals where a stable cycle of ``branches`` coexists with
    stable steady rolling.  Rolling's stability comes from ``equilibrium``
    (a Dataset with ``E_max`` over the parameter, interpolated) or, without
    it, from the Hopf point's criticality (rolling is stable on the side of
    a subcritical point where its cycles lie).  Each interval runs over the
    stable cycles (a fold ends one) where rolling is stable, and stops at
    the Hopf point exactly where that lies inside the run; overlapping
    intervals (two branches through the same cycles, e.g. one joining two
    Hopf points continued from each end) are merged."""
    ranges = []
    for data in branches:
        name = data.attrs["parameter"]
        p = data[name].values
        h = data.attrs["hopf_value"]
        stable = data.stable.values | (data.label.values == "fold")   # a fold ends a range
        if equilibrium is not None:
            rolling_stable = np.interp(p, equilibrium[name].values, equilibrium.E_max.values) < 0
        elif data.attrs["criticality"] == "subcritical":
            rolling_stable = np.sign(p - h) == np.sign(p[0] - h)
        else:
            rolling_stable = np.zeros(len(p), bool)
        index = np.arange(len(p))
        for run, _, flag in _segments(index, index, stable, overlap=False):
            both = run[rolling_stable[run]]
            if not flag or len(both) < 1 or len(run) < 2:
                continue
            a, b = float(p[both].min()), float(p[both].max())
            if p[run].min() < h < p[run].max():          # the run crosses the Hopf value
                if abs(a - h) < abs(b - h):
                    a = h
                else:
                    b = h
            ranges.append((float(min(a, b)), float(max(a, b))))
    merged: list[tuple[float, float]] = []
    for a, b in sorted(ranges):
        if merged and a <= merged[-1][1]:
            merged[-1] = (merged[-1][0], max(merged[-1][1], b))
        else:
            merged.append((a, b))
    return merged


def bifurcation_diagram(branches, path, equilibrium=None, simulated=(), title=None) -> Path:
    """Draw the diagram of the branch datasets ``branches`` (one or a list,
    same parameter) into the PNG ``path`` and the plotted branch points into
    ``path`` with suffix .csv; ``simulated``: (parameter, max abs(psi)) pairs of
    long simulations."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    if not isinstance(branches, (list, tuple)):
        branches = [branches]
    name = branches[0].attrs["parameter"]
    units = branches[0][name].attrs.get("units", "")
    fig, ax = plt.subplots(figsize=(7, 4.5))
    rows = []
    for data in branches:
        p, a, st = data[name].values, data.max_psi.values, data.stable.values
        ax.plot([data.attrs["hopf_value"], p[0]], [0.0, a[0]], "-" if st[0] else "--",
                color="C0" if st[0] else "C3", lw=1.6)            # from the Hopf point
        for xs, ys, flag in _segments(p, a, st):
            ax.plot(xs, ys, "-" if flag else "--", color="C0" if flag else "C3", lw=1.6)
        for kind, (marker, _) in MARKERS.items():
            sel = data.label.values == kind
            ax.plot(p[sel], a[sel], marker, color="k", ms=7, ls="none")
        ax.plot([data.attrs["hopf_value"]], [0.0], "o", color="k", ms=6, mfc="w")
        rows.append(np.column_stack([p, a, st, data.period.values]))
    lo = min(float(d[name].min()) for d in branches)
    hi = max(float(d[name].max()) for d in branches)
    hopfs = sorted(d.attrs["hopf_value"] for d in branches)
    lo, hi = min(lo, hopfs[0]), max(hi, hopfs[-1])
    if equilibrium is not None:
        grid, E = equilibrium[name].values, equilibrium.E_max.values
        inside = (grid >= lo - 0.05 * (hi - lo)) & (grid <= hi + 0.05 * (hi - lo))
        for xs, ys, flag in _segments(grid[inside], 0 * grid[inside], E[inside] < 0):
            ax.plot(xs, ys, "-" if flag else "--", color="0.3", lw=1.2)
    for a, b in bistable_ranges(branches, equilibrium):
        ax.axvspan(a, b, color="C1", alpha=0.15, lw=0)
    if len(simulated):
        sim = np.asarray(simulated, float)
        ax.plot(sim[:, 0], sim[:, 1], "x", color="C2", ms=8, mew=1.8, ls="none")
    handles = [plt.Line2D([], [], color="C0", label="stable cycles"),
               plt.Line2D([], [], color="C3", ls="--", label="unstable cycles"),
               plt.Line2D([], [], marker="o", color="k", mfc="w", ls="none", label="Hopf point")]
    handles += [plt.Line2D([], [], marker=m, color="k", ls="none", label=lab)
                for kind, (m, lab) in MARKERS.items()
                if any((d.label.values == kind).any() for d in branches)]
    if len(simulated):
        handles.append(plt.Line2D([], [], marker="x", color="C2", ls="none",
                                  label="long simulation (8 states)"))
    if bistable_ranges(branches, equilibrium):
        handles.append(plt.Rectangle((0, 0), 1, 1, color="C1", alpha=0.15, label="bistable"))
    ax.legend(handles=handles, fontsize=8, loc="best")
    ax.set_xlabel(f"{name} ({units})" if units else name)
    ax.set_ylabel("max |psi| (rad)")
    ax.set_ylim(bottom=-0.02)
    ax.set_title(title or f"Shimmy cycles of model {branches[0].attrs['model']}", fontsize=10)
    ax.grid(alpha=0.3)
    path = Path(path)
    save_csv(path.with_suffix(".csv"), f"bifurcation diagram: max |psi| (rad) of the cycles "
             f"against {name}", [name, "max_psi", "stable", "period"], np.vstack(rows))
    return save_png(fig, path)


REFERENCE_TRAIL = 4.0
"""Trail (in) of `reference_diagram`: the reference gear's T = 4 in line of Fig. 9."""
DAMPERS = (10.0, 30.0)
"""Steering dampers C_D (in lb s) of the report's damper note (`damper_hopf_points`):
the values of `hopf`'s docstring, where the bistable range narrows (10) and
the high-speed Hopf point turns supercritical (30)."""
DAMPED_DIAGRAM = 10.0
"""C_D (in lb s) of the report's second, damped diagram (`cycles_figure`)."""


def reference_diagram(params, out_dir, model: str = "friction", T: float = REFERENCE_TRAIL,
                      V0_range=(50.0, 3000.0), max_psi: float = 0.8, simulations: int = 5):
    """The bifurcation diagram in V0 of the gear ``params`` at trail ``T``
    with the friction-limited tire (beyond the paper): the cycle branches
    born at every Hopf point of steady rolling in ``V0_range`` (in/s),
    continued up to ``max_psi`` (rad), the validity domain or the range,
    steady rolling's stability from its eigenvalues, and ``simulations``
    stable cycles per branch checked by long simulations of the free
    8-state model (`hopf.simulate_cycles`; each must agree within 0.5 % in
    amplitude and period, else ValueError).  Writes
    ``cycles-V0-T<T>.png`` (``cycles-V0-T<T>-CD<C_D>.png`` with a steering
    damper), its CSV, the branches as NetCDF (``...-branch<k>.nc``) and the
    numbers of `diagram_summary` as JSON (``....json``); returns the paths."""
    from pathlib import Path

    from . import hopf, models

    out_dir = Path(out_dir)
    variant = models.get(model)
    base = params.replace(T=T)
    grid = np.linspace(V0_range[0], V0_range[1], 60)
    points = hopf.hopf_points(base, "V0", grid, variant)
    branches, simulated, errors, paths = [], [], [], []
    stem = f"cycles-V0-T{T:g}" + (f"-CD{params.C_D:g}" if params.C_D else "")
    for k, point in enumerate(points):
        flow = point.system.flow(rtol=1e-10)
        scale = point.system.scale[0]
        branch = hopf.cycle_branch(point, max_points=120, flow=flow, rtol=1e-10, ds=0.2,
                                   ds_max=0.5, max_amplitude=max_psi,
                                   p_range=(V0_range[0] / scale, V0_range[1] / scale))
        data = hopf.branch_dataset(point, branch, flow)
        stable = np.flatnonzero(data.stable.values & (data.label.values == ""))
        if simulations and len(stable):
            pick = stable[np.unique(np.linspace(0, len(stable) - 1, simulations).round()
                                    .astype(int))]
            rows = hopf.simulate_cycles(point, data, pick)
            worst = max(np.abs(rows[:, 1] / data.max_psi.values[pick] - 1).max(),
                        np.abs(rows[:, 2] / data.period.values[pick] - 1).max())
            if worst > 5e-3:
                raise ValueError(f"reference_diagram: a stable cycle disagrees with its long "
                                 f"simulation by {worst:.2g} (> 0.5 %)")
            simulated.extend(rows[:, :2].tolist())
            errors.append(worst)
        path = out_dir / f"{stem}-branch{k + 1}.nc"
        data.to_netcdf(path)
        paths.append(path)
        branches.append(data)
    if not branches:
        raise ValueError(f"reference_diagram: no Hopf point of V0 in {V0_range} at T = {T:g} in")
    equilibrium = hopf.rolling_stability(base, "V0", np.linspace(V0_range[0], V0_range[1], 600), variant)
    png = bifurcation_diagram(branches, out_dir / f"{stem}.png", equilibrium=equilibrium,
                              simulated=simulated,
                              title=f"Shimmy cycles, {model} tire, T = {T:g} in "
                                    f"(bistable: {_ranges_text(branches, equilibrium)})")
    summary = diagram_summary(branches, equilibrium, len(simulated),
                              max(errors) if errors else None)
    summary.update({"model": model, "T": T, "C_D": params.C_D, "V0_range": list(V0_range),
                    "max_psi_limit": max_psi})
    json_path = write_summary(out_dir / f"{stem}.json", summary)
    return [png, png.with_suffix(".csv"), *paths, json_path]


def diagram_summary(branches, equilibrium=None, simulations: int = 0,
                    simulation_error: float | None = None) -> dict:
    """The numbers a reader of a bifurcation diagram wants, from its branch
    datasets (`hopf.branch_dataset`) and steady rolling's ``equilibrium``
    scan (as in `bistable_ranges`): ``hopf`` (per branch: value, omega
    rad/s, l1, criticality), ``folds`` (parameter, max abs(psi) rad),
    ``bistable`` (`bistable_ranges`), ``max_psi_stable`` (the largest stable
    cycle: max abs(psi) rad, the parameter, frequency Hz; None without a
    stable cycle), ``max_damper_torque`` (in lb) and ``max_F_t`` (lb) over
    every cycle, ``stop_reasons``, and the long-simulation check
    (``simulations`` cycles simulated, worst relative difference in
    amplitude or period)."""
    name = branches[0].attrs["parameter"]
    hopfs, folds, best = [], [], None
    for data in branches:
        hopfs.append({"value": float(data.attrs["hopf_value"]),
                      "omega": float(data.attrs["hopf_omega"]), "l1": float(data.attrs["hopf_l1"]),
                      "criticality": str(data.attrs["criticality"])})
        p = data[name].values
        for i in np.flatnonzero(data.label.values == "fold"):
            if not any(math.isclose(f["value"], p[i], rel_tol=1e-6) and
                       math.isclose(f["max_psi"], data.max_psi.values[i], rel_tol=1e-4)
                       for f in folds):               # the same fold reached from two ends
                folds.append({"value": float(p[i]), "max_psi": float(data.max_psi.values[i])})
        stable = np.flatnonzero(data.stable.values)
        if len(stable):
            i = stable[np.argmax(data.max_psi.values[stable])]
            if best is None or data.max_psi.values[i] > best["max_psi"]:
                best = {"max_psi": float(data.max_psi.values[i]), "value": float(p[i]),
                        "frequency": float(data.frequency.values[i])}
    return {"parameter": name, "units": str(branches[0][name].attrs.get("units", "")),
            "hopf": hopfs, "folds": sorted(folds, key=lambda f: f["value"]),
            "bistable": [list(r) for r in bistable_ranges(branches, equilibrium)],
            "max_psi_stable": best,
            "max_damper_torque": max(float(d.damper_torque.values.max()) for d in branches),
            "max_F_t": max(float(d.max_F_t.values.max()) for d in branches),
            "stop_reasons": [str(d.attrs["stop_reason"]) for d in branches],
            "simulations": int(simulations),
            "simulation_worst_relative_error": simulation_error}


def damper_hopf_points(params, dampers=DAMPERS, model: str = "friction",
                       T: float = REFERENCE_TRAIL, V0_range=(50.0, 3000.0)) -> list[dict]:
    """The Hopf points in V0 of the gear ``params`` at trail ``T`` with each
    steering damper C_D of ``dampers`` (in lb s; `hopf.hopf_points`, no cycle
    continuation): per damper ``{"C_D", "hopf": [{"value", "omega", "l1",
    "criticality"}]}``.  A subcritical point (l1 > 0) opens a bistable range
    on its stable side; where every point is supercritical no bistable range
    starts at a Hopf point."""
    from . import hopf, models

    variant = models.get(model)
    grid = np.linspace(V0_range[0], V0_range[1], 60)
    rows = []
    for C_D in dampers:
        points = hopf.hopf_points(params.replace(T=T, C_D=C_D), "V0", grid, variant)
        rows.append({"C_D": float(C_D), "hopf": [
            {"value": float(h.value), "omega": float(h.omega), "l1": float(h.l1),
             "criticality": "supercritical" if h.supercritical else "subcritical"}
            for h in points]})
    return rows


def write_summary(path: Path, summary: dict) -> Path:
    """``summary`` as JSON at ``path`` (atomically)."""
    import json

    text = json.dumps(summary, indent=2) + "\n"
    return write_atomically(Path(path), lambda tmp: tmp.write_text(text, encoding="utf-8"))


@figure("cycles", beyond=True)
def cycles_figure(params, out_dir: Path) -> list[Path]:
    """Limit cycles of the friction-limited variant at T = 4 in: max abs(psi)
    of the shimmy cycles against V0 (`reference_diagram`: stable solid,
    unstable dashed, Hopf points circles, folds triangles, long simulations
    of the free 8-state model crosses, bistable ranges shaded), and the
    Hopf points with the steering dampers of `DAMPERS` (`damper_hopf_points`)."""
    paths = reference_diagram(params, out_dir)
    dampers = damper_hopf_points(params)
    return [*paths, write_summary(Path(out_dir) / "cycles-dampers.json",
                                  {"model": "friction", "T": REFERENCE_TRAIL, "dampers": dampers})]


@figure("cycles-damped", beyond=True)
def damped_cycles_figure(params, out_dir: Path) -> list[Path]:
    """The same diagram with a steering damper (`DAMPED_DIAGRAM`):
    `reference_diagram` of the gear with that damper at T = 4 in."""
    return reference_diagram(params.replace(C_D=DAMPED_DIAGRAM), out_dir)


def _ranges_text(branches, equilibrium) -> str:
    ranges = bistable_ranges(branches, equilibrium)
    return ", ".join(f"{a:.1f}-{b:.1f}" for a, b in ranges) or "none"
