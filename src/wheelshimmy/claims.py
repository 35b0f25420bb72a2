"""The paper's claims, each measured with the package's own public functions.

A claim is a statement of the paper (or a physical law the model must obey)
turned into a number and a criterion: ``evaluate("fig9-real-negative")``
returns a `Claim` with the measured value, its unit, the criterion and
whether it holds.  The same registry feeds the report's claims table
(`wheelshimmy.report`) and the test suite (``tests/test_claims.py`` asserts
``claim.passed == spec.expected`` for every registered claim), so the report
and the tests draw their numbers from the same code.

Registering a claim (from any module; list the module in `CLAIM_MODULES` so
that `load_claim_modules` imports it)::

    from wheelshimmy.claims import Measurement, claim

    @claim("fig99-something", figure="99", text="What the paper says.",
           source="Section ..., Fig. 99")
    def _something(params):
        value = ...                       # computed with public functions
        return Measurement(value, "1/s", "< 0", value < 0, "where and how")

``expected=False`` with a ``deviation`` marks a claim our reproduction does
not confirm (it is shown as FAIL in the report with the reason; the tests
assert that it still fails, so a change in the model that "fixes" it is
noticed).

Every claim is cheap enough for ``make figures``: the grids are the tests'
reduced grids (stated in each claim's detail), a few seconds in all once
the numba cache is warm.  Units: in, lb, s, rad.
"""
from __future__ import annotations

import importlib
import math
import time
from dataclasses import dataclass, field
from functools import lru_cache
from typing import Callable

import numpy as np
from scipy.optimize import brentq, minimize_scalar

from .params import Parameters

CLAIM_MODULES: tuple[str, ...] = ("wheelshimmy.longitudinal",)
"""Further modules that register claims with `claim` (imported by
`load_claim_modules`): ``wheelshimmy.longitudinal`` registers the claims of
ref. [15] (accelerations, braking-traction forces)."""


@dataclass(frozen=True)
class Measurement:
    """What a claim function returns: the measured ``value`` in ``unit``, the
    ``criterion`` it is held to (text, e.g. ``"< 0"``), whether it ``passed``
    and a ``detail`` saying where and how it was measured."""

    value: float
    unit: str
    criterion: str
    passed: bool
    detail: str = ""


@dataclass(frozen=True)
class ClaimSpec:
    """A registered claim: identity, the paper's statement, the function
    ``(params) -> Measurement`` and whether our reproduction confirms it
    (``expected``; ``deviation`` says why not)."""

    id: str
    figure: str | None
    text: str
    source: str
    function: Callable[[Parameters], Measurement]
    expected: bool = True
    deviation: str | None = None
    kind: str = "paper"


@dataclass(frozen=True)
class Claim:
    """One evaluated claim (see `ClaimSpec` and `Measurement`); ``seconds``
    is the wall time of the evaluation, ``error`` the message of an
    exception that prevented it (then ``passed`` is False)."""

    spec: ClaimSpec = field(repr=False)
    value: float
    unit: str
    criterion: str
    passed: bool
    detail: str
    seconds: float
    error: str | None = None

    @property
    def id(self) -> str:
        return self.spec.id

    @property
    def status(self) -> str:
        """``"PASS"``, ``"FAIL"`` or ``"ERROR"`` (could not be evaluated)."""
        if self.error is not None:
            return "ERROR"
        return "PASS" if self.passed else "FAIL"

    @property
    def as_expected(self) -> bool:
        """The outcome is the one the registry expects (a confirmed claim
        passes, a known deviation fails)."""
        return self.error is None and self.passed == self.spec.expected


CLAIMS: dict[str, ClaimSpec] = {}
"""The registry: claim id -> `ClaimSpec`, in registration order."""


