"""``make audit``: the derived equations against the paper's printed ones.

For every printed equation (``paper.py``) the counterpart is taken from the
derivation (``model.py``, ``linearise.py``; never retyped), both are brought
to the same variables and normalisation, expanded into monomials of the
state variables, loads, irregularities and sin/cos(theta) (reduced modulo
sin^2 + cos^2 = 1), and compared coefficient by coefficient (numerically, at
random parameter values; the coefficients are printed symbolically).  Every
printed additive term is checked for dimensional consistency.  Every
difference must be explained by an entry of ``errata.toml``; an unexplained
difference or an erratum that explains nothing (stale) makes the audit fail.
The report is written to ``derivation/AUDIT.md``.
"""
import dataclasses
import math
import os
import sys
import tempfile
import time
import tomllib
import zlib
from dataclasses import dataclass, field
from functools import lru_cache
from pathlib import Path

import sympy as sp

from . import dimensions as dim
from . import linearise, model, paper, variants
from .dimensions import plain, show
from .symbols import (C1f, C2f, CLf, C_f, F_t, F_x, I_XXf, I_XYf, I_ZZf, K1f,
                      K_psi, K_T, M_t, N, N0, N_ref, R0, V0, a, beta, d, delta_p, e1,
                      e2, e3, eta, g, h, lam, mu1f, nu, psi, t)

HERE = Path(__file__).resolve().parent
ERRATA = HERE / "errata.toml"
REPORT = HERE / "AUDIT.md"
CLASSES = ("transcription", "dimension", "neglected", "sign", "convention")

# -- plain variables and monomials ------------------------------------------
_S = lambda name: sp.Symbol(name)          # noqa: E731  the names `plain` produces
TH = _S("theta")
P_X = sp.Symbol("p_x", real=True)
"""Road slope dp/dx at the contact point."""

GENERATORS = [
    _S("psi_ddot"), _S("eta_ddot"), _S("theta_ddot"), _S("Delta_dot"), _S("psi_t_dot"),
    N, F_t, M_t, F_x, a,
    _S("Delta"), _S("psi_t"), _S("psi"), _S("eta"),
    _S("psi_dot"), _S("eta_dot"), _S("theta_dot"),
    beta, e1, e2, e3, paper.p, P_X,
]
"""Monomial generators of the equations of motion and the tire relations,
in the order the report writes them; sin(theta), cos(theta) come last."""
TRIG = [sp.sin(TH), sp.cos(TH)]
LATERAL_NAMES = {"psi", "psi_dot", "psi_ddot", "beta", "Delta", "Delta_dot", "psi_t",
                 "psi_t_dot", "F_t", "M_t", "gamma"}
"""Generators odd under the mirror z -> -z (model.LATERAL and their rates)."""


def gens(*extra):
    return list(GENERATORS) + list(extra) + TRIG


@dataclass(frozen=True)
class Poly:
    """A polynomial in generators: monomial (tuple of (name, power)) -> coefficient."""
    terms: dict


def lateral_order(mono):
    return sum(k for name, k in mono if name in LATERAL_NAMES)


def mono_text(mono):
    if not mono:
        return "1"
    return "*".join(name if k == 1 else f"{name}**{k}" for name, k in mono)


def _name(g_):
    return str(g_)


_SIN_T, _COS_T = sp.Symbol("sin_theta_"), sp.Symbol("cos_theta_")
_SIN_N, _COS_N = sp.Symbol("sin_nu_"), sp.Symbol("cos_nu_")
_TRIG_IN = {sp.sin(TH): _SIN_T, sp.cos(TH): _COS_T, sp.sin(nu): _SIN_N, sp.cos(nu): _COS_N}
_TRIG_OUT = {v_: k_ for k_, v_ in _TRIG_IN.items()}
_PYTHAGORAS = [_SIN_T**2 + _COS_T**2 - 1, _SIN_N**2 + _COS_N**2 - 1]


@lru_cache(maxsize=None)
def _reduced_denominator(den):
    rem = sp.reduced(sp.expand(den), _PYTHAGORAS, _SIN_T, _COS_T, _SIN_N, _COS_N)[1]
    if rem.has(_SIN_T, _COS_T):
        raise ValueError(f"denominator depends on theta: {den}")
    return rem


def canonical(expr, generators):
    """``expr`` (plain variables) as a Poly in ``generators`` and
    sin/cos(theta), reduced modulo sin^2 + cos^2 = 1 (sin(theta) to the
    first power at most)."""
    return _canonical(sp.sympify(expr), tuple(generators))


@lru_cache(maxsize=4096)
def _canonical(expr, generators):
    gens_ = [g_ for g_ in generators if g_ not in TRIG]
    expr = sp.expand(sp.sympify(expr).xreplace(_TRIG_IN))
    groups = {}
    for term in sp.Add.make_args(expr):
        num, den = term.as_numer_denom()
        if any(den.has(g_) for g_ in gens_):
            raise ValueError(f"denominator depends on a generator: {den}")
        groups.setdefault(den, []).append(num)
    out = {}
    for den, nums in groups.items():
        rden = _reduced_denominator(den) if den.has(_SIN_T, _COS_T, _SIN_N, _COS_N) else den
        used = [g_ for g_ in gens_ if any(n_.has(g_) for n_ in nums)] + [_SIN_T, _COS_T]
        poly = sp.Poly(sp.Add(*nums), *used)
        for powers, coeff in poly.terms():
            *rest, ks, kc = powers
            m = ks // 2                                  # sin^2 = 1 - cos^2
            for i in range(m + 1):
                c_ = coeff * sp.binomial(m, i) * (-1)**i / rden
                key = tuple(rest) + (ks % 2, kc + 2 * i)
                mono = tuple((_name(g_), k) for g_, k in zip(used[:-2], rest) if k)
                mono += (("sin(theta)", 1),) if ks % 2 else ()
                mono += ((("cos(theta)", kc + 2 * i),) if kc + 2 * i else ())
                out[mono] = out.get(mono, 0) + c_
                del key
    result = {}
    for mono, c_ in out.items():
        c_ = sp.expand(c_).xreplace(_TRIG_OUT)
        if c_ != 0 and not _numerically_zero(c_):
            result[mono] = c_
    return Poly(dict(sorted(result.items(), key=lambda kv: _mono_sort_key(kv[0], generators))))


def _mono_sort_key(mono, generators):
    order = {_name(g_): i for i, g_ in enumerate(generators)}
    order.update({"sin(theta)": len(order), "cos(theta)": len(order) + 1})
    return tuple(sorted((order.get(n_, 999), -k) for n_, k in mono)) + ((1000, 0),)


def _numerically_zero(c_):
    return equal(c_, 0)


def _name_locals(generators=()):
    names = {_name(g_): g_ for g_ in list(generators) + _all_generators() if isinstance(g_, sp.Symbol)}
    names.update({"theta": TH})
    return names


def parse_monomial(text, generators):
    """An errata key such as ``psi_dot*theta_dot*sin(theta)`` as a monomial."""
    return _parse_monomial(text, tuple(generators))


@lru_cache(maxsize=None)
def _parse_monomial(text, generators):
    """The monomial, or None when ``text`` is not a monomial in ``generators``."""
    try:
        expr = sp.sympify(text, locals=_name_locals(generators))
    except (sp.SympifyError, SyntaxError, TypeError, ValueError):
        return None
    if not isinstance(expr, sp.Expr) or not expr.free_symbols <= set(generators) | {TH}:
        return None
    if expr == 1:
        return ()
    try:
        poly = sp.Poly(expr, *generators)
    except sp.PolynomialError:
        return None
    if len(poly.monoms()) != 1 or poly.coeffs() != [1]:
        return None
    (powers,) = poly.monoms()
    return tuple((_name(g_), k) for g_, k in zip(generators, powers) if k)


# -- numerical equality of coefficients --------------------------------------
def _value(sym, point):
    seed = zlib.crc32(f"{sym.name}:{point}".encode())
    x = 0.55 + (seed % 10007) / 10007 * 1.2
    return x


def numeric(expr, point=0):
    expr = sp.sympify(expr)
    vals = {s_: _value(s_, point) for s_ in expr.free_symbols}
    return complex(sp.N(expr.xreplace(vals), 30))


@lru_cache(maxsize=None)
def _equal(x, y):
    for point in (0, 1):
        u, v = numeric(x, point), numeric(y, point)
        if abs(u - v) > 1e-9 * max(1.0, abs(u), abs(v)):
            return False
    return True


def equal(x, y):
    """Equal at two random parameter points (relative tolerance 1e-9)."""
    return _equal(sp.sympify(x), sp.sympify(y))


def tidy(expr):
    """Short deterministic text of a coefficient (reduced modulo
    sin^2 + cos^2 = 1 for nu, factored)."""
    return _tidy(sp.sympify(expr))


@lru_cache(maxsize=None)
def _tidy(expr):
    if not expr.has(sp.sin(nu), sp.cos(nu)):
        return show(sp.factor(expr))
    reduced = linearise.trig_reduce(expr, angles=(nu,))
    candidates = [sp.factor(reduced),
                  sp.factor(sp.expand(reduced).subs(sp.cos(nu)**2, 1 - sp.sin(nu)**2))]
    return min((show(c_) for c_ in candidates), key=lambda x_: (len(x_), x_))


# -- the derivation's counterparts ---------------------------------------------
def road_to_symbols(expr):
    """The road height delta_p cos(2 pi x/lam) -> p and its slope -> p_x."""
    def rep(f):
        if isinstance(f, sp.cos):
            return paper.p / delta_p
        return -lam * P_X / (2 * sp.pi * delta_p)
    return expr.replace(lambda f: isinstance(f, (sp.sin, sp.cos)) and f.has(lam), rep)


def prepare(expr, order):
    """A derived expression in r (Eq. 6), truncated again to ``order`` in the
    lateral quantities (the road height under the contact point depends on
    them), with the road as p, p_x, plain variables and the instant t = 0 (so
    that the speed V0 + a t reads V0)."""
    expr = model.lateral_orders(linearise.in_terms_of_r(expr), order)
    return plain(road_to_symbols(expr)).subs(t, 0)


def _plain_printed(expr, keep=()):
    """A printed expression with its intermediate definitions substituted
    (except ``keep``) and the printed unit constants set to 1."""
    expr = paper.expand_definitions(expr, keep=keep).xreplace({paper.lb: 1})
    return plain(expr)


