"""Model parameters: the paper's Tables 1 and 2, the operating point, the
irregularities, validation, and TOML files.

Paper units throughout: inch, pound-force, second, radian (mass in
lb s^2/in, inertia in lb s^2 in).  Every value is validated when a
`Parameters` is built; a bad one raises `ParameterError` with a one-line
message naming the field, the value and the allowed range.
"""
from __future__ import annotations

import dataclasses
import math
import numbers
import tomllib
from dataclasses import dataclass, field
from functools import partial
from pathlib import Path
from typing import Callable, NamedTuple

import numpy as np


class ParameterError(ValueError):
    """A parameter value, set or file is invalid; the message is one line."""


@dataclass(frozen=True)
class Rule:
    """An allowed range: a predicate and the words of the error message."""

    text: str
    test: Callable[[float], bool]


ANY = Rule("any finite value", lambda v: True)
POSITIVE = Rule("must be > 0", lambda v: v > 0)
NONNEGATIVE = Rule("must be >= 0", lambda v: v >= 0)
CASTER = Rule("must satisfy 0 < nu < pi/2", lambda v: 0 < v < math.pi / 2)
CASTER_DEG = Rule("must satisfy 0 < nu_deg < 90", lambda v: 0 < v < 90)
WOBBLE = Rule("must satisfy |beta| < pi/2", lambda v: abs(v) < math.pi / 2)


@dataclass(frozen=True)
class FieldInfo:
    """Per-field metadata: units, where the value comes from, its group
    (a heading in TOML files) and its allowed range."""

    units: str
    source: str
    group: str
    rule: Rule


def _param(group: str, default: float, units: str, source: str, rule: Rule = ANY):
    """A dataclass field with its `FieldInfo` as metadata."""
    return field(default=default,
                 metadata={"info": FieldInfo(units, source, group, rule)})


_fork = partial(_param, "fork")
_wheel = partial(_param, "wheel")
_suspension = partial(_param, "suspension and steering")
_tire = partial(_param, "tire (Eqs. 4, 22)")
_operating = partial(_param, "operating point")
_irregularity = partial(_param, "irregularities")
_longitudinal = partial(_param, "longitudinal")
_constant = partial(_param, "constants")


class TireConstants(NamedTuple):
    """The load- and speed-dependent tire constants of Eq. 22."""

    C: float     # rad/lb
    C1: float    # s/rad
    C2: float    # rad
    mu1: float   # in lb/rad
    K1: float    # lb/in
    C_L: float   # lb s/in


_MU1F_SOURCE = "Table 2 (printed 8.9, see Parameters.paper)"


