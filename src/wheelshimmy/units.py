"""Quantities with units in parameter files, converted with pint.

A parameter file may give any value as a string with units, such as
``K_s = "131 kN/m"``, ``m_w = "35 kg"`` or ``nu = "27 deg"``, and a file
with ``units = "SI"`` gives its plain numbers in the SI units of each field
(`FieldInfo.si_units`).  Everything is converted on load to the paper units
the model uses inside (in, lbf, s, rad).  Radians are dimensionless, so the
compound units of the tire constants of Eq. 22 (rad/lb, s/(rad lb), in
lb/rad, ...) convert as written, and a value given without the radian
(``"1.7e-5 1/N"`` for C_f) is accepted as well.

In the paper's unit strings "lb" is the pound-force; pint's ``lb`` is the
pound of mass, so the paper's strings are read with ``lb`` -> ``lbf``.  A
file should write ``lbf`` for a force: "3100 lb" for N0 is refused as a
mass, with a hint.

pint is imported only when a file, or ``params --units SI``, needs it, so
``import wheelshimmy`` and paper-unit files do not load it.
"""
from __future__ import annotations

import math
import re
from functools import cache

from .params import FieldInfo, ParameterError

_DIMENSION_WORDS = {"lb": "force", "in": "length", "s": "time"}
"""Physical dimension of each base unit of the paper's unit strings."""

_NAMED_DIMENSIONS = {"lb s^2/in": "mass", "lb s^2 in": "mass length^2 (moment of inertia)"}


@cache
def registry():
    """The pint UnitRegistry (created on first use)."""
    import pint
    return pint.UnitRegistry()


def pint_units(units: str) -> str:
    """A paper unit string (``"lb s^2/in"``) in pint syntax (``lb`` is lbf)."""
    return re.sub(r"\blb\b", "lbf", units)


def dimension_words(units: str) -> str:
    """The physical dimension of a paper unit string, in words
    (``"lb/in"`` -> ``"force/length"``; radians are dimensionless)."""
    if units in _NAMED_DIMENSIONS:
        return _NAMED_DIMENSIONS[units]
    numerator, _, denominator = units.partition("/")

    def words(part: str) -> list[str]:
        tokens = part.strip("() ").split()
        return [_DIMENSION_WORDS[t.split("^")[0]] + t[len(t.split("^")[0]):]
                for t in tokens if t.split("^")[0] not in ("rad", "deg", "1")]

    top, bottom = words(numerator), words(denominator)
    if not top and not bottom:
        return "an angle or a plain number (dimensionless)"
    text = " ".join(top) or "1"
    if bottom:
        text += "/" + (f"({' '.join(bottom)})" if len(bottom) > 1 else bottom[0])
    return text


def _quantity(name: str, text: str, units: str):
    """``text`` parsed as a pint quantity, or a ParameterError naming ``name``."""
    ureg = registry()
    import pint
    try:
        quantity = ureg.Quantity(text)
    except (pint.errors.PintError, SyntaxError, TypeError, ValueError, AttributeError) as err:
        raise ParameterError(
            f"{name} = {text!r} has the wrong type: expected a number ({units}) or a quantity "
            f"with units such as '1.5 m' ({' '.join(str(err).split())})") from None
    if not isinstance(quantity, ureg.Quantity) or quantity.unitless:
        raise ParameterError(
            f"{name} = {text!r} has the wrong type: a number in a string needs its units "
            f"({units}); write a plain number for paper units")
    if not isinstance(quantity.magnitude, (int, float)) or not math.isfinite(quantity.magnitude):
        raise ParameterError(f"{name} = {text!r} is not a finite quantity")
    return quantity


def to_paper(name: str, text: str, units: str) -> float:
    """The quantity string ``text`` of field ``name`` in the paper units
    ``units`` (a float), or a ParameterError: unparsable, no units, or a
    dimension mismatch ("K_s = '35 kg': expects force/length, got kg")."""
    quantity = _quantity(name, text, units)
    target = registry().Unit(pint_units(units))
    if not quantity.is_compatible_with(target):
        given = f"{quantity.units:~}"
        hint = ""
        if quantity.check("[mass]") and registry().Unit(pint_units(units)).is_compatible_with("lbf"):
            hint = " (lb is a pound of mass: write lbf for a force)"
        raise ParameterError(
            f"{name} = {text!r}: expects {dimension_words(units)} ({units}), got {given}{hint}")
    return float(quantity.to(target).magnitude)


def si_to_paper(name: str, value: float, info: FieldInfo) -> float:
    """A plain number of a ``units = "SI"`` file (in ``info.si_units``) in
    paper units."""
    if not math.isfinite(value):
        raise ParameterError(f"{name} = {value!r} is not finite: expected a real number ({info.si_units})")
    ureg = registry()
    return float(ureg.Quantity(float(value), info.si_units).to(pint_units(info.units)).magnitude)


def paper_to_si(name: str, value: float, info: FieldInfo) -> float:
    """The value of field ``name`` (paper units) in its SI units."""
    ureg = registry()
    return float(ureg.Quantity(float(value), pint_units(info.units)).to(info.si_units).magnitude)