TIRE_SYMBOLS = {"C": paper.C, "C1": paper.C1, "C2": paper.C2, "mu1": paper.mu1,
                "K1": paper.K1, "C_L": paper.C_L}


@lru_cache(maxsize=None)
def tire_relations():
    """model.tire_loads with the tire constants as the symbols of Eqs. 7-11
    and Delta', gamma, delta as symbols: the tire laws as the model states them."""
    eq = model.equations()
    eq_sym = dataclasses.replace(eq, Delta_dot=paper.Delta_d, gamma=paper.gamma, delta=paper.delta)
    original = model.tire_constants
    model.tire_constants = lambda load, speed: dict(TIRE_SYMBOLS)
    try:
        loads, psi_t_dot = model.tire_loads(eq_sym)
    finally:
        model.tire_constants = original
    return loads, psi_t_dot


def _second_order(expr):
    """The part of ``expr`` of degree 2 in model.LATERAL (as
    model.lateral_orders does for degrees 0 and 1)."""
    eps = sp.Symbol("eps_")
    scaled = expr.subs({v: eps * v for v in model.LATERAL}, simultaneous=True)
    return sp.diff(scaled, eps, 2).subs(eps, 0) / 2


def _lateral_part(expr, order):
    return _second_order(expr) if order == 2 else model.lateral_orders(expr, order)


def _exact_order2_rows():
    """Second-order (lateral) parts of the eta and theta rows of U u' - f,
    for a round tire on a flat road at constant speed without braking force
    (e3 = delta_p = a = F_x = 0; enough for the printed second-order terms of
    Eqs. 13 and 14, none of which has these factors; a printed one that had
    would show as a difference)."""
    eq = model.equations()
    off = {delta_p: 0, a: 0, F_x: 0, e3: 0}
    order_of_u = [1, 0, 0]
    rows = []
    for i in (1, 2):
        res = sum(_lateral_part(eq.mass_matrix[i, j].subs(off), 2 - order_of_u[j])
                  * linearise.u_dot[j] for j in range(3))
        res -= _second_order(eq.forcing[i].subs(off))
        res = linearise.in_terms_of_r(res).subs(delta_p, 0)
        rows.append(plain(res))
    return rows


def _derived_trail():
    """Eq. 25 from the geometry: the horizontal distance from the point P2 on
    the ground under the axle to the ground intersection P1 of the steering
    axis (through B along F.y), upright wheel, flat road, the axle height
    from the tire deflection at the static load N0 (Eqs. 4 and 5)."""
    geo = model.geometry()
    upright = {psi: 0, beta: 0, e3: 0, delta_p: 0, a: 0, t: 0}
    rB = geo.B.pos_from(geo.O).to_matrix(geo.N).subs(upright)
    axis = geo.F.y.to_matrix(geo.N).subs(upright)
    rA = geo.A.pos_from(geo.O).to_matrix(geo.N).subs(upright)
    s_ = -rB[1] / axis[1]
    x_P1 = rB[0] + s_ * axis[0]
    trail = sp.simplify(x_P1 - rA[0])
    # axle height from N0 = K_T delta, delta of the upright wheel (lin.delta)
    delta_up = linearise.linearised().delta.subs(upright)
    h_static = sp.solve(sp.Eq(K_T * delta_up, N0), h)[0]
    return sp.simplify(trail.subs(h, h_static))


def _combine(rows, coeffs):
    return sum(c_ * r_ for c_, r_ in zip(coeffs, rows))


BEYOND_PAPER = {K_psi: 0}
"""Parameters of the model that the paper does not have, at the value that
gives the paper's model; the comparisons with the print are made there and
their terms are listed in "Beyond the paper"."""


def _paper_only(expr):
    return expr.subs(BEYOND_PAPER)


@lru_cache(maxsize=None)
def derived_forms():
    """Every derived counterpart, computed once (the slow part)."""
    started = time.perf_counter()
    lin = linearise.linearised()
    eq = model.equations()
    out = {}
    # rows of U1 u' - f (Eqs. 12-14): psi row to first order, eta and theta to zeroth
    residuals = [prepare(lin.residual(0), 1), prepare(lin.residual(1), 0),
                 prepare(lin.residual(2), 0)]
    out["rows_beyond"] = residuals
    out["rows"] = [_paper_only(r_) for r_ in residuals]
    out["rows2"] = [_paper_only(r_) for r_ in _exact_order2_rows()]
    out["mass"] = lin.mass_matrix.applyfunc(plain)
    # slip kinematics (Eqs. 10, 18), camber (9), deflection (5), axle height (6)
    out["Delta_dot"] = prepare(lin.Delta_dot, 1)
    out["gamma"] = prepare(lin.gamma, 1)
    out["delta"] = prepare(lin.delta, 0)
    geo = model.geometry()
    y_A = geo.A.pos_from(geo.O).dot(geo.N.y)
    out["axle_height"] = plain(road_to_symbols(model.lateral_orders(y_A - geo.road, 0)))
    # tire relations (Eqs. 4, 7, 8, 11, 19, 20)
    loads, psi_t_dot = tire_relations()
    out["tire_loads"] = {k: plain(v) for k, v in loads.items()}
    out["psi_t_dot_law"] = plain(psi_t_dot)
    lin_slip = {paper.Delta_d: lin.Delta_dot, paper.gamma: lin.gamma}
    out["F_t_19"] = prepare(loads[F_t].subs(lin_slip), 1)
    out["psi_t_dot_20"] = prepare(psi_t_dot.subs(lin_slip), 1)
    # Eq. 22, 24, 25, 1
    out["tire_constants"] = model.tire_constants(N, V0)
    red = linearise.reduced()
    out["reduced_beyond"] = red
    out["reduced"] = dataclasses.replace(red, B=red.B.subs(BEYOND_PAPER),
                                         B_undropped=red.B_undropped.subs(BEYOND_PAPER))
    out["trail"] = _derived_trail()
    out["road"] = geo.road
    out["eq29"] = _eq29_derived(lin)
    out["mirror"] = linearise.mirror_symmetry_holds()
    out["fork_inertias_absent"] = not any(
        eq.mass_matrix.has(s_) or eq.forcing.has(s_) for s_ in (I_XXf, I_ZZf, I_XYf))
    out["seconds"] = time.perf_counter() - started
    return out


def _eq29_derived(lin):
    """Static load, dynamic stiffness and load amplitudes of Eq. 29 from the
    derived eta equation (zeroth order) with N = K_T delta (Eqs. 4, 5)."""
    eta_p, v, acc = _S("eta"), _S("eta_dot"), _S("eta_ddot")
    delta_ = plain(road_to_symbols(lin.delta)).subs(t, 0)
    row = plain(road_to_symbols(lin.residual(1))).subs(t, 0)
    row = row.subs(N, K_T * delta_)
    quiet = {e1: 0, e2: 0, e3: 0, paper.p: 0, a: 0, F_x: 0, _S("theta_dot"): 0,
             _S("theta_ddot"): 0}
    static_row = row.subs(quiet).subs({v: 0, acc: 0})
    eta0 = sp.solve(static_row, eta_p)[0]
    N0_static = sp.simplify(K_T * delta_.subs(quiet).subs(eta_p, eta0))
    K_eff = sp.diff(row, eta_p)
    C_eff = sp.diff(row, v)
    M_eff = sp.diff(row, acc)
    assert not any(x.has(eta_p, v, acc, TH) for x in (K_eff, C_eff, M_eff))
    spin = {_S("theta_dot"): -paper.omega_c, _S("theta_ddot"): 0}
    N_eta = sp.diff(K_T * delta_, eta_p)
    at_rest = {eta_p: 0, v: 0, acc: 0}

    def amplitude2(sources, phasor, Z):
        """|N^|^2 of the steady load oscillation caused by ``sources``."""
        on = {k_: v_ for k_, v_ in quiet.items() if k_ not in sources}
        forcing = -(row.subs(spin).subs(on).subs(at_rest) - row.subs(quiet).subs(at_rest))
        direct = (K_T * delta_).subs(on).subs(at_rest) - (K_T * delta_).subs(quiet).subs(at_rest)
        N_hat = N_eta * phasor(forcing) / Z + phasor(direct)
        return sp.simplify(sp.expand(N_hat * sp.conjugate(N_hat)))

    def wheel_phasor(x):     # theta = -omega_c t: cos(theta) -> 1, sin(theta) -> i
        return sp.expand(x).subs({sp.sin(TH): sp.I, sp.cos(TH): 1})

    def road_phasor(x):      # p = delta_p cos(omega_r t)
        return sp.expand(x).subs(paper.p, delta_p)

    Z_wheel = paper.d3 + sp.I * paper.d4
    Z_road = paper.d5 + sp.I * paper.d6
    return {
        "N0": N0_static,
        "d3": (K_eff - M_eff * paper.omega_c**2), "d4": C_eff * paper.omega_c,
        "d5": (K_eff - M_eff * paper.omega_r**2), "d6": C_eff * paper.omega_r,
        "N1": amplitude2({e1, e2}, wheel_phasor, Z_wheel),
        "N2": amplitude2({e3}, wheel_phasor, Z_wheel),
        "N3": amplitude2({paper.p}, road_phasor, Z_road),
    }


# -- differences ------------------------------------------------------------------
@dataclass
class Difference:
    equation: str
    term: str             # monomial, or "[dim] ...", "[units] ...", "[value] ...", ...
    derived: str
    printed: str
    note: str = ""
    explained_by: object = None


@dataclass
class Comparison:
    """One printed equation against its derived counterpart."""
    key: str
    title: str
    printed_line: str
    normalisation: str
    derived_text: list = field(default_factory=list)     # (name, whole derived form)
    printed_text: list = field(default_factory=list)     # (name, whole printed form)
    rows: list = field(default_factory=list)             # (term, derived, printed, Difference|None, note)
    matched: int = 0
    differences: list = field(default_factory=list)
    not_compared: str = ""
    dimensions: list = field(default_factory=list)        # (printed term, dimension, ok)
    hints: list = field(default_factory=list)             # (title, rows) shown in the report
    derived_dimension_problems: list = field(default_factory=list)


