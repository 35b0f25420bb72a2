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
import re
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
    """Per-field metadata, the one source of truth for the parameter
    tables, the comments of TOML files, the glossary, ``params --explain``
    and the validation messages.

    ``units`` are the paper units (in, lb, s, rad) the value is held in;
    ``si_units`` the SI units of the same quantity (pint syntax);
    ``group`` is a heading in TOML files; ``rule`` the allowed range;
    ``meaning`` says in a sentence what the quantity is; ``where`` where it
    appears in the paper's figures and equations; ``sign`` its sign
    convention (empty only for quantities that have none, such as a mass);
    ``typical`` an indicative range for aircraft nose gears (our
    estimate, not from the paper, unless it says otherwise); ``source``
    where the paper's value comes from.
    """

    units: str
    source: str
    group: str
    rule: Rule
    meaning: str = ""
    where: str = ""
    sign: str = ""
    si_units: str = ""
    typical: str = ""

    @property
    def source_in_words(self) -> str:
        """`source` in `general_words` ("Table 2 (Smiley [16])" -> "the
        paper's tire data (Smiley [16])"), for the outputs of a user's
        parameter set."""
        return general_words(self.source)


REQUIRED_INFO = ("units", "source", "meaning", "where", "si_units", "typical")
"""The `FieldInfo` entries every field must fill (a test checks them)."""


def _param(group: str, default: float, units: str, source: str, rule: Rule = ANY, *,
           meaning: str = "", where: str = "", sign: str = "", si: str = "",
           typical: str = ""):
    """A dataclass field with its `FieldInfo` as metadata."""
    info = FieldInfo(units, source, group, rule, meaning=meaning, where=where, sign=sign,
                     si_units=si, typical=typical)
    return field(default=default, metadata={"info": info})


_fork = partial(_param, "fork")
_wheel = partial(_param, "wheel")
_suspension = partial(_param, "suspension and steering")
_tire = partial(_param, "tire (Eqs. 4, 22)")
_operating = partial(_param, "operating point")
_irregularity = partial(_param, "irregularities")
_longitudinal = partial(_param, "longitudinal")
_constant = partial(_param, "constants")
_beyond = partial(_param, "beyond the paper")
OPTIONAL_GROUPS = ("beyond the paper",)
"""Groups whose keys a parameter file may leave out (the default then holds):
the parameters beyond the paper (K_psi = 0 and the model variants' laws),
so that files written for the paper's model stay valid.  Every other key
is required."""

PAPER_MODEL = "paper"
"""The name of the paper's model variant (``wheelshimmy.generated.DEFAULT``),
the model of every parameter set and file that names none."""

MODEL_PARAMETERS: dict[str, tuple[str, str]] = {
    "mu": ("lateral_force", "friction"),
    "C_kappa": ("spin", "rolling"),
    "f_r": ("spin", "rolling"),
    "M_b": ("spin", "rolling"),
    "N_min": ("contact", "unilateral"),
}
"""The parameters of the model options: field -> (option, value) of the law
that reads it.  In a file they may sit in the ``[model]`` table (where
`Parameters.toml_text` writes them when the model is not the paper's) or at
the top level (files for the paper's model, and files written before the
table existed), never both.  ``K_psi``, the steering stiffness of every
variant, belongs to the gear: top level only."""

_FIT = "depends on the tire: fit it from measurements (wheelshimmy fit-tire)"
_DN = "N - N_ref"

PAPER_NAME = "paper reference case"
"""The name of `Parameters.paper`."""

PAPER_AS_PRINTED_NAME = "paper as printed (Tables 1 and 2 verbatim)"
"""The name of `Parameters.paper_as_printed`."""

PAPER_NAMES = (PAPER_NAME, PAPER_AS_PRINTED_NAME)
"""The names that only the paper's parameter sets may carry (`is_paper`)."""

_PAPER_VARIES = ("operating point", "irregularities", "longitudinal")
"""Groups of fields that the paper's own cases vary: a set named as the
paper's is still the paper's when only these differ."""


_GENERAL_WORDS = ((re.compile(r"\bTables? [12]'s\b", re.I), "the paper's"),
                  (re.compile(r"\bTables 1 and 2\b", re.I), "the paper's gear and tire data"),
                  (re.compile(r"\bTable 1\b", re.I), "the paper's gear data"),
                  (re.compile(r"\bTable 2\b", re.I), "the paper's tire data"),
                  (re.compile(r"\bReference Case\b"), "Perfect Wheel"),
                  (re.compile(r"\breference case\b", re.I), "perfect wheel"))


