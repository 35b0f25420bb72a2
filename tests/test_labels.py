"""Labels tell the truth: a user's parameter file is named in every output,
with the tire data it used, and never called the paper's "reference case"
or "Table 2" (not even in the report of ``reproduce``, which quotes the
paper, nor in ``params --explain``, which gives the paper's values); the
paper's own set still is."""
import re
from pathlib import Path

import pytest
from matplotlib.text import Text

from wheelshimmy import Parameters, figures_floquet, figures_linear
from wheelshimmy.cli import main
from wheelshimmy.glossary import params_text
from wheelshimmy.params import FIELD_INFO

FORBIDDEN = re.compile(r"reference case|table 2", re.IGNORECASE)


def _users_file(tmp_path) -> Path:
    """What a user makes of ``wheelshimmy params``: the paper's numbers with a
    tweak, in a file of their own, the tire moved into [tire]."""
    lines = params_text(Parameters.paper().replace(C_D=5.0)).splitlines()
    tire = {n for n, i in FIELD_INFO.items() if i.group.startswith("tire")}
    tire_lines = [line for line in lines if line.split(" =")[0] in tire]
    path = tmp_path / "mine.toml"
    path.write_text("\n".join([line for line in lines if line not in tire_lines]
                              + ["[tire]"] + tire_lines) + "\n")
    return path


@pytest.fixture()
def figure_texts(monkeypatch):
    """Every text drawn on the figures saved (titles, legends, notes)."""
    texts = []

    def capture(save):
        def save_png(fig, path, *args, **kwargs):
            written = save(fig, path, *args, **kwargs)         # stamps the parameter set
            texts.extend(t.get_text() for t in fig.findobj(Text))
            return written
        return save_png

    for module in (figures_linear, figures_floquet):
        monkeypatch.setattr(module, "save_png", capture(module.save_png))
    return texts


COMMANDS = [
    ["stability"],
    ["check", "--speeds", "100:3000:60"],
    ["floquet", "--V0", "1000", "--T", "6", "--delta-N", "200"],
    ["params"],
    ["params", "--explain"],
    ["fit-tire", str(Path(__file__).resolve().parents[1] / "parameters" / "tire-example.csv")],
    ["simulate", "--t-end", "0.05", "--out", "{tmp}/sim.csv"],
    ["figures", "--only", "9", "--out", "{tmp}/figs"],
    # every claim is evaluated (on the user's set), the report quotes the paper
    ["reproduce", "--only", "9", "--out", "{tmp}/report", "--no-progress"],
]


def test_a_users_file_is_named_and_never_called_the_papers(tmp_path, capsys, figure_texts):
    path = _users_file(tmp_path)
    outputs = []
    for command in COMMANDS:
        args = [a.replace("{tmp}", str(tmp_path)) for a in command]
        assert main([*args, "--params", str(path)]) == 0, command
        captured = capsys.readouterr()
        outputs.append((" ".join(command[:2]) if command[0] == "params" else command[0],
                        captured.out + captured.err))
        if command[0] not in ("params", "fit-tire", "figures", "reproduce") or "--explain" in command:
            assert "parameter set: mine; tire: mine.toml [tire]" in captured.out, command
    written = [(p.name, p.read_text()) for p in tmp_path.rglob("*")
               if p.suffix in (".csv", ".toml", ".md", ".html", ".json") and p != path]
    assert any(name == "sim.csv" for name, _ in written)
    assert any(name.startswith("fig09") for name, _ in written)
    report = (tmp_path / "report" / "report.md").read_text()
    assert "parameter set: mine; tire: mine.toml [tire]" in report
    assert "Fig. 9. Stability Diagram, Perfect Wheel" in report      # the paper's title, in general words
    assert "| Fig. 9 |" in report and "C_v-units" in report          # the claims and the errata are there
    explained = next(text for name, text in outputs if name == "params --explain")
    assert "the paper's tire data (Smiley [16])" in explained         # the paper's K_T, named in words
    for name, text in outputs + written + [("figure texts", "\n".join(figure_texts))]:
        match = FORBIDDEN.search(text)
        assert match is None, f"{name}: {match.group(0)!r} in {text[max(0, match.start() - 80):match.end() + 40]!r}"
    assert "parameter set: mine; tire: mine.toml [tire]" in figure_texts
    assert any("perfect wheel, flat road" in t for t in figure_texts)


def test_the_papers_set_keeps_its_words(capsys):
    assert main(["stability"]) == 0
    out = capsys.readouterr().out
    assert "parameter set: paper reference case; tire: Table 2" in out
    assert "reference case at V0" in out
    assert main(["params", "--explain"]) == 0
    assert "1350.0 lb/in (Table 2 (Smiley [16]))" in capsys.readouterr().out


def test_a_missing_key_of_a_users_file_names_the_papers_value_in_words(tmp_path, capsys):
    path = _users_file(tmp_path)
    path.write_text("\n".join(line for line in path.read_text().splitlines()
                              if not line.startswith("K_T ")) + "\n")
    assert main(["stability", "--params", str(path)]) == 2
    err = capsys.readouterr().err
    assert "missing parameter 'K_T' (lb/in; the paper's value: the paper's tire data" in err
    assert FORBIDDEN.search(err) is None


def test_an_edited_copy_of_the_paper_file_is_not_called_the_papers(tmp_path, capsys):
    """paper.toml copied, K_s changed, its name kept: not the paper's gear,
    so neither "reference case" nor "Table 2"; the paper's own cases (other
    speeds, trails, irregularities) stay the paper's."""
    path = tmp_path / "q.toml"
    path.write_text(Path("parameters/paper.toml").read_text().replace("K_s = 750.0", "K_s = 900.0"))
    params = Parameters.from_toml(path)
    assert params.K_s == 900.0 and not params.is_paper
    assert main(["stability", "--params", str(path)]) == 0
    out = capsys.readouterr().out
    assert "edited copy of the paper's parameters" in out
    assert "reference case" not in out.lower() and "table 2" not in out.lower()
    assert Parameters.paper().replace(V0=2260.0, T=4.5, e1=0.25).is_paper
    assert not Parameters.paper().replace(C_D=10.0).is_paper