@dataclass(frozen=True)
class Parameters:
    """All parameters of the model, in paper units (in, lb, s, rad).

    Defaults are the paper's reference case: Tables 1 and 2 with
    N0 = 3100 lb (Fig. 9), except that ``mu1f`` is read as 0.89e4 in lb/rad
    (see `paper`).  Values the paper does not print (``V0``, ``T``, ``lam``,
    ``g``) are our choices; the irregularities and longitudinal loads
    default to zero (perfect wheel, flat road, constant speed).

    Derived quantities (``L_f``, ``d``, ``R_e``, ``eta0``, ``h``) are
    properties, so ``getattr(params, name)`` works for every name a
    generated module lists in ``PARAM_NAMES``.
    """

    # fork (Table 1)
    m_f: float = _fork(0.07, "lb s^2/in", "Table 1", POSITIVE)
    I_YYf: float = _fork(0.4, "lb s^2 in", "Table 1", POSITIVE)
    I_XYf: float = _fork(0.0, "lb s^2 in", "Table 1")
    L1: float = _fork(15.0, "in", "Table 1", POSITIVE)
    L2: float = _fork(15.0, "in", "Table 1", POSITIVE)
    e: float = _fork(0.0, "in", "Table 1")
    # wheel (Table 1)
    m_w: float = _wheel(0.145, "lb s^2/in", "Table 1", POSITIVE)
    I_XXw: float = _wheel(6.5, "lb s^2 in", "Table 1", POSITIVE)
    I_YYw: float = _wheel(6.5, "lb s^2 in", "Table 1", POSITIVE)
    I_ZZw: float = _wheel(11.0, "lb s^2 in", "Table 1", POSITIVE)
    R0: float = _wheel(13.5, "in", "Table 1", POSITIVE)
    # suspension and steering (Table 1)
    K_s: float = _suspension(750.0, "lb/in", "Table 1", POSITIVE)
    C_s: float = _suspension(45.0, "lb s/in", "Table 1", NONNEGATIVE)
    C_D: float = _suspension(0.0, "in lb s", "Table 1", NONNEGATIVE)
    nu: float = _suspension(math.radians(27.0), "rad", "Table 1 (27 deg)", CASTER)
    # tire (Table 2; N_ref is the pivot 3100 lb of Eq. 22).  Units follow
    # Eq. 22 (Table 2 prints "rad." for C_v, which Eq. 22 makes rad/lb^2).
    K_T: float = _tire(1350.0, "lb/in", "Table 2", POSITIVE)
    C_f: float = _tire(0.75e-4, "rad/lb", "Table 2", POSITIVE)
    C_v: float = _tire(0.33548e-7, "rad/lb^2", "Table 2")
    C1f: float = _tire(0.0, "s/rad", "Table 2")
    C1v: float = _tire(-0.86021e-7, "s/(rad lb)", "Table 2")
    C1fv: float = _tire(0.11e-5, "s^2/in", "Table 2")
    C1vv: float = _tire(0.12473e-8, "s^2/(in lb)", "Table 2")
    C2f: float = _tire(0.1, "rad", "Table 2")
    C2v: float = _tire(0.0, "1/lb", "Table 2")
    mu1f: float = _tire(0.89e4, "in lb/rad", _MU1F_SOURCE)
    mu1v: float = _tire(12.129, "in/rad", "Table 2")
    K1f: float = _tire(1615.0, "lb/in", "Table 2", POSITIVE)
    K1v: float = _tire(-0.10753, "1/in", "Table 2")
    CLf: float = _tire(8.9, "lb s/in", "Table 2", NONNEGATIVE)
    CLv: float = _tire(0.15914e-2, "s/in", "Table 2")
    N_ref: float = _tire(3100.0, "lb", "Eq. 22", POSITIVE)
    # operating point
    V0: float = _operating(1000.0, "in/s", "our choice", POSITIVE)
    N0: float = _operating(3100.0, "lb", "Fig. 9", POSITIVE)
    T: float = _operating(4.0, "in", "our choice", ANY)
    # irregularities (zero: the reference case)
    beta: float = _irregularity(0.0, "rad", "Fig. 3", WOBBLE)
    e1: float = _irregularity(0.0, "in", "Eq. 28")
    e2: float = _irregularity(0.0, "in", "Eq. 28")
    e3: float = _irregularity(0.0, "in", "Eq. 5")
    delta_p: float = _irregularity(0.0, "in", "Eq. 28")
    lam: float = _irregularity(1000.0, "in", "our choice (road wavelength)", POSITIVE)
    # longitudinal
    a: float = _longitudinal(0.0, "in/s^2", "design.md (default 0)")
    F_x: float = _longitudinal(0.0, "lb", "design.md (default 0)")
    # constants
    g: float = _constant(386.088, "in/s^2", "standard gravity", POSITIVE)

    def __post_init__(self) -> None:
        for name, info in FIELD_INFO.items():
            value = _as_real(name, getattr(self, name), info.units)
            object.__setattr__(self, name, value)
        for name, info in FIELD_INFO.items():
            _check_rule(name, getattr(self, name), info.rule, info.units)
        self._check_tire_not_flattened()
        self._check_tire_constants()

    # -- derived quantities -------------------------------------------------

    @property
    def L_f(self) -> float:
        """Fork length L_f = L1 + L2 (in)."""
        return self.L1 + self.L2

    @property
    def d(self) -> float:
        """Axle offset from the steering axis (in): Eq. 25 solved for d,
        d = (R0 - N0/K_T) sin(nu) - T cos(nu)."""
        return (self.R0 - self.N0 / self.K_T) * math.sin(self.nu) - self.T * math.cos(self.nu)

    @property
    def R_e(self) -> float:
        """Effective rolling radius (in), theta' = -V0/R_e (Eq. 23).

        Not printed in the paper; our choice is the usual aircraft-tire
        rule R_e = R0 - N0/(3 K_T), a third of the static deflection below R0.
        """
        return self.R0 - self.N0 / (3.0 * self.K_T)

    @property
    def eta0(self) -> float:
        """Static suspension deflection (in): the balance of forces on fork
        and wheel along the steering axis, K_s eta0 = (N0 - (m_f + m_w) g) cos(nu)."""
        return (self.N0 - (self.m_f + self.m_w) * self.g) * math.cos(self.nu) / self.K_s

    @property
    def h(self) -> float:
        """Height of the sprung-mass point S above the road (in) for which
        the static tire load is exactly N0.

        Upright wheel, psi = 0: the axle height is
        r = h - (L_f - eta0) cos(nu) + d sin(nu) (Eq. 6) and the tire load
        N0 = K_T (R0 - r) (Eq. 4), so
        h = R0 - N0/K_T + (L_f - eta0) cos(nu) - d sin(nu).
        The paper's Eq. 29 for N0 is this balance with the unsprung weight
        (m_f + m_w) g neglected in eta0.
        """
        return (self.R0 - self.N0 / self.K_T
                + (self.L_f - self.eta0) * math.cos(self.nu)
                - self.d * math.sin(self.nu))

    def tire_constants(self, N: float | None = None, V: float | None = None) -> TireConstants:
        """The tire constants of Eq. 22 at normal load N (lb) and speed V
        (in/s); default N0 and V0.  Works elementwise on numpy arrays."""
        N = self.N0 if N is None else N
        V = self.V0 if V is None else V
        dN = N - self.N_ref
        return TireConstants(
            C=self.C_f + self.C_v * dN,
            C1=self.C1f + self.C1v * dN + (self.C1fv + self.C1vv * dN) * V,
            C2=self.C2f + self.C2v * dN,
            mu1=self.mu1f + self.mu1v * dN,
            K1=self.K1f + self.K1v * dN,
            C_L=self.CLf + self.CLv * dN,
        )

    # -- constructors and conversions ----------------------------------------

    @classmethod
    def paper(cls) -> Parameters:
        """The paper's reference case: Tables 1 and 2, N0 = 3100 lb.

        ``mu1f`` is read as 0.89e4 in lb/rad.  Table 2 prints 8.9, which
        with mu1v = 12.129 in/rad makes mu1 = mu1f + mu1v (N - 3100) negative
        for every N below 3099.3 lb, i.e. an aligning torque that turns the
        wheel away from the slip: an exponent lost in the copy, like the
        neighbouring ".75 x 10^-4" entries.  `paper_as_printed` keeps 8.9.
        """
        return cls()

    @classmethod
    def paper_as_printed(cls) -> Parameters:
        """Tables 1 and 2 exactly as printed, including mu1f = 8.9 in lb/rad."""
        return cls(mu1f=8.9)

    def replace(self, **changes: float) -> Parameters:
        """A copy with some fields changed, validated like a new instance."""
        for name in changes:
            if name not in FIELD_INFO:
                raise ParameterError(f"unknown parameter {name!r}: not a field of Parameters")
        return dataclasses.replace(self, **changes)

    def vector(self, names) -> np.ndarray:
        """The flat float64 parameter vector [getattr(self, n) for n in names],
        in the order a generated module's PARAM_NAMES gives."""
        for name in names:
            if name not in FIELD_INFO and name not in DERIVED:
                raise ParameterError(
                    f"unknown parameter {name!r}: neither a field nor a derived quantity of Parameters")
        return np.array([getattr(self, name) for name in names], dtype=np.float64)

    @classmethod
    def from_toml(cls, path: str | Path) -> Parameters:
        """Read and validate a parameter file.

        Keys are exactly the field names, all required; ``nu`` may be given
        instead as ``nu_deg`` (degrees), exactly one of the two.  Any problem
        raises `ParameterError` with a one-line message naming the file and
        the field.
        """
        path = Path(path)
        table = _read_toml(path)
        try:
            return cls(**_fields_from_table(table))
        except ParameterError as err:
            raise ParameterError(f"{path}: {err}") from None

    def to_toml(self, path: str | Path, *, nu_deg: bool = False, header: str = "") -> None:
        """Write a parameter file that `from_toml` reads back exactly.

        Floats are written with repr.  With ``nu_deg=True`` the caster angle
        is written in degrees, allowed only when that reads back exactly.
        ``header`` lines are written as leading comments.
        """
        Path(path).write_text(self.toml_text(nu_deg=nu_deg, header=header), encoding="utf-8")

    def toml_text(self, *, nu_deg: bool = False, header: str = "") -> str:
        """The text `to_toml` writes, with units and sources as comments."""
        lines = [f"# {line}".rstrip() for line in header.splitlines()]
        lines += [""] if lines else []
        lines += ["# wheelshimmy parameters, paper units (in, lb, s, rad).",
                  "# Every key is required; nu may be given instead as nu_deg (degrees)."]
        group = None
        for name, info in FIELD_INFO.items():
            if info.group != group:
                group = info.group
                lines += ["", f"# {group}"]
            key, value, units, rule = name, getattr(self, name), info.units, info.rule
            if name == "nu" and nu_deg:
                key, value, units, rule = "nu_deg", self._nu_in_degrees(), "deg", CASTER_DEG
            assignment = f"{key} = {value!r}"
            lines.append(f"{assignment:<26} # {units}; {info.source}; {rule.text}")
        return "\n".join(lines) + "\n"

    def _nu_in_degrees(self) -> float:
        degrees = math.degrees(self.nu)
        if math.radians(degrees) != self.nu:
            raise ParameterError(
                f"nu = {self.nu!r} rad has no exact value in degrees; write it in radians")
        return degrees

    # -- derived checks -------------------------------------------------------

    def _check_tire_not_flattened(self) -> None:
        deflection = self.N0 / self.K_T
        if not deflection < self.R0:
            raise ParameterError(
                f"N0/K_T = {deflection!r} in is out of range: the static tire deflection "
                f"must be < R0 = {self.R0!r} in (N0 = {self.N0!r} lb, K_T = {self.K_T!r} lb/in)")

    def _check_tire_constants(self) -> None:
        """C, C1, K1, C_L, mu1 (Eq. 22) > 0 at (N0, V0): `validity.check_operating_point`."""
        from .validity import check_operating_point

        check_operating_point(self)


