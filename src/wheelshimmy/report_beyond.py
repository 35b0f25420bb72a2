"""The report's "Beyond the paper" section: the captions of the figures
registered with ``beyond=True`` (`figures.BEYOND_THE_PAPER`) and the
sentence on Fig. 16's rolling-wheel curve, each written from the files the
run wrote (the summaries of `figures_cycles.reference_diagram` and
`figures_forced_nonlinear.nonlinear_fig10`, Fig. 16's CSVs), never from
typed-in numbers.

Each caption function takes the paths a figure wrote and returns the
caption's sentences (Markdown inline text; paper units in, lb, s, rad);
a file missing from the paths gives no sentence for it.
"""
from __future__ import annotations

import json
import math
from pathlib import Path

import numpy as np

BEYOND_TITLES: dict[str, str] = {
    "cycles": "Limit cycles with the friction-limited tire (T = 4 in)",
    "cycles-damped": "The same with a steering damper",
    "10-nonlinear": "Fig. 10, nonlinear: the out-of-true wheel with the friction-limited tire",
}
"""Headings of the beyond-the-paper figures in the report."""

INTRO = ("Results the paper does not have: the model variants of the toolchain (issues 12-13; "
         "`wheelshimmy models`), here the friction-limited tire (|F_t| <= mu N, the patch "
         "slides), which bounds the shimmy the paper's linear tire law lets grow without "
         "limit. These are not claims of the paper and are not in the claims table; every "
         "number below was computed by this run, from the data files it links.")


def _path(paths, name: str) -> Path | None:
    return next((Path(p) for p in paths if Path(p).name == name), None)


def _load(paths, name: str) -> dict | None:
    path = _path(paths, name)
    return None if path is None else json.loads(path.read_text(encoding="utf-8"))


def _v(value: float, digits: int = 6) -> str:
    return f"{value:.{digits}g}"


def _hopf_text(h: dict, units: str) -> str:
    return (f"{_v(h['value'])} {units} ({h['criticality']}, l1 = {h['l1']:+.3g}, "
            f"omega = {_v(h['omega'], 4)} rad/s)")


def _summaries(paths) -> list[dict]:
    """The diagram summaries among ``paths`` (``cycles-V0-*.json``), by C_D."""
    found = [json.loads(Path(p).read_text(encoding="utf-8")) for p in paths
             if Path(p).suffix == ".json" and Path(p).name.startswith("cycles-V0-")]
    return sorted(found, key=lambda s: s["C_D"])


def _diagram_sentences(summary: dict, mu: float | None, damped: bool) -> list[str]:
    units, name = summary["units"], summary["parameter"]
    friction = f", mu = {mu:g}" if mu is not None else ""
    lines = [("With a steering damper, " if damped else "")
             + f"{'s' if damped else 'S'}teady rolling at T = {summary['T']:g} in, C_D = "
             f"{summary['C_D']:g} in lb s{friction}, changes stability at the Hopf points "
             f"{name} = " + " and ".join(_hopf_text(h, units) for h in summary["hopf"])
             + (": l1 < 0 gives stable cycles where rolling is unstable, l1 > 0 unstable ones "
                "where it is stable." if not damped else ".")]
    if summary["folds"]:
        lines.append("Folds of cycles at " + ", ".join(
            f"{name} = {_v(f['value'])} {units} ({f['max_psi']:.3g} rad)"
            for f in summary["folds"]) + ".")
    if summary["bistable"]:
        lines.append("Bistable for " + ", ".join(
            f"{_v(a)} < {name} < {_v(b)} {units}" for a, b in summary["bistable"])
            + (": straight rolling is linearly stable there, yet a disturbance beyond the "
               "unstable cycle grows to the stable shimmy (the dangerous case)." if not damped
               else "."))
    else:
        lines.append("No bistable range: every stable cycle lies where rolling is unstable.")
    best = summary["max_psi_stable"]
    if best:
        torque = (f", peak steering-damper torque on any cycle {summary['max_damper_torque']:.4g} "
                  "in lb" if summary["max_damper_torque"] > 0 else "")
        lines.append(f"Largest stable amplitude: max |psi| = {best['max_psi']:.3g} rad at "
                     f"{name} = {_v(best['value'])} {units} ({best['frequency']:.3g} Hz); "
                     f"largest lateral tire force on any cycle {summary['max_F_t']:.4g} lb"
                     f"{torque}.")
    error = summary["simulation_worst_relative_error"]
    if summary["simulations"]:
        lines.append(f"Check: {summary['simulations']} stable cycles against long simulations "
                     "of the free 8-state model started near them: amplitude and period agree "
                     f"within {error:.2g} relative (criterion 0.5 %, the figure fails "
                     f"otherwise): {'PASS' if error <= 5e-3 else 'FAIL'}.")
    return lines


