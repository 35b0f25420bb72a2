"""The full model's periodic rolling orbit and the Floquet exponents of its shimmy.

An unbalanced (e1) or out-of-round (e3) wheel rolling straight does not roll
steadily: the wheel's own rotation drives heave and spin at omega_c = V0/R_e,
and the normal load oscillates (Eqs. 28-30).  That motion is a periodic
solution of the full model (Eq. 21) with psi = 0, of period one wheel
revolution, P = 2 pi R_e / V0.  Shimmy is the stability of that orbit to
lateral perturbations: the Floquet exponents (Eq. 31) of the full model's
lateral variational equation along it.  This is the full-model counterpart of
the paper's Floquet analysis of Eq. 24 (``floquet.shimmy_exponents``), which
replaces the orbit by its load N(t) = N0 + delta_N cos(omega t) acting
through the tire constants and keeps everything else at steady rolling.

``rolling_orbit``: the orbit by shooting
----------------------------------------
The full model has no longitudinal tire law, so the free wheel is not held at
V0/R_e: the suspension damper C_s dissipates the imbalance-driven heave
energy, which comes out of the spin (theta'' ~ -5 rad/s^2 at 2200 in/s).  On
the road the tire supplies it through its rolling resistance, a small
backward force at the contact point.  The orbit is therefore sought together
with the constant contact-point force F_x (lb) that keeps the mean spin at
V0/R_e: four unknowns (eta, eta', theta' at theta = 0, and F_x) for four
conditions after one period P (eta, eta' and theta' return, theta has turned
by -2 pi), solved by ``scipy.optimize.root`` (MINPACK hybrd) on the compiled
Radau IIA integrator of ``simulate`` (rtol 1e-12).  The perfect wheel gives
steady rolling with F_x = 0.

``orbit_exponents``: the lateral Floquet exponents
--------------------------------------------------
With e2 = 0 and beta = 0 the model is mirror symmetric (psi -> -psi with
the lateral states), so the orbit lies in the invariant subspace where the
lateral states Delta, psi_t, psi, psi' vanish, and at first order their
variations decouple from those of heave and spin.  Their variational
equation is ``y' = J_lat(x(t)) y`` with J_lat the lateral block of the
generated analytic Jacobian (``full_model.jacobian``) along the orbit x(t)
(a cubic spline through 4096 samples per period); its monodromy is
``floquet.converged_monodromy`` (4th-order Gauss-Magnus, E_max converged to
``e_tol`` by step doubling, Liouville-checked).  The heave/spin block is left
out on purpose: an autonomous orbit always has the multiplier 1 (a shift
along the orbit), which would mask every stable shimmy exponent.

What Eq. 24 leaves out (measured along omega_c = 2 omega_s, Fig. 16, paper
wheel with e1 = 0.25 in): the full model's E_max is 0.2-0.46 1/s above Eq.
24's at T = 2-5 in.  About half of that is the trail following the tire
deflection, dT = -(N - N0) tan(nu)/K_T (Eq. 24 with that T(t) moves 0.15-0.23
1/s towards the full model); the rest is the eccentric-mass terms of Eq. 12
(the wheel mass centre off the axle modulates the steering inertia and the
gyroscopic coupling at omega_c), -0.05 to +0.32 1/s.  Simulations of the
full model agree with ``orbit_exponents`` (tests/test_orbit.py).
"""
from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass

import numpy as np
from scipy import optimize
from scipy.interpolate import CubicSpline

from . import models
from .floquet import FloquetResult, converged_monodromy
from .params import ParameterError, Parameters
from .simulate import STATE_NAMES, simulate
from .validity import check_load_cycle

LATERAL = tuple(STATE_NAMES.index(n) for n in ("Delta", "psi_t", "psi", "psi_dot"))
"""Indices of the lateral states in the full model's state vector."""
_ETA, _THETA, _ETA_DOT, _THETA_DOT = (STATE_NAMES.index(n)
                                      for n in ("eta", "theta", "eta_dot", "theta_dot"))

SAMPLES = 4096
"""Orbit samples per period behind the spline of x(t)."""
RTOL, ATOL = 1e-12, 1e-13
"""Integration tolerances of the orbit."""