def claim(id: str, *, figure: str | None, text: str, source: str = "",
          expected: bool = True, deviation: str | None = None, kind: str = "paper"):
    """Decorator: register ``function(params) -> Measurement`` as claim ``id``.

    ``figure`` is the paper's figure number (a string) the claim is about,
    or None; ``text`` the paper's statement; ``source`` where it is made;
    ``kind`` is ``"paper"`` (a statement of the paper) or ``"model"`` (a
    physical law or consistency check the tests hold the model to).
    """
    if kind not in ("paper", "model"):
        raise ValueError(f"claim {id!r}: kind must be 'paper' or 'model', not {kind!r}")
    if not expected and not deviation:
        raise ValueError(f"claim {id!r}: a claim expected to fail needs a deviation text")

    def register(function: Callable[[Parameters], Measurement]):
        if id in CLAIMS:
            raise ValueError(f"claim {id!r} is registered twice")
        CLAIMS[id] = ClaimSpec(id, figure, text, source, function, expected, deviation, kind)
        return function
    return register


def load_claim_modules() -> dict[str, ClaimSpec]:
    """Import `CLAIM_MODULES` (which register their claims); the registry."""
    for module in CLAIM_MODULES:
        importlib.import_module(module)
    return CLAIMS


def evaluate(claim_id: str, params: Parameters | None = None) -> Claim:
    """Evaluate one registered claim with ``params`` (default: the paper's
    reference case).  An exception inside the claim is caught and reported
    as status ERROR with its message (the report must go on); a claim id
    that is not registered raises KeyError."""
    spec = load_claim_modules()[claim_id]
    params = Parameters.paper() if params is None else params
    start = time.perf_counter()
    try:
        m = spec.function(params)
    except Exception as err:                       # noqa: BLE001  reported, not hidden
        return Claim(spec, math.nan, "", "", False, "", time.perf_counter() - start,
                     error=f"{type(err).__name__}: {' '.join(str(err).split())}")
    return Claim(spec, float(m.value), m.unit, m.criterion, bool(m.passed), m.detail,
                 time.perf_counter() - start)


def evaluate_all(params: Parameters | None = None, ids=None) -> list[Claim]:
    """`evaluate` every registered claim (or those in ``ids``), in order."""
    registry = load_claim_modules()
    return [evaluate(claim_id, params) for claim_id in (registry if ids is None else ids)]


# =============================================================================
# Shared measurements (used by the claims below and by the tests)
# =============================================================================

PLANE_V0 = np.linspace(50.0, 3000.0, 60)
"""The reduced V0 grid (in/s) of the eigenstructure claims (the tests' grid)."""
PLANE_T = np.linspace(0.0, 8.0, 41)
"""The reduced T grid (in) of the eigenstructure claims (the tests' grid)."""


@lru_cache(maxsize=8)
def reference_eigenvalues(params: Parameters) -> np.ndarray:
    """All eigenvalues of [B] (Eq. 24, 1/s) on `PLANE_T` x `PLANE_V0` by
    LAPACK (`linear.shimmy_mode`), shape (T, V0, 4): the two real ones in
    increasing order, then the complex pair; NaN where [B] has not two real
    eigenvalues and one complex pair (`linear.EigenstructureError`)."""
    from .linear import EigenstructureError, shimmy_mode

    out = np.full((PLANE_T.size, PLANE_V0.size, 4), np.nan, dtype=complex)
    for j, T in enumerate(PLANE_T):
        for i, V0 in enumerate(PLANE_V0):
            try:
                out[j, i] = shimmy_mode(params, V0, T).eigenvalues
            except EigenstructureError:
                pass
    return out


def wobble_peak(params: Parameters, T: float, V0_range=None, points: int = 231) -> tuple[float, float]:
    """The speed V0 (in/s) and height (rad/rad) of the peak of the linear
    steady wobble shimmy |psi_ss|/beta (`forced.wobble_response`, Fig. 10)
    at trail T (in): the largest of ``points`` speeds in ``V0_range``
    (default `forced.V0_RANGE`), refined by a bounded scalar search between
    its neighbours."""
    from .forced import V0_RANGE, wobble_response

    speeds = np.linspace(*(V0_RANGE if V0_range is None else V0_range), points)
    response = np.array([wobble_response(params, V0, T) for V0 in speeds])
    k = int(np.argmax(response))
    if k in (0, speeds.size - 1):
        return float(speeds[k]), float(response[k])
    best = minimize_scalar(lambda V0: -wobble_response(params, V0, T),
                           bounds=(speeds[k - 1], speeds[k + 1]), method="bounded",
                           options={"xatol": 1e-6})
    return float(best.x), float(-best.fun)