def compare_polys(comp, derived, printed, orders=(0, 1), printed_only=None):
    """Coefficient by coefficient over the monomials of the given lateral
    orders; ``printed_only`` = (order, Poly): printed monomials of that order
    are checked against that derived part (beyond the linearisation, the
    derived terms the print lacks are not differences)."""
    def record(m, x, y, note=""):
        if equal(x, y):
            comp.matched += 1
            comp.rows.append((mono_text(m), tidy(x), tidy(y), None, note))
        else:
            diff = Difference(comp.key, mono_text(m), tidy(x), tidy(y), note=note)
            comp.differences.append(diff)
            comp.rows.append((mono_text(m), diff.derived, diff.printed, diff, note))

    monos = [m for m in derived.terms if lateral_order(m) in orders]
    monos += [m for m in printed.terms if lateral_order(m) in orders and m not in derived.terms]
    for m in monos:
        record(m, derived.terms.get(m, 0), printed.terms.get(m, 0))
    extra = [m for m in printed.terms if lateral_order(m) not in orders]
    if printed_only is not None:
        k, second = printed_only
        for m in extra:
            if lateral_order(m) == k:
                record(m, second.terms.get(m, 0), printed.terms[m], note=f"lateral order {k}")
        n_beyond = sum(1 for m in second.terms if m not in printed.terms)
        comp.not_compared = (f"{n_beyond} derived monomials of lateral order {k} that the print "
                             "does not have are beyond the linearisation and not compared")
        extra = [m for m in extra if lateral_order(m) != k]
    for m in extra:
        diff = Difference(comp.key, mono_text(m), "(not derived at this order)",
                          tidy(printed.terms[m]), note=f"lateral order {lateral_order(m)}")
        comp.differences.append(diff)
        comp.rows.append((diff.term, diff.derived, diff.printed, diff, diff.note))


def apply_conventions(expr, key, conventions):
    for conv in conventions:
        if key in conv["equations"]:
            expr = expr.xreplace(conv["subs"])
    return expr


EXPECTED = {
    "1": dim.IN, "4": dim.LB, "5": dim.IN, "6": dim.IN, "7": dim.LB, "8": dim.LB * dim.IN,
    "9": dim.ONE, "10": dim.ONE, "11": dim.LB, "12": dim.LB * dim.IN, "13": dim.LB,
    "14": dim.LB * dim.IN, "18": dim.IN / dim.S, "19": dim.LB, "20": dim.ONE / dim.S,
    "25": dim.IN,
}
"""Dimension of each scalar equation (its left-hand side); rad = 1."""


def check_dimensions(comp, printed, expected):
    """Each printed additive term of ``printed`` (a paper.Printed) against
    ``expected``, and every sum inside it."""
    for term in printed.terms():
        d_, problems = dim.dimension(term)
        ok = d_ is not None and d_.same(expected)
        comp.dimensions.append((show(term), "inconsistent" if d_ is None else str(d_.without_rad()), ok))
        if d_ is not None and not ok:
            comp.differences.append(Difference(
                comp.key, f"[dim] {show(term)}", str(expected.without_rad()), str(d_.without_rad()),
                note="printed term's dimension differs from the equation's"))
        for prob in problems:
            comp.differences.append(Difference(comp.key, f"[dim] {prob.where}", "-", prob.what,
                                               note="dimensionally inconsistent"))


def check_derived_dimensions(poly, expected):
    """The derived terms must all have the equation's dimension (a check of
    the derivation and of the dimension table)."""
    bad = []
    for m, c_ in poly.terms.items():
        mono = sp.sympify(mono_text(m), locals=_name_locals())
        d_, problems = dim.dimension(c_ * mono)
        if problems or d_ is None or not d_.same(expected):
            bad.append(mono_text(m))
    return bad


# -- the comparisons ---------------------------------------------------------------
def _rows(D, conventions, key, i, title, norm):
    """Eqs. 12-14 against rows of the derived U1 u' - f."""
    G = gens()
    rows = [apply_conventions(r_, key, conventions) for r_ in D["rows"]]
    rows2 = [apply_conventions(r_, key, conventions) for r_ in D["rows2"]]
    printed = paper.EQUATIONS[key]
    comp = Comparison(key, title, printed.line, norm)
    printed_poly = canonical(_plain_printed(printed.expr), G)
    if i == 0:
        derived = canonical(rows[0], G)
        compare_polys(comp, derived, printed_poly, orders=(0, 1))
    else:
        coeffs = [0, 1, 0] if i == 1 else [0, _B1_PLAIN(), 1]
        derived = canonical(_combine(rows, coeffs), G)
        second = canonical(_combine([0] + rows2, coeffs), G)
        compare_polys(comp, derived, printed_poly, orders=(0, 1), printed_only=(2, second))
        psi2 = [(mono_text(m), tidy(c_)) for m, c_ in second.terms.items()
                if ("psi_dot", 2) in m]
        if psi2:
            comp.hints.append(("derived second-order psi'^2 terms (residual form)", psi2))
    check_dimensions(comp, printed, EXPECTED[key])
    comp.derived_dimension_problems = check_derived_dimensions(derived, EXPECTED[key])
    return [comp]


def _B1_PLAIN():
    return plain(paper.DEFINITIONS[paper.B1].lhs)


def _eq12(D, conventions):
    return _rows(D, conventions, "12", 0, "fork rotation (psi)",
                 "row psi of U1 u' - f, first order in the lateral quantities; the printed "
                 "LHS - RHS as it stands")


def _eq13(D, conventions):
    return _rows(D, conventions, "13", 1, "suspension deflection (eta)",
                 "row eta of U1 u' - f at zeroth order (its first-order part vanishes by the "
                 "mirror symmetry); the printed LHS - RHS as it stands; printed second-order "
                 "terms checked against the derived second-order part")


def _eq14(D, conventions):
    return _rows(D, conventions, "14", 2, "wheel rotation (theta)",
                 "the derived theta row PLUS B1 TIMES THE ETA ROW (the printed Eq. 14 is this "
                 "combination: it gives its I_theta = I_ZZw + m_w B2^2 and its eta'' coefficient "
                 "B1 m_f, and leaves det U unchanged); zeroth order; printed second-order terms "
                 "checked against the derived second-order part")


def _combined_mass(D, conventions, key):
    mass = D["mass"].applyfunc(lambda x_: apply_conventions(x_, key, conventions))
    comb = sp.Matrix([[1, 0, 0], [0, 1, 0], [0, _B1_PLAIN(), 1]])
    return (comb * mass).applyfunc(sp.expand)


def _u1(D, conventions):
    G = gens()
    combined = _combined_mass(D, conventions, "U1")
    comp = Comparison("U1", "mass matrix [U1] of Eq. 21", "[U1] (3 x 3), rows psi, eta, theta",
                      "the derived mass matrix with row theta replaced by row theta + B1 row eta, "
                      "as in Eq. 14; psi cross entries to first order, the others to zeroth")
    for (i, j), entry in paper.U1.items():
        label = f"{i + 1},{j + 1}"
        sub = Comparison(f"U1[{label}]", "", entry.line, "")
        compare_polys(sub, canonical(combined[i, j], G), canonical(_plain_printed(entry.lhs), G))
        _merge(comp, sub, label)
        comp.derived_text.append((f"U1[{label}]", tidy(combined[i, j])))
        comp.printed_text.append((f"U1[{label}]", show(entry.lhs)))
        if entry.lhs == 0:
            continue
        expected = [dim.INERTIA, dim.LB * dim.S**2, dim.INERTIA][i] / [dim.ONE, dim.IN, dim.ONE][j]
        d_, problems = dim.dimension(entry.lhs)
        ok = d_ is not None and d_.same(expected) and not problems
        comp.dimensions.append((f"[{label}] {show(entry.lhs)}",
                                str(d_.without_rad()) if d_ else "inconsistent", ok))
        if not ok:
            comp.differences.append(Difference("U1", f"[dim] [{label}] {show(entry.lhs)}",
                                               str(expected.without_rad()),
                                               str(d_.without_rad()) if d_ else "inconsistent"))
    symmetric = all(equal(_plain_printed(paper.U1[(i, j)].lhs), _plain_printed(paper.U1[(j, i)].lhs))
                    for i in range(3) for j in range(i))
    if not symmetric:
        _scalar(comp, "[symmetry]", "symmetric (Kane's mass matrix)", "not symmetric", False)
    return [comp]


def _det(D, conventions):
    G = gens()
    Ip = paper.I_psi
    mdet = _combined_mass(D, conventions, "det").copy()
    mdet[0, 0] = Ip
    det_d = canonical(sp.expand(mdet.det()), G + [Ip])
    det_p = canonical(_plain_printed(paper.DET_U.lhs, keep=(Ip,)), G + [Ip])
    comp = Comparison("det", "determinant of [U] (footnote to Eq. 21)", paper.DET_U.line,
                      "det of the derived [U1] as combined for Eq. 14 (a row operation, same "
                      "det), with I_psi kept as a symbol (I_psi is compared in Eq. 12); zeroth "
                      "order (the beta^2 part is beyond the linearisation)")
    compare_polys(comp, det_d, det_p, orders=(0, 1))
    det_u1 = sp.Matrix(3, 3, lambda i, j: paper.U1[(i, j)].lhs).det()
    consistent = equal(sp.expand(_plain_printed(det_u1, keep=(Ip,))).subs(beta, 0),
                       _plain_printed(paper.DET_U.lhs, keep=(Ip,)))
    comp.not_compared = ("the footnote equals the determinant of the printed [U1] (to zeroth order)"
                         if consistent else "the footnote DIFFERS from the determinant of the printed [U1]")
    d_, problems = dim.dimension(paper.DET_U.lhs)
    comp.dimensions.append((show(paper.DET_U.lhs), str(d_) if d_ else "inconsistent", not problems))
    for prob in problems:
        comp.differences.append(Difference("det", f"[dim] {prob.where}", "-", prob.what))
    return [comp]


def _slip(D, conventions):
    G = gens()
    out = []
    for key, factor, norm in (
            ("10", V0, "both solved for Delta' (monic in Delta'): the printed residual times V0; "
                       "the derived exact slip relation, first order, Delta' - Delta'(psi_t, ...)"),
            ("18", 1, "monic in Delta', first order")):
        printed = paper.EQUATIONS[key]
        comp = Comparison(key, "slip angle and Delta'", printed.line, norm)
        derived = canonical(_S("Delta_dot") - D["Delta_dot"], G)
        compare_polys(comp, derived, canonical(_plain_printed(printed.expr * factor), G))
        check_dimensions(comp, printed, EXPECTED[key])
        comp.derived_dimension_problems = check_derived_dimensions(derived, dim.IN / dim.S)
        out.append(comp)
    return out


