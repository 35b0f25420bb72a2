"""Physical dimensions of the paper's symbols, and dimensional checks.

Base dimensions are inch, pound-force and second (``in``, ``lb``, ``s``);
the radian is dimensionless for the equation checks (an angle is a ratio of
lengths), but it is tracked as a fourth exponent so that the units of
Table 2, which carry "rad.", can be shown and compared both ways.

``dimension(expr)`` returns the dimension of an expression together with the
inconsistencies found inside it (sums whose terms differ, transcendental
functions of dimensional arguments, dimensional exponents).
"""
import re
from dataclasses import dataclass
from fractions import Fraction

import sympy as sp
from sympy.core.function import AppliedUndef


@dataclass(frozen=True)
class Dim:
    """Exponents of in, lb, s and rad."""
    inch: Fraction = Fraction(0)
    lb: Fraction = Fraction(0)
    s: Fraction = Fraction(0)
    rad: Fraction = Fraction(0)

    def __mul__(self, other):
        return Dim(self.inch + other.inch, self.lb + other.lb, self.s + other.s, self.rad + other.rad)

    def __truediv__(self, other):
        return self * other ** -1

    def __pow__(self, k):
        k = Fraction(k)
        return Dim(self.inch * k, self.lb * k, self.s * k, self.rad * k)

    def without_rad(self):
        return Dim(self.inch, self.lb, self.s)

    def same(self, other, rad=False):
        return self == other if rad else self.without_rad() == other.without_rad()

    def __str__(self):
        num, den = [], []
        for name, k in (("lb", self.lb), ("in", self.inch), ("s", self.s), ("rad", self.rad)):
            if k == 0:
                continue
            text = name if abs(k) == 1 else f"{name}^{abs(k)}"
            (num if k > 0 else den).append(text)
        out = " ".join(num) or "1"
        if den:
            out += "/" + (den[0] if len(den) == 1 else "(" + " ".join(den) + ")")
        return out


ONE = Dim()
IN, LB, S, RAD = Dim(inch=Fraction(1)), Dim(lb=Fraction(1)), Dim(s=Fraction(1)), Dim(rad=Fraction(1))
MASS = LB * S**2 / IN          # lb s^2/in
INERTIA = LB * S**2 * IN       # lb s^2 in

_LENGTH = "L1 L2 L_f e d R0 R_e e1 e2 e3 delta_p lam T h r p eta Delta delta B1 B2 A1 A2 A3"
_ANGLE = "psi theta beta nu gamma tau psi_t"
_FORCE = "N N0 N_min N_c F_t F_x F_Z N_ref N1_amp N2_amp N3_amp"

SYMBOL_DIMENSIONS = {
    **{n: IN for n in _LENGTH.split()},
    **{n: RAD for n in _ANGLE.split()},
    **{n: LB for n in _FORCE.split()},
    "m_f": MASS, "m_w": MASS,
    **{n: INERTIA for n in "I_XXf I_YYf I_ZZf I_XYf I_XXw I_YYw I_ZZw I_psi I_theta".split()},
    "K_s": LB / IN, "K_T": LB / IN, "C_s": LB * S / IN, "C_D": LB * IN * S / RAD,
    "K_psi": LB * IN / RAD, "C_kappa": LB, "f_r": ONE, "M_b": LB * IN, "kappa": ONE,
    "mu": ONE, "Delta_dot_0": IN / S,
    "M_t": LB * IN,
    "V0": IN / S, "a": IN / S**2, "g": IN / S**2, "t": S,
    "gamma_dot": RAD / S, "omega_c": RAD / S, "omega_r": RAD / S,
    "d3": LB / IN, "d4": LB / IN, "d5": LB / IN, "d6": LB / IN,
    "p_x": ONE, "lb_unit": LB,
    # tire constants as Eqs. 7, 8 and 11 require them (psi_t, gamma in rad)
    "C": RAD / LB, "C1": S, "C2": ONE, "mu1": LB * IN / RAD, "K1": LB / IN, "C_L": LB * S / IN,
}
"""Dimension of every symbol the printed and derived equations use."""

TIRE_LAWS = {"C": ("C_f", "C_v"), "C2": ("C2f", "C2v"), "mu1": ("mu1f", "mu1v"),
             "K1": ("K1f", "K1v"), "C_L": ("CLf", "CLv")}


def eq22_required():
    """Units Eq. 22 requires of each constant of Table 2: the constant term
    has the unit of the tire constant (as Eqs. 7, 8, 11 need it), a load
    coefficient that unit per lb, a speed coefficient that unit per in/s."""
    req = {}
    for const, (f, v) in TIRE_LAWS.items():
        req[f] = SYMBOL_DIMENSIONS[const]
        req[v] = SYMBOL_DIMENSIONS[const] / LB
    c1 = SYMBOL_DIMENSIONS["C1"]
    req.update({"C1f": c1, "C1v": c1 / LB, "C1fv": c1 / (IN / S), "C1vv": c1 / (IN / S) / LB})
    return req


SYMBOL_DIMENSIONS.update(eq22_required())

