"""The validity domain of the model: N > 0 and the tire constants of Eq. 22 > 0.

The model holds while the tire stays on the road (normal load N > 0, lb)
and the load- and speed-dependent tire constants of Eq. 22 keep their
physical sign (design.md, "Validity domain"):

====  ==========  ===============================================================
name  units       role
====  ==========  ===============================================================
C     rad/lb      lateral compliance of the contact-point tire theory (Eq. 20)
C1    s/rad       relaxation coefficient: Eq. 20 divides by it (B21..B24, Eq. 24)
K1    lb/in       lateral stiffness of the contact patch (Eq. 19)
C_L   lb s/in     lateral damping of the contact patch (Eqs. 11, 19)
mu1   in lb/rad   aligning-torque stiffness, M_t = mu1 psi_t (Eq. 8)
====  ==========  ===============================================================

Eq. 22 makes C, K1, C_L and mu1 linear in N, ``X = X_f + X_v (N - N_ref)``,
and C1 bilinear in N and V, ``C1 = C1f + C1v dN + (C1fv + C1vv dN) V``, so
each constant is positive on an open interval of N at a given speed (and C1
on an interval of V at a given load): `load_interval`, `speed_interval`.
For Table 2 (``Parameters.paper``): C > 0 above 864 lb, K1 below 18119 lb,
C_L above N = 0, mu1 above 2366 lb, and C1 at 1000 in/s above 2153 lb; for a
5000 lb gear C1 < 0 below 47.1 in/s.  mu1 <= 0 (Table 2 as printed below
3099.3 lb) is an aligning torque that turns the wheel away from the slip.

Because the constants are linear in N, their minimum over a load cycle
N_min <= N <= N_max is at one of its ends, so `check_load_cycle` is exact,
not sampled.

What lives here:

* `CHECKED_CONSTANTS`: the table above (name -> `TireConstantInfo`);
* `load_interval`, `speed_interval`, `domain_loads`: where Eq. 22 keeps
  the constants (and N) positive;
* `check_operating_point`: the check `Parameters` runs at (N0, V0), and
  for contact = unilateral `check_light_load` (Eq. 22 at N_min);
* `check_load_cycle`, `check_shimmy_cycle`: the check of a load cycle
  (Eqs. 24, 30, the rolling orbit, the steady loads of Eqs. 28-30), with
  `LoadRangeError`; mu1 crossing zero inside the cycle, which the Floquet
  layer allows (it leaves Eq. 24 regular), is reported (`LoadCycle.mu1_zero`);
* `Status`: the per-point status codes of the sweeps.

Every message is one line naming the quantity, its value (as a number), where,
and the range of load and speed over which Eq. 22 keeps it valid.
"""
from __future__ import annotations

import math
from dataclasses import dataclass
from enum import IntEnum

import numpy as np

from .params import ParameterError


@dataclass(frozen=True)
class TireConstantInfo:
    """A checked tire constant of Eq. 22: units, role, and the `Parameters`
    fields of its load law ``X = base + slope (N - N_ref)`` (C1 also has the
    speed terms ``(C1fv + C1vv dN) V``)."""

    units: str
    role: str
    base: str
    slope: str


CHECKED_CONSTANTS: dict[str, TireConstantInfo] = {
    "C": TireConstantInfo("rad/lb", "lateral compliance (Eq. 20)", "C_f", "C_v"),
    "C1": TireConstantInfo("s/rad", "relaxation coefficient (Eq. 20 divides by it)", "C1f", "C1v"),
    "K1": TireConstantInfo("lb/in", "lateral patch stiffness (Eq. 19)", "K1f", "K1v"),
    "C_L": TireConstantInfo("lb s/in", "lateral patch damping (Eqs. 11, 19)", "CLf", "CLv"),
    "mu1": TireConstantInfo("in lb/rad", "aligning-torque stiffness (Eq. 8)", "mu1f", "mu1v"),
}
"""The tire constants of Eq. 22 that must be > 0, in the order they are checked."""


class OutOfDomainError(ParameterError):
    """The model is evaluated outside its validity domain: N <= 0 or a tire
    constant of Eq. 22 <= 0.  ``quantity`` is "N" or the constant's name."""

    def __init__(self, message: str, quantity: str):
        super().__init__(message)
        self.quantity = quantity