def _geometry(D, conventions):
    G = gens()
    out = []
    simple = [
        ("9", "camber angle", paper.gamma - D["gamma"], G + [paper.gamma],
         "monic in gamma, first order"),
        ("5", "tire deflection", paper.delta - D["delta"], G + [paper.delta],
         "monic in delta, zeroth order, in r"),
        ("6", "axle height", linearise.r - D["axle_height"], G + [linearise.r, h],
         "monic in r, zeroth order (the first-order part vanishes)"),
    ]
    for key, title, derived_expr, gg, norm in simple:
        printed = paper.EQUATIONS[key]
        comp = Comparison(key, title, printed.line, norm)
        keep = (paper.gamma,) if key == "9" else ()
        derived = canonical(derived_expr, gg)
        compare_polys(comp, derived, canonical(_plain_printed(printed.expr, keep=keep), gg))
        check_dimensions(comp, printed, EXPECTED[key])
        comp.derived_dimension_problems = check_derived_dimensions(derived, EXPECTED[key])
        out.append(comp)
    return out


def _tire(D, conventions):
    Gt = gens(paper.delta, paper.gamma)
    loads = D["tire_loads"]
    eq11 = paper.EQUATIONS["11"]
    tire = [
        ("4", "normal load", N - loads[N], paper.EQUATIONS["4"].expr, "monic in N"),
        ("8", "aligning torque", M_t - loads[M_t], paper.EQUATIONS["8"].expr, "monic in M_t"),
        ("11", "cornering force and patch deflection", F_t - loads[F_t],
         paper.EQUATIONS["11"].expr, "monic in F_t"),
        ("7", "cornering force and slip angle", _S("psi_t_dot") - D["psi_t_dot_law"],
         -paper.C * paper.EQUATIONS["7"].expr.subs(F_t, eq11.rhs) / paper.C1,
         "solved for psi_t' with F_t from Eq. 11 (the model's law is Eqs. 7 and 11 "
         "combined): the printed residual times -C/C1"),
        ("19", "cornering force with Delta' eliminated", F_t - D["F_t_19"],
         paper.EQUATIONS["19"].expr, "monic in F_t, first order"),
        ("20", "slip angle rate", _S("psi_t_dot") - D["psi_t_dot_20"],
         paper.EQUATIONS["20"].expr, "monic in psi_t', first order"),
    ]
    out = []
    for key, title, derived_expr, printed_expr, norm in tire:
        printed = paper.EQUATIONS[key]
        comp = Comparison(key, title, printed.line, norm)
        derived = canonical(plain(derived_expr), Gt)
        keep = (paper.gamma,) if key == "7" else ()
        compare_polys(comp, derived, canonical(_plain_printed(printed_expr, keep=keep), Gt))
        check_dimensions(comp, printed, EXPECTED[key])
        out.append(comp)
    return out


COMPARERS = [
    (("12",), _eq12), (("13",), _eq13), (("14",), _eq14), (("U1",), _u1), (("det",), _det),
    (("10", "18"), _slip), (("9", "5", "6"), _geometry), (("4", "8", "11", "7", "19", "20"), _tire),
    (("22",), lambda D, c: _eq22(D)), (("24",), lambda D, c: _eq24(D)),
    (("25",), lambda D, c: [_eq25(D)]), (("1",), lambda D, c: [_eq1(D)]),
    (("29",), lambda D, c: _eq29(D)), (("2",), lambda D, c: [_fork_inertias(D)]),
]
"""Comparison functions and the equation keys each produces."""


def comparisons(conventions, only=None):
    """The comparisons (all, or those producing a key in ``only``), from the
    cached derived forms and paper.py as it is now."""
    D = derived_forms()
    out = []
    for keys, fn in COMPARERS:
        if only is None or any(k in only for k in keys):
            out.extend(fn(D, conventions))
    return out


def _eq22(D):
    tc = D["tire_constants"]
    Gn = [paper.C, paper.C1, paper.C2, paper.mu1, paper.K1, paper.C_L, N, V0]
    comp = Comparison("22", "tire constants", "Eq. 22 (six laws)",
                      "each law monic in its constant; the derived pivot N_ref = 3100 lb")
    for name, printed in paper.EQ22.items():
        derived = canonical(TIRE_SYMBOLS[name] - tc[name].subs(N_ref, 3100), Gn)
        sub = Comparison(f"22:{name}", "", printed.line, "")
        compare_polys(sub, derived, canonical(_plain_printed(printed.expr), Gn))
        check_dimensions(sub, printed, dim.SYMBOL_DIMENSIONS[name])
        _merge(comp, sub, name)
        comp.derived_text.append((name, show(tc[name].subs(N_ref, 3100))))
        comp.printed_text.append((name, show(printed.rhs.xreplace({paper.lb: 1}))))
    return [comp]


def _inverse_tire_constants():
    """Eq. 22 solved for the load-free constants, so that [B] can be read in
    the tire constants C, C1, ... of the print."""
    tc = model.tire_constants(N, V0)
    unknowns = [C_f, C1f, C2f, mu1f, K1f, CLf]
    eqs = [TIRE_SYMBOLS[k] - tc[k] for k in ("C", "C1", "C2", "mu1", "K1", "C_L")]
    return sp.solve(eqs, unknowns, dict=True)[0]


B_GENS = [N, V0, sp.Symbol("T", real=True), F_x, g, sp.Symbol("C_D", positive=True),
          paper.C, paper.C1, paper.C2, paper.K1, paper.C_L, paper.mu1]


def _eq24(D):
    red = D["reduced"]
    inv = _inverse_tire_constants()
    comp = Comparison("24", "[B] of the reduced lateral model",
                      "Eq. 24, B_ij for states (Delta, psi_t, psi, psi')",
                      "row 2 times C1, row 4 times I_psi (the printed denominators; the derived "
                      "row 4 times the derived I_psi); N_o of the print is the load N (the paper "
                      "replaces N_o by N(t), Eq. 28); tire constants as C, C1, ...")
    norm = [1, paper.C1, 1, red.I_psi]
    norm_p = [1, paper.C1, 1, paper.I_psi]
    for (i, j), printed in paper.B.items():
        derived = sp.cancel(red.B[i, j].subs(inv) * norm[i])
        printed_n = sp.cancel(printed.lhs.subs(N0, N) * norm_p[i])
        label = f"B{i + 1}{j + 1}"
        sub = Comparison(f"24:{label}", "", printed.line, "")
        compare_polys(sub, canonical(derived, B_GENS), canonical(printed_n, B_GENS))
        ydim = [dim.IN, dim.ONE, dim.ONE, dim.ONE / dim.S]
        expected = ydim[i] / ydim[j] / dim.S
        for term in sp.Add.make_args(sp.expand(printed.lhs)):
            if term == 0:
                continue
            td, _ = dim.dimension(term)
            ok = td is not None and td.same(expected)
            sub.dimensions.append((show(term), str(td.without_rad()) if td else "inconsistent", ok))
            if not ok:
                sub.differences.append(Difference(sub.key, f"[dim] {show(term)}",
                                                  str(expected.without_rad()),
                                                  str(td.without_rad()) if td else "inconsistent"))
        _merge(comp, sub, label)
        shown = red.B[i, j].subs(inv)
        if i == 3:                     # with the derived I_psi written as I_psi
            shown = sp.cancel(shown * red.I_psi) / paper.I_psi
        comp.derived_text.append((label, tidy(shown)))
        comp.printed_text.append((label, show(printed.lhs)))
    # the I_psi of Eq. 24: Eq. 12's I_psi for the perfect wheel, d from the derived trail
    d_of_T = sp.solve(sp.Eq(sp.Symbol("T", real=True), D["trail"]), d)[0]
    Ip_printed = plain(paper.DEFINITIONS[paper.I_psi].lhs.subs({paper.B1: 0}).subs(d, d_of_T))
    sub = Comparison("24:I_psi", "", "I_psi of Eq. 12 with B1 = 0", "")
    Gi = [sp.Symbol("T", real=True), N0] + TRIG
    compare_polys(sub, canonical(red.I_psi, Gi), canonical(Ip_printed, Gi))
    _merge(comp, sub, "I_psi")
    comp.derived_text.append(("I_psi", tidy(red.I_psi)))
    comp.printed_text.append(("I_psi", show(Ip_printed)))
    return [comp]


def _eq25(D):
    printed = paper.EQUATIONS["25"]
    Tsym = sp.Symbol("T", real=True)
    comp = Comparison("25", "trail", printed.line,
                      "monic in T; the derived trail is the horizontal distance from the point "
                      "under the axle to the steering axis' ground intersection, axle height "
                      "from the static deflection N0/K_T")
    Gt = [Tsym, d, N0]
    compare_polys(comp, canonical(Tsym - D["trail"], Gt), canonical(printed.expr, Gt))
    comp.derived_text = [("T", show(D["trail"]))]
    check_dimensions(comp, printed, EXPECTED["25"])
    return comp


def _eq1(D):
    """Road profile: the phase rate along the road."""
    printed = paper.EQUATIONS["1"]
    comp = Comparison("1", "road profile", printed.line,
                      "the phase of the cosine per unit time at the sprung-mass speed V0, with "
                      "the paper's lambda read as lam (Eq. 29 uses omega_r = 2 pi V0/lambda)")
    road = D["road"]
    (arg,) = [f.args[0] for f in road.atoms(sp.cos) if f.has(lam)]
    # the sprung mass's own travel: no suspension motion, round tire, no acceleration
    rate_d = sp.simplify(sp.diff(model.lateral_orders(arg, 0).subs({a: 0, e3: 0, eta: 0}), t))
    (parg,) = [f.args[0] for f in printed.rhs.atoms(sp.cos)]
    rate_p = sp.diff(parg, t)
    _scalar(comp, "[phase rate]", show(rate_d), show(rate_p), equal(rate_d, rate_p))
    comp.derived_text = [("p", show(model.lateral_orders(road, 0).subs({a: 0, e3: 0, eta: 0})))]
    comp.printed_text = [("p", show(printed.rhs))]
    check_dimensions(comp, printed, EXPECTED["1"])
    # omega_r of Eq. 29 is the same rate
    pr = paper.EQ29["omega_r"]
    _scalar(comp, "[omega_r]", show(rate_d), show(pr.rhs), equal(rate_d, pr.rhs))
    return comp