_DERIVATIVE_SUFFIX = {"_dot": 1, "_ddot": 2, "_d": 1, "_dd": 2}


def symbol_dimension(name):
    """Dimension of a symbol or function name; ``x_dot`` / ``x_ddot`` are
    time derivatives of ``x``."""
    if name in SYMBOL_DIMENSIONS:
        return SYMBOL_DIMENSIONS[name]
    for suffix, k in sorted(_DERIVATIVE_SUFFIX.items(), key=lambda kv: -len(kv[0])):
        if name.endswith(suffix) and name[: -len(suffix)] in SYMBOL_DIMENSIONS:
            return SYMBOL_DIMENSIONS[name[: -len(suffix)]] / S**k
    raise KeyError(f"no dimension for symbol {name!r}")


@dataclass(frozen=True)
class Inconsistency:
    where: str       # the offending sub-expression (a sum, a function, a power)
    what: str        # e.g. "terms differ: a [in], b [lb]"


def dimension(expr, rad=False):
    """(dimension or None, [Inconsistency]) of ``expr``.  A sum whose terms
    differ has no dimension (None) and is reported once."""
    problems = []
    d = _dim(sp.sympify(expr), problems, rad)
    return d, problems


def _dim(e, problems, rad):
    if e.is_Number or e in (sp.pi, sp.E):
        return ONE
    if isinstance(e, sp.Symbol):
        return symbol_dimension(e.name)
    if isinstance(e, AppliedUndef):
        return symbol_dimension(e.func.__name__)
    if isinstance(e, sp.Derivative):
        inner = _dim(e.expr, problems, rad)
        n = sum(k for _, k in e.variable_count)
        return None if inner is None else inner / S**n
    if isinstance(e, sp.Mul):
        out = ONE
        for arg in e.args:
            d = _dim(arg, problems, rad)
            if d is None:
                return None
            out = out * d
        return out
    if isinstance(e, sp.Pow):
        base = _dim(e.base, problems, rad)
        exp = _dim(e.exp, problems, rad)
        if exp is not None and not exp.same(ONE, rad):
            problems.append(Inconsistency(show(e), f"dimensional exponent [{exp}]"))
            return None
        if not e.exp.is_Rational:
            return base if base is not None and base.same(ONE, rad) else None
        return None if base is None else base ** Fraction(int(e.exp.p), int(e.exp.q))
    if isinstance(e, sp.Add):
        dims = [(arg, _dim(arg, problems, rad)) for arg in e.args]
        if any(d is None for _, d in dims):
            return None
        first = dims[0][1]
        if all(d.same(first, rad) for _, d in dims):
            return first
        listing = ", ".join(f"{show(a)} [{d}]" for a, d in dims)
        problems.append(Inconsistency(show(e), f"terms differ: {listing}"))
        return None
    if isinstance(e, sp.Function):
        for arg in e.args:
            d = _dim(arg, problems, rad)
            if d is not None and not d.same(ONE, rad):
                problems.append(Inconsistency(show(e), f"argument has dimension [{d}]"))
        return ONE
    raise TypeError(f"cannot take the dimension of {e!r}")


def plain(expr):
    """``expr`` with the time functions of the derivation as plain symbols:
    psi(t) -> psi, psi_dot(t) -> psi_dot, d/dt psi_dot(t) -> psi_ddot,
    d/dt Delta(t) -> Delta_dot (the names the audit and the report use)."""
    expr = sp.sympify(expr)
    reps = {}
    for der in expr.atoms(sp.Derivative):
        f = der.expr
        n = sum(k for _, k in der.variable_count)
        name = f.func.__name__
        if name.endswith("_dot") and n == 1:
            reps[der] = sp.Symbol(name[:-4] + "_ddot")
        else:
            reps[der] = sp.Symbol(name + "_dot" * n if n == 1 else name + "_ddot")
    expr = expr.xreplace(reps)
    funcs = {f: sp.Symbol(f.func.__name__) for f in expr.atoms(AppliedUndef)}
    return expr.xreplace(funcs)


def show(expr):
    """Readable, deterministic text of an expression (``plain`` names)."""
    return sp.sstr(plain(expr))




# -- printed units (Tables 1 and 2) -------------------------------------------
_UNIT_WORDS = {"in": IN, "lb": LB, "lbs": LB, "sec": S, "rad": RAD, "deg": RAD, "1": ONE}


def parse_units(text):
    """Units as printed in Tables 1 and 2 ("sec./rad.lb.", "lb.sec.^2 in."):
    words separated by '.', ' ' or juxtaposition, '^k' powers, one '/'
    putting everything after it in the denominator."""
    num, _, den = text.partition("/")

    def side(part):
        words = [w for w in re.split(r"[. ]+|(?=\^)", part) if w]
        out, last = ONE, None
        for word in words:
            if word.startswith("^"):          # a power of the previous word
                out = out * last ** (Fraction(word[1:]) - 1)
                continue
            last = _UNIT_WORDS[word]
            out = out * last
        return out
    return side(num) / side(den) if den else side(num)