class LoadRangeError(OutOfDomainError):
    """N(t) leaves the range where the tire law (Eq. 22) is meaningful.

    Raised, never a number returned, when over the load cycle the normal load
    or one of the tire constants C, C1, K1, C_L (and mu1, unless allowed)
    reaches zero or below (C1 = 0 makes Eq. 20 singular: B21..B24 = ... / C1).
    A ``ParameterError``, so the command line reports it as one line with
    exit status 2.
    """


class Mu1SignChange(UserWarning):
    """mu1 (Eq. 22) changes sign inside the load cycle of some points of a
    batch (allowed: Eq. 24 stays regular; the aligning torque then turns
    the wheel away from the slip over part of the cycle).  The batch APIs
    warn with this and record the load (``mu1_zero``) where they can."""


def warn_mu1_sign_change(cycle: "LoadCycle", V0) -> None:
    """Warn (`Mu1SignChange`) when mu1 changes sign at any point of a batch's
    load cycles: how many points, and the first one's load and speed."""
    import warnings

    zero = np.asarray(cycle.mu1_zero, dtype=float).ravel()
    crossed = np.isfinite(zero)
    if crossed.any():
        i = int(np.flatnonzero(crossed)[0])
        speed = float(np.broadcast_to(np.asarray(V0, dtype=float), np.shape(cycle.mu1_zero)).ravel()[i])
        warnings.warn(Mu1SignChange(
            f"mu1 (Eq. 22) changes sign inside the load cycle at {int(crossed.sum())} of "
            f"{zero.size} points (first: at N = {zero[i]:.6g} lb, V0 = {speed:.6g} in/s); "
            "allowed by Eq. 24, the aligning torque reverses over part of the cycle"),
            stacklevel=3)


class Status(IntEnum):
    """Per-point status of a sweep (the Dataset variable ``status``)."""

    OK = 0
    LIFT_OFF = 1
    TIRE_CONSTANT = 2
    NO_ORBIT = 3
    LIOUVILLE = 4
    EIGENSTRUCTURE = 5
    NOT_FINITE = 6

    @property
    def description(self) -> str:
        return _STATUS_DESCRIPTIONS[self]


_STATUS_DESCRIPTIONS = {
    Status.OK: "computed",
    Status.LIFT_OFF: "the normal load N reaches 0 (the tire leaves the road): outside the model",
    Status.TIRE_CONSTANT: "a tire constant of Eq. 22 (C, C1, K1, C_L, mu1) reaches 0: outside the model",
    Status.NO_ORBIT: "the rolling orbit was not found (shooting did not converge)",
    Status.LIOUVILLE: "the monodromy failed its Liouville check",
    Status.EIGENSTRUCTURE: "[B] (Eq. 24) has no single complex pair: no shimmy mode E_r, omega_s "
                           "(E_max is still the largest real part of its eigenvalues)",
    Status.NOT_FINITE: "the computation gave inf or NaN",
}


def status_attrs() -> dict:
    """Attributes of a ``status`` variable: CF ``flag_values``/``flag_meanings``
    and one line per code."""
    return {"long_name": "per-point status",
            "flag_values": np.array([int(s) for s in Status], dtype=np.int8),
            "flag_meanings": " ".join(s.name.lower() for s in Status),
            "description": "; ".join(f"{int(s)}: {s.description}" for s in Status)}


def status_of(error: BaseException) -> Status:
    """The `Status` of a point whose computation raised ``error`` (any
    other error than these is a rolling orbit not found: ``NO_ORBIT``)."""
    from .floquet import LiouvilleError     # they import this module
    from .linear import EigenstructureError

    if isinstance(error, OutOfDomainError):
        return Status.LIFT_OFF if error.quantity == "N" else Status.TIRE_CONSTANT
    if isinstance(error, FloatingPointError):
        return Status.NOT_FINITE
    if isinstance(error, LiouvilleError):
        return Status.LIOUVILLE
    if isinstance(error, EigenstructureError):
        return Status.EIGENSTRUCTURE
    return Status.NO_ORBIT


# -- where each constant is positive ------------------------------------------------

def _load_law(params, name: str, V):
    """(a, b) of ``X = a + b (N - N_ref)`` at speed V (in/s)."""
    info = CHECKED_CONSTANTS[name]
    a, b = getattr(params, info.base), getattr(params, info.slope)
    if name == "C1":
        a, b = a + params.C1fv * V, b + params.C1vv * V
    return a, b


