"""Accelerations and braking-traction forces (the paper's ref. [15]).

The paper (Section 3, "The Effect of Accelerations and Braking-Traction
Forces on Wheel Shimmy") reports two results of its ref. [15]:

1. A constant acceleration of the system has a negligible effect: the
   shimmy decays while the point (instantaneous speed, trail) lies in a
   stable region of Fig. 9 and grows while it lies in an unstable one.
2. The torque about the steering axis of a braking-traction force at the
   contact point, when the tire is deflected sideways, changes the
   stability slightly: braking stabilises, traction destabilises, and the
   change is negligible beside the reference case's own variation.

Both inputs are in the derived model (design.md): ``a`` is the constant
acceleration of the sprung mass (its position is ``V0 t + a t^2/2``, the
tire constants of Eq. 22 are taken at the instantaneous speed ``V0 + a t``)
and ``F_x`` the force along the wheel heading (line L) at the contact point.

Acceleration (`acceleration_run`)
---------------------------------
The full model (Eq. 21, `simulate`) runs with ``a != 0`` along a path of
constant trail through the V0-T plane (`PlanePath`; `TAKE_OFF` and
`LANDING` cross the two branches of the boundary of Fig. 9), starting on
the shimmy mode at the starting speed (`shimmy_initial_state`), and the
growth rate of psi is measured over short windows (`windowed_growth_rates`).  It is
compared with the quasi-static prediction: E_r of the reference case
(Eq. 24, ``linear``) at the instantaneous speed, and the envelope
``psi0 exp(int E_r dt)``.  What separates the two, to first order in ``a``:

* the adiabatic (WKB) lag: the mode shape changes with the speed, so the
  psi component of the solution gains ``d ln c/dt = -w^T v'/(w^T v)`` (``v``,
  ``w`` right and left eigenvectors of [B], ``v_psi = 1``): the growth rate
  of psi is ``E_r + a kappa(V)`` with ``kappa = -Re(w^T dv/dV)/(w^T v)``
  (`adiabatic_correction`).  Its size is set by the rate of change of the
  mode relative to its frequency, ``|d lambda/dt| / omega_s``
  (`wkb_rate_scale`);
* d'Alembert forces on the unsprung fork and wheel: along the inclined
  strut they shift the static suspension deflection and so the normal load
  (``N0 -> N0 + delta_N(a)``, `accelerated_equilibrium`; -12.9 lb at
  a = 200 in/s^2 for the paper's data), and about the steering axis they
  add a small moment like the gravity term the paper drops.
  `quasi_static_eigenvalue` is the full model's shimmy eigenvalue at that
  shifted equilibrium.

`AccelerationRun.tolerance` is the sum ``|d lambda/dt|/omega_s + |load
shift| + ESTIMATOR_FLOOR`` per window.  Along `TAKE_OFF` and `LANDING`
(0.52 g) the simulated rate minus E_r is at most 0.053 and 0.110 1/s (0.5
and 2.5 % of the swing of E_r along the path, 39 % and 68 % of the
tolerance), and the adiabatic lag plus the quasi-static shift explain it to
0.017 1/s.

Not modelled (so not part of the claim): the pitch of the sprung mass
(load transfer between nose and main gear).  The wheel spins freely in
this model -- no longitudinal tire force holds ``theta' = -(V0 + a t)/R_e``
-- so with ``a != 0`` the spin rate stays at its initial value while the
speed changes.  For the perfect wheel this does not matter: the tire law
uses the sprung-mass speed and the lateral eigenvalues of the full model
do not depend on ``theta'``; it would matter for wobble and imbalance,
whose forcing frequency is the spin rate.  The model variant ``rolling``
(``model="rolling"`` in `acceleration_run`) has the tire's slip force
F_x = -C_kappa kappa: its spin follows the ground speed without any
calibration, within 0.31 % of V/R_e on the take-off path and 0.20 % on
the landing path after the first 0.1 s (tests/test_longitudinal.py).

Braking and traction (`braking_effect`)
---------------------------------------
The generated [B] (``reduced_model.matrix``) carries F_x in one entry:
B41 gains ``F_x cos(nu)/I_psi``, the moment about the steering axis of the
force ``F_x`` along the heading applied at the contact point displaced
sideways by Delta (design.md's road loads; the audit lists it as the
paper's [15] addition).  `braking_effect` evaluates the change of E_r over
the V0-T plane for F_x = fraction x N0 through ``linear.stability_map``
(which reads F_x from the parameters).  The sign of the change is the
paper's everywhere except in a strip of low speeds (V0 <= 330 in/s for the
paper's data, mostly at large trails), where it is reversed but tiny (at
most 0.062 1/s at F_x = -0.2 N0); `NEGLIGIBLE_RATE` says what tiny means.

A brake torque instead (the variant ``rolling``, parameter ``M_b``): the
torque is internal to fork and wheel, so its only steering moment is that
of the contact force it calls up, F_x = -M_b / r with r = R0 - N0/K_T the
loaded radius at the contact point -- not the braking study's -M_b/R_e:
its effect on E_r is the study's scaled by R_e/r (1.14 for the paper's
tire), and the rolling resistance adds one term, the restoring stiffness
-f_r N r sin(nu) cos(nu) / I_psi in B43 (tests/test_variants.py,
``test_rolling_B_is_the_braking_study_with_the_force_of_the_torque``).

Units: in, lb, s, rad; rates 1/s, frequencies rad/s, a in/s^2.
"""
from __future__ import annotations

import math
from dataclasses import dataclass
from functools import lru_cache

import numpy as np
import scipy.linalg
import xarray as xr
from scipy.integrate import cumulative_trapezoid
from scipy.optimize import brentq

from .claims import Measurement, claim
from . import models
from .linear import shimmy_mode, stability_map
from .params import Parameters
from .simulate import LeftDomainError, SimulationResult, simulate, steady_rolling