def floquet_effect(params: Parameters, V0: float, T: float, delta_N: float, ratios,
                   case: str = "A") -> np.ndarray:
    """E_max - E_r (1/s): the change of the growth rate of the shimmy by a
    load oscillation delta_N (lb) at omega = ratio * omega_s (Eq. 30-31,
    `floquet.shimmy_exponents`) against the reference case (`linear.shimmy_mode`,
    its E_max over all eigenvalues of [B], which is E_r at the points of
    Figs. 12-14: tests/test_validity.py), at each of ``ratios``; E_max of
    tire-constant ``case`` (Fig. 14)."""
    from .floquet import shimmy_exponents
    from .linear import shimmy_mode

    mode = shimmy_mode(params, V0, T)
    return np.array([shimmy_exponents(params, V0, T, delta_N, r * mode.omega_s, case).e_max
                     for r in np.atleast_1d(ratios)]) - mode.E_max


def peak_floquet_effect(params: Parameters, V0: float, T: float, delta_N: float,
                        case: str = "A") -> float:
    """The largest E_max - E_r (1/s) over the parametric resonance
    omega/omega_s in [1.98, 2.02] (`floquet_effect`): a scan at steps of
    0.001 refined by a bounded scalar search (the tongue of case B is
    narrower than 0.002)."""
    ratios = np.linspace(1.98, 2.02, 41)
    effect = floquet_effect(params, V0, T, delta_N, ratios, case)
    k = int(np.argmax(effect))
    low, high = ratios[max(k - 1, 0)], ratios[min(k + 1, ratios.size - 1)]
    best = minimize_scalar(lambda r: -floquet_effect(params, V0, T, delta_N, [r], case)[0],
                           bounds=(low, high), method="bounded", options={"xatol": 1e-7})
    return float(max(effect[k], -best.fun))


def unbalanced_on_resonance(params: Parameters, T: float, V0: float | None = None,
                            e1: float = 0.25, e2: float = 0.0) -> tuple[float, float, float]:
    """At trail T (in) and speed V0 (in/s; default on the parametric
    resonance omega_c = 2 omega_s, `linear.resonance_speed` harmonic 2):
    (V0, E_r of the reference case -- its E_max over all eigenvalues of [B],
    which is E_r on and near the resonance curve: tests/test_validity.py --,
    E_max of the wheel with static imbalance e1, e2 (in)), the load from
    `loads.normal_load` (Eq. 29-30, omega = omega_c) and E_max from
    `floquet.shimmy_exponents` (Eq. 31)."""
    from .floquet import shimmy_exponents
    from .linear import resonance_speed, shimmy_mode
    from .loads import normal_load

    if V0 is None:
        V0 = resonance_speed(params, T, 2)
    load = normal_load(params.replace(V0=V0, T=T, e1=e1, e2=e2), "imbalance")
    e_max = shimmy_exponents(params, V0, T, load.delta_N, load.omega).e_max
    return float(V0), shimmy_mode(params, V0, T).E_max, float(e_max)


# =============================================================================
# Fig. 9: the reference case
# =============================================================================

_PLANE = f"{PLANE_V0.size} x {PLANE_T.size} grid, V0 50-3000 in/s, T 0-8 in"


@claim("fig9-eigenstructure", figure="9", source="Section 3, The Reference Case",
       text="At each point of the V0-T plane the eigenvalues of [B] are two purely "
            "real ones and one complex conjugate pair.")
def _eigenstructure(params: Parameters) -> Measurement:
    bad = int(np.isnan(reference_eigenvalues(params)[..., 0]).sum())
    return Measurement(bad, "points", "= 0", bad == 0,
                       f"points without that structure, LAPACK on the {_PLANE}")


@claim("fig9-real-negative", figure="9", source="Section 3, The Reference Case",
       text="The two real eigenvalues are negative at all points in the plane.")
