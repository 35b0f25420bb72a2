"""``wheelshimmy reproduce``: every figure of the paper, its claims, a report.

`reproduce` makes every registered figure (PNG + CSV, `figures.FIGURES`)
with a progress bar and per-figure timings, evaluates every registered claim
(`claims.CLAIMS`), and writes

* ``report.md`` -- each figure with a caption saying what the paper claims
  about it, the claims table (the number measured, the criterion,
  PASS/FAIL; the same functions the tests call), the errata the audit found
  (``derivation/errata.toml``), our choices for values the paper does not
  print, the parameters and the timings;
* ``report.html`` -- the same, self-contained (PNGs embedded as base64);
* ``claims.json`` -- the claims table, machine-readable;
* ``parameters.toml`` -- the parameters the run used.

Every file is written to a temporary name and moved into place
(`figures.write_atomically`), so Ctrl-C never leaves a half-written file.
The output directory is checked before anything is written, and bad
parameters stop the command (exit status 2) before that.
"""
from __future__ import annotations

import argparse
import base64
import html
import inspect
import json
import math
import os
import re
import sys
import time
import tomllib
from dataclasses import dataclass, field
from pathlib import Path

from . import claims as claims_module
from .cli import UsageError, command, output_dir
from . import figures_cycles, figures_forced_nonlinear  # noqa: F401  register the beyond figures
from . import report_beyond
from .figures import BEYOND_THE_PAPER, FIGURES, write_atomically
from .params import ParameterError, Parameters, general_words
from .report_beyond import BEYOND_TITLES

PAPER_TITLE = ("The Wheel Shimmy Problem: Its Relationship to Wheel and Road Irregularities")
REPO_ROOT = Path(__file__).resolve().parents[2]
ERRATA_PATH = REPO_ROOT / "derivation" / "errata.toml"
"""The audit's errata (written by ``make audit``'s author; absent in a
non-editable install, which the report then says)."""


@dataclass(frozen=True)
class Caption:
    """A figure's title as printed and what the paper claims about it."""

    title: str
    paper: str


CAPTIONS: dict[str, Caption] = {
    "9": Caption("Stability Diagram, Reference Case",
                 "The stability of the shimmy as a function of V0 and T, from the eigenvalues of [B] "
                 "(Eq. 24) with the constants of Tables 1 and 2 and N0 = 3100 lb: the reference for "
                 "every other result. At every point [B] has two real, negative eigenvalues and one "
                 "complex pair E_r +- i omega_s; the shimmy is stable where E_r < 0, and omega_s "
                 "increases monotonically with V0 and with T."),
    "10": Caption("Steady State Shimmy Magnitude",
                  "An out-of-true wheel (wobble beta) forces a steady shimmy at the wheel rotation rate "
                  "omega_c = V0/R_e (Eq. 26); it exists where the reference case is stable. "
                  "|psi_ss|/beta against V0 for three trails, from the full Eq. 21: for each trail the "
                  "amplitude peaks near the speed where omega_c = omega_s, and the peak height "
                  "decreases as the trail increases."),
    "11": Caption("Resonance Curve omega_c = omega_s",
                  "Eq. 27, V0/R_e = omega_s(V0, T), is a curve in the V0-T plane near which the "
                  "resonance occurs; the peaks of Fig. 10 lie close to it."),
    "12": Caption("Effect of Normal Load Oscillation Frequency on Stability",
                  "E_max (Eq. 31) against omega/omega_s at constant delta_N for three points of the "
                  "V0-T plane: a normal-load oscillation (Eq. 30) affects stability only when "
                  "omega/omega_s is about 2."),
    "13": Caption("Effect of Normal Load Oscillation Magnitude on Stability",
                  "E_max against delta_N/N0 at omega/omega_s = 2 for the same three points: a larger "
                  "oscillation decreases the stability."),
    "14": Caption("Effect of Tire Constant Assumptions on Stability",
                  "E_max against omega at one point for the tire-constant cases A-G: the load "
                  "variation alone (case B) has a very small effect; the main cause is the load "
                  "dependence of the tire constants (Eq. 22), above all of the cornering stiffness."),
    "15": Caption("Stability Diagram, Unbalanced Wheel",
                  "With e1 = 0.25 in, e2 = 0 (Floquet theory) the diagram is the reference one plus a "
                  "small additional region of instability in its upper portion, centred on the "
                  "parametric resonance curve omega_c = 2 omega_s."),
    "16": Caption("Stability on omega_c = 2 omega_s",
                  "E_max along the resonance curve omega_c = 2 omega_s (Floquet theory with Eq. 24), "
                  "with the reference case and growth-decay rates from simulation: stability is lost "
                  "all along the curve, the system goes unstable where its inherent stability is "
                  "small, and Floquet theory and simulation agree well."),
    "17": Caption("Stability at Constant Trail",
                  "E_max against V0 at constant T: the stability decreases (E_max increases) where V0 "
                  "is close to the resonance curve omega_c = 2 omega_s."),
    "acceleration": Caption(
        "Results of ref. [15] reproduced: constant acceleration (no figure in the paper)",
        "Constant system acceleration has a negligible effect on shimmy: the shimmy motion decays "
        "whenever the point (instantaneous velocity, trail) is in a stable region of Fig. 9 and "
        "grows whenever it is in an unstable one."),
    "braking": Caption(
        "Results of ref. [15] reproduced: braking and traction forces (no figure in the paper)",
        "The torque of a braking-traction force when the tire is deflected sideways alters the "
        "stability slightly: braking stabilises, traction destabilises; the changes are negligible "
        "beside the shimmy behaviour of the reference case."),
}
"""Figs. 9-17 of the paper, and the figures of the ref. [15] results it reports
without figures (`figures_longitudinal`)."""