def _positive_interval(a: float, b: float, pivot: float, floor: float = 0.0) -> tuple[float, float]:
    """The open interval of x > floor where a + b (x - pivot) > 0;
    (nan, nan) when it is empty."""
    if b > 0:
        low, high = max(floor, pivot - a / b), math.inf
    elif b < 0:
        low, high = floor, pivot - a / b
    else:
        low, high = (floor, math.inf) if a > 0 else (math.nan, math.nan)
    return (low, high) if low < high else (math.nan, math.nan)


def load_interval(params, name: str, V: float | None = None) -> tuple[float, float]:
    """The open load interval (N_lo, N_hi) (lb, N_lo >= 0, N_hi may be inf)
    in which the tire constant ``name`` of Eq. 22 is > 0 at speed V (in/s,
    default ``params.V0``); (nan, nan) if there is none."""
    V = params.V0 if V is None else float(V)
    return _positive_interval(*_load_law(params, name, V), params.N_ref)


def domain_loads(params, V: float | None = None, *, allow_mu1: bool = False):
    """The open load interval (lb) of the validity domain at speed V (in/s,
    default ``params.V0``): N > 0 and every checked constant > 0 (mu1 left
    out with ``allow_mu1``), as ``(N_lo, N_hi, lo_name, hi_name)`` with the
    quantity that sets each end ("N" for N = 0, None for no upper end) --
    the thresholds a simulation's events watch.  (nan, nan, name, name) when
    the domain is empty at V."""
    low, high, low_name, high_name = 0.0, math.inf, "N", None
    for name in CHECKED_CONSTANTS:
        if name == "mu1" and allow_mu1:
            continue
        a, b = load_interval(params, name, V)
        if math.isnan(a):
            return math.nan, math.nan, name, name
        if a > low:
            low, low_name = a, name
        if b < high:
            high, high_name = b, name
    if not low < high:
        return math.nan, math.nan, low_name, high_name
    return low, high, low_name, high_name


def speed_interval(params, name: str, N: float | None = None) -> tuple[float, float]:
    """The open speed interval (V_lo, V_hi) (in/s, V > 0) in which the tire
    constant ``name`` is > 0 at load N (lb, default ``params.N0``); only C1
    depends on the speed, every other constant gives (0, inf) or (nan, nan)."""
    N = params.N0 if N is None else float(N)
    dN = N - params.N_ref
    if name == "C1":
        return _positive_interval(params.C1f + params.C1v * dN, params.C1fv + params.C1vv * dN, 0.0)
    a, b = _load_law(params, name, 0.0)
    return (0.0, math.inf) if a + b * dN > 0 else (math.nan, math.nan)


def _interval_text(low: float, high: float, symbol: str, units: str) -> str:
    if math.isnan(low):
        return f"for no {symbol} > 0"
    if high == math.inf:
        return f"for {symbol} > {low:.6g} {units}"
    if low == 0.0:
        return f"for {symbol} < {high:.6g} {units}"
    return f"for {low:.6g} < {symbol} < {high:.6g} {units}"


def valid_range(params, name: str, N: float, V: float, load: str = "N") -> str:
    """Words for where Eq. 22 keeps ``name`` > 0: over the load at speed V
    and, for C1, over the speed at load N; ``load`` is the symbol of the load."""
    low, high = load_interval(params, name, V)
    text = f"Eq. 22 keeps {name} > 0"
    if name == "C1":
        text += f" at V0 = {V:.6g} in/s " + _interval_text(low, high, load, "lb")
        text += f" and at {load} = {N:.6g} lb " + _interval_text(*speed_interval(params, name, N),
                                                                    "V0", "in/s")
    else:
        text += " " + _interval_text(low, high, load, "lb") + " at every speed"
    return text


# -- operating point ------------------------------------------------------------------

def check_operating_point(params, N: float | None = None, V: float | None = None) -> None:
    """Raise `OutOfDomainError` (a ``ParameterError``) if a tire constant of
    `CHECKED_CONSTANTS` is <= 0 at load N (lb, default ``params.N0``) and
    speed V (in/s, default ``params.V0``); the message names the constant,
    its value, and the load and speed range over which Eq. 22 keeps it > 0.
    For a model with contact = unilateral also `check_light_load` at V."""
    N = params.N0 if N is None else float(N)
    V = params.V0 if V is None else float(V)
    constants = params.tire_constants(N, V)
    for name, info in CHECKED_CONSTANTS.items():
        value = float(getattr(constants, name))
        if not value > 0:
            raise OutOfDomainError(
                f"tire constant {name} = {value:.6g} {info.units} (Eq. 22) at N0 = {N:.6g} lb, "
                f"V0 = {V:.6g} in/s is out of range: must be > 0; "
                + valid_range(params, name, N, V, load="N0"), name)
    if _unilateral(params):
        check_light_load(params, V)