def _eq29(D):
    E = D["eq29"]
    comp = Comparison("29", "normal load: static value, suspension stiffness, oscillation amplitudes",
                      "Eq. 29 (N_o, omega_r, d3-d6, amplitudes of N1-N3)",
                      "N_o times (K_s + K_T cos^2 nu); d3-d6 monic; the amplitudes compared "
                      "squared, d3-d6 as symbols (the derived dynamic stiffness is d3 + i d4, "
                      "d5 + i d6); the derived eta equation with N = K_T delta, e1 = e2 = e3 = "
                      "p = 0 except for the source, theta = -omega_c t")
    den = (sp.Symbol("K_s", positive=True) + K_T * sp.cos(nu)**2)
    Gn = [N0, g, h, R0, d]
    pr = paper.EQ29["N0"]
    derived = canonical(sp.expand(den * (N0 - E["N0"])), Gn)
    printed_poly = canonical(sp.expand(den * pr.expr), Gn)
    sub = Comparison("29:N0", "", pr.line, "")
    compare_polys(sub, derived, printed_poly)
    _merge(comp, sub, "N0")
    comp.derived_text.append(("N0", tidy(E["N0"])))
    comp.printed_text.append(("N0", show(pr.rhs)))
    for name in ("d3", "d4", "d5", "d6"):
        pr = paper.EQ29[name]
        Gd = [getattr(paper, name), paper.omega_c, paper.omega_r]
        sub = Comparison(f"29:{name}", "", pr.line, "")
        compare_polys(sub, canonical(getattr(paper, name) - E[name], Gd), canonical(pr.expr, Gd))
        _merge(comp, sub, name)
        comp.derived_text.append((name, tidy(E[name])))
        comp.printed_text.append((name, show(pr.rhs)))
    for name in ("N1", "N2", "N3"):
        pr = paper.EQ29[name]
        _scalar(comp, f"[{name}] amplitude", _amplitude_text(E[name]), show(pr.rhs),
                equal(E[name], pr.rhs**2))
        comp.derived_text.append((f"|{name}|", _amplitude_text(E[name])))
        comp.printed_text.append((f"|{name}|", show(pr.rhs)))
    for name, pr in paper.EQ29.items():
        expected = {"omega_r": dim.ONE / dim.S}.get(name, dim.LB / dim.IN if name[0] == "d" else dim.LB)
        sub = Comparison(f"29:{name}", "", "", "")
        check_dimensions(sub, pr, expected)
        _merge(comp, sub, name)
    return [comp]


def _amplitude_text(square):
    square = sp.factor(linearise.trig_reduce(sp.expand(square), angles=(nu,)))
    return show(sp.sqrt(square))


def _scalar(comp, term, derived, printed, same):
    """A whole-expression comparison (no monomials)."""
    if same:
        comp.matched += 1
        comp.rows.append((term, derived, printed, None, ""))
    else:
        diff = Difference(comp.key, term, derived, printed)
        comp.differences.append(diff)
        comp.rows.append((term, derived, printed, diff, ""))


def _merge(comp, sub, label):
    """Fold a sub-comparison (one entry or sub-equation) into ``comp``,
    labelling its terms with ``[label]``."""
    comp.dimensions += [(f"[{label}] {t_}", d_, ok) for t_, d_, ok in sub.dimensions]
    comp.rows += [(f"[{label}] {r_[0]}",) + tuple(r_[1:]) for r_ in sub.rows]
    comp.matched += sub.matched
    for diff in sub.differences:
        diff.equation = comp.key
        diff.term = f"[{label}] {diff.term}"
        comp.differences.append(diff)


def _fork_inertias(D):
    comp = Comparison("2", "fork inertia tensor", "Eq. 2 / Table 1: I_XXf, I_YYf, I_ZZf, I_XYf",
                      "which fork inertias enter the equations of motion")
    printed_has = any(paper.EQUATIONS[k].expr.has(s_) for k in ("12", "13", "14")
                      for s_ in (I_XXf, I_ZZf, I_XYf))
    _scalar(comp, "[absent] I_XXf, I_ZZf, I_XYf",
            "absent from the derived equations" if D["fork_inertias_absent"] else "PRESENT in the derived equations",
            "absent from Eqs. 12-14 (Table 1 gives I_XYf = 0; I_XXf, I_ZZf are not given)"
            if not printed_has else "present in Eqs. 12-14",
            same=False if (D["fork_inertias_absent"] and not printed_has) else True)
    return comp


# -- Tables 1 and 2 -------------------------------------------------------------------
def table_checks():
    """Printed units against what the equations need; printed values against
    Parameters.paper()."""
    from wheelshimmy import Parameters
    ref = Parameters.paper()
    rows, diffs = [], []
    required = dict(dim.SYMBOL_DIMENSIONS)
    for table, entries in (("Table 1", paper.TABLE1), ("Table 2", paper.TABLE2)):
        for name, (value, units) in entries.items():
            given = dim.parse_units(units)
            need = required[name]
            ok1, ok_rad = given.same(need), given.same(need, rad=True)
            used = ref.nu if name == "nu" else getattr(ref, name)
            value_in_rad = math.radians(value) if name == "nu" else value
            same_value = math.isclose(value_in_rad, used, rel_tol=1e-12, abs_tol=0.0)
            rows.append((table, name, value, units, str(need), ok1, ok_rad, used, same_value))
            if not ok1:
                diffs.append(Difference(table, f"[units] {name}", str(need), units))
            elif not ok_rad:
                diffs.append(Difference(table, f"[rad] {name}", str(need), units,
                                        note="differs only in the radian"))
            if not same_value:
                diffs.append(Difference(table, f"[value] {name}", repr(used), repr(value),
                                        note="Parameters.paper() uses a different value"))
    mu1f_p, mu1v_p = paper.TABLE2["mu1f"][0], paper.TABLE2["mu1v"][0]
    zero = 3100 - mu1f_p / mu1v_p
    return rows, diffs, zero


# -- errata ---------------------------------------------------------------------------
def load_errata(path=ERRATA):
    with open(path, "rb") as fh:
        data = tomllib.load(fh)
    conventions = []
    for conv in data.get("convention", []):
        subs = {sp.Symbol(k, real=True): sp.sympify(v, locals={k: sp.Symbol(k, real=True)
                                                               for k in conv["substitute"]})
                for k, v in conv["substitute"].items()}
        conventions.append({**conv, "subs": subs})
    errata = data.get("erratum", [])
    for err in errata:
        if err["class"] not in CLASSES:
            raise ValueError(f"erratum {err.get('id')}: class {err['class']!r} not in {CLASSES}")
        err.setdefault("equations", [err.get("equation")])
        err["matched"] = []
        err["terms_hit"] = set()
    return conventions, errata, data.get("reading", [])


def _matching_term(err, diff, G):
    """The entry of ``err`` that explains ``diff`` (a listed term, or
    "has ..."), or None."""
    if diff.equation not in err["equations"]:
        return None
    for term in err.get("terms", []):
        if _same_term(term, diff.term, G):
            return term
    has = err.get("has")
    label, _, body = diff.term.rpartition("] ")
    if has and not any(kind in label for kind in _KINDS) and not body.startswith("["):
        names = {part.split("**")[0] for part in body.split("*") if part}
        if all(h_ in names for h_ in has.split()):
            return f"has {has}"
    return None


_KINDS = ("[dim", "[units", "[rad", "[value", "[phase", "[omega", "[absent", "[present",
          "[symmetry")
"""Labels of differences that are not monomials."""


def _same_term(a_, b_, G):
    """Two term keys are the same: equal text, or the same label and the
    same monomial."""
    if a_ == b_:
        return True
    pa, _, ra = a_.rpartition("] ")
    pb, _, rb = b_.rpartition("] ")
    if pa != pb or any(kind in pa for kind in _KINDS):
        return False
    ma = parse_monomial(ra, G)
    return ma is not None and ma == parse_monomial(rb, G)


def _all_generators():
    G = gens(paper.gamma, paper.delta, linearise.r, h, paper.I_psi) + B_GENS + [N0, R0, d]
    return list(dict.fromkeys(G))


def explain(differences, errata):
    """Attach to every difference the first erratum that explains it; return
    the unexplained ones.  Each erratum records the terms it matched."""
    G = _all_generators()
    for diff in differences:
        for err in errata:
            term = _matching_term(err, diff, G)
            if term is not None:
                diff.explained_by = err
                err["matched"].append(diff)
                err["terms_hit"].add(term)
                break
    return [d_ for d_ in differences if d_.explained_by is None]


def stale_errata(errata):
    """Errata that explain nothing, and listed terms that match no difference."""
    out = []
    for err in errata:
        if not err["matched"]:
            out.append(f"{err['id']}: matches no difference")
            continue
        for term in err.get("terms", []):
            if term not in err["terms_hit"]:
                out.append(f"{err['id']}: term {term!r} matches no difference")
        if err.get("has") and f"has {err['has']}" not in err["terms_hit"]:
            out.append(f"{err['id']}: 'has {err['has']}' matches no difference")
    return out


def check_readings(readings):
    """Each glyph reading must be visible in the transcription: the symbol it
    is read as occurs in that equation."""
    problems = []
    for rd in readings:
        key = rd["equation"]
        if key in paper.EQUATIONS:
            expr = paper.EQUATIONS[key].expr
        elif key.startswith("29:"):
            expr = paper.EQ29[key[3:]].expr
        else:
            problems.append(f"reading {rd['printed']!r}: no equation {key}")
            continue
        names = {str(s_) for s_ in plain(expr).free_symbols}
        if not all(n_ in names for n_ in rd["read_as"].split()):
            problems.append(f"reading {rd['printed']!r} -> {rd['read_as']!r} not visible in Eq. {key}")
    return problems