def general_words(text: str) -> str:
    """``text`` (the paper's words) with the paper's names of its own gear
    replaced by general ones: "reference case" -> "perfect wheel" (a
    perfect wheel on a flat road at constant load), "Table 1" / "Table 2"
    -> "the paper's gear data" / "the paper's tire data", "Table 2's C_v"
    -> "the paper's C_v".  The outputs of a user's parameter set quote the
    paper in these words: they never call the user's gear "the reference
    case" or its tire "Table 2" (issue 14, section 4)."""
    for pattern, words in _GENERAL_WORDS:
        text = pattern.sub(words, text)
    return text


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
    m_f: float = _fork(
        0.07, "lb s^2/in", "Table 1", POSITIVE, si="kg",
        meaning="mass of the fork: the steerable lower part of the gear (fork, axle, "
                "lower strut) that turns with psi and slides with eta",
        where="Fig. 2; Eqs. 12-14, 29", typical="0.03-0.5 lb s^2/in (5-90 kg)")
    I_YYf: float = _fork(
        0.4, "lb s^2 in", "Table 1", POSITIVE, si="kg m^2",
        meaning="moment of inertia of the fork about its Y_f axis through its mass centre "
                "(parallel to the steering axis)",
        where="Eq. 2; I_psi of Eq. 12", typical="0.1-20 lb s^2 in (0.01-2.3 kg m^2)")
    I_XYf: float = _fork(
        0.0, "lb s^2 in", "Table 1", si="kg m^2",
        meaning="product of inertia of the fork in its X_f-Y_f plane (the fork plane)",
        where="Eq. 2", sign="the X_f Y_f entry of the fork inertia tensor of Eq. 2, "
                           "X_f forward (perpendicular to the steering axis), Y_f up the axis",
        typical="0 for a fork symmetric about axes through its mass centre; |I_XYf| < I_YYf")
    L1: float = _fork(
        15.0, "in", "Table 1", POSITIVE, si="m",
        meaning="distance along the steering axis from the top of the fork B down to "
                "the fork's mass centre",
        where="Fig. 2; Eq. 6 (L_f = L1 + L2)", typical="5-40 in (0.13-1 m)")
    L2: float = _fork(
        15.0, "in", "Table 1", POSITIVE, si="m",
        meaning="distance along the steering axis from the fork's mass centre down to "
                "the axle's level (L_f = L1 + L2 is the fork length)",
        where="Fig. 2; Eq. 6 (L_f = L1 + L2)", typical="5-40 in (0.13-1 m)")
    e: float = _fork(
        0.0, "in", "Table 1", si="m",
        meaning="offset of the fork's mass centre from the steering axis, "
                "perpendicular to it in the fork plane",
        where="Fig. 2; Eq. 12", sign="> 0: mass centre ahead of the steering axis (along F.x)",
        typical="-3 to 3 in (-0.08 to 0.08 m)")
    # wheel (Table 1)
    m_w: float = _wheel(
        0.145, "lb s^2/in", "Table 1", POSITIVE, si="kg",
        meaning="mass of the wheel with its tire",
        where="Fig. 3; Eqs. 12-14, 29", typical="0.05-1 lb s^2/in (9-175 kg)")
    I_XXw: float = _wheel(
        6.5, "lb s^2 in", "Table 1", POSITIVE, si="kg m^2",
        meaning="diametral moment of inertia of wheel and tire about the X_w axis (in the "
                "wheel plane, through its mass centre)",
        where="Eq. 3; Eqs. 12, 14", typical="1-100 lb s^2 in (0.1-11 kg m^2)")
    I_YYw: float = _wheel(
        6.5, "lb s^2 in", "Table 1", POSITIVE, si="kg m^2",
        meaning="diametral moment of inertia of wheel and tire about the Y_w axis (in the "
                "wheel plane, through its mass centre)",
        where="Eq. 3; Eqs. 12, 14", typical="1-100 lb s^2 in (0.1-11 kg m^2)")
    I_ZZw: float = _wheel(
        11.0, "lb s^2 in", "Table 1", POSITIVE, si="kg m^2",
        meaning="polar moment of inertia of wheel and tire about its spin axis Z_w",
        where="Eq. 3; I_theta of Eq. 14", typical="2-200 lb s^2 in (0.2-23 kg m^2)")
    R0: float = _wheel(
        13.5, "in", "Table 1", POSITIVE, si="m",
        meaning="unloaded radius of the tire",
        where="Fig. 6; Eqs. 5, 25", typical="7-25 in (0.18-0.64 m)")
    # suspension and steering (Table 1)
    K_s: float = _suspension(
        750.0, "lb/in", "Table 1", POSITIVE, si="N/m",
        meaning="spring rate of the suspension (shock strut) along the steering axis",
        where="Fig. 2; Eqs. 13, 29", typical="300-20000 lb/in (50-3500 kN/m)")
    C_s: float = _suspension(
        45.0, "lb s/in", "Table 1", NONNEGATIVE, si="N s/m",
        meaning="viscous damping constant of the suspension along the steering axis",
        where="Fig. 2; Eq. 13", typical="10-1000 lb s/in (1.8-175 kN s/m)")
    C_D: float = _suspension(
        0.0, "in lb s", "Table 1", NONNEGATIVE, si="N m s",
        meaning="viscous damping constant of the steering (shimmy) damper, torque per "
                "steering rate psi'",
        where="Eq. 12; B44 of Eq. 24", typical="0 (none) to 2000 in lb s (0-230 N m s)")
    nu: float = _suspension(
        math.radians(27.0), "rad", "Table 1 (27 deg)", CASTER, si="rad",
        meaning="caster angle: the inclination of the steering axis from the vertical",
        where="Figs. 2, 4; Eqs. 6, 9, 10, 24, 25",
        sign="> 0: the top of the steering axis leans back (rotation about N.z)",
        typical="0.05-0.5 rad (3-30 deg); files may give nu_deg in degrees")
    # tire (Table 2; N_ref is the pivot 3100 lb of Eq. 22).  Units follow
    # Eq. 22 (Table 2 prints "rad." for C_v, which Eq. 22 makes rad/lb^2).
    K_T: float = _tire(
        1350.0, "lb/in", "Table 2 (Smiley [16])", POSITIVE, si="N/m",
        meaning="vertical spring rate of the tire: normal load per tire deflection, N = K_T delta",
        where="Fig. 6; Eqs. 4, 25", typical="1000-20000 lb/in (175-3500 kN/m)")
    C_f: float = _tire(
        0.75e-4, "rad/lb", "Table 2", POSITIVE, si="rad/N",
        meaning="cornering compliance C at the load N_ref: slip angle per pound of steady "
                "cornering force (1/C is the cornering stiffness)",
        where="Eqs. 7, 20, 22", typical="1e-5 to 2e-4 rad/lb (cornering stiffness "
                                       "5000-100000 lb/rad)")
    C_v: float = _tire(
        0.33548e-7, "rad/lb^2", "Table 2 (printed rad.)", si="rad/N^2",
        meaning="rate of change of the cornering compliance C with normal load",
        where="Eq. 22", sign=f"C = C_f + C_v ({_DN})", typical=_FIT)
    C1f: float = _tire(
        0.0, "s/rad", "Table 2", si="s/rad",
        meaning="speed-independent part of the tire time constant C1 at the load N_ref "
                "(C1 multiplies the slip rate psi_t' in the cornering force)",
        where="Eqs. 7, 20, 22", sign=f"C1 = C1f + C1v ({_DN}) + (C1fv + C1vv ({_DN})) V0",
        typical="0-0.01 s/rad; " + _FIT)
    C1v: float = _tire(
        -0.86021e-7, "s/(rad lb)", "Table 2", si="s/(rad N)",
        meaning="rate of change of the speed-independent part of C1 with normal load",
        where="Eq. 22", sign=f"C1 = C1f + C1v ({_DN}) + ...", typical=_FIT)
    C1fv: float = _tire(
        0.11e-5, "s^2/in", "Table 2", si="s^2/m",
        meaning="rate of change of C1 with speed at the load N_ref (C1fv V0 is the "
                "speed-dependent part of the time constant)",
        where="Eq. 22", sign="C1 = ... + (C1fv + C1vv (N - N_ref)) V0", typical=_FIT)
    C1vv: float = _tire(
        0.12473e-8, "s^2/(in lb)", "Table 2", si="s^2/(m N)",
        meaning="rate of change with normal load of the speed coefficient of C1",
        where="Eq. 22", sign="C1 = ... + (C1fv + C1vv (N - N_ref)) V0", typical=_FIT)
    C2f: float = _tire(
        0.1, "rad", "Table 2", si="rad",
        meaning="camber coefficient C2 at the load N_ref: the slip angle equivalent to a "
                "unit camber angle gamma in the cornering force",
        where="Eqs. 7, 9, 20, 22", sign="F_t = (psi_t + C1 psi_t' - C2 gamma)/C (Eq. 7)",
        typical="0-0.3")
    C2v: float = _tire(
        0.0, "1/lb", "Table 2", si="1/N",
        meaning="rate of change of the camber coefficient C2 with normal load",
        where="Eq. 22", sign=f"C2 = C2f + C2v ({_DN})", typical=_FIT)
    mu1f: float = _tire(
        0.89e4, "in lb/rad", _MU1F_SOURCE, si="N m/rad",
        meaning="aligning-torque stiffness mu1 at the load N_ref: aligning torque per "
                "radian of slip angle, M_t = mu1 psi_t",
        where="Eqs. 8, 22; B42 of Eq. 24",
        sign="M_t = mu1 psi_t (Eq. 8); mu1 > 0: the torque turns the wheel towards its "
             "direction of travel", typical="1e3-1e5 in lb/rad (110-11000 N m/rad)")
    mu1v: float = _tire(
        12.129, "in/rad", "Table 2", si="m/rad",
        meaning="rate of change of the aligning-torque stiffness mu1 with normal load",
        where="Eq. 22", sign=f"mu1 = mu1f + mu1v ({_DN})", typical=_FIT)
    K1f: float = _tire(
        1615.0, "lb/in", "Table 2", POSITIVE, si="N/m",
        meaning="lateral stiffness K1 of the tire at the load N_ref: cornering force per "
                "lateral deflection Delta of the contact point",
        where="Eqs. 11, 19, 20, 22", sign="F_t = K1 Delta + C_L Delta' (Eq. 11)",
        typical="500-10000 lb/in (90-1750 kN/m)")
    K1v: float = _tire(
        -0.10753, "1/in", "Table 2", si="1/m",
        meaning="rate of change of the lateral stiffness K1 with normal load",
        where="Eq. 22", sign=f"K1 = K1f + K1v ({_DN})", typical=_FIT)
    CLf: float = _tire(
        8.9, "lb s/in", "Table 2", NONNEGATIVE, si="N s/m",
        meaning="lateral damping C_L of the tire at the load N_ref: cornering force per "
                "lateral deflection rate Delta'",
        where="Eqs. 11, 19, 22", sign="F_t = K1 Delta + C_L Delta' (Eq. 11)",
        typical="0-50 lb s/in (0-8.8 kN s/m)")
    CLv: float = _tire(
        0.15914e-2, "s/in", "Table 2", si="s/m",
        meaning="rate of change of the lateral damping C_L with normal load",
        where="Eq. 22", sign=f"C_L = CLf + CLv ({_DN})", typical=_FIT)
    N_ref: float = _tire(
        3100.0, "lb", "Eq. 22 (3100 lb)", POSITIVE, si="N",
        meaning="the reference load of Eq. 22: the load at which the f-constants "
                "(C_f, C1f, ...) hold and about which the v-constants vary",
        where="Eq. 22", typical="the static nose-gear load of the tire data")
    # operating point
    V0: float = _operating(
        1000.0, "in/s", "our choice", POSITIVE, si="m/s",
        meaning="forward speed of the sprung mass (the aircraft)",
        where="Fig. 1; Eqs. 10, 18, 22, 24", sign="> 0: travel along N.x",
        typical="100-3500 in/s (2.5-90 m/s, taxi to take-off)")
    N0: float = _operating(
        3100.0, "lb", "Fig. 9", POSITIVE, si="N",
        meaning="static normal load on the tire (the nose-gear load)",
        where="Eqs. 24, 25, 29, 30", sign="> 0: the road pushes up on the tire",
        typical="500-50000 lb (2-220 kN)")
    T: float = _operating(
        4.0, "in", "our choice", ANY, si="m",
        meaning="trail: the horizontal distance from where the steering axis meets the "
                "ground (P1) back to the point under the axle (P2); d follows from it",
        where="Fig. 8; Eqs. 24, 25",
        sign="> 0: the ground point under the axle is behind the steering axis (stabilising)",
        typical="0-10 in (0-0.25 m)")
    # irregularities (zero: the reference case)
    beta: float = _irregularity(
        0.0, "rad", "Fig. 3", WOBBLE, si="rad",
        meaning="wobble: the built-in tilt of the wheel centre plane from the fork plane",
        where="Fig. 3; Eqs. 9, 10, 12, 14; Fig. 10",
        sign="rotation of the wheel about its X axis (W from Theta, design.md)",
        typical="0-0.01 rad (0-0.6 deg)")
    e1: float = _irregularity(
        0.0, "in", "Eq. 28", si="m",
        meaning="static imbalance: offset of the wheel's mass centre from the axle along "
                "the wheel's X_w axis",
        where="Fig. 3; Eqs. 12-14, 28; Fig. 15",
        sign="along +W.x (the paper's e1 points the other way: errata imbalance-sign)",
        typical="0-0.3 in (0-8 mm)")
    e2: float = _irregularity(
        0.0, "in", "Eq. 28", si="m",
        meaning="static imbalance: offset of the wheel's mass centre from the axle along "
                "the wheel's Y_w axis",
        where="Fig. 3; Eqs. 12-14, 28",
        sign="along +W.y (the paper's e2 points the other way: errata imbalance-sign)",
        typical="0-0.3 in (0-8 mm)")
    e3: float = _irregularity(
        0.0, "in", "Eq. 5", si="m",
        meaning="out-of-round tire: offset of the tire's geometric centre GC from the axle",
        where="Figs. 3, 6; Eqs. 5, 28",
        sign="GC = A + e3 (-cos(nu) W.x + sin(nu) W.y) (design.md)",
        typical="0-0.1 in (0-2.5 mm)")
    delta_p: float = _irregularity(
        0.0, "in", "Eq. 28", si="m",
        meaning="amplitude of the sinusoidal road profile p = delta_p cos(2 pi x/lam)",
        where="Eqs. 1, 6, 28", sign="p > 0: road above the reference plane",
        typical="0-2 in (0-50 mm)")
    lam: float = _irregularity(
        1000.0, "in", "our choice (road wavelength)", POSITIVE, si="m",
        meaning="wavelength of the road profile (the paper's Eq. 1 writes 2 pi lambda for it)",
        where="Eqs. 1, 28", typical="100-10000 in (2.5-250 m)")
    # longitudinal
    a: float = _longitudinal(
        0.0, "in/s^2", "design.md (default 0)", si="m/s^2",
        meaning="constant acceleration of the sprung mass along the road (ref. [15])",
        where="Section 3, acceleration and braking", sign="> 0: speeding up along N.x",
        typical="-200 to 200 in/s^2 (about +-0.5 g)")
    F_x: float = _longitudinal(
        0.0, "lb", "design.md (default 0)", si="N",
        meaning="constant longitudinal (braking or traction) force on the tire at the "
                "contact point (ref. [15])",
        where="Section 3, acceleration and braking",
        sign="< 0 braking, > 0 traction (along the line L)",
        typical="0 for an unbraked nose wheel; |F_x| < 0.5 N0")
    # constants
    g: float = _constant(
        386.088, "in/s^2", "standard gravity", POSITIVE, si="m/s^2",
        meaning="acceleration of gravity", where="Eqs. 12-14",
        sign="acts along -N.y", typical="386.088 in/s^2 (9.80665 m/s^2)")
    # beyond the paper (issue 12): the common steering stiffness and the variants' laws
    K_psi: float = _beyond(
        0.0, "in lb/rad", "our choice (0: the paper has none)", NONNEGATIVE, si="N m/rad",
        meaning="torsional stiffness of the steering about the steering axis (torque -K_psi psi "
                "on the fork), in every model variant",
        where="beyond the paper: Eq. 12's steering moment, B43 of Eq. 24 (-K_psi/I_psi)",
        sign="> 0 pulls the wheel back to psi = 0",
        typical="0 (free castoring) to 5e5 in lb/rad (0-56 kN m/rad) for steered gears")
    C_kappa: float = _beyond(
        2.48e4, "lb", "spin = rolling: 0.8 N_ref / 0.1, the slope to the peak braking "
        "friction 0.8 (Sawyer & Kolnick, NASA TR R-20, 1959) at a slip of "
        "0.1 (peaks below 0.2: Williams, RRL LR 50, 1966)", POSITIVE, si="N",
        meaning="longitudinal slip stiffness of the tire: F_x = -C_kappa kappa for the "
                "longitudinal slip kappa (rolling-wheel variant only)",
        where="beyond the paper: the rolling-wheel variant (AUDIT.md, beyond the paper)",
        sign="> 0: the slip force opposes the slip of the contact patch",
        typical="5-20 times the normal load per unit slip")
    f_r: float = _beyond(
        0.02, "1", "spin = rolling: our choice, the order of the rolling-friction "
        "coefficients of take-off estimates on dry hard runways (not measured "
        "for this tire)", NONNEGATIVE, si="1",
        meaning="rolling-resistance coefficient: the drag is f_r N (rolling-wheel variant only)",
        where="beyond the paper: the rolling-wheel variant (AUDIT.md, beyond the paper)",
        sign=">= 0: the resistance opposes the rolling", typical="0.01-0.04 on hard runways")
    M_b: float = _beyond(
        0.0, "in lb", "spin = rolling: brake torque on the wheel (> 0 brakes); default 0",
        si="N m",
        meaning="brake torque on the wheel, its reaction on the fork (rolling-wheel variant only)",
        where="beyond the paper: the rolling-wheel variant; compare F_x of ref. [15]",
        sign="> 0 brakes the wheel", typical="0 for an unbraked nose wheel")
    mu: float = _beyond(
        0.8, "1", "lateral_force = friction: mean peak friction coefficient of aircraft "
        "tires on dry concrete (Sawyer & Kolnick, NASA TR R-20, 1959)", POSITIVE, si="1",
        meaning="tire-road friction coefficient: |F_t| <= mu N (friction-limited tire variant only)",
        where="beyond the paper: the friction-limited variant (AUDIT.md, beyond the paper)",
        sign="> 0", typical="0.1 (ice) to 0.9 (dry concrete)")
    N_min: float = _beyond(
        2800.0, "lb", "contact = unilateral: our choice for the paper's tire, the lightest load "
        "at which every constant of Eq. 22 keeps at least half its value at N_ref at every "
        "speed (mu1 sets it: 2733 lb), rounded up; there C1 > 0 at every speed, mu1 is 0.59 "
        "of mu1f (it vanishes at 2366 lb), 10 % below N0 = 3100 lb", POSITIVE, si="N",
        meaning="light-load threshold of the unilateral contact: below it the tire is the "
                "tire at N_min (Eq. 22 at N_min) whose cornering force and aligning torque "
                "fade out as N / N_min (unilateral-contact variant only; a tiny N_min keeps "
                "the paper's law down to lift-off for a tire whose constants stay > 0)",
        where="beyond the paper: the unilateral-contact variant (AUDIT.md, beyond the paper)",
        sign="> 0, at most N0; Eq. 22 must keep C, C1, K1, C_L, mu1 > 0 at N_min",
        typical="above the load where a constant of Eq. 22 vanishes, below N0 (2800 lb, "
                "12.5 kN, for the paper's tire)")
    name: str = field(default="", compare=False)
    """The name of the parameter set, for labels: a file's ``name`` key,
    else its stem; `PAPER_NAME` for `paper` ('' when built in Python)."""
    tire_source: str = field(default="", compare=False)
    """Where the tire constants come from, for labels: "Table 2" for the
    paper's sets, else the file they were read from (``mine.toml [tire]``)."""
    model: str = PAPER_MODEL
    """The model variant the set is meant for (a name of
    ``wheelshimmy.models.names()``): a file's ``[model]`` table, default
    the paper's.  It is what the command line resolves ``--model`` against
    and what `to_toml` writes back; the analyses take the model as their
    own ``model`` argument (``wheelshimmy.models.get(params.model)``)."""

    def __post_init__(self) -> None:
        for name, info in FIELD_INFO.items():
            value = _as_real(name, getattr(self, name), info.units)
            object.__setattr__(self, name, value)
        for name, info in FIELD_INFO.items():
            _check_rule(name, getattr(self, name), info)
        for name in ("name", "tire_source", "model"):
            if not isinstance(getattr(self, name), str):
                raise ParameterError(
                    f"{name} = {getattr(self, name)!r} has the wrong type: expected a string")
        if self.model != PAPER_MODEL and self.model not in registered_variants():
            raise ParameterError(f"model = {self.model!r} is not a registered variant: one of "
                                 f"{', '.join(registered_variants())}")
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
        Named `PAPER_NAME`.
        """
        return cls(name=PAPER_NAME, tire_source="Table 2")

    @classmethod
    def paper_as_printed(cls) -> Parameters:
        """Tables 1 and 2 exactly as printed, including mu1f = 8.9 in lb/rad."""
        return cls(mu1f=8.9, name=PAPER_AS_PRINTED_NAME, tire_source="Table 2 as printed")

    @property
    def is_paper(self) -> bool:
        """True for the paper's parameter sets: named `PAPER_NAME` or
        `PAPER_AS_PRINTED_NAME` and with that set's gear and tire (every field
        but the operating point, the irregularities and the longitudinal
        loads, which the paper itself varies).  Only their outputs say
        "reference case" and "Table 2"; a copy of ``paper.toml`` whose gear
        or tire was edited but whose name was kept is not the paper's."""
        if self.name == PAPER_NAME:
            original = Parameters.paper()
        elif self.name == PAPER_AS_PRINTED_NAME:
            original = Parameters.paper_as_printed()
        else:
            return False
        return all(getattr(self, name) == getattr(original, name)
                   for name, info in FIELD_INFO.items() if info.group not in _PAPER_VARIES)

    @property
    def label(self) -> str:
        """The name for titles and headers ("unnamed parameter set" if none;
        an edited copy of the paper's set that kept its name is called so)."""
        if self.name in PAPER_NAMES and not self.is_paper:
            return "an edited copy of the paper's parameters (give it a name of its own)"
        return self.name or "unnamed parameter set"

    @property
    def tire_label(self) -> str:
        """Where the tire constants come from, for titles and headers."""
        return self.tire_source or f"the tire constants of {self.label}"

    @property
    def perfect_case(self) -> str:
        """The words for the perfect wheel on a flat road at constant load:
        the paper's "reference case" for the paper's sets, else a
        description (a user's gear is not the paper's reference case)."""
        return "reference case" if self.is_paper else "perfect wheel, flat road"

    @property
    def header(self) -> str:
        """The line that names the set, its tire and (when it is not the
        paper's) its model variant in outputs."""
        model = "" if self.model == PAPER_MODEL else f"; model: {self.model}"
        return f"parameter set: {self.label}; tire: {self.tire_label}{model}"

    def replace(self, **changes) -> Parameters:
        """A copy with some fields changed, validated like a new instance.

        The name, tire source and model are kept unless given (``name=...``,
        ``model="friction"``)."""
        for name in changes:
            if name not in FIELD_INFO and name not in ("name", "tire_source", "model"):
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
        instead as ``nu_deg`` (degrees), exactly one of the two.  The tire
        constants may sit in a ``[tire]`` table (as `fit-tire` writes it).
        A ``[model]`` table names the model variant (default: the paper's):
        its options ``contact``, ``lateral_force``, ``spin`` (the values of
        ``wheelshimmy.models``; an option left out is the paper's) or its
        ``name``, and the parameters of its laws (`MODEL_PARAMETERS`: mu,
        C_kappa, f_r, M_b, N_min, which may instead sit at the top level, never
        both); options that match no registered variant are refused.  Any
        value may be a quantity with units, a string such as ``"131 kN/m"``
        (converted with pint, see `wheelshimmy.units`);
        plain numbers are in paper units, or in SI units (``si_units`` of
        `FIELD_INFO`) when the file says ``units = "SI"``.  An optional
        ``name`` names the set (default: the file stem).  Any problem raises
        `ParameterError` with a one-line message naming the file and the
        field.
        """
        path = Path(path)
        table = _read_toml(path)
        try:
            args = _fields_from_table(table)
            args.setdefault("name", path.stem)
            tire = " [tire]" if isinstance(table.get("tire"), dict) else ""
            return cls(**args, tire_source=f"{path.name}{tire}")
        except ParameterError as err:
            raise ParameterError(f"{path}: {err}") from None

    def to_toml(self, path: str | Path, *, nu_deg: bool = False, header: str = "",
                units: str = "paper", tire_table: bool = False) -> None:
        """Write a parameter file that `from_toml` reads back.

        In paper units (the default) it reads back exactly: floats are
        written with repr.  With ``nu_deg=True`` the caster angle is written
        in degrees, allowed only when that reads back exactly.  With
        ``units="SI"`` the file says ``units = "SI"`` and holds SI values
        (pint's conversion; they read back to about 1e-15 relative).
        ``header`` lines are written as leading comments.  With
        ``tire_table=True`` the tire constants go into a ``[tire]`` table at
        the end.  A model other than the paper's is written as a ``[model]``
        table (its options and the parameters of its laws, before ``[tire]``);
        the paper's model has none, as the files written before it existed.
        """
        Path(path).write_text(self.toml_text(nu_deg=nu_deg, header=header, units=units,
                                             tire_table=tire_table), encoding="utf-8")

    def toml_text(self, *, nu_deg: bool = False, header: str = "", units: str = "paper",
                  tire_table: bool = False) -> str:
        """The text `to_toml` writes: each field with its meaning, units and
        allowed range as comments (from `FIELD_INFO`), and for the paper's
        sets the source of each value."""
        if units not in UNIT_SYSTEMS:
            raise ParameterError(f"units = {units!r} is not one of {', '.join(map(repr, UNIT_SYSTEMS))}")
        si = units == "SI"
        lines = [f"# {line}".rstrip() for line in header.splitlines()]
        lines += [""] if lines else []
        system = "SI units (m, kg, s, N, rad)" if si else "paper units (in, lb, s, rad)"
        lines += [f"# wheelshimmy parameters, {system}.",
                  "# Every key is required except those beyond the paper (default: the paper's",
                  "# model); nu may be given instead as nu_deg (degrees); a [model] table names",
                  "# the model variant (default: the paper's; wheelshimmy models lists them).",
                  '# Any value may be a quantity with units instead, e.g. K_s = "131 kN/m".',
                  "# The meaning of every field: wheelshimmy params --explain."]
        if si:
            lines += ['units = "SI"']
        if self.name:
            lines += [f"name = {_toml_string(self.name)}"]
        else:
            lines += ['# name = "my gear"     # names the set in outputs (default: the file stem)']
        tire = [name for name in FIELD_INFO if tire_table and FIELD_INFO[name].group.startswith("tire")]
        in_model = [name for name in MODEL_PARAMETERS if self.model != PAPER_MODEL]
        top = [name for name in FIELD_INFO if name not in tire and name not in in_model]
        group = None
        for name in top + in_model + tire:
            info = FIELD_INFO[name]
            if name in in_model and group != "model":
                group = "model"
                lines += ["", *self._model_table_head()]
            elif name not in in_model and info.group != group:
                group = info.group
                lines += ["", f"# -- {group}"] + (["[tire]"] if name in tire else [])
            key, value, info_used = name, getattr(self, name), info
            if name == "nu" and nu_deg:
                key, value, info_used = "nu_deg", self._nu_in_degrees(), _NU_DEG
            elif si:
                from .units import paper_to_si
                value = paper_to_si(name, value, info)
            shown = info_used.si_units if si else info_used.units
            assignment = f"{key} = {value!r}"
            lines.append(f"# {name}: {info.meaning}")
            # the source of the paper's value, only in the paper's own sets
            source = f"{info.source}; " if self.is_paper else ""
            lines.append(f"{assignment:<26} # {shown}; {source}{info_used.rule.text}")
        return "\n".join(lines) + "\n"

    def _model_table_head(self) -> list[str]:
        """The first lines of the ``[model]`` table: its options."""
        options = registered_variants()[self.model]
        allowed = option_values()
        lines = [f"# -- model variant {self.model!r} (wheelshimmy models; --model on the "
                 "command line overrides it)",
                 "[model]"]
        for option, value in options.items():
            lines.append(f"{f'{option} = {_toml_string(value)}':<26} # {' | '.join(allowed[option])}")
        return lines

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
    f.name: f.metadata["info"] for f in dataclasses.fields(Parameters) if "info" in f.metadata}
"""Metadata of every field of `Parameters`, in field order."""


@dataclass(frozen=True)
class DerivedInfo:
    """Metadata of a derived quantity (a property of `Parameters`)."""

    units: str
    si_units: str
    meaning: str
    where: str
    formula: str


DERIVED: dict[str, DerivedInfo] = {
    "L_f": DerivedInfo("in", "m", "length of the fork, from the top B to the axle's level",
                       "Fig. 2; Eq. 6", "L1 + L2"),
    "d": DerivedInfo("in", "m", "axle offset: distance of the axle A from the steering axis, "
                     "perpendicular to it in the fork plane (> 0: ahead of the axis)",
                     "Fig. 2; Eqs. 6, 12, 25", "Eq. 25 solved for d: (R0 - N0/K_T) sin(nu) - T cos(nu)"),
    "R_e": DerivedInfo("in", "m", "effective rolling radius of the tire: theta' = -V0/R_e",
                       "Eqs. 23, 26", "R0 - N0/(3 K_T), our choice (not printed in the paper)"),
    "eta0": DerivedInfo("in", "m", "static compression of the suspension under the load N0",
                        "Eqs. 6, 13", "(N0 - (m_f + m_w) g) cos(nu)/K_s"),
    "h": DerivedInfo("in", "m", "height of the sprung-mass point S above the road for which "
                     "the static tire load is N0", "Fig. 6; Eqs. 6, 29",
                     "R0 - N0/K_T + (L_f - eta0) cos(nu) - d sin(nu)"),
}
"""The derived quantities (properties) of `Parameters`, with their metadata."""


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


def _check_rule(name: str, value: float, info: FieldInfo) -> None:
    """A ParameterError naming the field, its range and its meaning unless
    ``info.rule`` holds for ``value``."""
    if not info.rule.test(value):
        raise ParameterError(f"{name} = {value!r} is out of range: {info.rule.text} ({info.units}); "
                             f"{name} is the {info.meaning}")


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


UNIT_SYSTEMS = ("paper", "SI")
"""Values of a file's ``units`` key: the units of its plain numbers."""


def _fields_from_table(table: dict) -> dict:
    """The constructor arguments of a parsed TOML table: every field exactly
    once, ``nu_deg`` converted to ``nu``, values with units (strings such
    as "131 kN/m") and plain numbers of a ``units = "SI"`` file converted to
    paper units, ``[tire]`` flattened, ``name`` kept."""
    table = dict(table)
    system = table.pop("units", "paper")
    if system not in UNIT_SYSTEMS:
        raise ParameterError(f"units = {system!r} is not one of {', '.join(map(repr, UNIT_SYSTEMS))} "
                             "(the units of plain numbers; values with units may be given in any)")
    args = {}
    if "name" in table:
        args["name"] = table.pop("name")
        if not isinstance(args["name"], str) or not args["name"].strip():
            raise ParameterError(f"name = {args['name']!r} has the wrong type: expected a non-empty string")
    model = table.pop("model", None)
    if model is not None:
        if not isinstance(model, dict):
            raise ParameterError(f"model = {model!r} has the wrong type: expected the table [model]")
        args["model"] = _model_name(model)
        for key, value in model.items():
            if key in MODEL_PARAMETERS:
                if key in table:
                    raise ParameterError(f"{key} is given twice: at the top and in [model]")
                table[key] = value
    tire = table.pop("tire", None)
    if tire is not None:
        if not isinstance(tire, dict):
            raise ParameterError(f"tire = {tire!r} has the wrong type: expected the table [tire]")
        for key, value in tire.items():
            if key not in FIELD_INFO or not FIELD_INFO[key].group.startswith("tire"):
                raise ParameterError(f"[tire] {key!r} is not a tire constant "
                                     f"(those are {', '.join(_tire_fields())})")
            if key in table:
                raise ParameterError(f"{key} is given twice: at the top and in [tire]")
            table[key] = value
    for key in table:
        if key not in FIELD_INFO and key != "nu_deg":
            raise ParameterError(f"unknown parameter {key!r}")
    if "nu_deg" in table:
        if "nu" in table:
            raise ParameterError("both nu and nu_deg are given: give exactly one of them")
        table["nu"] = _nu_from_degrees(table.pop("nu_deg"))
    for name, info in FIELD_INFO.items():
        if name not in table and info.group in OPTIONAL_GROUPS:
            continue                       # the field's default: the paper's model
        if name not in table:
            alternative = " (or nu_deg)" if name == "nu" else ""
            raise ParameterError(
                f"missing parameter {name!r}{alternative} ({info.units}; the paper's value: "
                f"{info.source_in_words}): "
                f"the {info.meaning}")
        args[name] = _value_in_paper_units(name, table[name], info, system)
    return args


def registered_variants() -> dict[str, dict[str, str]]:
    """The registered model variants: name -> options (``wheelshimmy.models``,
    the generated code only), the paper's first."""
    from . import models

    return {name: dict(models.get(name).options) for name in models.names()}


def option_values() -> dict[str, list[str]]:
    """Each model option and the values the registered variants give it, the
    paper's first."""
    values: dict[str, list[str]] = {}
    for options in registered_variants().values():
        for option, value in options.items():
            values.setdefault(option, [])
            if value not in values[option]:
                values[option].append(value)
    return values


def _variants_in_words() -> str:
    return "; ".join(f"{name} ({', '.join(f'{k} = {v}' for k, v in options.items())})"
                     for name, options in registered_variants().items())


def _model_name(table: dict) -> str:
    """The registered variant a ``[model]`` table names: by ``name``, or by
    its options (an option left out is the paper's), or both if they agree."""
    registered = registered_variants()
    allowed = option_values()
    for key in table:
        if key == "K_psi":
            raise ParameterError("[model] K_psi belongs at the top level: the steering stiffness "
                                 "of every model variant")
        if key != "name" and key not in allowed and key not in MODEL_PARAMETERS:
            raise ParameterError(f"[model] {key!r} is not a model option or a variant's parameter "
                                 f"(options: name, {', '.join(allowed)}; parameters: "
                                 f"{', '.join(MODEL_PARAMETERS)})")
    for key in ("name", *allowed):
        if key in table and not isinstance(table[key], str):
            raise ParameterError(f"[model] {key} = {table[key]!r} has the wrong type: expected a "
                                 f"string")
    name = table.get("name")
    if name is not None and name not in registered:
        raise ParameterError(f"[model] name = {name!r} is not a registered variant: one of "
                             f"{', '.join(registered)}")
    given = {option: table[option] for option in allowed if option in table}
    for option, value in given.items():
        if value not in allowed[option]:
            raise ParameterError(f"[model] {option} = {value!r} is not one of "
                                 f"{', '.join(allowed[option])}")
    if name is not None:
        for option, value in given.items():
            if registered[name][option] != value:
                raise ParameterError(f"[model] name = {name!r} has {option} = "
                                     f"{registered[name][option]}, not {value!r}: give the name "
                                     f"or the options")
        return name
    wanted = {option: given.get(option, registered[PAPER_MODEL][option]) for option in allowed}
    for variant, options in registered.items():
        if options == wanted:
            return variant
    raise ParameterError(f"[model] {', '.join(f'{k} = {v}' for k, v in wanted.items())} is not a "
                         f"registered variant: the registered ones are {_variants_in_words()}")


def _toml_string(text: str) -> str:
    """``text`` as a TOML basic string."""
    return '"' + text.replace("\\", "\\\\").replace('"', '\\"') + '"'


def _tire_fields() -> list[str]:
    return [name for name, info in FIELD_INFO.items() if info.group.startswith("tire")]


def _value_in_paper_units(name: str, value, info: FieldInfo, system: str):
    """A file's value in paper units: a quantity string converted by pint
    (`units.to_paper`), a plain number of an SI file from ``info.si_units``."""
    if isinstance(value, str):
        from .units import to_paper
        converted = to_paper(name, value, info.units)
    elif system == "SI" and not isinstance(value, bool) and isinstance(value, numbers.Real):
        from .units import si_to_paper
        converted = si_to_paper(name, value, info)
        value = f"{value!r} {info.si_units}"
    else:
        return value
    if not info.rule.test(converted):          # name the value as the file gives it
        raise ParameterError(f"{name} = {value!r} (= {converted!r} {info.units}) is out of range: "
                             f"{info.rule.text}; {name} is the {info.meaning}")
    return converted


def _nu_from_degrees(value) -> float:
    if isinstance(value, str):
        from .units import to_paper
        value = to_paper("nu_deg", value, "deg")
    degrees = _as_real("nu_deg", value, "deg")
    _check_rule("nu_deg", degrees, _NU_DEG)
    return math.radians(degrees)


_NU_DEG = FieldInfo("deg", "Table 1 (27 deg)", FIELD_INFO["nu"].group, CASTER_DEG,
                    meaning=FIELD_INFO["nu"].meaning, si_units="deg")
"""The caster angle in degrees, as files may give it (``nu_deg``)."""