def _unilateral(params) -> bool:
    """True if the model variant of ``params`` has contact = unilateral."""
    from .params import registered_variants

    return registered_variants().get(params.model, {}).get("contact") == "unilateral"


def check_light_load(params, V: float | None = None) -> None:
    """contact = unilateral: raise a ``ParameterError`` naming ``N_min``
    unless N_min <= N0, and `OutOfDomainError` unless every constant of `CHECKED_CONSTANTS` is > 0 at the load
    N_min and speed V (in/s, default ``params.V0``).

    Below N_min the variant's tire is the tire at N_min with its loads faded
    out (``derivation.model.light_load_tire_loads``; airborne its states
    relax with Eq. 22 at N_min), so Eq. 22 is used at N_min whenever N <
    N_min.  The constants are linear in N, so > 0 at N_min and at N0 makes
    them > 0 at every load between.  N_min <= N0 keeps steady rolling on the
    paper's law, whose [B] (Eq. 24) the variant's linear analyses use."""
    V = params.V0 if V is None else float(V)
    if not params.N_min <= params.N0:
        raise ParameterError(
            f"N_min = {params.N_min:.6g} lb is out of range: must be <= N0 = {params.N0:.6g} lb "
            f"(contact = unilateral: the paper's tire law holds at and above N_min)")
    constants = params.tire_constants(params.N_min, V)
    for name, info in CHECKED_CONSTANTS.items():
        value = float(getattr(constants, name))
        if not value > 0:
            raise OutOfDomainError(
                f"N_min = {params.N_min:.6g} lb is out of range: the tire constant {name} "
                f"(Eq. 22) is {value:.6g} {info.units} at N_min, V0 = {V:.6g} in/s and must be "
                f"> 0 (contact = unilateral takes Eq. 22 at N_min below it); "
                + valid_range(params, name, params.N_min, V, load="N_min"), name)


def check_speeds(params, low: float, high: float, option: str = "V0", N: float | None = None,
                 *, label: str | None = None) -> None:
    """Raise `OutOfDomainError` naming ``option`` (or starting with ``label``,
    e.g. the option as the user typed it) unless every tire constant is > 0
    at load N (default ``params.N0``) for all speeds in [low, high] (in/s,
    low > 0): C1 is linear in V, so the two ends decide."""
    N = params.N0 if N is None else float(N)
    for speed in (low, high):
        constants = params.tire_constants(N, speed)
        for name, info in CHECKED_CONSTANTS.items():
            value = float(getattr(constants, name))
            if not value > 0:
                where = label or (f"{option} from {low:.6g} to {high:.6g} in/s" if low != high
                                  else f"{option} = {low:.6g} in/s")
                raise OutOfDomainError(
                    f"{where} is out of range: the tire constant {name} (Eq. 22) is "
                    f"{value:.6g} {info.units} at V0 = {speed:.6g} in/s, N0 = {N:.6g} lb and must be "
                    f"> 0; " + valid_range(params, name, N, speed, load="N0"), name)


# -- load cycles --------------------------------------------------------------------------

@dataclass(frozen=True)
class LoadCycle:
    """A load cycle found inside the domain: its extreme loads (lb) and,
    where mu1 changes sign inside it (allowed by ``allow_mu1``), the load
    ``mu1_zero`` (lb) at which it does (NaN where it does not; scalars for
    scalar input)."""

    N_min: float | np.ndarray
    N_max: float | np.ndarray
    mu1_zero: float | np.ndarray


def mu1_note(mu1_zero: float, N_min: float) -> str:
    """One line saying that mu1 (Eq. 22) changes sign at the load
    ``mu1_zero`` (lb) inside a load cycle reaching down to ``N_min`` (lb);
    "" when ``mu1_zero`` is NaN (no sign change)."""
    if not math.isfinite(mu1_zero):
        return ""
    return (f"note: mu1 (Eq. 22) changes sign at N = {mu1_zero:.6g} lb inside the load cycle "
            f"(N down to {N_min:.6g} lb): below it the aligning torque turns the wheel away "
            f"from the slip")