GENERAL_WORDS = ("Where the paper names its own gear, this report uses general words "
                 "(`params.general_words`): \"the perfect wheel\" is a gear with a perfect wheel "
                 "on a flat road at the constant load N0 ([B] of Eq. 24), and \"the paper's gear "
                 "data\" and \"the paper's tire data\" are the paper's printed tables of the "
                 "gear's and the tire's constants.")
"""The sentence of a user's report that says how `in_words_for` words things."""


def in_words_for(params: Parameters | None, text: str) -> str:
    """``text`` (a caption, a claim, an erratum: the paper's words) as the
    report on ``params`` shows it: unchanged for the paper's own sets, in
    `params.general_words` for any other, so that a user's gear is never
    called the paper's (issue 14, section 4)."""
    return text if params is None or params.is_paper else general_words(text)


def figure_heading(key: str, params: Parameters | None = None) -> str:
    """The heading of a figure in the report: "Fig. 9. Stability Diagram, ..."
    for the paper's figures, the title alone for ours; in the words for
    ``params`` (`in_words_for`)."""
    caption = CAPTIONS.get(key)
    if key in BEYOND_TITLES:
        heading = BEYOND_TITLES[key]
    elif not key.isdigit():
        heading = caption.title if caption else f"Figure {key}"
    else:
        heading = f"Fig. {key}. {caption.title}" if caption else f"Fig. {key}"
    return in_words_for(params, heading)


# =============================================================================
# A tiny document model, rendered as Markdown and as self-contained HTML
# =============================================================================

@dataclass
class Document:
    """Blocks of a report: ``(kind, payload)`` with kind one of heading,
    text, list, table, image, code, details.  Inline text may use
    ``code`` spans (backticks) and ``[label](href)`` links."""

    blocks: list = field(default_factory=list)

    def heading(self, level: int, text: str, anchor: str | None = None) -> None:
        """A heading of ``level`` (1-6), with an HTML ``id`` ``anchor``."""
        self.blocks.append(("heading", (level, text, anchor)))

    def text(self, text: str) -> None:
        """A paragraph."""
        self.blocks.append(("text", text))

    def items(self, items: list[str]) -> None:
        """A bulleted list."""
        self.blocks.append(("list", list(items)))

    def table(self, header: list[str], rows: list[list[str]]) -> None:
        """A table; cells "PASS", "FAIL", "ERROR" are coloured in HTML."""
        self.blocks.append(("table", (list(header), [list(row) for row in rows])))

    def image(self, path: Path, relative: str, alt: str) -> None:
        """A PNG: linked by ``relative`` in Markdown, embedded from ``path`` in HTML."""
        self.blocks.append(("image", (Path(path), relative, alt)))

    def code(self, text: str, summary: str | None = None) -> None:
        """Preformatted text, folded under ``summary`` when given."""
        self.blocks.append(("code", (text, summary)))


_INLINE = re.compile(r"`([^`]+)`|\[([^\]]+)\]\(([^)\s]+)\)")


def _inline_html(text: str) -> str:
    """Escape ``text`` for HTML, turning `code` spans and [label](href) links into tags."""
    out, last = [], 0
    for match in _INLINE.finditer(text):
        out.append(html.escape(text[last:match.start()]))
        if match.group(1) is not None:
            out.append(f"<code>{html.escape(match.group(1))}</code>")
        else:
            out.append(f'<a href="{html.escape(match.group(3), quote=True)}">'
                       f"{html.escape(match.group(2))}</a>")
        last = match.end()
    out.append(html.escape(text[last:]))
    return "".join(out)


def _cell_md(text: str) -> str:
    return str(text).replace("|", "\\|").replace("\n", " ")