def cycles_caption(paths, mu: float | None = None) -> list[str]:
    """The caption of the ``cycles`` figure from the diagram summaries
    ``cycles-V0-T4*.json`` (`figures_cycles.diagram_summary`; the least C_D
    first, the others as damped cases) and ``cycles-dampers.json``
    (`figures_cycles.damper_hopf_points`); ``mu`` the friction coefficient."""
    lines = []
    for k, summary in enumerate(_summaries(paths)):
        lines += _diagram_sentences(summary, mu, damped=k > 0)
    dampers = _load(paths, "cycles-dampers.json")
    if dampers is not None:
        parts = []
        for row in dampers["dampers"]:
            points = " and ".join(f"{_v(h['value'])} in/s ({h['criticality']}, l1 = "
                                  f"{h['l1']:+.2g})" for h in row["hopf"]) or "none"
            sub = any(h["criticality"] == "subcritical" for h in row["hopf"])
            parts.append(f"C_D = {row['C_D']:g} in lb s: Hopf points {points}, "
                         + ("a bistable range still opens at the subcritical point"
                            if sub else "every point supercritical, so no bistable range "
                                        "opens at a Hopf point"))
        lines.append("Hopf points with steering dampers (T = "
                     f"{dampers['T']:g} in, computed in this run): " + "; ".join(parts) + ". "
                     "Any damped branch: `wheelshimmy continue cycles --model friction "
                     "--parameter V0 --set T=4 --set C_D=...`.")
    return lines


def forced_caption(paths) -> list[str]:
    """The caption of the ``10-nonlinear`` figure from ``fig10_nonlinear.json``
    (`figures_forced_nonlinear.forced_summary`)."""
    summary = _load(paths, "fig10_nonlinear.json")
    if summary is None:
        return []
    linear = summary["linear_peak"]
    lines = [f"At T = {summary['T']:g} in the linear curve (Fig. 10's theory, Eq. 26) peaks at "
             f"|psi_ss|/beta = {linear['response']:.4g} near V0 = {linear['V0']:.4g} in/s."]
    for br in summary["branches"]:
        text = f"beta = {br['beta']:g} rad"
        if br["peak"] is not None:
            text += (f": the stable response peaks at {br['peak']:.4g} near V0 = "
                     f"{br['peak_V0']:.4g} in/s ({br['peak'] / linear['response']:.0%} of the "
                     "linear peak)")
        if br["folds"]:
            text += (f"; folds at V0 = {', '.join(f'{v:.6g}' for v in sorted(br['folds']))} in/s: "
                     "between them three responses coexist (the middle one unstable) and the "
                     "steady shimmy jumps as the speed is swept")
        else:
            text += "; no fold"
        lines.append(text + f" ({br['points']} points in {br['seconds']:.0f} s).")
    return lines


def _csv_columns(path: Path) -> dict[str, np.ndarray]:
    """The columns of a CSV of `figures.save_csv` (``#`` header lines, then names)."""
    lines = [line for line in Path(path).read_text(encoding="utf-8").splitlines()
             if line and not line.startswith("#")]
    names = lines[0].split(",")
    data = np.array([[float(v) for v in line.split(",")] for line in lines[1:]]).reshape(-1, len(names))
    return {name: data[:, k] for k, name in enumerate(names)}


def rolling_change(paths) -> dict | None:
    """Fig. 16's rolling-wheel curve against the calibrated-F_x curve, from
    ``fig16_full_model.csv`` and ``fig16_rolling_wheel.csv``: at the trails
    both have, ``delta`` = E_max(rolling) - E_max(calibrated F_x) (1/s),
    with its least, largest and mean value, the trail of the largest
    ``|delta|``, and the trails where the two disagree in sign (one stable,
    the other not).  None without both files."""
    full, rolling = _path(paths, "fig16_full_model.csv"), _path(paths, "fig16_rolling_wheel.csv")
    if full is None or rolling is None:
        return None
    a, b = _csv_columns(full), _csv_columns(rolling)
    rows = []
    for T, e_roll in zip(b["T_in"], b["E_max_rolling_per_s"]):
        match = np.flatnonzero(np.isclose(a["T_in"], T, rtol=0, atol=1e-9))
        if len(match) and math.isfinite(e_roll):
            rows.append((T, float(a["E_max_full_per_s"][match[0]]), float(e_roll)))
    if not rows:
        return None
    T, e_full, e_roll = (np.array(c) for c in zip(*rows))
    delta = e_roll - e_full
    k = int(np.argmax(np.abs(delta)))
    flips = T[np.sign(e_full) != np.sign(e_roll)]
    return {"trails": T, "delta": delta, "min": float(delta.min()), "max": float(delta.max()),
            "mean": float(delta.mean()), "T_largest": float(T[k]), "largest": float(delta[k]),
            "sign_changes": flips}


def rolling_sentence(paths) -> str | None:
    """The report's sentence on `rolling_change` (None without the data)."""
    change = rolling_change(paths)
    if change is None:
        return None
    T = change["trails"]
    text = (f"Fig. 16's second full-model curve, the rolling-wheel variant (`rolling`: the spin "
            f"held by the tire's longitudinal slip force, no calibrated F_x), at {len(T)} trails "
            f"T = {T.min():g}-{T.max():g} in on omega_c = 2 omega_s: E_max(rolling) - "
            f"E_max(calibrated F_x) runs from {change['min']:+.3f} to {change['max']:+.3f} 1/s "
            f"(mean {change['mean']:+.3f} 1/s; largest {change['largest']:+.3f} 1/s at "
            f"T = {change['T_largest']:g} in)")
    flips = change["sign_changes"]
    if len(flips):
        text += (f"; the two disagree on stability (the sign of E_max) at T = "
                 f"{', '.join(f'{t:g}' for t in flips)} in")
    else:
        text += "; the two agree on stability (the sign of E_max) at every one of them"
    return text + "."
