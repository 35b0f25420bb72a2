"""``wheelshimmy reproduce`` and its report: the files, a self-contained
HTML page, the claims table drawn from `claims.evaluate` (the function the
claim tests use), the errata file, atomic writes and Ctrl-C."""
import json
import os
import re
import signal
import subprocess
import sys
import time
from html.parser import HTMLParser
from pathlib import Path

import pytest

from wheelshimmy import Parameters
from wheelshimmy.claims import Measurement, evaluate, load_claim_modules
from wheelshimmy.cli import UsageError
from wheelshimmy.figures import BEYOND_THE_PAPER, FIGURES
from wheelshimmy.report import (CAPTIONS, Document, FigureRun, build_report, check_out_dir,
                                figure_heading, load_errata, render_html, render_markdown)
from wheelshimmy.report_beyond import (BEYOND_TITLES, cycles_caption, forced_caption,
                                       rolling_change, rolling_sentence)

ROOT = Path(__file__).resolve().parents[1]
CLAIMS = load_claim_modules()      # the registry with the claims of CLAIM_MODULES
PAPER = Parameters.paper()
PNG = b"\x89PNG\r\n\x1a\n"


def run(*args, cwd=None, env=None):
    return subprocess.run([sys.executable, "-m", "wheelshimmy", *map(str, args)],
                          capture_output=True, text=True, timeout=600, cwd=cwd, env=env)


@pytest.fixture(scope="module")
def reproduced(tmp_path_factory):
    out = tmp_path_factory.mktemp("reproduce") / "figures"
    result = run("reproduce", "--only", "9,cycles", "--out", out, "--no-progress",
                 "--params", ROOT / "parameters" / "paper.toml")
    assert result.returncode == 0, result.stderr
    return out, result


def test_reproduce_writes_figures_report_and_nothing_else(reproduced):
    out, result = reproduced
    names = sorted(p.name for p in out.iterdir())
    cycles = [f"cycles-V0-T4{suffix}"
              for suffix in ("-branch1.nc", "-branch2.nc", ".csv", ".json", ".png")]
    assert names == sorted(["claims.json", "cycles-dampers.json", *cycles,
                            "fig09_stability_diagram.csv", "fig09_stability_diagram.png",
                            "parameters.toml", "report.html", "report.md"])
    assert (out / "fig09_stability_diagram.png").read_bytes()[:8] == PNG
    assert re.search(r"Fig\.  9: +\d+\.\d s", result.stdout)          # per-figure timing
    assert "claims:" in result.stdout


def test_parameter_file_of_the_run_reads_back(reproduced):
    out, _ = reproduced
    assert Parameters.from_toml(out / "parameters.toml") == PAPER


def test_report_claims_are_the_claims_of_claims_evaluate(reproduced):
    """The report's numbers come from `claims.evaluate`, which the claim tests call."""
    out, _ = reproduced
    table = {row["id"]: row for row in json.loads((out / "claims.json").read_text())}
    assert set(table) == set(CLAIMS)
    markdown = (out / "report.md").read_text()
    for claim_id in CLAIMS:
        fresh = evaluate(claim_id, PAPER)
        assert table[claim_id]["status"] == fresh.status
        assert table[claim_id]["value"] == pytest.approx(fresh.value, rel=1e-9, abs=1e-12)
        row = next(line for line in markdown.splitlines() if line.startswith(f"| `{claim_id}` |"))
        assert f"| {fresh.status} |" in row


def test_report_shows_every_figure_with_the_papers_caption(reproduced):
    out, _ = reproduced
    markdown = (out / "report.md").read_text()
    for key, caption in CAPTIONS.items():
        assert f"### {figure_heading(key)}" in markdown
        assert caption.paper in markdown
    assert f"![{figure_heading('9')}](fig09_stability_diagram.png)" in markdown
    headings = [line for line in markdown.splitlines() if line.startswith("## ")]
    assert headings == ["## Figures", "## Claims", "## Errata found by the audit",
                        "## Our choices (values the paper does not print)", "## Beyond the paper",
                        "## Parameters", "## Timings"]      # beyond the paper: after the paper's parts
    for choice in ("R_e = R0 - N0/(3 K_T)", "g = 386.088", "V0 50-3000 in/s, T 0-8 in", "mu1f = 8900"):
        assert choice in markdown