# -- dropped terms of [B] ---------------------------------------------------------------
def dropped_terms(D):
    from wheelshimmy import Parameters
    red = D["reduced"]
    par = Parameters.paper()
    values = {s_: getattr(par, s_.name) for s_ in (red.B_undropped.free_symbols | red.B.free_symbols)
              if hasattr(par, s_.name)}
    values[N] = par.N0
    rows = []
    for name, switch in linearise.DROPPED.items():
        part = red.B_undropped - red.B_undropped.subs(switch, 0)
        for i in range(4):
            for j in range(4):
                if part[i, j] == 0:
                    continue
                size = float(part[i, j].xreplace(values))
                total = float(red.B_undropped[i, j].xreplace(values))
                kept = float(red.B[i, j].xreplace(values))
                shown = sp.cancel(part[i, j] * red.I_psi) / paper.I_psi if i == 3 else part[i, j]
                rows.append((name, f"B{i + 1}{j + 1}", tidy(shown), size, kept, total))
    return rows


# -- the whole audit ---------------------------------------------------------------
@dataclass
class Result:
    comparisons: list
    table_rows: list
    mu1_zero: float
    dropped: list
    differences: list
    unexplained: list
    stale: list
    errata: list
    readings: list
    reading_problems: list
    conventions: list
    convention_effect: dict
    derived_dimension_problems: list
    mirror: bool
    beyond: list = field(default_factory=list)

    @property
    def beyond_dimension_problems(self):
        return [(b_.option, b_.quantity) for b_ in self.beyond if not b_.consistent]

    @property
    def clean(self):
        return not (self.unexplained or self.stale or self.reading_problems
                    or self.derived_dimension_problems or not self.mirror
                    or self.beyond_dimension_problems)

    def problems(self):
        """One line per reason the audit fails."""
        out = [f"unexplained difference: Eq. {d_.equation}: {d_.term} (derived {d_.derived}; "
               f"printed {d_.printed})" for d_ in self.unexplained]
        out += [f"stale erratum: {s_}" for s_ in self.stale]
        out += [f"reading: {p_}" for p_ in self.reading_problems]
        out += [f"derived term with a wrong dimension: Eq. {k}: {m}"
                for k, m in self.derived_dimension_problems]
        if not self.mirror:
            out.append("the derived equations break the mirror symmetry")
        out += [f"beyond the paper: {o_}: {q_} has no consistent dimension"
                for o_, q_ in self.beyond_dimension_problems]
        return out


def run(errata_path=ERRATA, only=None):
    """Compare, explain, and check the errata.  ``only``: restrict to some
    equation keys (the errata of other equations are then not checked for
    staleness)."""
    D = derived_forms()
    conventions, errata, readings = load_errata(errata_path)
    comps = comparisons(conventions, only=only)
    keys = {c_.key for c_ in comps}
    table_rows, table_diffs, zero = table_checks()
    if only is not None:
        table_diffs = [d_ for d_ in table_diffs if d_.equation in only]
        errata = [e_ for e_ in errata if any(k in keys or k in only for k in e_["equations"])]
        conventions_checked = [c_ for c_ in conventions if any(k in keys for k in c_["equations"])]
    else:
        conventions_checked = conventions
    differences = [x_ for c_ in comps for x_ in c_.differences] + table_diffs
    unexplained = explain(differences, errata)
    compared = keys | ({"Table 1", "Table 2"} if only is None else set(only))
    stale = stale_errata([e_ for e_ in errata if set(e_["equations"]) <= compared])
    effect = {}
    for conv in conventions_checked:        # each convention must matter
        others = [c_ for c_ in conventions if c_ is not conv]
        without = comparisons(others, only=[k for k in conv["equations"] if only is None or k in only])
        n_without = sum(len(c_.differences) for c_ in without)
        n_with = sum(len(c_.differences) for c_ in comps if c_.key in conv["equations"])
        effect[conv["id"]] = (n_with, n_without)
        if n_without <= n_with:
            stale.append(f"convention {conv['id']}: removing it does not add differences")
    derived_dim = [(c_.key, m) for c_ in comps for m in c_.derived_dimension_problems]
    return Result(comps, table_rows, zero, dropped_terms(D) if only is None else [], differences,
                  unexplained, stale, errata, readings, check_readings(readings), conventions,
                  effect, derived_dim, D["mirror"], beyond_the_paper(D) if only is None else [])


# -- the report ---------------------------------------------------------------------
ORDER = ["1", "2", "4", "5", "6", "7", "8", "9", "10", "11", "12", "13", "14", "U1", "det",
         "18", "19", "20", "22", "24", "25", "29"]


def _md(text):
    """Text for a Markdown table cell."""
    return str(text).replace("|", "\\|")


def _cell(text):
    text = str(text).replace("|", "\\|")
    return f"`{text}`" if text and text not in ("-", "") else text


def _status(comp):
    if not comp.differences:
        return "match"
    if all(d_.explained_by is not None for d_ in comp.differences):
        return "differences explained"
    return "**UNEXPLAINED**"


def _classes(diffs):
    counts = {}
    for d_ in diffs:
        if d_.explained_by is not None:
            err = d_.explained_by
            counts[err["class"]] = counts.get(err["class"], 0) + 1
    return ", ".join(f"{k} {v}" for k, v in sorted(counts.items()))


def _err_ref(diff):
    if diff is None:
        return "="
    if diff.explained_by is None:
        return "**unexplained**"
    return f"{diff.explained_by['class']}: {diff.explained_by['id']}"


def render(result):
    comps = sorted(result.comparisons, key=lambda c_: ORDER.index(c_.key) if c_.key in ORDER else 99)
    L = []
    add = L.append
    add("# Audit: the derived equations against the paper's printed ones")
    add("")
    add("Generated by `make audit` (`python -m derivation.audit`) from `derivation/paper.py` "
        "(the printed equations, transcribed as printed), `derivation/errata.toml` and the "
        "derivation (`model.py`, `linearise.py`). Do not edit.")
    add("")
    status = "CLEAN: every difference is explained, no erratum is stale." if result.clean else \
        "**FAILED**: " + "; ".join(result.problems())
    add(f"**Status:** {status}")
    add("")
    add("## How to read this")
    add("")
    add("- Every equation is compared in residual form (LHS - RHS), normalised as stated per "
        "equation (an overall factor, or for Eq. 14 a combination of rows).")
    add("- Both sides are brought to the same variables: the printed intermediate definitions "
        "(I_psi, B1, B2, A1, A2, A3, F_Z, I_theta, tau, gamma of Eq. 9) are substituted; the "
        "derived equations are written in the axle height r (Eq. 6) instead of the sprung-mass "
        "height h, with the road height under the contact point as `p` and its slope dp/dx as "
        "`p_x`, at the instant t = 0 (the speed V0 + a t reads V0).")
    add("- Terms are monomials in the accelerations, the rates Delta', psi_t', the loads N, "
        "F_t, M_t, the braking force F_x, the acceleration a, the states, the irregularities "
        "beta, e1, e2, e3, the road p, p_x, and sin/cos(theta) reduced modulo "
        "sin^2 + cos^2 = 1 (sin(theta) to the first power). `_dot`/`_ddot` are time derivatives.")
    add("- Coefficients are compared numerically at two random parameter points (relative "
        "tolerance 1e-9) and shown symbolically.")
    add("- Lateral order: the degree in psi, psi', psi'', beta, Delta, Delta', psi_t, psi_t', "
        "F_t, M_t (odd under the mirror z -> -z). The psi equation and the tire relations are "
        "compared to first order, the eta and theta equations to zeroth; their first-order parts "
        "vanish by the mirror symmetry (`linearise.mirror_symmetry_holds()`: "
        f"{'holds' if result.mirror else 'FAILS'}), so a printed first-order term there is a "
        "difference; printed second-order terms are checked against the derived second-order part.")
    add("- Dimensions: in, lb, s, with the radian dimensionless in the equation checks (it is "
        "shown where Table 2's units carry it). Every printed additive term must have the "
        "equation's dimension and every printed sum must be homogeneous.")
    add("- Every difference must match an entry of `errata.toml` (class: transcription, "
        "dimension, neglected, sign, convention); the audit fails on an unexplained difference "
        "and on a stale erratum (one that no longer matches anything).")
    add("")
    add("## Summary")
    add("")
    add("| Eq. | what | status | terms matching | differences | errata classes |")
    add("|---|---|---|---|---|---|")
    for c_ in comps:
        add(f"| {c_.key} | {c_.title} | {_status(c_)} | {c_.matched} | {len(c_.differences)} | "
            f"{_classes(c_.differences)} |")
    tables = [d_ for d_ in result.differences if d_.equation.startswith("Table")]
    add(f"| Tables 1, 2 | units and values | "
        f"{'match' if not tables else ('differences explained' if all(d_.explained_by for d_ in tables) else '**UNEXPLAINED**')}"
        f" | {len(result.table_rows) - len(tables)} | {len(tables)} | {_classes(tables)} |")
    add("")
    add("## Conventions of the print")
    add("")
    add("Substitutions applied to the derived side before comparing (`[[convention]]` in "
        "errata.toml); each must reduce the number of differences.")
    add("")
    add("| id | substitution | equations | differences with / without | reason |")
    add("|---|---|---|---|---|")
    for conv in result.conventions:
        with_, without = result.convention_effect.get(conv["id"], ("-", "-"))
        subs = ", ".join(f"{k} -> {v}" for k, v in conv["substitute"].items())
        add(f"| {conv['id']} | `{subs}` | {', '.join(conv['equations'])} | {with_} / {without} | "
            f"{_md(conv['reason'])} |")
    add("")
    add("## Glyph readings of the transcription")
    add("")
    add("| Eq. | printed | read as | reason |")
    add("|---|---|---|---|")
    for rd in result.readings:
        add(f"| {rd['equation']} | `{rd['printed']}` | `{rd['read_as']}` | {_md(rd['reason'])} |")
    add("")
    add("## Errata")
    add("")
    add("| id | Eq. | class | differences explained | reason |")
    add("|---|---|---|---|---|")
    for err in result.errata:
        add(f"| {err['id']} | {', '.join(err['equations'])} | {err['class']} | "
            f"{len(err['matched'])} | {_md(err['reason'])} |")
    add("")
    for c_ in comps:
        _render_comparison(add, c_)
    _render_dropped(add, result)
    _render_tables(add, result)
    _render_symbol_dimensions(add)
    _render_beyond(add, result)
    add("## Derivation self-checks")
    add("")
    add(f"- mirror symmetry (odd psi equation and tire relations, even eta and theta "
        f"equations): {'holds' if result.mirror else 'FAILS'}")
    bad = result.derived_dimension_problems
    add(f"- every derived term has its equation's dimension: "
        f"{'yes' if not bad else 'NO: ' + ', '.join(f'{k}: {m}' for k, m in bad)}")
    add("")
    return "\n".join(L) + "\n"