__all__ = [
    "NEGLIGIBLE_RATE",
    "ESTIMATOR_FLOOR",
    "BRAKING_FRACTIONS",
    "TAKE_OFF",
    "LANDING",
    "PlanePath",
    "WindowedRates",
    "WindowError",
    "AccelerationRun",
    "envelope_peaks",
    "windowed_growth_rates",
    "shimmy_vectors",
    "adiabatic_correction",
    "wkb_rate_scale",
    "accelerated_equilibrium",
    "quasi_static_mode",
    "quasi_static_eigenvalue",
    "shimmy_initial_state",
    "acceleration_run",
    "AccelerationSummary",
    "acceleration_summary",
    "standard_runs",
    "braking_effect",
    "BrakingSummary",
    "braking_summary",
    "braking_grid",
    "critical_trail",
    "SMALL_CHANGE",
    "BOUNDARY_SPEEDS",
    "REPORT_TITLE",
    "acceleration_report",
    "braking_report",
]

NEGLIGIBLE_RATE = 0.1
"""A change of a growth rate below this (1/s) is negligible: it changes the
shimmy amplitude by less than 10.5 % (e^0.1) per second, which is below
what the acceleration itself does along a take-off or landing roll (up to
~0.1 1/s at 0.5 g, see `acceleration_run`) and 0.23 % of the spread of the
reference E_r over Fig. 9's plane (-31.2 to +11.4 1/s)."""

ESTIMATOR_FLOOR = 0.02
"""Allowance (1/s) for what the windowed rate carries besides the effects of
``a``: the estimator's own error (<= 0.009 1/s on a synthetic signal with
the take-off path's rate and frequency; a constant-speed run gives E_r to
0.002 1/s) and the terms [B] drops from the full model (the gravity
steering moment: <= 0.007 1/s).  The adiabatic lag plus the quasi-static
shift explain the simulated rates of `TAKE_OFF` and `LANDING` to 0.017
1/s (the largest in the first window of the take-off, where E_r changes
fastest)."""

BRAKING_FRACTIONS = (-0.2, -0.1, 0.1, 0.2)
"""F_x / N0 examined: braking (< 0) and traction (> 0) of 10 % and 20 % of the load."""

BRAKING_V0 = (50.0, 3000.0, 201)
BRAKING_T = (0.0, 8.0, 161)
"""The V0-T grid (start, stop, points; in/s and in) of the braking-traction
study: Fig. 9's plotted ranges (`figures_linear`, our choice) and resolution."""


@dataclass(frozen=True)
class PlanePath:
    """A straight path at constant trail ``T`` (in) through the V0-T plane,
    from ``V_start`` to ``V_end`` (in/s) at constant acceleration ``a`` (in/s^2)."""

    name: str
    T: float
    V_start: float
    V_end: float
    a: float

    @property
    def duration(self) -> float:
        """Time (s) the path takes."""
        return (self.V_end - self.V_start) / self.a


TAKE_OFF = PlanePath("take-off roll", T=5.0, V_start=100.0, V_end=900.0, a=200.0)
"""Accelerating at 0.52 g through the lower branch of the stability
boundary (E_r = 0 at V0 = 370 in/s for T = 5 in): stable, then unstable."""

LANDING = PlanePath("landing roll", T=5.0, V_start=2200.0, V_end=1000.0, a=-200.0)
"""Braking at 0.52 g through the upper branch (E_r = 0 at V0 = 1686 in/s
for T = 5 in): stable, then unstable."""

_PSI = models.get().reduced_model.Y_NAMES.index("psi")
_PSI_FULL = models.get().full_model.STATE_NAMES.index("psi")


# -- measuring growth over short windows ------------------------------------------

class WindowError(ValueError):
    """A window of `windowed_growth_rates` holds too few extrema; ``window``
    (s) is the width that was too short."""

    def __init__(self, message: str, window: float):
        super().__init__(message)
        self.window = window


@dataclass(frozen=True)
class WindowedRates:
    """Growth rate and frequency of an oscillation about zero, window by window.

    ``t`` (s) the window centres, ``rate`` (1/s) the slope of the log of
    the envelope at the centre, ``frequency`` (rad/s) from the spacing of
    the extrema, ``amplitude`` the envelope at the centre, ``peaks`` the
    number of extrema in each window, ``window`` (s) its width.
    """

    t: np.ndarray
    rate: np.ndarray
    frequency: np.ndarray
    amplitude: np.ndarray
    peaks: np.ndarray
    window: float