@dataclass(frozen=True, eq=False)
class RollingOrbit:
    """The periodic rolling motion of the full model with psi = 0.

    params : the wheel, with ``F_x`` replaced by the force that holds the spin
        (free spin; unchanged for spin = rolling).
    F_x : that constant contact-point force (lb; < 0 is a rolling resistance);
        for spin = rolling the mean of the slip force F_x over the orbit.
    period : one wheel revolution (s): P = 2 pi R_e / V0 for the free spin,
        found by the shooting for spin = rolling (the slip that holds the
        rolling resistance makes the wheel turn a little slower).
    t, x : (SAMPLES + 1,) times (s) over one period from theta = 0 and the
        states (SAMPLES + 1, 8) in `STATE_NAMES` order.
    N : (SAMPLES + 1,) normal load (lb) along the orbit.
    residual : the largest periodicity residual of the shooting (eta in in,
        eta' R_e/V0 in, theta' rad/s, theta rad).
    evaluations : one-period integrations the shooting needed.
    mu1_zero : the load (lb) at which mu1 (Eq. 22) changes sign on the
        orbit, NaN if it does not (allowed and reported, as for Eq. 24).
    """

    params: Parameters
    F_x: float
    period: float
    t: np.ndarray
    x: np.ndarray
    N: np.ndarray
    residual: float
    evaluations: int
    mu1_zero: float = math.nan
    model: models.Model = dataclasses.field(default_factory=models.get)
    """The model variant whose full model the orbit is of."""

    def state(self, name: str) -> np.ndarray:
        """The samples of state ``name`` (one of `STATE_NAMES`)."""
        if name not in STATE_NAMES:
            raise ValueError(f"state {name!r} is not one of {', '.join(STATE_NAMES)}")
        return self.x[:, STATE_NAMES.index(name)]

    @property
    def x0(self) -> np.ndarray:
        """The state on the orbit at theta = 0 (a copy): a start without transient."""
        return self.x[0].copy()


@dataclass(frozen=True, eq=False)
class OrbitExponents:
    """Floquet exponents of the lateral variational equation along a `RollingOrbit`.

    e_max : the largest growth-decay rate E_max (1/s, Eq. 31); > 0: shimmy.
    change : the last step-doubling change of E_max (1/s), an error bound.
    floquet : the `floquet.FloquetResult` of the lateral 4 x 4 monodromy.
    orbit : the orbit.
    """

    e_max: float
    change: float
    floquet: FloquetResult
    orbit: RollingOrbit


def check_symmetric(params: Parameters) -> None:
    """Raise ``ParameterError`` unless ``params`` allow a rolling orbit:
    e2 = 0, beta = 0 (mirror symmetry), delta_p = 0 (no road wave), V0 > 0."""
    asymmetric = [f"{name} = {getattr(params, name)!r}" for name in ("e2", "beta")
                  if getattr(params, name) != 0.0]
    if asymmetric:
        raise ParameterError(
            f"{', '.join(asymmetric)}: the rolling orbit is computed for mirror-symmetric "
            "wheels only (e2 = 0, beta = 0), where it keeps psi = 0 and the lateral "
            "variations decouple")
    if params.delta_p != 0.0:
        raise ParameterError(
            f"delta_p = {params.delta_p!r}: a road wave has its own period lam/V0, not one "
            "wheel revolution; the rolling orbit covers the wheel's irregularities e1, e3")
    if not params.V0 > 0.0:
        raise ParameterError(f"V0 = {params.V0!r} in/s: the rolling orbit needs V0 > 0")


def _start(z) -> np.ndarray:
    x0 = np.zeros(len(STATE_NAMES))
    x0[_ETA], x0[_ETA_DOT], x0[_THETA_DOT] = z[0], z[1], z[2]
    return x0


def rolling_orbit(params: Parameters, *, samples: int = SAMPLES, model=None) -> RollingOrbit:
    """The full model's periodic rolling orbit (psi = 0) and the F_x holding its spin.

    ``model``: a `models.Model` or a registered name (None: ``params.model``, the paper's by default).
    Shooting over one wheel revolution (module docstring): unknowns eta, eta',
    theta' at theta = 0 and the contact-point force F_x; ``params.F_x`` is
    replaced.  For a model with spin = rolling the tire's slip force holds
    the spin, so no F_x is calibrated: the fourth unknown is the period
    (theta turns by -2 pi in it).  Needs e2 = 0, beta = 0, delta_p = 0 (``ParameterError``
    otherwise).  The orbit must stay in the validity domain: N > 0 and the
    tire constants of Eq. 22 > 0 at its lowest and highest load
    (`check_orbit_loads`, ``LoadRangeError``; mu1 changing sign is reported
    in ``mu1_zero``); when the shooting fails and the steady load of
    Eqs. 28-30 (`loads.normal_load`) already leaves the domain, that is
    the ``LoadRangeError`` raised.  Raises ``RuntimeError`` if the shooting
    does not converge otherwise or the orbit leaves the symmetric subspace.
    """
    check_symmetric(params)
    model = models.resolve(model, params)
    try:
        return _shoot(params, samples, model)
    except RuntimeError:
        _check_linear_load(params)
        raise


def _check_linear_load(params: Parameters) -> None:
    """``LoadRangeError`` if the first-order load of the irregularities
    (Eqs. 28-30) leaves the domain: the likely reason a shooting failed."""
    from .loads import normal_load

    for source, active in (("imbalance", params.e1 != 0.0), ("out_of_round", params.e3 != 0.0)):
        if active:
            normal_load(params, source)


def check_orbit_loads(orbit: RollingOrbit) -> float:
    """Raise ``LoadRangeError`` unless N > 0 and the tire constants of
    Eq. 22 are > 0 between the orbit's lowest and highest load (exact: they
    are linear in N); returns the load (lb) at which mu1 changes sign on the
    orbit, NaN if it does not."""
    p = orbit.params
    cycle = check_load_cycle(
        p, p.V0, float(orbit.N.min()), float(orbit.N.max()), allow_mu1=True,
        where=f"on the rolling orbit (N from {orbit.N.min():.6g} to {orbit.N.max():.6g} lb over one "
              f"wheel revolution, e1 = {p.e1:.6g} in, e3 = {p.e3:.6g} in, V0 = {p.V0:.6g} in/s)")
    return cycle.mu1_zero