def _render_comparison(add, c_):
    add(f"## Eq. {c_.key}: {c_.title}")
    add("")
    add(f"Printed: `{c_.printed_line}`")
    add("")
    add(f"Normalisation: {c_.normalisation}.")
    add("")
    if c_.derived_text or c_.printed_text:
        names = list(dict.fromkeys([n_ for n_, _ in c_.derived_text] + [n_ for n_, _ in c_.printed_text]))
        dd, pp = dict(c_.derived_text), dict(c_.printed_text)
        add("| quantity | derived | printed |")
        add("|---|---|---|")
        for n_ in names:
            add(f"| {n_} | {_cell(dd.get(n_, ''))} | {_cell(pp.get(n_, ''))} |")
        add("")
    if c_.rows:
        add("Term by term (`=`: same coefficient):")
        add("")
        add("| term | derived | printed | status |")
        add("|---|---|---|---|")
        for term, dtext, ptext, diff, note in c_.rows:
            extra = f" ({note})" if note else ""
            add(f"| {_cell(term)}{extra} | {_cell(dtext)} | {_cell(ptext)} | {_err_ref(diff)} |")
        add("")
    others = [d_ for d_ in c_.differences if not any(d_ is r_[3] for r_ in c_.rows)]
    if others:
        add("Other differences:")
        add("")
        add("| difference | expected | printed | status |")
        add("|---|---|---|---|")
        for d_ in others:
            add(f"| {_cell(d_.term)} | {_cell(d_.derived)} | {_cell(d_.printed)} | {_err_ref(d_)} |")
        add("")
    explained = {}
    for d_ in c_.differences:
        if d_.explained_by is not None:
            explained.setdefault(d_.explained_by["id"], d_.explained_by)
    if explained:
        add("Errata:")
        add("")
        for eid, err in explained.items():
            add(f"- **{eid}** ({err['class']}): {err['reason']}")
        add("")
    for title, rows in c_.hints:
        add(f"{title[0].upper() + title[1:]}:")
        add("")
        add("| term | coefficient |")
        add("|---|---|")
        for term, coeff in rows:
            add(f"| {_cell(term)} | {_cell(coeff)} |")
        add("")
    if c_.not_compared:
        add(f"Note: {c_.not_compared}.")
        add("")
    if c_.dimensions:
        add("Printed terms and their dimensions (rad = 1):")
        add("")
        add("| printed term | dimension | consistent |")
        add("|---|---|---|")
        for term, d_, ok in c_.dimensions:
            add(f"| {_cell(term)} | {d_} | {'yes' if ok else '**no**'} |")
        add("")


def _render_dropped(add, result):
    add("## [B] of Eq. 24: the terms the paper drops")
    add("")
    add("\"Several small linear terms were also neglected in Equation 21 in order to obtain "
        "Equation 24\" (footnote to Eq. 24). The derivation keeps them in "
        "`reduced().B_undropped` and removes the ones named in `linearise.DROPPED` from [B]. "
        "Sizes at the paper's parameters (`Parameters.paper()`: V0 = 1000 in/s, T = 4 in, "
        "N = N0 = 3100 lb):")
    add("")
    add("| dropped term | entry | derived term | size | entry without it | entry with it |")
    add("|---|---|---|---|---|---|")
    for name, entry, term, size, kept, total in result.dropped:
        add(f"| {name} | {entry} | {_cell(term)} | {size:.4g} | {kept:.4g} | {total:.4g} |")
    add("")


# -- beyond the paper ---------------------------------------------------------------
@dataclass(frozen=True)
class Beyond:
    """One equation of a model option the paper does not have."""
    option: str        # "common" or "option = value"
    quantity: str      # what the equation gives
    equation: str      # its text
    dimension: str     # the dimension of its terms
    consistent: bool   # every term has that dimension


Y_DIMENSIONS = (dim.IN, dim.RAD, dim.RAD, dim.RAD / dim.S)
"""Dimensions of the states of [B] (Delta, psi_t, psi, psi')."""


def _beyond(option, quantity, lhs, rhs, lhs_dim=None):
    """``lhs = rhs``, its dimension from ``lhs`` (or ``lhs_dim`` for a name
    that has none) and whether every term of ``rhs`` has it (Max(a, 0) has
    the dimension of a, Max(a, b) that of a and b, which must agree)."""
    d_lhs, p_lhs = (lhs_dim, []) if lhs_dim is not None else dim.dimension(plain(lhs))
    maxima = [e for e in sp.preorder_traversal(rhs) if isinstance(e, sp.Max)]
    same_args = all(len({str(dim.dimension(plain(a_))[0]) for a_ in m_.args if a_ != 0}) == 1
                    for m_ in maxima)
    checked = rhs.replace(lambda e: isinstance(e, sp.Max),
                          lambda e: [a_ for a_ in e.args if a_ != 0][0])
    d_rhs, p_rhs = (d_lhs, []) if checked == 0 else dim.dimension(plain(checked))
    ok = (d_lhs is not None and d_rhs is not None and d_lhs.same(d_rhs) and not (p_lhs or p_rhs)
          and same_args)
    text = f"{show(lhs)} = {show(rhs)}"
    return Beyond(option, quantity, text, str(d_lhs) if d_lhs is not None else "?", ok)


def beyond_the_paper(D):
    """The equations of each option beyond the paper, from the derivation:
    the steering stiffness K_psi (every variant) in Eq. 12 and [B] of Eq. 24,
    and the laws of each non-paper option value of ``variants.OPTIONS``."""
    rows = []
    psi_torque = sp.expand(D["rows"][0] - D["rows_beyond"][0])   # residual: LHS - RHS
    rows.append(_beyond("common", "steering stiffness torque in Eq. 12 (RHS)",
                        sp.Symbol("M_K_psi"), psi_torque, dim.LB * dim.IN))
    red, red_paper = D["reduced_beyond"], D["reduced"]
    I_psi = sp.Symbol("I_psi")
    for i, j in ((i, j) for i in range(4) for j in range(4)):
        extra = sp.cancel(red.B[i, j] - red_paper.B[i, j])
        if extra != 0:
            rows.append(_beyond("common", f"[B{i + 1}{j + 1}] of Eq. 24, the K_psi part",
                                sp.Symbol(f"B{i + 1}{j + 1}_K_psi"),
                                sp.cancel(extra * red.I_psi) / I_psi,
                                Y_DIMENSIONS[i] / dim.S / Y_DIMENSIONS[j]))
    rows += _beyond_unilateral()
    rows += _beyond_friction()
    rows += _beyond_rolling(red_paper, I_psi)
    return rows


def _beyond_unilateral():
    """contact = unilateral: the normal load, the light-load law below N_min
    (``model.light_load_tire_loads`` with the linear tire, its branch
    0 < N < N_min, in the tire symbols of Eqs. 7-11 standing for Eq. 22 at
    N_min and the no-slip rate Delta'_0 of Eq. 18 as ``Delta_dot_0``) and the
    airborne law; checked here: at N = N_min the light branch is the paper's
    law at N_min, and as N -> 0 it tends to the airborne law."""
    from .symbols import N_min
    option = "contact = unilateral"
    Delta_0 = sp.Symbol("Delta_dot_0")
    eq_sym = dataclasses.replace(model.equations(), Delta_dot=Delta_0, gamma=paper.gamma,
                                 delta=paper.delta)
    original = model.tire_constants
    model.tire_constants = lambda load, speed: dict(TIRE_SYMBOLS)
    try:
        loads, Delta_dot, psi_t_dot, load_c, fade = model.light_load_tire_loads(
            eq_sym, model.linear_tire_law, "light")
        heavy, heavy_Delta_dot, heavy_psi_t_dot = model.linear_tire_law(eq_sym, N_min)
        Delta_air, psi_t_air = model.airborne_tire_rates(eq_sym)
    finally:
        model.tire_constants = original
    in_N = {K_T: N / paper.delta}

    def light(expr):        # the phase light's law, in N
        assert not expr.has(sp.Piecewise)
        return sp.simplify(sp.sympify(expr).subs(in_N))

    s_ = light(fade)
    F_light, M_light, Delta_light, psi_t_light = (light(e) for e in (
        loads[F_t], loads[M_t], Delta_dot, psi_t_dot))
    v_s = (1 - s_) * (paper.K1 * paper.Delta + paper.C_L * Delta_0) / paper.C_L
    assert sp.simplify(Delta_0 - Delta_light - v_s) == 0
    K1, C_L, C, C1, C2 = paper.K1, paper.C_L, paper.C, paper.C1, paper.C2
    assert sp.simplify(s_ - N / N_min) == 0 and light(load_c) == N_min
    assert sp.simplify(F_light - s_ * (K1 * paper.Delta + C_L * Delta_0)) == 0
    assert sp.simplify(Delta_light - (F_light - K1 * paper.Delta) / C_L) == 0
    assert sp.simplify(psi_t_light - (C * F_light - paper.psi_t + C2 * paper.gamma) / C1) == 0
    at_threshold = {N: N_min}
    assert all(sp.simplify(a_.subs(at_threshold) - b_) == 0 for a_, b_ in (
        (F_light, heavy[F_t]), (M_light, heavy[M_t]), (Delta_light, heavy_Delta_dot),
        (psi_t_light, heavy_psi_t_dot)))
    lift_off = {N: 0}
    assert F_light.subs(lift_off) == 0 and M_light.subs(lift_off) == 0
    assert sp.simplify(Delta_light.subs(lift_off) - Delta_air) == 0
    assert sp.simplify(psi_t_light.subs(lift_off) - psi_t_air) == 0
    below = "phase light (0 < N <= N_min), Eq. 22 at N_min"
    rows = [
        _beyond(option, "normal load (Eq. 4 with contact loss)", N, K_T * sp.Max(paper.delta, 0)),
        _beyond(option, "load at which Eq. 22 is taken in contact (the paper's in the phase "
                "contact, N > N_min)", sp.Symbol("N_c"), sp.Max(N, N_min)),
        _beyond(option, "fade of the transmitted loads (1 at N >= N_min)", sp.Symbol("s"),
                s_, dim.ONE),
        _beyond(option, f"{below}: cornering force (s times Eq. 11 with the no-slip "
                "Delta'_0 of Eq. 18)", F_t, F_light),
        _beyond(option, f"{below}: aligning torque (s times Eq. 8)", M_t, M_light),
        _beyond(option, f"{below}: sliding velocity of the patch, relaxing Eq. 10",
                sp.Symbol("v_s"), v_s, dim.IN / dim.S),
        _beyond(option, f"{below}: patch deflection rate (Eq. 11 carries the faded F_t)",
                sp.Symbol("Delta_dot"), (F_t - K1 * paper.Delta) / C_L),
        _beyond(option, f"{below}: slip-angle rate (Eq. 7 with the faded F_t)",
                sp.Symbol("psi_t_dot"), (C * F_t - paper.psi_t + C2 * paper.gamma) / C1),
        _beyond(option, "phase airborne (delta <= 0): cornering force", F_t, sp.S.Zero),
        _beyond(option, "airborne: aligning torque", M_t, sp.S.Zero),
        _beyond(option, "airborne: patch deflection rate (Eq. 11 with F_t = 0, Eq. 22 at "
                "N_min; the light-load rate at N -> 0)", sp.Symbol("Delta_dot"), Delta_air),
        _beyond(option, "airborne: slip-angle rate (Eq. 7 with F_t = 0, Eq. 22 at N_min; the "
                "light-load rate at N -> 0)", sp.Symbol("psi_t_dot"), psi_t_air),
        _beyond(option, "phase event delta: lift-off (downward) and touchdown (upward) zero",
                sp.Symbol("event_delta"), paper.delta, dim.IN),
        _beyond(option, "phase event load: the phase light begins (downward zero) and ends "
                "(upward)", sp.Symbol("event_load"), K_T * paper.delta - N_min, dim.LB),
    ]
    spec = variants.ModelSpec(contact="unilateral")
    assert list(model.full_model(spec).events) == ["delta", "load"]
    assert model.phases(spec) == {"contact": (1, 1), "light": (1, -1), "airborne": (-1, 0)}
    return rows