def _real_negative(params: Parameters) -> Measurement:
    z = reference_eigenvalues(params)
    real = z[..., 1].real
    if np.isnan(real).all():
        return Measurement(math.nan, "1/s", "< 0", False, "no point has two real eigenvalues")
    j, i = np.unravel_index(np.nanargmax(real), real.shape)
    top = float(real[j, i])
    return Measurement(top, "1/s", "< 0", top < 0,
                       f"largest real eigenvalue, at V0 = {PLANE_V0[i]:.4g} in/s, T = {PLANE_T[j]:.3g} in "
                       f"({_PLANE})")


@claim("fig9-omega-rises-with-T", figure="9", source="Section 3, The Reference Case",
       text="omega_s increases monotonically as T increases.")
def _omega_rises_with_T(params: Parameters) -> Measurement:
    from .linear import stability_map

    T = np.linspace(0.0, 8.0, 161)
    omega = stability_map(params, PLANE_V0, T)["omega_s"].values
    step = np.diff(omega, axis=0)
    j, i = np.unravel_index(np.argmin(step), step.shape)
    return Measurement(float(step[j, i]), "rad/s", "> 0", bool(step[j, i] > 0),
                       f"smallest increase of omega_s between trails 0.05 in apart, at V0 = "
                       f"{PLANE_V0[i]:.4g} in/s, T = {T[j]:.3g} in ({PLANE_V0.size} x 161 grid)")


@claim("fig9-omega-rises-with-V0", figure="9", source="Section 3, The Reference Case",
       text="omega_s increases monotonically as V0 increases.", expected=False,
       deviation="With the paper's parameters omega_s dips at low speed for trails above "
                 "about 4.9 in (by 4.9 % at T = 8 in, where it falls until V0 = 411 in/s); "
                 "above 411 in/s it rises everywhere on the plotted plane.")
def _omega_rises_with_V0(params: Parameters) -> Measurement:
    from .linear import stability_map

    V0 = np.linspace(50.0, 3000.0, 2951)
    T = np.linspace(0.0, 8.0, 81)
    omega = stability_map(params, V0, T)["omega_s"].values
    fall = 1.0 - omega / np.maximum.accumulate(omega, axis=1)   # below the running maximum
    j, i = np.unravel_index(np.argmax(fall), fall.shape)
    worst = 100.0 * float(fall[j, i])
    if worst == 0.0:
        return Measurement(0.0, "%", "= 0 (never falls)", True,
                           "omega_s never falls as V0 grows (2951 x 81 grid, V0 step 1 in/s)")
    falling = np.diff(omega, axis=1) < 0
    trails = T[falling.any(axis=1)]
    last = V0[:-1][falling.any(axis=0)].max()
    return Measurement(worst, "%", "= 0 (never falls)", False,
                       f"largest fall of omega_s below its maximum at lower speed, at T = {T[j]:.3g} in, "
                       f"V0 = {V0[i]:.4g} in/s; omega_s falls somewhere for T in "
                       f"[{trails.min():.3g}, {trails.max():.3g}] in, never above V0 = {last:.4g} in/s "
                       f"(2951 x 81 grid, V0 step 1 in/s)")


@claim("model-nonholonomic-caster", figure=None, kind="model",
       source="physical limit of Eqs. 18, 20",
       text="A rigid tire that cannot slip (K1 -> inf, C -> 0, C2 = 0) rolls its contact point "
            "without lateral velocity, V0 psi + T psi' = 0, so [B] has the eigenvalue -V0/T.")
def _nonholonomic_caster(params: Parameters) -> Measurement:
    from .linear import shimmy_mode

    caster = params.replace(K1f=1e9, C_f=1e-14, C2f=0.0, C2v=0.0)
    worst = 0.0
    for V0, T in ((200.0, 1.0), (1000.0, 4.0), (2000.0, 6.0), (3000.0, 8.0)):
        z = shimmy_mode(caster, V0, T).eigenvalues
        closest = z[np.argmin(abs(z + V0 / T))]
        worst = max(worst, float(abs(closest + V0 / T) / (V0 / T)))
    return Measurement(100.0 * worst, "%", "<= 1 %", worst <= 0.01,
                       "largest relative distance of the nearest eigenvalue from -V0/T at "
                       "(V0, T) = (200, 1), (1000, 4), (2000, 6), (3000, 8)")