def render_markdown(doc: Document) -> str:
    """The document as GitHub-flavoured Markdown (images by relative path)."""
    parts = []
    for kind, payload in doc.blocks:
        if kind == "heading":
            level, text, _ = payload
            parts.append(f"{'#' * level} {text}")
        elif kind == "text":
            parts.append(payload)
        elif kind == "list":
            parts.append("\n".join(f"- {item}" for item in payload))
        elif kind == "table":
            header, rows = payload
            lines = ["| " + " | ".join(_cell_md(h) for h in header) + " |",
                     "|" + "|".join("---" for _ in header) + "|"]
            lines += ["| " + " | ".join(_cell_md(c) for c in row) + " |" for row in rows]
            parts.append("\n".join(lines))
        elif kind == "image":
            _, relative, alt = payload
            alt = alt.replace("[", "\\[").replace("]", "\\]")
            parts.append(f"![{alt}]({relative})")
        elif kind == "code":
            text, summary = payload
            block = f"```\n{text.rstrip()}\n```"
            parts.append(f"<details><summary>{summary}</summary>\n\n{block}\n\n</details>"
                         if summary else block)
    return "\n\n".join(parts) + "\n"


_STYLE = """
body { font-family: system-ui, sans-serif; max-width: 70em; margin: 2em auto; padding: 0 1em;
       line-height: 1.45; color: #222; }
table { border-collapse: collapse; margin: 1em 0; font-size: 0.9em; }
th, td { border: 1px solid #ccc; padding: 0.3em 0.5em; vertical-align: top; text-align: left; }
th { background: #f2f2f2; }
td.PASS { background: #dff0d8; font-weight: bold; }
td.FAIL, td.ERROR { background: #f2dede; font-weight: bold; }
img { max-width: 100%; border: 1px solid #ddd; }
code, pre { background: #f6f6f6; }
pre { padding: 0.6em; overflow-x: auto; font-size: 0.85em; }
"""


def render_html(doc: Document, title: str) -> str:
    """The document as one self-contained HTML page: every image is read
    and embedded as a base64 data URI, the style sheet is inline."""
    body = []
    for kind, payload in doc.blocks:
        if kind == "heading":
            level, text, anchor = payload
            ident = f' id="{html.escape(anchor, quote=True)}"' if anchor else ""
            body.append(f"<h{level}{ident}>{_inline_html(text)}</h{level}>")
        elif kind == "text":
            body.append(f"<p>{_inline_html(payload)}</p>")
        elif kind == "list":
            body.append("<ul>" + "".join(f"<li>{_inline_html(i)}</li>" for i in payload) + "</ul>")
        elif kind == "table":
            header, rows = payload
            head = "".join(f"<th>{_inline_html(h)}</th>" for h in header)
            lines = []
            for row in rows:
                cells = "".join(
                    f'<td class="{c}">{c}</td>' if c in ("PASS", "FAIL", "ERROR")
                    else f"<td>{_inline_html(str(c))}</td>" for c in row)
                lines.append(f"<tr>{cells}</tr>")
            body.append(f"<table><thead><tr>{head}</tr></thead><tbody>{''.join(lines)}</tbody></table>")
        elif kind == "image":
            path, _, alt = payload
            data = base64.b64encode(path.read_bytes()).decode("ascii")
            body.append(f'<p><img alt="{html.escape(alt, quote=True)}" '
                        f'src="data:image/png;base64,{data}"></p>')
        elif kind == "code":
            text, summary = payload
            pre = f"<pre>{html.escape(text.rstrip())}</pre>"
            body.append(f"<details><summary>{html.escape(summary)}</summary>{pre}</details>"
                        if summary else pre)
    return ("<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n"
            f"<title>{html.escape(title)}</title>\n<style>{_STYLE}</style>\n</head>\n<body>\n"
            + "\n".join(body) + "\n</body>\n</html>\n")


# =============================================================================
# Errata and choices
# =============================================================================

@dataclass(frozen=True)
class Errata:
    """The audit's findings from ``derivation/errata.toml``: ``errata``
    (id, equations, class, reason), ``conventions`` and ``readings`` (as
    read), and a ``note`` when the file is absent, unreadable or empty."""

    errata: list
    conventions: list
    readings: list
    note: str | None
    path: Path


def _equations(entry: dict) -> str:
    equations = entry.get("equations") or [entry.get("equation")]
    return ", ".join(str(e) for e in equations if e is not None) or "-"


def _reason(entry: dict) -> str:
    for key in ("reason", "why", "note", "description", "text"):
        if entry.get(key):
            return " ".join(str(entry[key]).split())
    return "-"