def _beyond_friction():
    """lateral_force = friction: the limited force and torque and the sliding
    patch, in the tire symbols of Eqs. 7-11 and the no-slip rate Delta'_0
    (Eq. 18) as ``Delta_dot_0``."""
    from .symbols import mu
    option = "lateral_force = friction"
    Delta_0 = sp.Symbol("Delta_dot_0")
    eq_sym = dataclasses.replace(model.equations(), Delta_dot=Delta_0, gamma=paper.gamma,
                                 delta=paper.delta)
    original = model.tire_constants
    model.tire_constants = lambda load, speed: dict(TIRE_SYMBOLS)
    try:
        loads, Delta_dot, psi_t_dot = model.friction_limited_tire_loads(eq_sym)
    finally:
        model.tire_constants = original
    in_N = {K_T: N / paper.delta}
    F_lin = paper.K1 * paper.Delta + paper.C_L * Delta_0
    v_s = sp.simplify(Delta_0 - Delta_dot).subs(in_N)
    r_ = F_lin / (mu * N)
    assert sp.simplify(sp.expand(v_s - mu * N / paper.C_L * (r_ - sp.tanh(r_)))) == 0
    return [
        _beyond(option, "cornering force, limited (F_lin: Eq. 11 with the no-slip Delta'_0 of "
                "Eq. 18)", F_t, loads[F_t].subs(in_N)),
        _beyond(option, "sliding velocity of the patch, relaxing Eq. 10",
                sp.Symbol("v_s"), v_s, dim.IN / dim.S),
        _beyond(option, "patch deflection rate (Eq. 11 carries the limited F_t)",
                sp.Symbol("Delta_dot"), sp.simplify(Delta_dot.subs(in_N))),
        _beyond(option, "slip-angle rate (Eq. 7 with the limited F_t)", sp.Symbol("psi_t_dot"),
                psi_t_dot.subs(in_N)),
        _beyond(option, "aligning torque, limited (|M_t| < mu N mu1 C)", M_t,
                loads[M_t].subs(in_N)),
    ]


def _beyond_rolling(red_paper, I_psi):
    """spin = rolling: the slip law, the loads it adds, and its [B]."""
    from .symbols import C_kappa, M_b, f_r, u_eta, u_psi
    option = "spin = rolling"
    geo = model.geometry()
    upright = {psi: 0, beta: 0, e3: 0, delta_p: 0, a: 0, u_psi: 0, u_eta: 0, paper.Delta: 0}
    kappa = sp.simplify(model.longitudinal_slip(geo).subs(upright).subs(t, 0))
    rows = [
        _beyond(option, "longitudinal force at the contact point (replaces the prescribed F_x)",
                F_x, -C_kappa * sp.Symbol("kappa")),
        _beyond(option, "slip ratio kappa, upright wheel (> 0 braking)", sp.Symbol("kappa"),
                kappa, dim.ONE),
        _beyond(option, "rolling-resistance torque on the wheel (N acts f_r rho ahead of CP), "
                "opposing the spin", sp.Symbol("M_rr"), f_r * N * (R0 - paper.delta),
                dim.LB * dim.IN),
        _beyond(option, "brake torque on the wheel about the axle (reaction -M_b on the fork)",
                sp.Symbol("M_wheel"), M_b, dim.LB * dim.IN),
        _beyond(option, "[B] of Eq. 24: F_x of steady rolling (spin balance; r = R0 - N0/K_T)",
                F_x, linearise.ROLLING_STEADY_F_x),
    ]
    red = linearise.reduced(variants.ModelSpec(spin="rolling"))
    with_force = red_paper.B.subs(F_x, linearise.ROLLING_STEADY_F_x.subs(linearise.r, R0 - N0 / K_T))
    for i, j in ((i, j) for i in range(4) for j in range(4)):
        extra = sp.cancel(red.B[i, j].subs(BEYOND_PAPER) - with_force[i, j])
        if extra != 0:
            rows.append(_beyond(option, f"[B{i + 1}{j + 1}] of Eq. 24, the rolling-resistance "
                                "torque's part", sp.Symbol(f"B{i + 1}{j + 1}_rr"),
                                sp.factor_terms(sp.cancel(extra * red.I_psi)) / I_psi,
                                Y_DIMENSIONS[i] / dim.S / Y_DIMENSIONS[j]))
    rows.append(Beyond(option, "[B] of Eq. 24 leaves out", linearise.ROLLING_SPIN_SHIFT, "-", True))
    return rows


def _render_beyond(add, result):
    add("## Beyond the paper")
    add("")
    add("Terms and laws of the model that the paper does not have (issue 12), from the "
        "derivation. The comparisons above are made with them switched off (K_psi = 0, the "
        "paper's options). Variants: " + "; ".join(s_.describe() for s_ in variants.REGISTERED)
        + ".")
    add("")
    add("| option | quantity | equation | dimension | consistent |")
    add("|---|---|---|---|---|")
    for b_ in result.beyond:
        add(f"| {b_.option} | {b_.quantity} | {_cell(b_.equation)} | {b_.dimension} | "
            f"{'yes' if b_.consistent else 'NO'} |")
    add("")


def _render_tables(add, result):
    add("## Tables 1 and 2: units and values")
    add("")
    add("The units each constant needs: Table 1 from the equations of motion; Table 2 from "
        "Eqs. 7, 8, 11 (psi_t and gamma in rad) and Eq. 22 (a load coefficient is the constant's "
        "unit per lb, a speed coefficient per in/s).")
    add("")
    add("| table | name | printed value | printed units | needed units | consistent (rad = 1) | "
        "consistent (with rad) | value used |")
    add("|---|---|---|---|---|---|---|---|")
    for table, name, value, units, need, ok1, ok_rad, used, same in result.table_rows:
        used_text = f"{used:.6g}" + ("" if same else " (differs)")
        add(f"| {table} | {name} | {value:g} | `{units}` | {need} | {'yes' if ok1 else '**no**'} | "
            f"{'yes' if ok_rad else 'no'} | {used_text} |")
    add("")
    add(f"With Table 2 as printed (mu1f = {paper.TABLE2['mu1f'][0]} in lb/rad, mu1v = "
        f"{paper.TABLE2['mu1v'][0]} in/rad), mu1 = mu1f + mu1v (N - 3100) is negative for "
        f"N < {result.mu1_zero:.1f} lb.")
    add("")
    diffs = [d_ for d_ in result.differences if d_.equation.startswith("Table")]
    if diffs:
        add("| difference | needed / used | printed | status |")
        add("|---|---|---|---|")
        for d_ in diffs:
            add(f"| {d_.equation} {_cell(d_.term)} | {_cell(d_.derived)} | {_cell(d_.printed)} | "
                f"{_err_ref(d_)} |")
        add("")


def _render_symbol_dimensions(add):
    add("## Dimensions of the symbols")
    add("")
    add("Base units in, lb, s; the radian is dimensionless in the equation checks (first "
        "column) and shown where it belongs (second column). A name ending in `_dot`/`_ddot` "
        "has its base symbol's dimension per s/s^2.")
    add("")
    add("| symbol | dimension (rad = 1) | with rad |")
    add("|---|---|---|")
    for name in sorted(dim.SYMBOL_DIMENSIONS, key=str.lower):
        if name == "lb_unit":
            continue
        d_ = dim.SYMBOL_DIMENSIONS[name]
        add(f"| {name} | {d_.without_rad()} | {d_} |")
    add("")


def write_report(text, path=REPORT):
    """Write atomically (a temporary file in the same folder, then rename)."""
    fd, tmp = tempfile.mkstemp(dir=path.parent, prefix=".AUDIT.", suffix=".md")
    try:
        with os.fdopen(fd, "w", encoding="utf-8") as fh:
            fh.write(text)
        umask = os.umask(0)
        os.umask(umask)
        os.chmod(tmp, 0o666 & ~umask)
        os.replace(tmp, path)
    except BaseException:
        if os.path.exists(tmp):
            os.unlink(tmp)
        raise


def main(argv=None):
    started = time.perf_counter()
    result = run()
    write_report(render(result))
    n_expl = sum(1 for d_ in result.differences if d_.explained_by is not None)
    print(f"audit: {len(result.comparisons)} equations, {n_expl} differences explained by "
          f"{len(result.errata)} errata; wrote {REPORT.relative_to(HERE.parent)} "
          f"in {time.perf_counter() - started:.1f} s")
    for line in result.problems():
        print(line, file=sys.stderr)
    return 0 if result.clean else 1


if __name__ == "__main__":
    sys.exit(main())