# =============================================================================
# Figs. 10 and 11: the out-of-true wheel and the resonance curve
# =============================================================================

_RESONANCE_TRAILS = np.linspace(0.0, 8.0, 9)


def _resonance_rises(params: Parameters, harmonic: int) -> Measurement:
    from .linear import resonance_speed

    speeds = np.array([resonance_speed(params, T, harmonic) for T in _RESONANCE_TRAILS])
    step = np.diff(speeds)
    k = int(np.argmin(step))
    return Measurement(float(step[k]), "in/s", "> 0", bool(step[k] > 0),
                       f"smallest rise of the resonance speed between trails 1 in apart "
                       f"(T = {_RESONANCE_TRAILS[k]:g} to {_RESONANCE_TRAILS[k + 1]:g} in); the curve "
                       f"runs from {speeds[0]:.5g} in/s at T = 0 to {speeds[-1]:.5g} in/s at T = 8 in")


@claim("fig11-resonance-curve", figure="11", source="Section 3, Eq. 27, Fig. 11",
       text="Eq. 27, V0/R_e = omega_s(V0, T), is a curve in the V0-T plane: one resonance "
            "speed for each trail, rising with the trail.")
def _resonance_curve(params: Parameters) -> Measurement:
    return _resonance_rises(params, 1)


@claim("fig15-parametric-curve", figure="15", source="Section 3, Fig. 15",
       text="The parametric resonance curve V0/R_e = 2 omega_s(V0, T) is a curve in the "
            "V0-T plane, rising with the trail.")
def _parametric_curve(params: Parameters) -> Measurement:
    return _resonance_rises(params, 2)


@claim("fig10-peak-near-resonance", figure="10", source="Section 3, Figs. 10 and 11",
       text="For a given trail the steady shimmy amplitude of an out-of-true wheel peaks at a "
            "speed close to the resonance omega_c = omega_s (Eq. 27); not exactly there, "
            "because of damping.")
def _peak_near_resonance(params: Parameters) -> Measurement:
    from .forced import TRAILS
    from .linear import resonance_speed

    offsets = []
    for T in TRAILS:
        V_peak, _ = wobble_peak(params, T)
        offsets.append(V_peak / resonance_speed(params, T) - 1.0)
    k = int(np.argmax(np.abs(offsets)))
    worst = 100.0 * abs(offsets[k])
    return Measurement(worst, "%", "< 10 %", worst < 10.0,
                       "largest |V_peak / V_resonance - 1| over T = "
                       + ", ".join(f"{T:g}" for T in TRAILS) + " in ("
                       + ", ".join(f"{100 * o:+.2f} %" for o in offsets)
                       + "); linear theory (forced.wobble_response), 231 speeds + refinement")


@claim("fig10-peak-falls-with-trail", figure="10", source="Section 3, Fig. 10",
       text="The height of the resonance peak decreases as the trail increases.")
def _peak_falls(params: Parameters) -> Measurement:
    from .forced import TRAILS

    heights = [wobble_peak(params, T)[1] for T in TRAILS]
    ratios = [a / b for a, b in zip(heights, heights[1:])]
    worst = min(ratios)
    return Measurement(worst, "", "> 1", worst > 1.0,
                       "smallest ratio of peak heights of neighbouring trails; peaks |psi_ss|/beta = "
                       + ", ".join(f"{h:.4g} (T = {T:g} in)" for h, T in zip(heights, TRAILS)))


@claim("fig10-full-model", figure="10", source="Section 3, Fig. 10",
       text="The steady shimmy is described by Eq. 24 with a forcing term; the paper's curves "
            "come from solving the full Eq. 21. Both give the same magnitude.")
