"""The parameter metadata is complete, and everything made from it lists
every field: ``params --explain``, the TOML comments, the glossary page,
the validation messages."""
import dataclasses

import pytest

from wheelshimmy import Parameters
from wheelshimmy.glossary import explain_text, glossary_rst, params_text
from wheelshimmy.params import DERIVED, FIELD_INFO, REQUIRED_INFO, ParameterError


@pytest.mark.parametrize("name", list(FIELD_INFO))
def test_every_field_has_complete_metadata(name):
    info = FIELD_INFO[name]
    for entry in REQUIRED_INFO:
        assert getattr(info, entry).strip(), f"{name}: no {entry}"
    assert info.rule.text.strip(), f"{name}: no allowed range"
    if info.rule.text == "any finite value":
        # a value that may be negative must say what its sign means
        assert info.sign.strip(), f"{name}: may be negative but has no sign convention"


def test_every_dataclass_field_is_described_or_a_label():
    fields = {f.name for f in dataclasses.fields(Parameters)}
    assert fields - set(FIELD_INFO) == {"name", "tire_source", "model"}   # model: the [model] table


@pytest.mark.parametrize("name", list(DERIVED))
def test_every_derived_quantity_has_a_meaning(name):
    derived = DERIVED[name]
    assert derived.meaning and derived.units and derived.si_units and derived.formula and derived.where
    assert isinstance(getattr(Parameters.paper(), name), float)


def test_explain_lists_every_field_and_derived_quantity():
    text = explain_text(Parameters.paper())
    for name in [*FIELD_INFO, *DERIVED]:
        assert f"\n  {name} = " in text, name
    assert FIELD_INFO["I_XYf"].meaning[1:] in " ".join(text.split())


def test_glossary_page_lists_every_field():
    page = glossary_rst()
    for name in [*FIELD_INFO, *DERIVED]:
        assert f"* - ``{name}``" in page, name


def test_params_output_carries_meanings():
    text = params_text(Parameters.paper())
    for name, info in FIELD_INFO.items():
        assert f"# {name}: {info.meaning}" in text, name
    for name in DERIVED:
        assert f"# {name} = " in text


def test_messages_carry_the_meaning(tmp_path):
    with pytest.raises(ParameterError, match="C_s is the viscous damping constant of the suspension"):
        Parameters(C_s=-1.0)
    lines = [line for line in Parameters.paper().toml_text().splitlines() if not line.startswith("L2 =")]
    path = tmp_path / "p.toml"
    path.write_text("\n".join(lines) + "\n")
    with pytest.raises(ParameterError, match="missing parameter 'L2' .*: the distance along the steering axis"):
        Parameters.from_toml(path)
