"""The audit of the printed equations (derivation/audit.py, errata.toml).

The audit must be clean (every difference between the derived and the
printed equations explained, no stale erratum), and it must not be vacuous:
corrupting a transcribed equation, adding a dimensionally wrong term or an
erratum that explains nothing makes it fail.  The derivation is computed once
per test session (``audit.derived_forms`` is cached); the corruption tests
re-run only the comparisons of the equation they touch.
"""
from pathlib import Path

import pytest

sp = pytest.importorskip("sympy")

from derivation import audit, dimensions, paper  # noqa: E402
from derivation.symbols import C_D, N, V0, d, u_psi  # noqa: E402


@pytest.fixture(scope="module")
def result():
    return audit.run()


def _unexplained_terms(res):
    return {(d_.equation, d_.term) for d_ in res.unexplained}


def test_audit_is_clean(result):
    assert result.unexplained == [], result.problems()
    assert result.stale == [], result.stale
    assert result.reading_problems == []
    assert result.derived_dimension_problems == []
    assert result.mirror
    assert result.clean


def test_every_printed_equation_is_compared(result):
    keys = {c_.key for c_ in result.comparisons}
    assert {"5", "6", "9", "10", "12", "13", "14", "U1", "det", "18", "20", "22", "24",
            "25", "29"} <= keys
    # and not trivially: many terms agree, and the known differences are there
    assert sum(c_.matched for c_ in result.comparisons) > 150
    diffs = {(d_.equation, d_.term) for d_ in result.differences}
    assert ("24", "[B43] V0*C_L") in diffs
    assert ("10", "psi_dot") in diffs


def test_report_is_deterministic_and_current(result):
    text = audit.render(result)
    assert text == audit.render(result)
    assert "CLEAN" in text.splitlines()[4]
    committed = audit.REPORT.read_text(encoding="utf-8")
    assert committed == text, "derivation/AUDIT.md is out of date: run `make audit`"


def test_flipped_sign_of_B12_is_unexplained(monkeypatch):
    entry = paper.B[(0, 1)]
    monkeypatch.setitem(paper.B, (0, 1), paper.Printed(-entry.lhs, entry.rhs, entry.line))
    res = audit.run(only=["24"])
    assert ("24", "[B12] V0") in _unexplained_terms(res)
    assert not res.clean


def test_dropped_term_is_unexplained(monkeypatch):
    eq12 = paper.EQUATIONS["12"]
    rhs = eq12.rhs + C_D * u_psi          # removes the printed "- C_D psi'"
    monkeypatch.setitem(paper.EQUATIONS, "12", paper.Printed(eq12.lhs, rhs, eq12.line))
    res = audit.run(only=["12"])
    assert ("12", "psi_dot") in _unexplained_terms(res)


def test_dimensionally_wrong_term_is_flagged(monkeypatch):
    eq8 = paper.EQUATIONS["8"]
    monkeypatch.setitem(paper.EQUATIONS, "8", paper.Printed(eq8.lhs, eq8.rhs + N, eq8.line))
    res = audit.run(only=["8"])
    assert ("8", "[dim] N") in _unexplained_terms(res)
    # the checker itself: a force added to a torque
    d_, problems = dimensions.dimension(paper.M_t + N)
    assert d_ is None and problems


def test_dimensions_of_printed_terms():
    # Eq. 13's "B1 m_w d theta''" is a torque in a force equation
    term = paper.B1 * paper.m_w * d * paper.theta_dd
    assert dimensions.dimension(term)[0].same(dimensions.LB * dimensions.IN)
    # Table 2: C_v printed "rad." while Eq. 22 needs rad/lb^2
    assert not dimensions.parse_units("rad.").same(dimensions.SYMBOL_DIMENSIONS["C_v"], rad=True)
    assert dimensions.parse_units("sec./rad.lb.").same(dimensions.S / dimensions.LB)
    assert str(dimensions.parse_units("lb.sec.^2/in.")) == "lb s^2/in"


def test_stale_and_missing_errata_are_reported(tmp_path):
    text = audit.ERRATA.read_text(encoding="utf-8")
    extra = tmp_path / "extra.toml"
    extra.write_text(text + '\n[[erratum]]\nid = "nothing"\nequations = ["24"]\n'
                     'terms = ["[B11] V0"]\nclass = "sign"\nreason = "matches nothing"\n',
                     encoding="utf-8")
    res = audit.run(errata_path=extra, only=["24"])
    assert any(s_.startswith("nothing:") for s_ in res.stale)
    # without the B43 erratum its differences are unexplained
    start = text.index('[[erratum]]\nid = "B43-missing-T"')
    end = text.index("[[erratum]]", start + 10)
    missing = tmp_path / "missing.toml"
    missing.write_text(text[:start] + text[end:], encoding="utf-8")
    res = audit.run(errata_path=missing, only=["24"])
    assert ("24", "[B43] V0*C_L") in _unexplained_terms(res)


def test_unknown_erratum_class_is_rejected(tmp_path):
    bad = tmp_path / "bad.toml"
    bad.write_text('[[erratum]]\nid = "x"\nequations = ["24"]\nterms = ["[B11] V0"]\n'
                   'class = "typo"\nreason = "-"\n', encoding="utf-8")
    with pytest.raises(ValueError, match="class"):
        audit.load_errata(bad)


def test_monomial_keys_ignore_factor_order():
    G = audit._all_generators()
    assert audit.parse_monomial("theta_dot*psi_dot*sin(theta)", G) == \
        audit.parse_monomial("psi_dot*sin(theta)*theta_dot", G)
    assert audit.parse_monomial("C1f", G) is None          # not a generator
    assert audit._same_term("[B43] C_L*V0*T", "[B43] V0*T*C_L", G)
    assert not audit._same_term("[B43] C_L*V0", "[B42] C_L*V0", G)


def test_paper_transcription_keeps_the_printed_errors():
    # Eq. 20 as printed: "- C2 gamma" and "C C2 [...]"
    rhs = paper.EQUATIONS["20"].rhs
    assert rhs.has(paper.C * paper.C2) and not rhs.has(paper.C_L)
    # Eq. 10 as printed: "+ d psi'"
    eq10 = sp.expand(paper.EQUATIONS["10"].rhs)
    assert eq10.coeff(u_psi).subs(V0, 1) == -d
    assert Path(audit.ERRATA).exists()


def test_beyond_the_paper_lists_each_option_with_consistent_dimensions(result):
    rows = {(b_.option, b_.quantity): b_ for b_ in result.beyond}
    options = {b_.option for b_ in result.beyond}
    assert {"common", "contact = unilateral"} <= options
    assert all(b_.consistent for b_ in result.beyond), result.beyond_dimension_problems
    torque = rows["common", "steering stiffness torque in Eq. 12 (RHS)"]
    assert torque.equation == "M_K_psi = -K_psi*psi" and torque.dimension == "lb in"
    assert [q_ for o_, q_ in rows if o_ == "common" and q_.startswith("[B")] == \
        ["[B43] of Eq. 24, the K_psi part"]
    assert rows["common", "[B43] of Eq. 24, the K_psi part"].equation == "B43_K_psi = -K_psi/I_psi"
    assert "Beyond the paper" in audit.render(result)


def test_a_dimensionally_wrong_beyond_term_fails_the_audit():
    from derivation.symbols import K_psi
    bad = audit._beyond("common", "test", sp.Symbol("M_K_psi"), -K_psi * paper.Delta_d,
                        audit.dim.LB * audit.dim.IN)
    assert not bad.consistent