FIELD_INFO: dict[str, FieldInfo] = {
    f.name: f.metadata["info"] for f in dataclasses.fields(Parameters)}
"""Metadata of every field of `Parameters`, in field order."""

DERIVED: dict[str, str] = {
    "L_f": "in; L1 + L2",
    "d": "in; Eq. 25 solved for d",
    "R_e": "in; R0 - N0/(3 K_T), our choice",
    "eta0": "in; static suspension deflection",
    "h": "in; static balance with tire load N0",
}
"""The derived quantities (properties) of `Parameters`: name -> units; meaning."""


def _as_real(name: str, value, units: str) -> float:
    """``value`` as a finite float, or a ParameterError naming ``name``."""
    if isinstance(value, bool) or not isinstance(value, numbers.Real):
        raise ParameterError(
            f"{name} = {value!r} has the wrong type: expected a real number ({units}), "
            f"got {type(value).__name__}")
    value = float(value)
    if not math.isfinite(value):
        raise ParameterError(f"{name} = {value!r} is not finite: expected a real number ({units})")
    return value


def _check_rule(name: str, value: float, rule: Rule, units: str) -> None:
    if not rule.test(value):
        raise ParameterError(f"{name} = {value!r} is out of range: {rule.text} ({units})")


def _read_toml(path: Path) -> dict:
    try:
        with path.open("rb") as file:
            return tomllib.load(file)
    except FileNotFoundError:
        raise ParameterError(f"{path}: no such parameter file") from None
    except OSError as err:
        raise ParameterError(f"{path}: cannot read: {err.strerror}") from None
    except tomllib.TOMLDecodeError as err:
        raise ParameterError(f"{path}: invalid TOML: {err}") from None
    except UnicodeDecodeError:
        raise ParameterError(f"{path}: invalid TOML: not UTF-8 text") from None


def _fields_from_table(table: dict) -> dict[str, float]:
    """The constructor arguments of a parsed TOML table: every field exactly
    once, ``nu_deg`` converted to ``nu``."""
    table = dict(table)
    for key in table:
        if key not in FIELD_INFO and key != "nu_deg":
            raise ParameterError(f"unknown parameter {key!r}")
    if "nu_deg" in table:
        if "nu" in table:
            raise ParameterError("both nu and nu_deg are given: give exactly one of them")
        table["nu"] = _nu_from_degrees(table.pop("nu_deg"))
    for name, info in FIELD_INFO.items():
        if name not in table:
            alternative = " (or nu_deg)" if name == "nu" else ""
            raise ParameterError(
                f"missing parameter {name!r}{alternative} ({info.units}, {info.source})")
    return table


def _nu_from_degrees(value) -> float:
    degrees = _as_real("nu_deg", value, "deg")
    _check_rule("nu_deg", degrees, CASTER_DEG, "deg")
    return math.radians(degrees)