def load_errata(path: Path = ERRATA_PATH) -> Errata:
    """Read the audit's errata file (TOML arrays ``erratum``, ``convention``,
    ``reading``); never raises: a missing, unreadable or empty file gives a
    ``note`` saying so."""
    path = Path(path)
    try:
        with path.open("rb") as file:
            data = tomllib.load(file)
    except FileNotFoundError:
        return Errata([], [], [], f"`{path.name}` was not found (the audit, `make audit`, writes "
                      "its findings to `derivation/errata.toml`; it is not part of an installed "
                      "package).", path)
    except (OSError, tomllib.TOMLDecodeError, UnicodeDecodeError) as err:
        return Errata([], [], [], f"`{path.name}` could not be read: {' '.join(str(err).split())}", path)
    entries = [dict(e) for e in data.get("erratum", []) if isinstance(e, dict)]
    conventions = [dict(e) for e in data.get("convention", []) if isinstance(e, dict)]
    readings = [dict(e) for e in data.get("reading", []) if isinstance(e, dict)]
    note = None if entries or conventions or readings else (
        f"`{path.name}` lists no errata yet (the audit has not recorded its findings).")
    return Errata(entries, conventions, readings, note, path)


def _figure_module_value(module: str, name: str):
    """A constant of a figure module, or None where that module or name does not exist."""
    import importlib

    try:
        return getattr(importlib.import_module(f"wheelshimmy.{module}"), name)
    except (ImportError, AttributeError):
        return None


def our_choices(params: Parameters) -> list[str]:
    """The values the paper does not print and what we chose, one line each."""
    lines = [
        f"Effective rolling radius R_e = R0 - N0/(3 K_T) (the usual aircraft-tire rule: a third of the "
        f"static deflection below R0) = {params.R_e:.6g} in; the paper uses R_e (Eq. 23, 26) but "
        "prints no value.",
        f"Gravity g = {params.g:g} in/s^2 (standard gravity in paper units).",
        (f"mu1f = {params.mu1f:g} in lb/rad: Table 2 prints 8.9, which with mu1v = 12.129 in/rad makes "
         "the aligning-torque stiffness mu1 = mu1f + mu1v (N - 3100) negative for every N below "
         "3099.3 lb; we read 0.89e4 (an exponent lost in the copy, like the neighbouring entries). "
         "`parameters/paper-as-printed.toml` keeps 8.9." if params.is_paper else
         f"Tire constants (Eq. 22): {params.tire_label}, mu1f = {params.mu1f:g} in lb/rad."),
        f"N_ref = {params.N_ref:g} lb, the pivot load of Eq. 22; the operating point's V0 = "
        f"{params.V0:g} in/s and T = {params.T:g} in and the road wavelength lam = {params.lam:g} in "
        "are defaults of ours (each figure sets its own V0 and T).",
    ]
    V0_range = _figure_module_value("figures_linear", "V0_RANGE")
    T_range = _figure_module_value("figures_linear", "T_RANGE")
    if V0_range and T_range:
        lines.append(f"Plotted ranges of the V0-T plane (Figs. 9, 11, 15-17): V0 {V0_range[0]:g}-"
                     f"{V0_range[1]:g} in/s, T {T_range[0]:g}-{T_range[1]:g} in (the paper's axes are "
                     "not recoverable from the copy).")
    trails = _figure_module_value("forced", "TRAILS")
    wobble_range = _figure_module_value("forced", "V0_RANGE")
    beta = _figure_module_value("forced", "DEFAULT_BETA")
    if trails and wobble_range:
        lines.append(f"Fig. 10: trails {', '.join(f'{T:g}' for T in trails)} in (the paper's three are "
                     f"not printed), V0 {wobble_range[0]:g}-{wobble_range[1]:g} in/s, simulations with "
                     f"beta = {beta:g} rad.")
    ratio = _figure_module_value("figures_floquet", "DELTA_RATIO")
    points = _figure_module_value("figures_floquet", "POINTS")
    case_point = _figure_module_value("figures_floquet", "CASE_POINT")
    trail17 = _figure_module_value("figures_floquet", "FIG17_TRAIL")
    if ratio is not None and points and case_point:
        lines.append(f"Figs. 12-14: delta_N/N0 = {ratio:g}; points (V0 in/s, T in) "
                     + ", ".join(f"({V:g}, {T:g})" for V, T in points)
                     + f"; Fig. 14 at {tuple(case_point)}.")
    if trail17 is not None:
        lines.append(f"Fig. 17: T = {trail17:g} in.")
    lines.append("Every claim's criterion (the threshold in the claims table) is ours: the paper "
                 "states its findings in words.")
    return lines


# =============================================================================
# The report
# =============================================================================

@dataclass(frozen=True)
class FigureRun:
    """One figure of a run: its key, the files written, the wall time (s),
    and the error message when it failed (None otherwise)."""

    key: str
    paths: list
    seconds: float
    error: str | None = None


def _number(value: float) -> str:
    if value is None or (isinstance(value, float) and math.isnan(value)):
        return "-"
    if value == 0 or 1e-3 <= abs(value) < 1e5:
        return f"{value:.4g}"
    return f"{value:.3e}"