def _full_model(params: Parameters) -> Measurement:
    from .forced import TRAILS, wobble_response, wobble_response_simulated
    from .linear import resonance_speed

    differences = []
    for T in TRAILS:
        V0 = resonance_speed(params, T)
        differences.append(wobble_response_simulated(params, V0, T) / wobble_response(params, V0, T) - 1)
    worst = 100.0 * float(np.max(np.abs(differences)))
    return Measurement(worst, "%", "< 5 %", worst < 5.0,
                       "largest |simulated / linear - 1| of |psi_ss|/beta at the resonance speed of "
                       "each trail T = " + ", ".join(f"{T:g}" for T in TRAILS)
                       + " in (full model, forced.wobble_response_simulated)")


# =============================================================================
# Figs. 12-17: normal-load oscillations, Floquet theory (Eqs. 28-31)
# =============================================================================

def _floquet_choices():
    """The points and amplitudes the Floquet figures use (`figures_floquet`)."""
    from . import figures_floquet as ff

    return ff


@claim("fig12-only-near-twice", figure="12", source="Section 3, Fig. 12",
       text="The stability of the system is affected by the normal load oscillation only when "
            "omega/omega_s is approximately 2.")
def _only_near_twice(params: Parameters) -> Measurement:
    ff = _floquet_choices()
    off = np.concatenate([np.linspace(0.5, 3.0, 126), np.linspace(0.995, 1.005, 41)])
    off = off[np.abs(off - 2.0) > 0.05]
    delta_N = ff.DELTA_RATIO * params.N0
    ratios, parts = [], []
    for V0, T in ff.POINTS:
        at_two = peak_floquet_effect(params, V0, T, delta_N)
        elsewhere = float(floquet_effect(params, V0, T, delta_N, off).max())
        ratios.append(at_two / elsewhere if elsewhere > 0 else math.inf)
        parts.append(f"({V0:g}, {T:g}): {at_two:.3g} vs {elsewhere:.3g}")
    worst = float(min(ratios))
    return Measurement(worst, "", ">= 5", worst >= 5.0,
                       f"smallest ratio of the loss of stability E_max - E_r (1/s) at omega/omega_s ~ 2 "
                       f"to its largest value elsewhere (0.5-3, incl. the narrow band near 1), "
                       f"delta_N/N0 = {ff.DELTA_RATIO:g}, at (V0, T) = " + "; ".join(parts))


@claim("fig13-grows-with-amplitude", figure="13", source="Section 3, Fig. 13",
       text="At omega/omega_s = 2 an increase in the magnitude of the normal load oscillation "
            "yields a decrease in the stability of the shimmy.")
def _grows_with_amplitude(params: Parameters) -> Measurement:
    ff = _floquet_choices()
    fractions = np.array([0.0, 0.05, 0.1, 0.15, 0.2])
    steps = []
    for V0, T in ff.POINTS:
        effect = np.array([floquet_effect(params, V0, T, f * params.N0, [2.0])[0] for f in fractions])
        steps.append(np.diff(effect).min())
    worst = float(min(steps))
    return Measurement(worst, "1/s", "> 0", worst > 0,
                       "smallest increase of E_max between delta_N/N0 = 0, 0.05, ..., 0.2 at "
                       "omega = 2 omega_s, at (V0, T) = " + ", ".join(f"({V:g}, {T:g})" for V, T in ff.POINTS))


def _case_effects(params: Parameters) -> dict[str, float]:
    from .floquet import CASES

    ff = _floquet_choices()
    V0, T = ff.CASE_POINT
    return {case: peak_floquet_effect(params, V0, T, ff.DELTA_RATIO * params.N0, case)
            for case in CASES}


@claim("fig14-load-alone-small", figure="14", source="Section 3, Fig. 14",
       text="The effect on stability of the normal load variation alone (case B: tire constants "
            "independent of N) is very small but does decrease the stability somewhat.")
def _load_alone_small(params: Parameters) -> Measurement:
    effect = _case_effects(params)
    share = effect["B"] / effect["A"]
    return Measurement(share, "", "0 < B/A < 0.25", 0 < share < 0.25,
                       f"peak loss of stability E_max - E_r of case B ({effect['B']:.3g} 1/s) over "
                       f"case A ({effect['A']:.3g} 1/s) at (V0, T) = {_floquet_choices().CASE_POINT}")