def envelope_peaks(t: np.ndarray, y: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Times and values of the local maxima of ``|y|`` (both signs of the
    oscillation), each refined by the parabola through it and its two
    neighbours: ``(t_k, |y_k|)``.

    For ``y = A exp(s t) cos(w t + phi)`` the extrema sit where
    ``tan(w t + phi) = s/w``, so ``|y_k| = A exp(s t_k)/sqrt(1 + s^2/w^2)``:
    their logarithm has slope ``s`` exactly when ``s/w`` is constant and
    follows ``int s dt`` when it drifts slowly.
    """
    t, y = np.asarray(t, dtype=float), np.asarray(y, dtype=float)
    m = np.abs(y)
    k = np.nonzero((m[1:-1] >= m[:-2]) & (m[1:-1] > m[2:]))[0] + 1
    t0, t1, t2 = t[k - 1], t[k], t[k + 1]
    y0, y1, y2 = y[k - 1], y[k], y[k + 1]
    # vertex of the parabola through the three samples (any spacing)
    d01, d12 = (y1 - y0) / (t1 - t0), (y2 - y1) / (t2 - t1)
    curvature = (d12 - d01) / (t2 - t0)
    ok = curvature != 0
    k, t1, y1, d01, curvature, t0 = k[ok], t1[ok], y1[ok], d01[ok], curvature[ok], t0[ok]
    slope_at_t1 = d01 + curvature * (t1 - t0)
    shift = -slope_at_t1 / (2 * curvature)
    return t1 + shift, np.abs(y1 + slope_at_t1 * shift + curvature * shift ** 2)


def windowed_growth_rates(result: SimulationResult, window: float, step: float | None = None,
                          *, state: str = "psi") -> WindowedRates:
    """The instantaneous growth rate of ``state`` (default psi) over short
    windows of width ``window`` (s), centred every ``step`` (s, default
    window/2) from ``t[0] + window/2`` to ``t[-1] - window/2``.

    In each window the logarithm of the extrema of ``|psi|``
    (`envelope_peaks`) is fitted by a parabola in time (least squares); the
    rate is its slope at the window centre, exact for a rate that varies
    linearly across the window.  The extrema sit a factor
    ``1/sqrt(1 + (rate/frequency)^2)`` below the envelope; with a drifting
    rate that biases the slope by ``rate rate'/frequency^2`` (0.013 1/s at
    the start of `TAKE_OFF`), so the fit is repeated twice with that factor
    undone from the fitted rate.  What remains is the truncation of the
    parabola, ``rate'' window^2/40`` (<= 0.009 1/s on the paths here).  Unlike the one-mode fit of
    `simulate.growth_rate` (which assumes a constant rate and frequency)
    this follows a rate and frequency that drift during the window.  Each
    window must hold at least 4 extrema (two periods), else `WindowError`;
    the oscillation must be about zero (true for psi of the perfect wheel).
    """
    window = float(window)
    if not (math.isfinite(window) and window > 0):
        raise ValueError(f"window = {window!r} must be a finite time > 0 s")
    step = window / 2 if step is None else float(step)
    if not (math.isfinite(step) and step > 0):
        raise ValueError(f"step = {step!r} must be a finite time > 0 s")
    t, y = result.t, result.state(state)
    if not result.success and t.size > 2:
        t, y = t[:-1], y[:-1]
    if t[-1] - t[0] < window:
        raise ValueError(f"window = {window!r} s is longer than the record ({t[-1] - t[0]:.6g} s)")
    tp, ap = envelope_peaks(t, y)
    log_a = np.log(ap)
    centres = np.arange(t[0] + window / 2, t[-1] - window / 2 + 1e-12, step)
    rate, frequency, amplitude, peaks = (np.empty(centres.size) for _ in range(4))
    for i, c in enumerate(centres):
        inside = np.abs(tp - c) <= window / 2
        n = int(inside.sum())
        if n < 4:
            raise WindowError(f"the window at t = {c:.6g} s holds {n} extrema of |{state}|: "
                              f"need at least 4 (two periods); a window longer than "
                              f"{window:g} s holds more", window)
        x = tp[inside] - c
        omega = math.pi * (n - 1) / (x[-1] - x[0])
        c2, c1, c0 = np.polyfit(x, log_a[inside], 2)
        for _ in range(2):     # undo |y_k| = A / sqrt(1 + (s/w)^2) with the fitted s(t)
            s_k = (c1 + 2 * c2 * x) / omega
            c2, c1, c0 = np.polyfit(x, log_a[inside] + 0.5 * np.log1p(s_k * s_k), 2)
        rate[i], amplitude[i], peaks[i], frequency[i] = c1, math.exp(c0), n, omega
    return WindowedRates(t=centres, rate=rate, frequency=frequency, amplitude=amplitude,
                         peaks=peaks, window=window)


# -- the shimmy mode of [B]: vectors, adiabatic correction ---------------------------

def _B(params: Parameters, V: float, T: float) -> np.ndarray:
    """[B] of Eq. 24 (generated, of the variant ``params.model``) at speed V,
    trail T and load ``params.N0``."""
    reduced_model = models.resolve(None, params).reduced_model
    B = np.empty((4, 4))
    reduced_model.matrix(float(V), float(T), params.N0, params.vector(reduced_model.PARAM_NAMES), B)
    return B


def shimmy_vectors(params: Parameters, V: float, T: float):
    """The shimmy eigenvalue ``lam = E_r + i omega_s`` of [B] (Eq. 24) at
    speed V, trail T and load ``params.N0``, its right eigenvector ``v``
    scaled to ``v_psi = 1`` and its left eigenvector ``w`` (``w^T B = lam
    w^T``): ``(lam, v, w)``, states (Delta, psi_t, psi, psi')."""
    mode = shimmy_mode(params, V, T)          # validates V, T and the eigenstructure
    lam, left, right = scipy.linalg.eig(_B(params, V, T), left=True, right=True)
    k = int(np.argmin(np.abs(lam - mode.eigenvalues[2])))
    v = right[:, k] / right[_PSI, k]
    w = left[:, k].conj()
    return complex(lam[k]), v, w


def _check_speeds(V) -> np.ndarray:
    V = np.atleast_1d(np.asarray(V, dtype=float))
    if not np.all(np.isfinite(V) & (V > 0)):
        raise ValueError(f"speeds must be finite and > 0 in/s, got {float(V[~(np.isfinite(V) & (V > 0))][0])!r}")
    return V


def adiabatic_correction(params: Parameters, V, T: float, a: float,
                         rel_step: float = 1e-4) -> np.ndarray:
    """First-order adiabatic (WKB) correction (1/s) to the growth rate of psi
    when the speed changes at ``a`` (in/s^2): ``a kappa(V)`` with
    ``kappa = -Re(w^T dv/dV / (w^T v))`` (``v``, ``w`` of `shimmy_vectors`,
    ``v_psi = 1``; dv/dV by a central difference of relative step
    ``rel_step``).  The simulated growth rate of psi is ``E_r(V) + a kappa``
    plus the quasi-static effects of ``a`` (see the module docstring)."""
    V = _check_speeds(V)
    out = np.empty(V.size)
    for i, speed in enumerate(V):
        h = rel_step * speed
        _, v, w = shimmy_vectors(params, speed, T)
        dv = (shimmy_vectors(params, speed + h, T)[1] - shimmy_vectors(params, speed - h, T)[1]) / (2 * h)
        out[i] = -a * ((w @ dv) / (w @ v)).real
    return out


def wkb_rate_scale(params: Parameters, V, T: float, a: float, rel_step: float = 1e-4) -> np.ndarray:
    """``|d lambda/dt| / omega_s`` (1/s) of the shimmy eigenvalue along a path
    at acceleration ``a``: the rate of change of the mode relative to its
    frequency, times the frequency -- the natural size of the adiabatic
    error of a quasi-static growth rate (the WKB parameter
    ``|d lambda/dt|/omega_s^2`` is ~1e-3 here)."""
    V = _check_speeds(V)
    out = np.empty(V.size)
    for i, speed in enumerate(V):
        h = rel_step * speed
        up, down, mid = (shimmy_mode(params, s, T) for s in (speed + h, speed - h, speed))
        dlam = complex(up.E_r - down.E_r, up.omega_s - down.omega_s) / (2 * h)
        out[i] = abs(a * dlam) / mid.omega_s
    return out


# -- quasi-static effect of a in the full model ----------------------------------------

_ETA, _ETA_DOT = (models.get().full_model.STATE_NAMES.index(name) for name in ("eta", "eta_dot"))


def accelerated_equilibrium(params: Parameters, a: float, *, model=None) -> tuple[np.ndarray, float]:
    """Steady rolling of the full model of ``model`` (None: ``params.model``, the paper's by default)
    under the acceleration ``a`` (in/s^2): the suspension deflection at
    which ``eta'' = 0`` with the d'Alembert force on fork and wheel
    (Newton's method on the generated rhs and Jacobian, at ``t = 0`` and
    speed ``params.V0``).  Returns the state (8,) and the normal load N
    (lb) there; for ``a = 0`` it is `steady_rolling` and N0."""
    full_model = models.resolve(model, params).full_model
    q = params.replace(a=float(a))
    p = q.vector(full_model.PARAM_NAMES)
    x = steady_rolling(q, 0.0)
    f, J = np.empty(8), np.empty((8, 8))
    for _ in range(20):
        full_model.rhs(0.0, x, p, f)          # f[_ETA_DOT] is eta''
        full_model.jacobian(0.0, x, p, J)
        step = f[_ETA_DOT] / J[_ETA_DOT, _ETA]
        x[_ETA] -= step
        if abs(step) <= 1e-14 * max(1.0, abs(x[_ETA])):
            break
    else:
        raise ArithmeticError(f"no static suspension deflection found for a = {a!r} in/s^2")
    out = np.empty(len(full_model.OUTPUT_NAMES))
    full_model.outputs(0.0, x, p, out)
    return x, float(out[full_model.OUTPUT_NAMES.index("N")])


def quasi_static_mode(params: Parameters, V: float, T: float, a: float, *,
                      model=None) -> tuple[complex, np.ndarray]:
    """The shimmy mode of the full model linearised at speed V, trail T
    about `accelerated_equilibrium` (``a`` held fixed: the instantaneous
    operating point of the accelerating system): its eigenvalue ``lam``
    (the eigenvalue of the generated Jacobian nearest to the shimmy pair of
    [B]) and eigenvector (8,) scaled to ``psi = 1``, and the equilibrium
    state: ``(lam, vector, x_equilibrium)``; ``model`` as in
    `accelerated_equilibrium` ([B] is the paper's)."""
    full_model = models.resolve(model, params).full_model
    q = params.replace(V0=float(V), T=float(T), a=float(a))
    x, _ = accelerated_equilibrium(q, a, model=model)
    J = np.empty((8, 8))
    full_model.jacobian(0.0, x, q.vector(full_model.PARAM_NAMES), J)
    eigenvalues, vectors = np.linalg.eig(J)
    k = int(np.argmin(np.abs(eigenvalues - shimmy_mode(params, V, T).eigenvalues[2])))
    return complex(eigenvalues[k]), vectors[:, k] / vectors[_PSI_FULL, k], x


def quasi_static_eigenvalue(params: Parameters, V: float, T: float, a: float, *,
                            model=None) -> complex:
    """The eigenvalue of `quasi_static_mode`: the E_r + i omega_s that a
    frozen-speed analysis of the accelerating full model gives."""
    return quasi_static_mode(params, V, T, a, model=model)[0]


def shimmy_initial_state(params: Parameters, psi0: float, *, model=None) -> np.ndarray:
    """Full-model state (8,) on the shimmy mode at the start of a run:
    steady rolling at ``params.V0`` under the acceleration ``params.a``
    (`accelerated_equilibrium`: the strut deflection that balances the
    d'Alembert force, so the strut starts at rest) plus ``Re(psi0 v)``, ``v``
    the eigenvector of `quasi_static_mode` at ``(params.V0, params.T)``.
    So ``psi = psi0``, ``psi' = Re(lam) psi0`` and the other modes start
    unexcited; ``theta' = -V0/R_e`` (Eq. 23).  ``model`` as in
    `accelerated_equilibrium`."""
    if not (math.isfinite(psi0) and psi0 != 0):
        raise ValueError(f"psi0 = {psi0!r} must be a finite nonzero angle (rad)")
    _, v, x = quasi_static_mode(params, params.V0, params.T, params.a, model=model)
    return x + (psi0 * v).real


# -- an accelerating run -----------------------------------------------------------------

@dataclass(frozen=True, eq=False)
class AccelerationRun:
    """A run of the full model along `PlanePath` and its quasi-static prediction.

    Every sample: ``t`` (s), ``V = V_start + a t`` (in/s), ``psi`` (rad),
    ``E_r`` and ``omega_s`` of the reference case at ``V`` (Eq. 24 at N0),
    ``envelope`` = ``psi0 exp(int_0^t E_r dt)``, the predicted envelope.
    ``windows``: the simulated rates (`windowed_growth_rates`); at their
    centres ``E_r_windows`` (reference case), ``adiabatic`` (`adiabatic_correction`),
    ``quasi_static`` (Re of `quasi_static_eigenvalue`), ``wkb`` (`wkb_rate_scale`),
    ``load_shift`` (the change of the reference E_r when N0 becomes the
    accelerated load ``N_accelerated``) and ``tolerance`` = ``wkb + |load_shift|
    + ESTIMATOR_FLOOR``.  ``peak_t``, ``peak_psi``: the extrema of |psi|.
    """

    path: PlanePath
    psi0: float
    result: SimulationResult
    t: np.ndarray
    V: np.ndarray
    psi: np.ndarray
    E_r: np.ndarray
    omega_s: np.ndarray
    envelope: np.ndarray
    peak_t: np.ndarray
    peak_psi: np.ndarray
    windows: WindowedRates
    E_r_windows: np.ndarray
    adiabatic: np.ndarray
    quasi_static: np.ndarray
    wkb: np.ndarray
    load_shift: np.ndarray
    N_accelerated: float
    tolerance: np.ndarray

    @property
    def deviation(self) -> np.ndarray:
        """Simulated minus quasi-static (reference-case) growth rate, per window (1/s)."""
        return self.windows.rate - self.E_r_windows

    @property
    def envelope_error(self) -> np.ndarray:
        """ln(simulated / predicted envelope) at the extrema of |psi|."""
        return np.log(self.peak_psi / np.interp(self.peak_t, self.t, self.envelope))

    @property
    def crossing_speed(self) -> float | None:
        """The speed (in/s) at which the reference E_r changes sign along the path, if it does."""
        k = np.nonzero(np.signbit(self.E_r[1:]) != np.signbit(self.E_r[:-1]))[0]
        if k.size == 0:
            return None
        i = int(k[0])
        (E0, E1), (V0, V1) = self.E_r[i:i + 2], self.V[i:i + 2]
        return float(V0 - E0 * (V1 - V0) / (E1 - E0))


def acceleration_run(params: Parameters, path: PlanePath, *, psi0: float = 1e-4,
                     window: float = 0.2, dt: float = 5e-4, model=None) -> AccelerationRun:
    """Simulate the full model (Eq. 21) with the sprung-mass speed
    ``V_start + a t`` from the shimmy mode at ``V_start`` (`shimmy_initial_state`,
    ``psi = psi0``, small enough to stay linear) until the speed reaches
    ``V_end``, sampled every ``dt`` (s), and compare the windowed growth
    rate of psi (``window`` s) with the reference case's E_r at the
    instantaneous speed.  The other parameters are ``params``' (its V0, T, a
    are replaced by the path's).  The absolute tolerance of the integration
    is ``1e-6 psi0`` (the lateral states are proportional to psi0).
    Raises `simulate.LeftDomainError` (with the partial run) when the motion
    leaves the model's validity domain on the way, `WindowError` when
    ``window`` holds fewer than two periods of the shimmy.  ``model``: the
    variant simulated (a `models.Model` or a name; None: ``params.model``,
    the paper's by default); the reference E_r is that variant's [B]
    (Eq. 24)."""
    model = models.resolve(model, params)
    params = params.replace(model=model.name)     # the helpers below read params.model
    for name in ("T", "V_start", "V_end", "a"):
        value = getattr(path, name)
        if not math.isfinite(value):
            raise ValueError(f"path {name} = {value!r} is not finite")
    _check_speeds([path.V_start, path.V_end])
    if path.a == 0 or (path.V_end - path.V_start) / path.a <= 0:
        raise ValueError(f"path: a = {path.a!r} in/s^2 does not take the speed from V_start = "
                         f"{path.V_start!r} to V_end = {path.V_end!r} in/s")
    run_params = params.replace(V0=path.V_start, T=path.T, a=path.a)
    t_end = path.duration
    n_out = int(round(t_end / dt)) + 1
    result = simulate(run_params, t_end, shimmy_initial_state(run_params, psi0, model=model),
                      n_out=n_out, atol=1e-6 * abs(psi0),   # the lateral states scale with psi0
                      model=model)
    if result.left_domain:
        raise LeftDomainError(f"the run along the {path.name} left the model's validity "
                              f"domain: {result.domain_exit.describe()}", result)
    if not result.success:
        hint = " (start from a smaller psi0)" if result.diverged else ""
        raise ArithmeticError(f"the run along the {path.name} failed{hint}: {result.message}")
    t = result.t
    V = path.V_start + path.a * t
    order = np.argsort(V)
    ds = stability_map(params, V[order], [path.T])
    E_r, omega_s = np.empty(V.size), np.empty(V.size)
    E_r[order], omega_s[order] = ds["E_r"].values[0], ds["omega_s"].values[0]
    envelope = abs(psi0) * np.exp(cumulative_trapezoid(E_r, t, initial=0.0))
    psi = result.state("psi")
    peak_t, peak_psi = envelope_peaks(t, psi)
    windows = windowed_growth_rates(result, window)
    Vw = path.V_start + path.a * windows.t
    E_r_w = np.array([shimmy_mode(params, s, path.T).E_r for s in Vw])
    _, N_acc = accelerated_equilibrium(run_params, path.a, model=model)
    loaded = params.replace(N0=N_acc)
    load_shift = np.array([shimmy_mode(loaded, s, path.T).E_r for s in Vw]) - E_r_w
    wkb = wkb_rate_scale(params, Vw, path.T, path.a)
    return AccelerationRun(
        path=path, psi0=float(psi0), result=result, t=t, V=V, psi=psi, E_r=E_r, omega_s=omega_s,
        envelope=envelope, peak_t=peak_t, peak_psi=peak_psi, windows=windows, E_r_windows=E_r_w,
        adiabatic=adiabatic_correction(params, Vw, path.T, path.a),
        quasi_static=np.array([quasi_static_eigenvalue(params, s, path.T, path.a, model=model).real
                               for s in Vw]),
        wkb=wkb, load_shift=load_shift, N_accelerated=N_acc,
        tolerance=wkb + np.abs(load_shift) + ESTIMATOR_FLOOR)


# -- braking and traction ------------------------------------------------------------------

def braking_effect(params: Parameters, V0_grid, T_grid,
                   fractions=BRAKING_FRACTIONS, *, model=None) -> xr.Dataset:
    """The change of the shimmy growth rate E_r of [B] (Eq. 24) over the
    V0-T plane when a constant force ``F_x = fraction x N0`` acts at the
    contact point (braking < 0 < traction), relative to F_x = 0 (the
    reference case with ``params``' other values).

    Returns a Dataset with ``E_r_ref`` (T, V0), ``E_r`` and ``delta_E_r``
    (fraction, T, V0), in 1/s, with coordinates ``fraction``, ``F_x`` (lb),
    ``T`` and ``V0``.  Everything goes through `linear.stability_map`,
    which evaluates the generated [B] with F_x in its parameter vector, of
    the variant ``model`` (None: ``params.model``, the paper's by default).
    A variant with the rolling wheel (spin = rolling) is refused with
    ValueError: its F_x is the slip force, not a parameter; its brake is the
    torque M_b.
    """
    model = models.resolve(model, params)
    if model.options.get("spin") == "rolling":
        raise ValueError(f"the braking study prescribes F_x, which the model {model.name!r} "
                         "derives from the tire's slip: give its brake torque M_b instead")
    params = params.replace(model=model.name)
    fractions = np.asarray(fractions, dtype=float)
    if fractions.ndim != 1 or fractions.size == 0 or not np.all(np.isfinite(fractions)):
        raise ValueError(f"fractions must be a non-empty list of finite numbers, got {fractions!r}")
    reference = stability_map(params.replace(F_x=0.0), V0_grid, T_grid)
    E_r = np.stack([stability_map(params.replace(F_x=f * params.N0), V0_grid, T_grid)["E_r"].values
                    for f in fractions])
    dims = ("fraction", "T", "V0")
    return xr.Dataset(
        {"E_r_ref": (("T", "V0"), reference["E_r"].values,
                     {"units": "1/s", "long_name": "reference E_r (F_x = 0)"}),
         "E_r": (dims, E_r, {"units": "1/s", "long_name": "E_r with F_x"}),
         "delta_E_r": (dims, E_r - reference["E_r"].values[None],
                       {"units": "1/s", "long_name": "change of E_r by F_x"})},
        coords={"fraction": ("fraction", fractions, {"units": "1", "long_name": "F_x / N0"}),
                "F_x": ("fraction", fractions * params.N0, {"units": "lb"}),
                "T": reference["T"], "V0": reference["V0"]},
        attrs={"N0": params.N0, "negligible_rate": NEGLIGIBLE_RATE,
               "model": "[B] of Eq. 24 with B41 += F_x cos(nu)/I_psi (ref. [15])"})


@dataclass(frozen=True)
class BrakingSummary:
    """The numbers behind the braking-traction claim for one F_x.

    ``max_change`` (1/s) the largest |delta E_r| over the plane;
    ``relative_change`` that over the spread (max - min) of the reference
    E_r over the plane; ``checked`` the grid points where |delta E_r| >=
    `NEGLIGIBLE_RATE`, ``agreeing`` how many of them have the paper's sign
    (braking: delta E_r < 0, traction: > 0); ``reversed_points``,
    ``reversed_max`` (1/s) and ``reversed_V0_max`` (in/s) the points of the
    opposite sign, the largest |delta E_r| among them and the highest speed
    at which one occurs.
    """

    fraction: float
    F_x: float
    max_change: float
    relative_change: float
    points: int
    checked: int
    agreeing: int
    reversed_points: int
    reversed_max: float
    reversed_V0_max: float


def braking_summary(ds: xr.Dataset, negligible: float = NEGLIGIBLE_RATE) -> list[BrakingSummary]:
    """`BrakingSummary` of each fraction of a `braking_effect` Dataset."""
    spread = float(np.ptp(ds["E_r_ref"].values))
    V0 = np.broadcast_to(ds["V0"].values[None, :], ds["E_r_ref"].shape)
    out = []
    for k, fraction in enumerate(ds["fraction"].values):
        d = ds["delta_E_r"].values[k]
        paper_sign = np.sign(fraction) * d > 0
        checked = np.abs(d) >= negligible
        reversed_ = ~paper_sign
        out.append(BrakingSummary(
            fraction=float(fraction), F_x=float(ds["F_x"].values[k]),
            max_change=float(np.abs(d).max()), relative_change=float(np.abs(d).max() / spread),
            points=int(d.size), checked=int(checked.sum()),
            agreeing=int((checked & paper_sign).sum()),
            reversed_points=int(reversed_.sum()),
            reversed_max=float(np.abs(d[reversed_]).max()) if reversed_.any() else 0.0,
            reversed_V0_max=float(V0[reversed_].max()) if reversed_.any() else math.nan))
    return out


def braking_grid(params: Parameters, fractions=BRAKING_FRACTIONS, *, model=None) -> xr.Dataset:
    """`braking_effect` on the grid `BRAKING_V0` x `BRAKING_T`."""
    return braking_effect(params, np.linspace(*BRAKING_V0), np.linspace(*BRAKING_T), fractions,
                          model=model)


def critical_trail(params: Parameters, V0: float, T_range: tuple[float, float] = (0.0, 8.0), *,
                   model=None) -> float:
    """The trail (in) at which E_r = 0 at speed V0 (in/s): the stability
    boundary of Fig. 9 of the variant ``model`` (None: ``params.model``),
    unstable below and stable above; E_r must change sign once from
    ``T_range[0]`` to ``T_range[1]`` (refined by Brent's method)."""
    low, high = T_range

    def E_r(T: float) -> float:
        return shimmy_mode(params, V0, T, model=model).E_r

    if not (E_r(low) > 0 > E_r(high)):
        raise ValueError(f"E_r at V0 = {V0!r} in/s does not go from unstable at T = {low!r} in "
                         f"to stable at T = {high!r} in")
    return float(brentq(E_r, low, high, xtol=1e-10))


def standard_runs(params: Parameters, *, model=None) -> list[AccelerationRun]:
    """`acceleration_run` of ``model`` (None: ``params.model``, the paper's by default) along `TAKE_OFF` and `LANDING`."""
    return [acceleration_run(params, path, model=model) for path in (TAKE_OFF, LANDING)]


# -- the claims, in numbers --------------------------------------------------------------

@dataclass(frozen=True)
class AccelerationSummary:
    """The numbers behind the acceleration claim for one `AccelerationRun`.

    ``max_deviation`` (1/s): the largest |simulated - reference E_r| over
    the windows; ``max_ratio``: the largest |deviation|/tolerance;
    ``max_adiabatic`` and ``max_load_shift`` (1/s) the largest of those two
    first-order effects of ``a``; ``E_r_swing`` (1/s) the range of E_r
    along the path; ``envelope_error`` the largest |ln(simulated/predicted
    envelope)| and ``log_growth`` ``int |E_r| dt`` (what the envelope does);
    ``sign_checked``/``sign_agreeing``: windows where |E_r| exceeds the
    tolerance, and how many of them grow (decay) where E_r > 0 (< 0);
    ``crossing_speed`` (in/s) where the reference E_r = 0 on the path and
    ``simulated_crossing_speed`` where the windowed rate changes sign.
    """

    path: PlanePath
    max_deviation: float
    max_ratio: float
    max_adiabatic: float
    max_load_shift: float
    N_accelerated: float
    E_r_swing: float
    envelope_error: float
    log_growth: float
    sign_checked: int
    sign_agreeing: int
    crossing_speed: float | None
    simulated_crossing_speed: float | None

    @property
    def holds(self) -> bool:
        """The claim holds: within the tolerance everywhere and the right sign."""
        return self.max_ratio <= 1.0 and self.sign_agreeing == self.sign_checked


def acceleration_summary(run: AccelerationRun) -> AccelerationSummary:
    """`AccelerationSummary` of a run."""
    rate, E_r = run.windows.rate, run.E_r_windows
    checked = np.abs(E_r) > run.tolerance
    k = np.nonzero(np.signbit(rate[1:]) != np.signbit(rate[:-1]))[0]
    crossing = None
    if k.size:
        i = int(k[0])
        t0 = run.windows.t[i] - rate[i] * (run.windows.t[i + 1] - run.windows.t[i]) / (rate[i + 1] - rate[i])
        crossing = float(run.path.V_start + run.path.a * t0)
    return AccelerationSummary(
        path=run.path, max_deviation=float(np.abs(run.deviation).max()),
        max_ratio=float((np.abs(run.deviation) / run.tolerance).max()),
        max_adiabatic=float(np.abs(run.adiabatic).max()),
        max_load_shift=float(np.abs(run.load_shift).max()), N_accelerated=run.N_accelerated,
        E_r_swing=float(np.ptp(run.E_r)), envelope_error=float(np.abs(run.envelope_error).max()),
        log_growth=float(np.trapezoid(np.abs(run.E_r), run.t)),
        sign_checked=int(checked.sum()),
        sign_agreeing=int((checked & (np.sign(rate) == np.sign(E_r))).sum()),
        crossing_speed=run.crossing_speed, simulated_crossing_speed=crossing)


BOUNDARY_SPEEDS = (400.0, 900.0, 1500.0, 3000.0)
"""Speeds (in/s) at which `report` gives the shift of the stability boundary."""


def _windows_of(runs: list[AccelerationRun]) -> str:
    """The window width(s) of ``runs`` (s), as text."""
    return "/".join(f"{w:g}" for w in sorted({run.windows.window for run in runs}))


def acceleration_report(params: Parameters, runs: list[AccelerationRun]) -> str:
    """Markdown: the acceleration part of "Results of ref. [15] reproduced"."""
    lines = ["### Constant acceleration (full model, Eq. 21, sprung-mass speed V0 + a t)", "",
             f"Simulated growth rate of psi over {_windows_of(runs)} s windows against E_r of the "
             f"{params.perfect_case} (Fig. 9, [B] of Eq. 24 at N0) at the instantaneous speed; tolerance per "
             "window = |d lambda/dt|/omega_s (adiabatic/WKB scale) + |E_r(N0 + delta_N) - "
             "E_r(N0)| (load shift by the d'Alembert force on fork and wheel) + "
             f"{ESTIMATOR_FLOOR} 1/s (estimator and the terms [B] drops).", ""]
    verdicts = []
    for run in runs:
        s = acceleration_summary(run)
        p = s.path
        cross = "no crossing" if s.crossing_speed is None else \
            f"E_r = 0 at V0 = {s.crossing_speed:.1f} in/s (simulated growth changes sign at " + \
            ("-" if s.simulated_crossing_speed is None else f"{s.simulated_crossing_speed:.1f}") + " in/s)"
        lines += [
            f"- {p.name}: T = {p.T:g} in, V0 {p.V_start:g} -> {p.V_end:g} in/s at a = {p.a:+g} in/s^2 "
            f"({p.a / params.g:+.2f} g, {p.duration:.2f} s); reference E_r from "
            f"{run.E_r.min():+.2f} to {run.E_r.max():+.2f} 1/s; {cross}.",
            f"  - simulated - reference rate: max {s.max_deviation:.3f} 1/s "
            f"({100 * s.max_deviation / s.E_r_swing:.1f} % of the E_r swing along the path), "
            f"at most {100 * s.max_ratio:.0f} % of the tolerance; adiabatic lag <= "
            f"{s.max_adiabatic:.3f} 1/s, load shift (N = {s.N_accelerated:.1f} lb) <= "
            f"{s.max_load_shift:.3f} 1/s.",
            f"  - envelope: |ln(simulated/predicted)| <= {s.envelope_error:.2f} while "
            f"int |E_r| dt = {s.log_growth:.2f}; decays where E_r < 0 and grows where E_r > 0 "
            f"in {s.sign_agreeing} of {s.sign_checked} windows with |E_r| > tolerance."]
        verdicts.append(s.holds)
    lines += ["", "Paper: \"The effect of acceleration on shimmy motion was found to be negligible\" -- "
              + ("reproduced." if all(verdicts) else "NOT reproduced (see above).")]
    return "\n".join(lines)


def braking_report(params: Parameters, ds: xr.Dataset, *, model=None) -> str:
    """Markdown: the braking-traction part of "Results of ref. [15] reproduced"
    (for the variant ``model``; None: ``params.model``, the paper's by default)."""
    params = params.replace(model=models.resolve(model, params).name)
    summaries = braking_summary(ds)
    V0 = ds["V0"].values
    lines = ["### Braking and traction forces ([B] of Eq. 24 with B41 += F_x cos(nu)/I_psi)", "",
             f"Grid: V0 {V0[0]:g}-{V0[-1]:g} in/s x T {ds['T'].values[0]:g}-{ds['T'].values[-1]:g} in "
             f"({summaries[0].points} points); reference E_r from {ds['E_r_ref'].values.min():.2f} "
             f"to {ds['E_r_ref'].values.max():.2f} 1/s; a change below {NEGLIGIBLE_RATE} 1/s "
             "counts as negligible.", "",
             "| F_x / N0 | F_x (lb) | max abs(delta E_r) (1/s) | / reference spread | paper's sign "
             "(non-negligible points) | reversed points: max abs(delta E_r), V0 <= | "
             + " | ".join(f"dT_crit at {v:g} in/s" for v in BOUNDARY_SPEEDS) + " |",
             "|---|---|---|---|---|---|" + "---|" * len(BOUNDARY_SPEEDS)]
    T_ref = [critical_trail(params.replace(F_x=0.0), v) for v in BOUNDARY_SPEEDS]
    holds = True
    for s in summaries:
        shifted = [critical_trail(params.replace(F_x=s.F_x), v) - t for v, t in zip(BOUNDARY_SPEEDS, T_ref)]
        reversed_ = "none" if s.reversed_points == 0 else \
            f"{s.reversed_points}: {s.reversed_max:.3f}, {s.reversed_V0_max:g} in/s"
        lines.append(f"| {s.fraction:+g} | {s.F_x:+.0f} | {s.max_change:.3f} | "
                     f"{100 * s.relative_change:.1f} % | {s.agreeing} of {s.checked} | {reversed_} | "
                     + " | ".join(f"{d:+.3f} in" for d in shifted) + " |")
        holds &= s.agreeing == s.checked and s.relative_change < SMALL_CHANGE
    reversed_V0 = max((s.reversed_V0_max for s in summaries if s.reversed_points), default=None)
    lines += ["", "Reference boundary T_crit (in): " + ", ".join(
        f"{t:.3f} at {v:g} in/s" for v, t in zip(BOUNDARY_SPEEDS, T_ref)) + "; dT_crit < 0: the "
        "boundary moves to smaller trails, the stable region (above it) grows.", "",
        "Paper: \"Braking forces stabilized the system, traction forces destabilized it. These "
        "changes, however, were so small ... as to be negligible\" -- "
        + ("reproduced" if holds else "NOT reproduced")
        + ("" if reversed_V0 is None else
           f" (the sign is reversed only at V0 <= {reversed_V0:g} in/s, by at most "
           f"{max(s.reversed_max for s in summaries):.3f} 1/s)")
        + f"; criteria: the paper's sign wherever |delta E_r| >= {NEGLIGIBLE_RATE} 1/s, and "
        f"max |delta E_r| < {SMALL_CHANGE:g} x the reference spread."]
    return "\n".join(lines)


REPORT_TITLE = "## Results of ref. [15] reproduced"


# -- registered claims (`wheelshimmy.claims`; the report's table and tests/test_claims.py) --

@lru_cache(maxsize=4)
def _cached_runs(params: Parameters) -> tuple[AccelerationRun, ...]:
    return tuple(standard_runs(params))


@lru_cache(maxsize=4)
def _cached_braking(params: Parameters) -> tuple[BrakingSummary, ...]:
    return tuple(braking_summary(braking_grid(params)))


SMALL_CHANGE = 0.05
"""The braking-traction change of E_r counts as small beside the reference
case when its largest value is below this fraction of the spread of the
reference E_r over the plane (a twentieth: the boundary then moves by a
fraction of an inch of trail, Fig. "braking")."""


@claim("ref15-acceleration-negligible", figure="acceleration",
       source="Section 3, The Effect of Accelerations and Braking-Traction Forces ([15])",
       text="The effect of acceleration on shimmy motion was found to be negligible: the shimmy "
            "follows the growth rate of the reference case at the instantaneous speed.")
def _acceleration_negligible(params: Parameters) -> Measurement:
    summaries = [acceleration_summary(run) for run in _cached_runs(params)]
    worst = max(s.max_ratio for s in summaries)
    detail = "; ".join(
        f"{s.path.name} (T = {s.path.T:g} in, {s.path.V_start:g} -> {s.path.V_end:g} in/s, "
        f"a = {s.path.a:+g} in/s^2): max |simulated - E_r| = {s.max_deviation:.3f} 1/s = "
        f"{100 * s.max_deviation / s.E_r_swing:.1f} % of the E_r swing" for s in summaries)
    return Measurement(worst, "of the tolerance", "<= 1", worst <= 1.0,
                       detail + "; tolerance = |d lambda/dt|/omega_s + load shift + "
                       f"{ESTIMATOR_FLOOR} 1/s, full model, 0.2 s windows")


@claim("ref15-acceleration-follows-stability", figure="acceleration",
       source="Section 3, The Effect of Accelerations and Braking-Traction Forces ([15])",
       text="The shimmy motion decayed whenever the point defined by the instantaneous velocity "
            "and the trail was in a stable region of Figure 9, and increased whenever the point "
            "was in an unstable region.")
def _acceleration_follows(params: Parameters) -> Measurement:
    summaries = [acceleration_summary(run) for run in _cached_runs(params)]
    wrong = sum(s.sign_checked - s.sign_agreeing for s in summaries)
    checked = sum(s.sign_checked for s in summaries)
    return Measurement(wrong, "windows", "== 0", wrong == 0,
                       f"windows where the simulated growth has the other sign than E_r, of "
                       f"{checked} with |E_r| > tolerance on the take-off and landing paths")


def _sign_claim(params: Parameters, braking: bool) -> Measurement:
    summaries = [s for s in _cached_braking(params) if (s.fraction < 0) == braking]
    wrong = sum(s.checked - s.agreeing for s in summaries)
    checked = sum(s.checked for s in summaries)
    reversed_ = [s for s in summaries if s.reversed_points]
    note = "" if not reversed_ else (
        f"; opposite sign only where negligible: at most {max(s.reversed_max for s in reversed_):.3f} "
        f"1/s, V0 <= {max(s.reversed_V0_max for s in reversed_):g} in/s")
    forces = ", ".join(f"{s.fraction:+g}" for s in summaries)
    return Measurement(wrong, "grid points", "== 0", wrong == 0,
                       f"points where F_x/N0 = {forces} changes E_r the other way, of {checked} where "
                       f"|delta E_r| >= {NEGLIGIBLE_RATE} 1/s ({BRAKING_V0[2]} x {BRAKING_T[2]} grid)"
                       + note)


@claim("ref15-braking-stabilises", figure="braking",
       source="Section 3, The Effect of Accelerations and Braking-Traction Forces ([15])",
       text="Braking forces stabilized the system (the torque of the force when the tire is "
            "deflected sideways).")
def _braking_stabilises(params: Parameters) -> Measurement:
    return _sign_claim(params, braking=True)


@claim("ref15-traction-destabilises", figure="braking",
       source="Section 3, The Effect of Accelerations and Braking-Traction Forces ([15])",
       text="Traction forces destabilized the system.")
def _traction_destabilises(params: Parameters) -> Measurement:
    return _sign_claim(params, braking=False)


@claim("ref15-braking-small", figure="braking",
       source="Section 3, The Effect of Accelerations and Braking-Traction Forces ([15])",
       text="These changes were so small (for the cases examined) as to be negligible when "
            "compared to the shimmy behavior associated with the reference case.")
def _braking_small(params: Parameters) -> Measurement:
    summaries = _cached_braking(params)
    worst = max(summaries, key=lambda s: s.relative_change)
    return Measurement(worst.relative_change, "of the reference E_r spread", f"< {SMALL_CHANGE}",
                       worst.relative_change < SMALL_CHANGE,
                       f"largest |delta E_r| = {worst.max_change:.3f} 1/s at F_x = {worst.fraction:+g} N0; "
                       f"|F_x| <= {max(abs(s.fraction) for s in summaries):g} N0")