def _figure_sort_key(key: str):
    return (0, int(key)) if key.isdigit() else (1, key)


def _measured(c) -> str:
    """A claim's measured value with its unit ("-" when it could not be evaluated)."""
    return "-" if c.error else f"{_number(c.value)} {c.unit}".strip()


def _in_figure_order(results: list) -> list:
    """Claims by figure number (model checks last), registration order within."""
    order = {id: k for k, id in enumerate(claims_module.CLAIMS)}
    return sorted(results, key=lambda c: (c.spec.figure is None,
                                          _figure_sort_key(c.spec.figure or ""), order.get(c.id, 0)))


def claims_rows(results: list, params: Parameters | None = None) -> list[list[str]]:
    """The claims table, in figure order: id, figure, the paper's statement,
    measured value, criterion, result (PASS/FAIL/ERROR), detail; in the
    words for ``params`` (`in_words_for`; a known deviation is one on the
    paper's gear, which a user's report says)."""
    rows = []
    known = ("Known deviation" if params is None or params.is_paper
             else "Known deviation on the paper's gear")
    for c in _in_figure_order(results):
        measured = _measured(c)
        detail = c.error or c.detail
        if c.spec.deviation:
            detail = f"{detail}. {known}: {c.spec.deviation}"
        figure = ("model" if not c.spec.figure else
                  f"Fig. {c.spec.figure}" if c.spec.figure.isdigit() else c.spec.figure)
        rows.append([f"`{c.id}`", figure, in_words_for(params, c.spec.text), measured,
                     c.criterion or "-", c.status, in_words_for(params, detail)])
    return rows