class _Tags(HTMLParser):
    VOID = {"meta", "img", "br", "hr", "link", "input"}

    def __init__(self):
        super().__init__()
        self.stack, self.images, self.links, self.balanced = [], [], [], True

    def handle_starttag(self, tag, attrs):
        attrs = dict(attrs)
        if tag == "img":
            self.images.append(attrs.get("src", ""))
        if tag in ("link", "script") and (attrs.get("href") or attrs.get("src")):
            self.links.append(attrs.get("href") or attrs.get("src"))
        if tag not in self.VOID:
            self.stack.append(tag)

    def handle_endtag(self, tag):
        if not self.stack or self.stack.pop() != tag:
            self.balanced = False


def test_html_is_self_contained(reproduced):
    out, _ = reproduced
    parser = _Tags()
    parser.feed((out / "report.html").read_text())
    assert parser.balanced and not parser.stack
    assert parser.images and all(src.startswith("data:image/png;base64,") for src in parser.images)
    assert parser.links == []


def test_no_temporary_files_are_left(reproduced):
    out, _ = reproduced
    assert not [p for p in out.iterdir() if p.name.startswith(".")]


def test_interrupt_leaves_only_complete_files(tmp_path):
    """Ctrl-C during the figures: exit status 130, one line, no temporary or
    half-written file (every PNG complete)."""
    out = tmp_path / "figures"
    env = dict(os.environ, PYTHONUNBUFFERED="1")
    process = subprocess.Popen([sys.executable, "-m", "wheelshimmy", "reproduce", "--only", "9,11",
                                "--out", str(out), "--no-progress"],
                               stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, env=env)
    assert process.stdout.readline().startswith("Fig.  9:")       # Fig. 9 done, Fig. 11 running
    time.sleep(0.5)
    process.send_signal(signal.SIGINT)
    _, stderr = process.communicate(timeout=300)
    assert process.returncode == 130, stderr
    assert len(stderr.splitlines()) == 1 and "interrupted" in stderr and "Traceback" not in stderr
    files = list(out.iterdir())
    assert not [p for p in files if p.name.startswith(".")]
    assert "report.md" not in {p.name for p in files}
    for png in out.glob("*.png"):
        data = png.read_bytes()
        assert data[:8] == PNG and data[-8:-4] == b"IEND"


def test_bad_out_is_refused_before_anything_is_written(tmp_path):
    target = tmp_path / "a-file"
    target.write_text("keep me")
    result = run("reproduce", "--out", target, "--only", "9")
    assert result.returncode == 2 and len(result.stderr.splitlines()) == 1
    assert "--out" in result.stderr and "not a directory" in result.stderr
    assert target.read_text() == "keep me" and sorted(tmp_path.iterdir()) == [target]
    with pytest.raises(UsageError, match="--out"):
        check_out_dir(target / "below")


# -- in-process: errata, rendering ---------------------------------------------

def _claim(status_ok=True):
    from wheelshimmy.claims import Claim, ClaimSpec

    spec = ClaimSpec("demo", "9", "The paper says so.", "Section 3",
                     lambda p: Measurement(1.0, "1/s", "> 0", status_ok))
    return Claim(spec, 1.0, "1/s", "> 0", status_ok, "at a | point", 0.01)


def test_errata_are_listed(tmp_path):
    errata = tmp_path / "errata.toml"
    errata.write_text('[[erratum]]\nid = "B43-sign"\nequation = "24:B43"\nclass = "sign"\n'
                      'reason = "the printed sign of V0 C_L cos^2(nu) is wrong"\n\n'
                      '[[reading]]\nprinted = "L_r"\nread_as = "L_f"\nequation = "6"\n')
    doc = build_report(PAPER, "test", tmp_path, [], [_claim()], errata=load_errata(errata))
    markdown = render_markdown(doc)
    assert "| `B43-sign` | 24:B43 | sign | the printed sign of V0 C_L cos^2(nu) is wrong |" in markdown
    assert "| L_r | L_f | 6 |" in markdown
    assert "| at a \\| point" in markdown                       # table cells are escaped


@pytest.mark.parametrize("content, note", [(None, "was not found"), ("x = = 1", "could not be read"),
                                            ("# placeholder\n", "lists no errata yet")])
def test_missing_or_empty_errata_give_a_note(tmp_path, content, note):
    path = tmp_path / "errata.toml"
    if content is not None:
        path.write_text(content)
    errata = load_errata(path)
    assert errata.errata == [] and note in errata.note
    assert note in render_markdown(build_report(PAPER, "test", tmp_path, [], [], errata=errata))