def _shoot(params: Parameters, samples: int, model: models.Model) -> RollingOrbit:
    """`rolling_orbit` after the symmetry check."""
    rolling = model.options["spin"] == "rolling"
    revolution = 2.0 * math.pi * params.R_e / params.V0
    spin_scale = params.R_e / params.V0

    def run_over(z, t_eval=None):
        """(wheel, period, run) of the unknowns z = (eta, eta', theta', F_x or period)."""
        wheel = params if rolling else params.replace(F_x=float(z[3]))
        period = float(z[3]) * revolution if rolling else revolution
        if not period > 0.0:
            raise RuntimeError(f"rolling orbit: the shooting tried a period of {period:.3g} s")
        t_eval = np.array([0.0, period]) if t_eval is None else t_eval * period
        run = simulate(wheel, period, _start(z), t_eval=t_eval, rtol=RTOL, atol=ATOL,
                       model=model)
        if not run.success:
            raise RuntimeError(f"rolling orbit: {run.message}")
        return wheel, period, run

    def residual(z):
        x0 = _start(z)
        x1 = run_over(z)[2].x[-1]
        return [x1[_ETA] - x0[_ETA], (x1[_ETA_DOT] - x0[_ETA_DOT]) * spin_scale,
                x1[_THETA_DOT] - x0[_THETA_DOT], x1[_THETA] + 2.0 * math.pi]

    guess = [params.eta0, 0.0, -params.V0 / params.R_e, 1.0 if rolling else 0.0]
    solution = optimize.root(residual, guess, method="hybr", options={"xtol": 1e-13})
    worst = float(np.max(np.abs(solution.fun)))
    if not solution.success and worst > 1e-10:
        raise RuntimeError(f"rolling orbit at V0 = {params.V0:g} in/s, T = {params.T:g} in not "
                           f"found: {solution.message} (residual {worst:.3g})")
    wheel, period, run = run_over(solution.x, np.linspace(0.0, 1.0, samples + 1))
    t = run.t
    drift = float(np.max(np.abs(run.x[:, list(LATERAL)])))
    if drift != 0.0:
        raise RuntimeError(f"rolling orbit left psi = 0 (lateral states up to {drift:.3g}): "
                           "the model is not mirror symmetric with these parameters")
    F_x = (float(np.mean(run.outputs("F_x")[:-1])) if rolling else wheel.F_x)
    orbit = RollingOrbit(params=wheel, F_x=F_x, period=period, t=t, x=run.x,
                         N=run.outputs("N"), residual=worst, evaluations=int(solution.nfev),
                         model=model)
    return dataclasses.replace(orbit, mu1_zero=check_orbit_loads(orbit))


def lateral_matrix(orbit: RollingOrbit, params: Parameters | None = None):
    """``A(t)``: the lateral block of the orbit's model's ``full_model.jacobian``
    along the orbit (1/s).

    ``params`` (default ``orbit.params``) are the parameters the Jacobian is
    evaluated with -- e.g. the orbit's with e1 = 0 to take the eccentric-mass
    terms out of the lateral equations while keeping the orbit's motion.
    """
    full_model = orbit.model.full_model
    spline = CubicSpline(orbit.t, orbit.x, axis=0)
    p = (orbit.params if params is None else params).vector(full_model.PARAM_NAMES)
    jacobian = np.empty((len(STATE_NAMES), len(STATE_NAMES)))
    rows = np.array(LATERAL)

    def A(t):
        full_model.jacobian(t, np.ascontiguousarray(spline(t)), p, jacobian)
        return jacobian[rows[:, None], rows]

    return A


def orbit_exponents(params: Parameters, *, e_tol: float = 1e-6,
                    orbit: RollingOrbit | None = None, model=None) -> OrbitExponents:
    """E_max (Eq. 31) of the full model's shimmy along its rolling orbit.

    params : the wheel (V0, T and the irregularities e1, e3; e2 = beta =
        delta_p = 0).  orbit : a `rolling_orbit` of it, computed if not given
        (of ``model``, a `models.Model` or a name; None: ``params.model``, the paper's by default).
    e_tol : E_max accuracy (1/s), by step doubling.

    Without irregularities the orbit is steady rolling and E_max is the
    largest real part of the full model's lateral eigenvalues there.
    Raises ``LoadRangeError`` for an orbit outside the validity domain
    (`check_orbit_loads`; `rolling_orbit` for the other errors).
    """
    orbit = rolling_orbit(params, model=model) if orbit is None else orbit
    check_orbit_loads(orbit)
    result, change = converged_monodromy(lateral_matrix(orbit), orbit.period, e_tol)
    return OrbitExponents(e_max=result.e_max, change=change, floquet=result, orbit=orbit)