def build_report(params: Parameters, params_source: str, out_dir: Path, figure_runs: list,
                 results: list, *, skipped: tuple = (), seconds_total: float | None = None,
                 errata: Errata | None = None) -> Document:
    """The report of a run as a `Document`: summary, figures with captions
    and their claims, the claims table, errata, our choices, parameters,
    timings.  ``figure_runs`` are `FigureRun`, ``results`` `claims.Claim`;
    ``skipped`` are figure keys not requested (``--only``)."""
    errata = load_errata() if errata is None else errata
    doc = Document()
    runs = {run.key: run for run in figure_runs}
    keys = sorted(set(CAPTIONS) | set(runs) - set(BEYOND_THE_PAPER), key=_figure_sort_key)
    beyond_skipped = tuple(k for k in skipped if k in BEYOND_THE_PAPER)
    skipped = tuple(k for k in skipped if k not in BEYOND_THE_PAPER)
    passed = sum(c.status == "PASS" for c in results)
    failed = sum(c.status == "FAIL" for c in results)
    errors = sum(c.status == "ERROR" for c in results)
    deviations = [c for c in results if c.status == "FAIL" and not c.spec.expected]

    doc.heading(1, "wheelshimmy: reproduction report")
    doc.text(f"Paper: \"{PAPER_TITLE}\". Parameters: {params_source}; {params.header}. "
             "Paper units: in, lb, s, rad.")
    if not params.is_paper:
        name = f"parameter set `{params.label}`"
        doc.text(f"The figures and every number below are computed from the {name}. The "
                 "captions (\"The paper: ...\") and the claims' statements say what the paper found "
                 "for its own gear. Each claim is evaluated on the " + name + ": the paper's "
                 "statement, measured with the same functions, grids and criteria (at the points, "
                 "trails and imbalance of the paper's figures, in/s and in), so PASS says that the "
                 "paper's finding holds for this set too and FAIL that it does not; a known "
                 "deviation is a claim that fails on the paper's gear itself. The errata concern "
                 "the paper's printed equations and tables, whatever the gear. " + GENERAL_WORDS)
    made = [k for k in keys if k in runs and runs[k].error is None]
    summary = [f"Figures made: {len(made)} ({', '.join(made) or 'none'})."]
    missing = [k for k in keys if k not in runs and k not in skipped]
    if missing:
        summary.append(f"Figures no module produces yet: {', '.join(missing)}.")
    if skipped:
        summary.append(f"Figures not requested in this run (`--only`): {', '.join(skipped)}.")
    broken = [k for k in keys if k in runs and runs[k].error]
    if broken:
        summary.append(f"Figures that failed: {', '.join(broken)}.")
    summary.append(f"Claims: {passed} PASS, {failed} FAIL"
                   + (f" ({len(deviations)} of them known deviations"
                      + ("" if params.is_paper else " of the paper's gear")
                      + ", explained in the table)" if deviations else "")
                   + (f", {errors} could not be evaluated" if errors else "") + ".")
    beyond_made = [k for k in BEYOND_THE_PAPER if k in runs and runs[k].error is None]
    summary.append(f"Beyond the paper: {len(beyond_made)} figure{'' if len(beyond_made) == 1 else 's'}"
                   " made"
                   + (f" ({', '.join(beyond_made)})" if beyond_made else "")
                   + (f"; not requested: {', '.join(beyond_skipped)}" if beyond_skipped else "")
                   + ".")
    if seconds_total is not None:
        summary.append(f"Wall time: {seconds_total:.1f} s.")
    doc.items(summary)

    doc.heading(2, "Figures", "figures")
    by_figure: dict[str, list] = {}
    for c in results:
        by_figure.setdefault(c.spec.figure, []).append(c)
    for key in keys:
        caption = CAPTIONS.get(key)
        doc.heading(3, figure_heading(key, params), f"fig{key}")
        if caption:
            doc.text(f"The paper: {in_words_for(params, caption.paper)}")
        _figure_body(doc, key, runs.get(key), params, out_dir, skipped)
        for c in by_figure.get(key, []):
            doc.text(f"Claim `{c.id}`: {c.status} (measured {_measured(c)}; criterion "
                     f"{c.criterion or '-'}). {in_words_for(params, c.spec.text)}")

    doc.heading(2, "Claims", "claims")
    doc.text("Every statement of the paper the tests check, measured with the package's public "
             "functions (`wheelshimmy.claims`; `tests/test_claims.py` runs the same registry). "
             "Kind `model` rows are physical laws the model must obey. A known deviation is a "
             "claim our reproduction does not confirm; the tests assert that it still fails.")
    doc.table(["claim", "figure", "the paper says", "measured", "criterion", "result", "how"],
              claims_rows(results, params))

    doc.heading(2, "Errata found by the audit", "errata")
    def words(text: str) -> str:
        return in_words_for(params, text)

    if errata.errata:
        doc.table(["id", "equation", "class", "reason"],
                  [[f"`{e.get('id', '-')}`", words(_equations(e)), str(e.get("class", "-")),
                    words(_reason(e))] for e in errata.errata])
    if errata.conventions:
        doc.text("Conventions (differences of notation, not errors):")
        doc.table(["id", "equation", "reason"],
                  [[f"`{e.get('id', '-')}`", words(_equations(e)), words(_reason(e))]
                   for e in errata.conventions])
    if errata.readings:
        doc.text("Readings of OCR glyphs:")
        doc.table(["printed", "read as", "equation", "reason"],
                  [[str(e.get("printed", "-")), str(e.get("read_as", "-")), words(_equations(e)),
                    words(_reason(e))] for e in errata.readings])
    if errata.note:
        doc.text(errata.note)
    doc.text("The full term-by-term comparison is `derivation/AUDIT.md` (`make audit`); the code "
             "uses the derived equations throughout.")

    doc.heading(2, "Our choices (values the paper does not print)", "choices")
    doc.items(our_choices(params))

    _beyond_section(doc, params, out_dir, runs, beyond_skipped)

    doc.heading(2, "Parameters", "parameters")
    doc.text(f"Also written as [parameters.toml](parameters.toml). Derived: d = {params.d:.6g} in, "
             f"R_e = {params.R_e:.6g} in, h = {params.h:.6g} in, eta0 = {params.eta0:.6g} in.")
    doc.code(_parameter_file(params), "the parameter file of this run")

    doc.heading(2, "Timings", "timings")
    rows = [[figure_heading(run.key, params), f"{run.seconds:.1f}", "failed" if run.error else "ok"]
            for run in sorted(figure_runs, key=lambda r: _figure_sort_key(r.key))]
    rows.append(["claims", f"{sum(c.seconds for c in results):.1f}", f"{len(results)} claims"])
    doc.table(["step", "seconds", ""], rows)
    return doc


def _figure_body(doc: Document, key: str, run: FigureRun | None, params: Parameters,
                 out_dir: Path, skipped: tuple, caption: list[str] = ()) -> None:
    """A figure of the report: what the figure function draws (the first
    paragraph of its docstring), the ``caption`` sentences, its PNGs and
    the links to its data; or why it is missing or failed."""
    if run is None:
        doc.text("Not produced in this run: " + ("not requested (`--only`)." if key in skipped
                                                 else "no module registers this figure yet."))
        return
    if run.error:
        doc.text(f"This figure failed: {run.error}")
        return
    function = FIGURES.get(key)
    if function is not None and inspect.getdoc(function):
        what = " ".join(inspect.getdoc(function).split("\n\n")[0].split())
        doc.text(f"Here: {in_words_for(params, what)}")
    if caption:
        doc.text(" ".join(caption))
    for path in run.paths:
        if path.suffix == ".png":
            doc.image(path, _relative(path, out_dir), figure_heading(key, params))
    data = [p for p in run.paths if p.suffix != ".png"]
    if data:
        doc.text("Data: " + ", ".join(f"[{p.name}]({_relative(p, out_dir)})" for p in data)
                 + f". Made in {run.seconds:.1f} s.")