def test_html_escapes_and_embeds(tmp_path):
    png = tmp_path / "x.png"
    png.write_bytes(PNG + b"rest")
    doc = Document()
    doc.text("a <b> & `c<d>` [link](x.csv)")
    doc.image(png, "x.png", "alt")
    doc.table(["h"], [["PASS"], ["<i>"]])
    page = render_html(doc, "t")
    assert "a &lt;b&gt; &amp; <code>c&lt;d&gt;</code> <a href=\"x.csv\">link</a>" in page
    assert 'src="data:image/png;base64,iVBORw0KGgpyZXN0"' in page
    assert '<td class="PASS">PASS</td>' in page and "<td>&lt;i&gt;</td>" in page


def test_failed_figure_is_reported(tmp_path):
    runs = [FigureRun("9", [], 0.5, "ValueError: no shimmy mode")]
    markdown = render_markdown(build_report(PAPER, "test", tmp_path, runs, [_claim(False)]))
    assert "This figure failed: ValueError: no shimmy mode" in markdown
    assert "Figures that failed: 9." in markdown
    assert "| FAIL |" in markdown


# -- beyond the paper: the section and its captions from the run's files -------

def test_beyond_the_paper_is_registered_and_reported(reproduced):
    """The beyond figures are registered figures, reported after the paper's
    parts; the run (``--only 9,cycles``) lists the one not requested."""
    out, _ = reproduced
    assert BEYOND_THE_PAPER == ["cycles", "cycles-damped", "10-nonlinear"]
    assert all(key in FIGURES and key not in CAPTIONS for key in BEYOND_THE_PAPER)
    markdown = (out / "report.md").read_text()
    paper, beyond = markdown.split("## Beyond the paper", 1)
    assert ("Beyond the paper: 1 figure made (cycles); not requested: cycles-damped, "
            "10-nonlinear.") in paper
    for key in BEYOND_THE_PAPER:
        assert BEYOND_TITLES[key] not in paper and f"### {BEYOND_TITLES[key]}" in beyond
    assert beyond.count("Not produced in this run: not requested") == 2
    assert "Not in this run: Fig. 16 was not made" in beyond
    assert "amplitude map" in beyond
    assert "![" + BEYOND_TITLES["cycles"] + "](cycles-V0-T4.png)" in beyond


def test_beyond_bistable_range_is_where_rolling_is_stable(reproduced):
    """The friction-limited reference gear at T = 4 in: the caption's
    bistable range (from the run's branch data) runs from the subcritical
    Hopf point to a fold of cycles, and the paper's linear theory ([B],
    Eq. 24, an independent route) finds straight rolling stable inside it
    and unstable just below it; with a damper the subcritical point moves
    below it (`cycles-dampers.json`)."""
    from wheelshimmy.linear import shimmy_mode

    out, _ = reproduced
    summary = json.loads((out / "cycles-V0-T4.json").read_text())
    dampers = json.loads((out / "cycles-dampers.json").read_text())["dampers"]
    (a, b), = summary["bistable"]
    sub = [h["value"] for h in summary["hopf"] if h["criticality"] == "subcritical"]
    assert sub == [pytest.approx(a, rel=1e-12)]
    assert any(f["value"] == pytest.approx(b, rel=1e-12) for f in summary["folds"])
    assert shimmy_mode(PAPER, 0.5 * (a + b), 4.0).E_r < 0 < shimmy_mode(PAPER, 0.98 * a, 4.0).E_r
    assert summary["simulation_worst_relative_error"] <= 5e-3
    for row in dampers:          # the damper lowers the high-speed Hopf point, as [B] does
        high = max(h["value"] for h in row["hopf"])
        assert high < a
        damped = PAPER.replace(C_D=row["C_D"])
        assert shimmy_mode(damped, 0.999 * high, 4.0).E_r > 0 > shimmy_mode(damped, 1.001 * high, 4.0).E_r
    markdown = (out / "report.md").read_text()
    assert f"Bistable for {a:.6g} < V0 < {b:.6g} in/s" in markdown
    assert f"max |psi| = {summary['max_psi_stable']['max_psi']:.3g} rad" in markdown


def test_no_beyond_with_a_beyond_figure_is_refused(tmp_path):
    result = run("reproduce", "--no-beyond", "--only", "9,cycles", "--out", tmp_path / "out")
    assert result.returncode == 2 and len(result.stderr.splitlines()) == 1
    assert "--no-beyond" in result.stderr and "cycles" in result.stderr
    assert not (tmp_path / "out").exists()