@claim("fig14-cornering-greatest", figure="14", source="Section 3, Fig. 14",
       text="The variation of the cornering stiffness of the tire with normal load has the greatest "
            "effect on stability (read as case C: C of Eq. 7 is the cornering compliance, "
            "its inverse the cornering stiffness).")
def _cornering_greatest(params: Parameters) -> Measurement:
    effect = _case_effects(params)
    others = {case: effect[case] for case in "DEFG"}
    runner_up = max(others, key=others.get)
    ratio = effect["C"] / others[runner_up]
    return Measurement(ratio, "", "> 1", ratio > 1.0,
                       "peak loss of stability of case C over the largest of cases D-G (case "
                       f"{runner_up}); " + ", ".join(f"{c}: {v:.3g}" for c, v in effect.items()) + " 1/s")


def _stable_trail(function, low: float = 2.0, high: float = 7.0) -> float:
    """The trail (in) in [low, high] where ``function(T)`` crosses zero."""
    return float(brentq(function, low, high, xtol=1e-6))


@claim("fig15-new-instability", figure="15", source="Section 3, Fig. 15",
       text="With the statically unbalanced wheel (e1 = 0.25 in) the stability diagram has a small "
            "additional region of instability in its upper portion, centred on omega_c = 2 omega_s.")
def _new_instability(params: Parameters) -> Measurement:
    ff = _floquet_choices()
    e1, e2 = ff.IMBALANCE["e1"], ff.IMBALANCE["e2"]
    reference = _stable_trail(lambda T: unbalanced_on_resonance(params, T, e1=e1, e2=e2)[1])
    unbalanced = _stable_trail(lambda T: unbalanced_on_resonance(params, T, e1=e1, e2=e2)[2])
    gain = unbalanced - reference
    return Measurement(gain, "in", "> 0", gain > 0,
                       f"along omega_c = 2 omega_s the reference case turns stable at T = {reference:.4g} in, "
                       f"the unbalanced wheel (Floquet E_max = 0) at T = {unbalanced:.4g} in")


@claim("fig15-unchanged-elsewhere", figure="15", source="Section 3, Fig. 15",
       text="Away from the resonance curve the unbalanced wheel's stability diagram is identical "
            "to the reference case's.")
def _unchanged_elsewhere(params: Parameters) -> Measurement:
    from .linear import resonance_speed

    ff = _floquet_choices()
    e1, e2 = ff.IMBALANCE["e1"], ff.IMBALANCE["e2"]
    change, flips, points = 0.0, 0, 0
    where = (math.nan, math.nan)
    for T in _RESONANCE_TRAILS:
        V_res = resonance_speed(params, T, 2)
        for factor in (0.5, 0.7, 0.9, 1.1, 1.3):
            V0 = factor * V_res
            if not 50.0 <= V0 <= 3000.0:
                continue
            _, E_r, E_max = unbalanced_on_resonance(params, T, V0, e1, e2)
            points += 1
            flips += (E_r < 0) != (E_max < 0)
            if abs(E_max - E_r) > change:
                change, where = abs(E_max - E_r), (V0, T)
    return Measurement(change, "1/s", "< 0.1 1/s", change < 0.1,
                       f"largest |E_max - E_r| at {points} points 10-50 % off the curve in V0 "
                       f"(T = 0, 1, ..., 8 in; V0 = 0.5, 0.7, 0.9, 1.1, 1.3 x the resonance speed, "
                       f"within 50-3000 in/s), at V0 = {where[0]:.5g} in/s, T = {where[1]:g} in; "
                       f"the verdict (stable or not) changes at {flips} of them. The criterion is "
                       f"ours: a fiftieth of the 5 1/s spacing of the E_r contours of Fig. 9")


@claim("fig16-loss-along-curve", figure="16", source="Section 3, Fig. 16",
       text="A loss of system stability (E_max > E_r) occurs all along the resonance curve "
            "omega_c = 2 omega_s.")