def check_load_cycle(params, V0, N_min, N_max, *, allow_mu1: bool = False,
                     where=None) -> LoadCycle:
    """Check that N > 0 and every tire constant of Eq. 22 is > 0 for all
    loads N_min <= N <= N_max (lb) at speed V0 (in/s); arrays broadcast
    together (scalars allowed).  The constants are linear in N, so the two
    ends decide: the check is exact.

    Raises `LoadRangeError` for the first offending point: its quantity,
    value, load and speed, the range where Eq. 22 keeps it > 0, and
    ``where(i)`` (words appended to the message for the flat index i of the
    offending point; a string is used as is).  With ``allow_mu1`` a mu1
    <= 0 is not refused but reported in `LoadCycle.mu1_zero`.
    """
    V0, low, high = np.broadcast_arrays(*(np.asarray(x, dtype=float) for x in (V0, N_min, N_max)))

    def suffix(i):
        words = where(i) if callable(where) else where
        return f" {words}" if words else ""

    bad = ~(low > 0)
    if bad.any():
        i = np.flatnonzero(bad.ravel())[0]
        raise LoadRangeError(
            f"normal load N = {low.ravel()[i]:.6g} lb is out of range: must be > 0, the tire "
            f"leaves the road{suffix(i)}", "N")
    for N in (low, high):
        constants = params.tire_constants(N, V0)
        for name, info in CHECKED_CONSTANTS.items():
            if name == "mu1" and allow_mu1:
                continue
            value = np.asarray(getattr(constants, name))
            bad = ~(value > 0)
            if bad.any():
                i = np.flatnonzero(bad.ravel())[0]
                load, speed = float(N.ravel()[i]), float(V0.ravel()[i])
                raise LoadRangeError(
                    f"tire constant {name} = {float(value.ravel()[i]):.6g} {info.units} (Eq. 22) at "
                    f"N = {load:.6g} lb, V0 = {speed:.6g} in/s is out of range: must be > 0 over the "
                    f"load cycle{suffix(i)}; " + valid_range(params, name, load, speed), name)
    zero = params.N_ref - params.mu1f / params.mu1v if params.mu1v != 0 else math.nan
    mu1 = params.tire_constants(low, V0).mu1, params.tire_constants(high, V0).mu1
    crossed = (np.asarray(mu1[0]) <= 0) | (np.asarray(mu1[1]) <= 0)
    mu1_zero = np.where(crossed, zero, np.nan)
    if mu1_zero.ndim == 0:
        return LoadCycle(float(low), float(high), float(mu1_zero))
    return LoadCycle(low, high, mu1_zero)


def check_shimmy_cycle(params, V0, T, delta_N, omega, case: str = "A") -> LoadCycle:
    """The load cycle N(t) = N0 + delta_N cos(omega t) of Eq. 24 with
    Eq. 30 (N0 = ``params.N0``, arrays broadcast, scalars allowed): V0 and
    omega finite and > 0, T and delta_N finite (``ParameterError``), then
    `check_load_cycle` on [N0 - |delta_N|, N0 + |delta_N|] with mu1 allowed
    to change sign (it leaves Eq. 24 regular; reported in the result)."""
    V0, T, delta_N, omega = np.broadcast_arrays(*(np.asarray(x, dtype=float)
                                                  for x in (V0, T, delta_N, omega)))
    for name, value in (("V0", V0), ("omega", omega)):
        bad = ~(np.isfinite(value) & (value > 0))
        if bad.any():
            i = np.flatnonzero(bad.ravel())[0]
            raise ParameterError(f"{name} = {float(value.ravel()[i]):.6g} is out of range: must be > 0 "
                                 f"({'in/s' if name == 'V0' else 'rad/s'})")
    for name, value in (("T", T), ("delta_N", delta_N)):
        bad = ~np.isfinite(value)
        if bad.any():
            i = np.flatnonzero(bad.ravel())[0]
            raise ParameterError(f"{name} = {float(value.ravel()[i])!r} is not finite")
    N0 = params.N0
    amplitude = np.abs(delta_N)
    low = N0 - amplitude

    def where(i):
        return (f"(N0 = {N0:.6g} lb, delta_N = {delta_N.ravel()[i]:.6g} lb, V0 = "
                f"{V0.ravel()[i]:.6g} in/s, T = {T.ravel()[i]:.6g} in, case {case})")

    return check_load_cycle(params, V0, low, N0 + amplitude, allow_mu1=True, where=where)