def _beyond_caption(key: str, run: FigureRun, params: Parameters) -> list[str]:
    """The computed caption of a beyond-the-paper figure (`report_beyond`)."""
    if key in ("cycles", "cycles-damped"):
        return report_beyond.cycles_caption(run.paths, params.mu)
    if key == "10-nonlinear":
        return report_beyond.forced_caption(run.paths)
    return []


def _beyond_section(doc: Document, params: Parameters, out_dir: Path, runs: dict,
                    skipped: tuple) -> None:
    """The report's "Beyond the paper" section: the figures of
    `figures.BEYOND_THE_PAPER` with their computed captions, and the
    change Fig. 16's rolling-wheel curve makes (when Fig. 16 was made)."""
    doc.heading(2, "Beyond the paper", "beyond")
    doc.text(in_words_for(params, report_beyond.INTRO))
    for key in BEYOND_THE_PAPER:
        doc.heading(3, figure_heading(key, params), f"beyond-{key}")
        run = runs.get(key)
        caption = _beyond_caption(key, run, params) if run and not run.error else []
        if key in skipped and run is None:
            doc.text("Not produced in this run: not requested (`--only` or `--no-beyond`).")
            continue
        _figure_body(doc, key, run, params, out_dir, skipped, caption)
    fig16 = runs.get("16")
    sentence = (report_beyond.rolling_sentence(fig16.paths)
                if fig16 is not None and not fig16.error else None)
    doc.heading(3, "Fig. 16 with a rolling wheel", "beyond-fig16-rolling")
    doc.text(in_words_for(params, sentence) if sentence else
             "Not in this run: Fig. 16 was not made (its rolling-wheel curve is one of its data "
             "files, `fig16_rolling_wheel.csv`).")
    doc.heading(3, "Not in this report: the amplitude map over (V0, T)", "beyond-map")
    doc.text("The stable shimmy amplitude over the (V0, T) plane (the sweep quantity "
             "`amplitude`, `wheelshimmy.shimmy_map`; drawn by "
             "`figures_forced_nonlinear.amplitude_map_figure`) simulates every grid point to "
             "steady state twice, which even on a coarse grid costs more than this whole "
             "section; run it with `wheelshimmy sweep` (resumable).")


def _relative(path: Path, base: Path) -> str:
    try:
        return Path(os.path.relpath(path, base)).as_posix()
    except ValueError:
        return path.as_posix()


def _write_text(path: Path, text: str) -> Path:
    return write_atomically(path, lambda tmp: tmp.write_text(text, encoding="utf-8"))


def claims_json(results: list, params: Parameters | None = None) -> str:
    """The claims table as JSON (a list of objects), in the words for
    ``params`` (`in_words_for`)."""
    def words(text):
        return text if text is None else in_words_for(params, text)

    return json.dumps([{"id": c.id, "figure": c.spec.figure, "kind": c.spec.kind,
                        "text": words(c.spec.text), "value": None if math.isnan(c.value) else c.value,
                        "unit": c.unit, "criterion": c.criterion, "status": c.status,
                        "expected": c.spec.expected, "deviation": words(c.spec.deviation),
                        "detail": words(c.detail), "error": c.error, "seconds": round(c.seconds, 3)}
                       for c in results], indent=2) + "\n"


def _parameter_file(params: Parameters) -> str:
    """The parameter file of a run (nu in degrees where that reads back exactly)."""
    header = "The parameters of this `wheelshimmy reproduce` run."
    try:
        return params.toml_text(nu_deg=True, header=header)
    except ParameterError:
        return params.toml_text(header=header)


def write_report(doc: Document, results: list, params: Parameters, out_dir: Path) -> list[Path]:
    """Write report.md, report.html, claims.json and parameters.toml into
    ``out_dir`` (each atomically); the paths."""
    return [_write_text(out_dir / "parameters.toml", _parameter_file(params)),
            _write_text(out_dir / "claims.json", claims_json(results, params)),
            _write_text(out_dir / "report.md", render_markdown(doc)),
            _write_text(out_dir / "report.html", render_html(doc, "wheelshimmy reproduction report"))]


def check_out_dir(out_dir: Path) -> Path:
    """``out_dir`` if it is a writable directory or can be created by making
    its last component; else `UsageError` naming ``--out`` (nothing is
    created here; `cli.output_dir`)."""
    return output_dir("--out", out_dir)