def _branch(V0, max_psi, stable, label, hopf, criticality):
    import numpy as np
    import xarray as xr

    n = len(V0)
    return xr.Dataset(
        {"max_psi": ("point", np.asarray(max_psi, float)), "stable": ("point", np.asarray(stable)),
         "label": ("point", np.asarray(label)), "frequency": ("point", np.full(n, 5.0)),
         "damper_torque": ("point", np.zeros(n)), "max_F_t": ("point", np.linspace(100, 200, n))},
        coords={"V0": ("point", np.asarray(V0, float), {"units": "in/s"})},
        attrs={"parameter": "V0", "hopf_value": hopf, "hopf_omega": 80.0, "hopf_l1": 1e-4,
               "criticality": criticality, "stop_reason": "max amplitude"})


def test_cycles_caption_from_a_made_up_subcritical_branch(tmp_path):
    """A subcritical Hopf point at 2345 in/s whose unstable cycles turn at a
    fold at 2470 in/s and come back stable: bistable exactly between the two
    (the Hopf point and the fold), the largest stable cycle the last point."""
    from wheelshimmy.figures_cycles import diagram_summary, write_summary

    branch = _branch([2350, 2420, 2470, 2420, 2000, 1800], [0.1, 0.15, 0.24, 0.32, 0.6, 0.7],
                     [False, False, False, True, True, True], ["", "", "fold", "", "", ""],
                     2345.0, "subcritical")
    summary = diagram_summary([branch], None, 3, 2e-4)
    assert summary["bistable"] == [[2345.0, 2470.0]]
    assert summary["folds"] == [{"value": 2470.0, "max_psi": 0.24}]
    assert summary["max_psi_stable"] == {"max_psi": 0.7, "value": 1800.0, "frequency": 5.0}
    summary.update({"T": 4.0, "C_D": 0.0})
    path = write_summary(tmp_path / "cycles-V0-T4.json", summary)
    text = " ".join(cycles_caption([path], mu=0.8))
    assert "V0 = 2345 in/s (subcritical, l1 = +0.0001" in text
    assert "Bistable for 2345 < V0 < 2470 in/s" in text
    assert "max |psi| = 0.7 rad at V0 = 1800 in/s" in text
    assert "3 stable cycles" in text and "within 0.0002 relative" in text and "PASS" in text


def test_forced_caption_names_peaks_and_folds(tmp_path):
    (tmp_path / "fig10_nonlinear.json").write_text(json.dumps(
        {"T": 6.0, "linear_peak": {"response": 13.2, "V0": 1194.0},
         "branches": [{"beta": 0.03, "peak": 6.6, "peak_V0": 1037.0, "folds": [1064.9, 1029.2],
                       "points": 120, "seconds": 30.0, "stop_reason": "range"}]}))
    text = " ".join(forced_caption([tmp_path / "fig10_nonlinear.json"]))
    assert "peaks at |psi_ss|/beta = 13.2 near V0 = 1194 in/s" in text
    assert "(50% of the linear peak)" in text and "folds at V0 = 1029.2, 1064.9 in/s" in text


def test_rolling_change_is_read_from_fig16s_csvs(tmp_path):
    """E_max(rolling) - E_max(calibrated F_x) at the trails both curves have
    (the rolling curve is on every other trail, as in Fig. 16)."""
    from wheelshimmy.figures import save_csv

    full = save_csv(tmp_path / "fig16_full_model.csv", "full", {
        "T_in": [0.0, 1.0, 2.0, 3.0], "V0_in_per_s": [1, 2, 3, 4],
        "E_max_full_per_s": [0.5, 0.1, -0.2, -0.4], "F_x_lb": [-1, -2, -3, -4],
        "liouville_error": [0, 0, 0, 0]})
    rolling = save_csv(tmp_path / "fig16_rolling_wheel.csv", "rolling", {
        "T_in": [0.0, 1.0, 3.0], "V0_in_per_s": [1, 2, 4],
        "E_max_rolling_per_s": [0.2, -0.1, -0.45], "F_x_mean_lb": [0, 0, 0],
        "period_s": [1, 1, 1], "liouville_error": [0, 0, 0]})
    change = rolling_change([full, rolling])
    assert change["delta"] == pytest.approx([-0.3, -0.2, -0.05])
    assert change["mean"] == pytest.approx(-0.55 / 3) and change["T_largest"] == 0.0
    assert list(change["sign_changes"]) == [1.0]
    sentence = rolling_sentence([full, rolling])
    assert "from -0.300 to -0.050 1/s" in sentence and "at T = 1 in" in sentence
    assert rolling_sentence([full]) is None
