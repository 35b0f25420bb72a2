"""The glossary of the parameters, made from their metadata (`FIELD_INFO`,
`DERIVED` in `wheelshimmy.params`): the text of ``wheelshimmy params
--explain``, the output of ``wheelshimmy params`` and the glossary page of
the documentation.  There is no second hand-written list.
"""
from __future__ import annotations

import textwrap
from itertools import groupby

from .params import DERIVED, FIELD_INFO, PAPER_NAMES, Parameters

_WIDTH = 88


def _si_value(name: str, value: float, info) -> str:
    """``value`` of field ``name`` in its SI units, as text."""
    from .units import paper_to_si
    return f"{paper_to_si(name, value, info):.6g} {info.si_units}"


def explain_text(params: Parameters) -> str:
    """A readable table of every field and derived quantity of ``params``:
    value in paper and SI units, meaning, place in the paper, sign
    convention, allowed and typical range, source of the paper's value."""
    lines = [f"parameter set: {params.label}; tire: {params.tire_label}",
             "paper units (in, lb, s, rad) with SI in brackets; 'typical' ranges are our",
             "indicative estimates for aircraft nose gears, not limits."]
    group = None
    for name, info in FIELD_INFO.items():
        if info.group != group:
            group = info.group
            lines += ["", group.upper()]
        value = getattr(params, name)
        lines.append(f"  {name} = {value!r} {info.units}  [{_si_value(name, value, info)}]")
        details = [info.meaning[0].upper() + info.meaning[1:] + "."]
        details.append(f"Paper: {info.where}.")
        if info.sign:
            details.append(f"Sign: {info.sign}.")
        paper = getattr(Parameters.paper(), name)
        # A user's set names the paper's values' source in words (issue 14, section 4).
        source = info.source if params.is_paper else info.source_in_words
        details.append(f"Allowed: {info.rule.text}. Typical: {info.typical}. "
                       f"Paper's value: {paper!r} {info.units} ({source}).")
        for detail in details:
            lines += textwrap.wrap(detail, _WIDTH, initial_indent="      ",
                                   subsequent_indent="        ")
    lines += ["", "DERIVED (computed, not read from files)"]
    for name, derived in DERIVED.items():
        value = getattr(params, name)
        lines.append(f"  {name} = {value!r} {derived.units}")
        for detail in (derived.meaning[0].upper() + derived.meaning[1:] + ".",
                       f"Paper: {derived.where}. Formula: {derived.formula}."):
            lines += textwrap.wrap(detail, _WIDTH, initial_indent="      ",
                                   subsequent_indent="        ")
    return "\n".join(lines) + "\n"


def params_text(params: Parameters, units: str = "paper") -> str:
    """The output of ``wheelshimmy params``: a parameter file of ``params``
    (paper or SI units) followed by the derived quantities as comments."""
    header = f"parameter set: {params.label}\ntire: {params.tire_label}"
    # Without the paper's name: a copy edited into a user's gear must not
    # call itself the paper's reference case.
    unnamed = params.replace(name="") if params.name in PAPER_NAMES else params
    lines = [unnamed.toml_text(header=header, units=units), "# derived (not read from files)"]
    for name, derived in DERIVED.items():
        lines.append(f"# {name} = {getattr(params, name)!r} {derived.units}: {derived.meaning} "
                     f"({derived.formula})")
    return "\n".join(lines) + "\n"


def _rst_cell(text: str) -> str:
    return " ".join(text.split()).replace("*", r"\*").replace("|", r"\|") or "--"


def glossary_rst() -> str:
    """The glossary page of the documentation (reStructuredText): one
    table per group of fields, then the derived quantities."""
    paper = Parameters.paper()
    out = ["Glossary of parameters", "======================", "",
           "Generated from the metadata of :class:`wheelshimmy.params.Parameters` "
           "(``FIELD_INFO`` and ``DERIVED`` in :mod:`wheelshimmy.params`); "
           "``wheelshimmy params --explain`` prints the same for any parameter file. "
           "Values are those of the paper's reference case. Paper units are inch, "
           "pound-force, second, radian; a file may give any value with units "
           "(``K_s = \"131 kN/m\"``) or declare ``units = \"SI\"``. The typical ranges "
           "are our indicative estimates for aircraft nose gears, not limits.", ""]
    for group, names in groupby(FIELD_INFO, key=lambda name: FIELD_INFO[name].group):
        out += [group[0].upper() + group[1:], "-" * len(group), "",
                ".. list-table::", "   :header-rows: 1", "   :widths: 8 30 12 14 12 12 12", "",
                "   * - name", "     - meaning", "     - paper value", "     - sign convention",
                "     - allowed", "     - typical", "     - source"]
        for name in names:
            info, value = FIELD_INFO[name], getattr(paper, name)
            out += [f"   * - ``{name}``",
                    f"     - {_rst_cell(info.meaning)} (paper: {_rst_cell(info.where)})",
                    f"     - {value!r} {info.units} ({_rst_cell(_si_value(name, value, info))})",
                    f"     - {_rst_cell(info.sign)}",
                    f"     - {_rst_cell(info.rule.text)}",
                    f"     - {_rst_cell(info.typical)}",
                    f"     - {_rst_cell(info.source)}"]
        out.append("")
    out += ["Derived quantities", "------------------", "",
            ".. list-table::", "   :header-rows: 1", "   :widths: 8 40 12 30", "",
            "   * - name", "     - meaning", "     - paper value", "     - formula"]
    for name, derived in DERIVED.items():
        out += [f"   * - ``{name}``",
                f"     - {_rst_cell(derived.meaning)} (paper: {_rst_cell(derived.where)})",
                f"     - {getattr(paper, name):.6g} {derived.units}",
                f"     - {_rst_cell(derived.formula)}"]
    return "\n".join(out) + "\n"