def _loss_along_curve(params: Parameters) -> Measurement:
    ff = _floquet_choices()
    e1, e2 = ff.IMBALANCE["e1"], ff.IMBALANCE["e2"]
    loss = []
    for T in _RESONANCE_TRAILS:
        _, E_r, E_max = unbalanced_on_resonance(params, T, e1=e1, e2=e2)
        loss.append(E_max - E_r)
    k = int(np.argmin(loss))
    return Measurement(float(loss[k]), "1/s", "> 0", loss[k] > 0,
                       f"smallest E_max - E_r on the curve, at T = {_RESONANCE_TRAILS[k]:g} in "
                       f"(T = 0, 1, ..., 8 in; e1 = {e1:g} in)")


@claim("fig16-floquet-matches-simulation", figure="16", source="Section 3, Fig. 16",
       text="Floquet theory (Eq. 24 with the oscillating load) and simulation agree well along "
            "the resonance curve omega_c = 2 omega_s.", expected=False,
       deviation="Against simulations of the full model (Eq. 21) Eq. 24's E_max is up to 0.46 "
                 "1/s too low at T = 2-5 in: Eq. 24 holds the trail at its mean-load value and "
                 "omits the eccentric-mass terms of Eq. 12. The Floquet exponents of the full "
                 "model along its rolling orbit (wheelshimmy.orbit) agree with the same "
                 "simulations to about 0.06 1/s.")
def _floquet_matches_simulation(params: Parameters) -> Measurement:
    from .orbit import orbit_exponents

    ff = _floquet_choices()
    trails = (3.0, 4.5, 6.0)
    worst, worst_full, where = 0.0, 0.0, math.nan
    for T in trails:
        V0, _, E_max = unbalanced_on_resonance(params, T, **ff.IMBALANCE)
        full = orbit_exponents(ff.unbalanced(params).replace(V0=V0, T=T))
        rate, = ff.simulated_rates([full.orbit.params], [full.e_max], [full.orbit.x0])
        ratio = abs(rate - E_max) / (0.05 * abs(E_max) + 0.1)
        worst_full = max(worst_full, abs(rate - full.e_max) / (0.05 * abs(full.e_max) + 0.1))
        if ratio > worst:
            worst, where = ratio, T
    return Measurement(worst, "", "<= 1", worst <= 1.0,
                       f"largest |simulated rate - E_max of Eq. 24| / (5 % |E_max| + 0.1 1/s) on "
                       f"the curve at T = {', '.join(f'{t:g}' for t in trails)} in (worst at "
                       f"T = {where:g} in; e1 = {ff.IMBALANCE['e1']:g} in, full-model simulations "
                       f"from the rolling orbit); the same ratio for the full model's own Floquet "
                       f"E_max: {worst_full:.2f}. The criterion (5 % + 0.1 1/s) is ours")


@claim("fig17-peak-at-resonance", figure="17", source="Section 3, Fig. 17",
       text="At constant trail E_max increases (the stability decreases) when V0 is close to the "
            "resonance curve omega_c = 2 omega_s.")
def _peak_at_resonance(params: Parameters) -> Measurement:
    from .linear import resonance_speed

    ff = _floquet_choices()
    e1, e2 = ff.IMBALANCE["e1"], ff.IMBALANCE["e2"]
    T = ff.FIG17_TRAIL
    V_res = resonance_speed(params, T, 2)
    speeds = np.linspace(0.9 * V_res, 1.1 * V_res, 81)
    rise = np.array([E_max - E_r for _, E_r, E_max in
                     (unbalanced_on_resonance(params, T, V0, e1, e2) for V0 in speeds)])
    k = int(np.argmax(rise))
    offset = 100.0 * abs(speeds[k] / V_res - 1.0)
    return Measurement(offset, "%", "< 1 %", offset < 1.0,
                       f"|V_peak / V_resonance - 1| of E_max - E_r at T = {T:g} in "
                       f"(peak {rise[k]:.3g} 1/s at V0 = {speeds[k]:.5g} in/s, resonance "
                       f"{V_res:.5g} in/s; 81 speeds within +-10 %)")