def reproduce(params: Parameters, out_dir: Path, *, only=None, params_source: str = "the paper's "
              "reference case (`Parameters.paper()`)", progress: bool = True,
              beyond: bool = True) -> tuple[list, list, list]:
    """Make the figures (all registered, or the keys in ``only``; without
    ``beyond`` none of `figures.BEYOND_THE_PAPER`), evaluate every claim,
    write the report into ``out_dir``.

    Returns ``(figure_runs, claims, report_paths)``.  A figure that raises
    is recorded as failed (its message in the report) and the run goes on.
    Prints per-figure timings; ``progress`` shows a tqdm bar on stderr.
    """
    from tqdm import tqdm

    out_dir = check_out_dir(out_dir)
    available = sorted((k for k in FIGURES if k not in BEYOND_THE_PAPER), key=_figure_sort_key)
    available += [k for k in BEYOND_THE_PAPER if k in FIGURES]      # after the paper's
    keys = available if only is None else list(only)
    unknown = [key for key in keys if key not in FIGURES]
    if unknown:
        raise UsageError(f"--only: unknown figure {unknown[0]!r} (known: {', '.join(available)})")
    if not beyond:
        named = [key for key in keys if key in BEYOND_THE_PAPER and only is not None]
        if named:
            raise UsageError(f"--no-beyond: --only names the beyond-the-paper figure {named[0]!r}")
        keys = [key for key in keys if key not in BEYOND_THE_PAPER]
    registry = claims_module.load_claim_modules()
    out_dir.mkdir(exist_ok=True)
    started = time.perf_counter()
    figure_runs, results = [], []
    with tqdm(total=len(keys) + len(registry), desc="reproduce", unit="step",
              disable=not progress, file=sys.stderr, dynamic_ncols=True) as bar:
        for key in keys:
            bar.set_postfix_str(f"Fig. {key}", refresh=False)
            start = time.perf_counter()
            try:
                paths, error = list(FIGURES[key](params, out_dir)), None
            except Exception as err:                 # noqa: BLE001  recorded in the report
                paths, error = [], f"{type(err).__name__}: {' '.join(str(err).split())}"
            run = FigureRun(key, [Path(p) for p in paths], time.perf_counter() - start, error)
            figure_runs.append(run)
            bar.update()
            label = f"Fig. {key:>2}" if key.isdigit() else key
            tqdm.write(f"{label}: {run.seconds:7.1f} s  "
                       + (f"FAILED: {error}" if error else ", ".join(p.name for p in run.paths)))
        claims_start = time.perf_counter()
        for claim_id in registry:
            bar.set_postfix_str(claim_id, refresh=False)
            results.append(claims_module.evaluate(claim_id, params))
            bar.update()
        tqdm.write(f"claims: {time.perf_counter() - claims_start:7.1f} s  "
                   f"{sum(c.status == 'PASS' for c in results)} PASS, "
                   f"{sum(c.status == 'FAIL' for c in results)} FAIL, "
                   f"{sum(c.status == 'ERROR' for c in results)} ERROR")
    skipped = tuple(k for k in available if k not in keys)
    doc = build_report(params, params_source, out_dir, figure_runs, results, skipped=skipped,
                       seconds_total=time.perf_counter() - started)
    return figure_runs, results, write_report(doc, results, params, out_dir)


# =============================================================================
# Command line
# =============================================================================

def _figure_keys(text: str) -> list[str]:
    keys = [key.strip() for key in text.split(",")]
    if not all(keys):
        raise argparse.ArgumentTypeError(f"{text!r} is not a comma-separated list of figure numbers")
    return keys


def _arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("--out", metavar="DIR", type=Path, default=Path("figures"),
                        help="output directory (default: figures)")
    parser.add_argument("--only", metavar="9,10,...", type=_figure_keys,
                        help="make only these figures (default: all); the claims and the report "
                             "are always made")
    parser.add_argument("--no-beyond", action="store_true",
                        help="skip the figures beyond the paper (" + ", ".join(BEYOND_THE_PAPER)
                             + "): the paper's figures, claims and report only")
    parser.add_argument("--no-progress", action="store_true", help="no progress bar")


@command("reproduce", "every figure of the paper (PNG + CSV), every claim, and report.md / "
         "report.html", _arguments)
def _reproduce(args: argparse.Namespace, params: Parameters) -> int:
    source = f"`{args.params}`" if args.params else "the paper's reference case (`Parameters.paper()`)"
    check_out_dir(args.out)
    try:
        figure_runs, results, paths = reproduce(params, args.out, only=args.only,
                                                params_source=source, progress=not args.no_progress,
                                                beyond=not args.no_beyond)
    except KeyboardInterrupt:
        print("wheelshimmy: interrupted; every file already written is complete (atomic writes), "
              "the report was not written", file=sys.stderr)
        return 130
    for path in paths:
        print(path)
    failed = [run.key for run in figure_runs if run.error]
    if failed:
        print(f"wheelshimmy: figures failed: {', '.join(failed)} (see the report)", file=sys.stderr)
        return 1
    return 0
