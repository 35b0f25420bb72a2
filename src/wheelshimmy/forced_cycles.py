"""The nonlinear forced response of an out-of-true or unbalanced wheel
(issue 13, section 3): the steady shimmy of Fig. 10 as a periodic orbit of
the full model, found by shooting and continued in the forward speed.

The forced system
-----------------
A wheel with a wobble ``beta`` (Fig. 3), an imbalance ``e1``, ``e2`` or an
out-of-round tire ``e3`` makes the full model (Eq. 21) depend on the wheel
angle ``theta``.  The states kept are those of `hopf.RollingSystem`,
``u = [Delta, psi_t, psi, eta, psi', eta']`` (in, rad, rad, in, rad/s,
in/s); the wheel angle is imposed, ``theta = -omega_c t`` and
``theta' = -omega_c``, ``omega_c = V0/R_e`` (Eq. 23, Eq. 26), so the
system ``u' = f(t, u)`` is non-autonomous through ``theta(t)`` and has the
period ``2 pi / omega_c`` exactly.  ``f`` and its Jacobian are the variant's
generated ``rhs`` and ``jacobian`` rows and columns of those states
(`wheelshimmy.models`).

Why the spin is held: in the free-spin variants nothing restores the spin
(``F_x`` is prescribed, there is no longitudinal slip law), and the road
loads on a wobbling wheel have a mean torque about its axle of order
``beta^2`` (`forced.DEFAULT_BETA`), so a free wheel slowly spins down under
its own steady shimmy and the 8-state model has no exactly periodic
response: its forcing frequency drifts.  Holding ``theta' = -V0/R_e`` is the
rolling condition the paper itself imposes to obtain Eq. 24 (and Fig. 10's
forcing at ``omega_c``): the wheel rolls without longitudinal slip at the
imposed speed.  By the mirror symmetry z -> -z the spin perturbation is
``O(beta^2)``, so at small ``beta`` holding it changes nothing at first
order (the linear theory of `forced.wobble_amplitudes` is this system's
linearisation); at finite ``beta`` it is the paper's rolling condition.

The response
------------
`forced_response` solves ``x(2 pi/omega_c; x0) = x0`` by Newton
(`numerics.cycles.forced_orbit`) from the linear response of
`forced.wobble_amplitudes` (a cold start at large ``beta`` is continued in
``beta`` from a small one, `forced_response_at`); `forced_branch`
continues it in ``V0`` by pseudo-arclength (`numerics.continuation.
continue_forced`), locating the folds of the response curve (its jumps).
The Floquet multipliers of each orbit are the eigenvalues of its monodromy
``Phi(2 pi/omega_c)``; the orbit is stable when all lie inside the unit
circle.  The amplitude is ``|psi_1|``, the modulus of the first harmonic of
``psi`` at ``omega_c`` -- the quantity of Fig. 10 (``|psi_ss|``) and of the
least-squares fit of `forced.wobble_response_simulated` -- from the
discrete Fourier transform of ``SAMPLES`` equally spaced samples of the
orbit (exact for a periodic orbit up to aliasing of harmonic ``SAMPLES-1``);
``max |psi|`` is recorded too.

Symmetry: ``beta -> -beta`` is the wheel turned by half a revolution
(``R_z(theta + pi) R_x(beta) = R_z(theta) R_x(-beta) R_z(pi)`` and the
wheel is symmetric about its axis), a time shift by half a period, so the
first harmonic is odd in ``beta`` and ``|psi_1| / beta = |Y_psi| (1 +
O(beta^2))``: the nonlinear response departs from the linear curves of
Fig. 10 by a relative amount of order ``beta^2`` (tests/test_forced_cycles.py
checks both the limit and the ``beta^2`` law).

The flow
--------
``ForcedFlow`` is ``flow(x0, s, T) -> (x(T), Phi(T))`` of `numerics.cycles`
for a non-autonomous system from ``t = 0``: SciPy's ``solve_ivp`` (Radau
with the generated Jacobian) on the state and its variational equation.
`numerics.cycles.ScipyFlow` is the same for an autonomous ``f(x, p)`` and
cannot take ``theta(t)``.  ``CompiledForcedFlow`` (the default) is the same
flow compiled: the variant's rendered module ``forced_flow``
(``derivation/templates/forced_flow.py.in``) running the Radau IIA of
`numerics.radau`.  Any flow with this interface plugs into `forced_response`
and `forced_branch` through their ``flow`` argument.

Validity: every orbit's load cycle is checked (`validity.check_load_cycle`:
N > 0 and the tire constants of Eq. 22 > 0 over the extreme loads of the
orbit); a branch ends at the first orbit that leaves the domain, with that
message as its ``stop_reason``.

Numbers (friction variant, N0 = 3100 lb, mu = 0.8; shared 2-core machine)
-------------------------------------------------------------------------
* One period with the variational equation (T = 6 in, V0 = 1000 in/s,
  rtol 1e-9): 0.49 s with `ForcedFlow`, 0.021 s compiled (458 steps; the two
  agree to 1e-13); compiling ``forced_flow`` once per variant ~40 s (cached).
* Against the linear theory (`forced.wobble_amplitudes`, complex psi_1/beta
  against Y_psi): 1.5e-8 relative at beta = 1e-6 rad at the sharp T = 6 in
  resonance (1194 in/s), 1.6e-11 at T = 8 in, 800 in/s; the difference is
  1.46e4 beta^2 at T = 6 in, 1194 in/s and 1.54e3 beta^2 at T = 8 in, 1300
  in/s (constant to 1 % from beta = 1e-4 to 4e-3 there).
* Against long simulations of the 8-state model (SciPy Radau on the
  generated kernels, from steady rolling): the rolling variant (slip law,
  f_r = 0) at beta = 0.03, T = 8 in, 1300 in/s: -0.20 % (the response is
  1.9 % above the linear theory); the friction variant at beta = 2e-3:
  +0.009 %.  The free-spin friction variant at beta = 0.02 spins down by
  5.5 % of omega_c within 1.2 s there, so it has no steady response to
  compare with at finite wobble (see "Why the spin is held").
* The nonlinear Fig. 10 at T = 6 in (`figures_forced_nonlinear`): at
  beta = 1e-4 rad the peak is the linear 13.20 at 1194 in/s; at 0.01 rad
  it is 12.0 near 1155 in/s; at 0.03 rad it leans to 7.98 near 1037 in/s
  and folds at V0 = 1064.944 and 1029.186 in/s: between them three
  responses, the middle one unstable (a multiplier crosses +1 at each fold,
  to 1e-15), so the steady shimmy jumps.  Branches of 93-139 points over
  200-2500 in/s take 28-32 s (71 s with the machine loaded).
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from scipy.integrate import solve_ivp

from . import models, validity
from .numerics import continuation, cycles, radau
from .numerics.equilibria import NoConvergence
from .hopf import check_fields
from .params import Parameters

CYCLIC = "theta"
"""The wheel angle, imposed: ``theta = -omega_c t``."""
SPIN = "theta_dot"
"""The spin rate, held at ``-omega_c = -V0/R_e`` (Eq. 23)."""
STEADY = ("delta_p", "a", "F_x")
"""Fields that must be 0: a road of its own wavelength forces at another
period, an acceleration changes omega_c in time, and a longitudinal force is
not part of the held rolling condition."""
IRREGULARITIES = ("beta", "e1", "e2", "e3")
"""The wheel-fixed irregularities that force at omega_c (at least one != 0)."""
SAMPLES = 256
"""Samples per period for the amplitude (first harmonic, max |psi|) and loads."""
RTOL = 1e-9
"""Relative tolerance of the default flow."""


class ForcedSystem:
    """The full model of the variant ``model`` with the wheel angle imposed
    (module docstring), free in the fields ``names`` (default ``("V0",)``).

    ``f(t, u, s)`` and ``jac(t, u, s)`` (the generated ``rhs`` and
    ``jacobian`` rows and columns of `states`) take the scaled parameters
    ``s = values / scale``, ``scale`` the fields' values in ``params``;
    ``s0`` the scaled values of ``params``.  ``period(s) = 2 pi R_e / V0``
    (s).  Each parameter value is validated (`Parameters.replace`).

    The states are scaled too: the flow works on ``z = (u - u_ref) / ustate``
    with ``u_ref`` steady rolling (``eta = eta0``) and ``ustate`` a typical
    size of each state's response (`state_scale`), so that the shooting
    unknowns, the tolerances and the arclength are comparable across states
    of very different units and sizes (``eta0`` is inches, ``psi`` may be
    1e-6 rad).  `unscale` and `rescale` convert.

    With ``forced=False`` a perfect wheel is allowed: the autonomous system
    of `hopf.RollingSystem` in this time-dependent form (`shimmy_map`).

    Raises ValueError if a field of `STEADY` is non-zero or free, no field
    of `IRREGULARITIES` is non-zero (unless ``forced=False``), or a name is
    not a field.
    """

    def __init__(self, params: Parameters, names=("V0",), model=None,
                 state_scale: np.ndarray | None = None, forced: bool = True):
        self.model = models.resolve(model, params)
        self.kernels = self.model.full_model
        self.params, self.names = params, tuple(names)
        check_fields(params, self.names, STEADY, free="the forced response",
                     fixed="the response at the wheel's rotation rate")
        if forced and not any(getattr(params, name) != 0 for name in IRREGULARITIES):
            raise ValueError("beta = e1 = e2 = e3 = 0: a perfect wheel is not forced "
                             "(give a wobble beta or an imbalance)")
        full = self.kernels.STATE_NAMES
        self.states = tuple(s for s in full if s not in (CYCLIC, SPIN))
        self._keep = np.array([full.index(s) for s in self.states])
        self._n_full = len(full)
        self._theta, self._spin = full.index(CYCLIC), full.index(SPIN)
        self.scale = np.array([abs(getattr(params, n)) or 1.0 for n in self.names])
        self.s0 = np.array([getattr(params, n) for n in self.names]) / self.scale
        self.u_ref = np.zeros(len(self.states))
        self.u_ref[self.states.index("eta")] = params.eta0
        self.ustate = (default_state_scale(params, self.states) if state_scale is None
                       else np.asarray(state_scale, dtype=float))
        self._cache: dict[bytes, tuple[Parameters, np.ndarray]] = {}

    # -- parameters and states ----------------------------------------------

    def _at(self, s) -> tuple[Parameters, np.ndarray]:
        s = np.asarray(s, dtype=float)
        key = s.tobytes()
        hit = self._cache.get(key)
        if hit is None:
            if len(self._cache) > 256:
                self._cache.clear()
            par = self.params.replace(**dict(zip(self.names, (float(v) for v in s * self.scale))))
            hit = self._cache[key] = (par, par.vector(self.kernels.PARAM_NAMES))
        return hit

    def parameters(self, s) -> Parameters:
        """The validated Parameters at scaled values ``s``."""
        return self._at(s)[0]

    def omega_c(self, s) -> float:
        """The wheel's rotation rate V0/R_e (rad/s, Eq. 26)."""
        par = self._at(s)[0]
        return par.V0 / par.R_e

    def period(self, s) -> float:
        """The forcing period ``2 pi / omega_c`` (s)."""
        return 2 * math.pi / self.omega_c(s)

    def unscale(self, z) -> np.ndarray:
        """Physical states ``u`` of scaled ones ``z`` (last axis the states)."""
        return self.u_ref + np.asarray(z) * self.ustate

    def rescale(self, u) -> np.ndarray:
        """Scaled states ``z`` of physical ones ``u``."""
        return (np.asarray(u) - self.u_ref) / self.ustate

    def full_state(self, t, u, s) -> np.ndarray:
        """The model's 8-state vector at time ``t`` (s): ``u`` in the kept
        states, ``theta = -omega_c t``, ``theta' = -omega_c``."""
        w = self.omega_c(s)
        x = np.zeros(self._n_full)
        x[self._keep] = u
        x[self._theta] = -w * t
        x[self._spin] = -w
        return x

    # -- the vector field in scaled states ----------------------------------

    def f(self, t, z, s) -> np.ndarray:
        out = np.empty(self._n_full)
        self.kernels.rhs(t, self.full_state(t, self.unscale(z), s), self._at(s)[1], out)
        return out[self._keep] / self.ustate

    def jac(self, t, z, s) -> np.ndarray:
        out = np.empty((self._n_full, self._n_full))
        self.kernels.jacobian(t, self.full_state(t, self.unscale(z), s), self._at(s)[1], out)
        J = out[np.ix_(self._keep, self._keep)]
        return J * self.ustate[None, :] / self.ustate[:, None]

    def outputs(self, t, u, s) -> dict[str, float]:
        """The generated outputs (N, F_t, M_t, ...) at physical states ``u``."""
        out = np.empty(len(self.kernels.OUTPUT_NAMES))
        self.kernels.outputs(t, self.full_state(t, u, s), self._at(s)[1], out)
        return dict(zip(self.kernels.OUTPUT_NAMES, out))


class ForcedFlow:
    """``flow(z0, s, T) -> (z(T), Phi(T))`` of a `ForcedSystem` from ``t = 0``
    (`numerics.cycles` flow interface, non-autonomous), by SciPy's
    ``solve_ivp`` on the ``n + n^2`` system ``z' = f(t, z)``, ``Phi' = f_z
    Phi``; ``method`` "Radau" (given the block-diagonal Jacobian
    ``diag(f_z, I (x) f_z)``, which serves only its Newton iteration) or
    "DOP853"; ``rtol``, ``atol`` on the scaled states.  ``samples(z0, s, T,
    m)`` gives the states at ``t = T j / m``, ``j = 0..m-1``."""

    def __init__(self, system: ForcedSystem, method="Radau", rtol=RTOL, atol=None):
        self.system, self.method = system, method
        self.rtol, self.atol = rtol, rtol if atol is None else atol

    def _solve(self, fun, jac, z0, T, t_eval=None):
        kw = {"jac": jac} if self.method in ("Radau", "BDF", "LSODA") else {}
        sol = solve_ivp(fun, (0.0, T), z0, method=self.method, t_eval=t_eval, rtol=self.rtol,
                        atol=self.atol, **kw)
        if not sol.success:
            raise NoConvergence(f"ForcedFlow: {sol.message}")
        return sol.y

    def __call__(self, z0, s, T):
        sys_, n = self.system, len(z0)

        def fun(t, y):
            return np.concatenate([sys_.f(t, y[:n], s),
                                   (sys_.jac(t, y[:n], s) @ y[n:].reshape(n, n)).ravel()])

        def jac(t, y):
            A = sys_.jac(t, y[:n], s)
            return np.block([[A, np.zeros((n, n * n))],
                             [np.zeros((n * n, n)), np.kron(A, np.eye(n))]])

        y = self._solve(fun, jac, np.concatenate([z0, np.eye(n).ravel()]), T)[:, -1]
        return y[:n], y[n:].reshape(n, n)

    def state(self, z0, s, T):
        sys_ = self.system
        return self._solve(lambda t, z: sys_.f(t, z, s), lambda t, z: sys_.jac(t, z, s),
                           np.asarray(z0, float), T)[:, -1]

    def samples(self, z0, s, T, m):
        sys_ = self.system
        return self._solve(lambda t, z: sys_.f(t, z, s), lambda t, z: sys_.jac(t, z, s),
                           np.asarray(z0, float), T, t_eval=T * np.arange(m) / m).T


class PsiBoundExceeded(NoConvergence):
    """The steer angle left the bound given to `CompiledForcedFlow`."""


class CompiledForcedFlow:
    """The flow of `ForcedFlow` compiled: the variant's rendered module
    ``forced_flow`` (``derivation/templates/forced_flow.py.in``), the
    compiled Radau IIA of `numerics.radau` on the state and its variational
    equation, same interface and tolerances.  ``max_steps`` bounds the steps
    of one integration; a failed integration raises
    `numerics.equilibria.NoConvergence` with the integrator's status, one
    whose steer angle exceeds ``psi_bound`` (rad; |psi - psi_ref| with psi_ref
    = 0) `PsiBoundExceeded`."""

    def __init__(self, system: ForcedSystem, rtol=RTOL, atol=None, max_steps: int = 1_000_000,
                 psi_bound: float = math.inf):
        self.system, self.rtol = system, float(rtol)
        self.atol = self.rtol if atol is None else float(atol)
        self.max_steps = int(max_steps)
        self.psi_bound = float(psi_bound)
        self.kernels = system.model.module("forced_flow")
        self._counts = np.zeros(radau.N_COUNTS, dtype=np.int64)

    def _p(self, s) -> np.ndarray:
        sys_ = self.system
        return np.concatenate([sys_._at(s)[1], [sys_.omega_c(s)], sys_.u_ref, sys_.ustate])

    def _run(self, y0, s, T, t_out):
        y0 = np.asarray(y0, float)
        x_out = np.empty((t_out.size, y0.size))
        x_stop = np.empty(y0.size)
        psi = self.system.states.index("psi")
        bound = self.psi_bound / self.system.ustate[psi]
        status = self.kernels.flow(y0, self._p(s), float(T), t_out, self.rtol, self.atol,
                                   self.max_steps, bound, x_out, x_stop, self._counts)
        if status == radau.BOUND_EXCEEDED:
            raise PsiBoundExceeded(f"|psi| > {self.psi_bound:g} rad")
        if status != radau.SUCCESS:
            raise NoConvergence(f"CompiledForcedFlow: integration over T = {T:.6g} s failed "
                                f"(status {status}, reason {self._counts[radau.REASON]})")
        return x_out, x_stop

    def __call__(self, z0, s, T):
        n = len(z0)
        y = self._run(np.concatenate([z0, np.eye(n).ravel()]), s, T, np.empty(0))[1]
        return y[:n], y[n:].reshape(n, n)

    def state(self, z0, s, T):
        return self._run(z0, s, T, np.empty(0))[1]

    def samples(self, z0, s, T, m):
        return self._run(z0, s, T, T * np.arange(m) / m)[0]


# -- amplitudes ----------------------------------------------------------------

def first_harmonic(samples: np.ndarray) -> np.ndarray:
    """Complex first-harmonic amplitudes ``c`` of each column of ``m``
    equally spaced samples over one period: ``y(t) ~ Re(c exp(-i omega t))
    + ...`` (the convention of `forced.wobble_amplitudes`), ``c = (2/m) sum_j
    y_j exp(+i 2 pi j/m)``."""
    m = samples.shape[0]
    return 2.0 / m * (np.exp(2j * np.pi * np.arange(m) / m) @ samples)


@dataclass(frozen=True)
class ForcedResponse:
    """One steady forced response: the parameters (``params``), the forcing
    rate ``omega_c`` (rad/s) and period (s), the initial state ``u0`` (the
    kept states at ``t = 0``, physical units), ``psi1`` the complex first
    harmonic of psi (rad; ``|psi1|`` is Fig. 10's ``|psi_ss|``),
    ``max_abs_psi`` (rad), the extreme loads ``N_min``, ``N_max`` (lb) and
    ``max_abs_F_t`` (lb) over the period, the Floquet ``multipliers``
    (decreasing modulus) and ``stable`` (all inside the unit circle)."""

    params: Parameters
    omega_c: float
    period: float
    u0: np.ndarray
    psi1: complex
    max_abs_psi: float
    N_min: float
    N_max: float
    max_abs_F_t: float
    multipliers: np.ndarray

    @property
    def amplitude(self) -> float:
        """``|psi_1|`` (rad)."""
        return float(abs(self.psi1))

    @property
    def stable(self) -> bool:
        return bool(np.all(np.abs(self.multipliers) < 1.0))


def _orbit_loads(system: ForcedSystem, flow, z0, s, m: int) -> tuple[np.ndarray, np.ndarray]:
    """``m`` physical states (m, 6) over the period of the orbit through
    scaled ``z0`` at ``s`` and the generated outputs N, F_t (lb) there
    (m, 2); raises `validity.LoadRangeError` if the load cycle (extreme
    loads refined by `numerics.cycles.extremes`) leaves the validity domain."""
    par = system.parameters(s)
    T = system.period(s)
    u = system.unscale(flow.samples(z0, s, T, m))
    loads = np.array([[(out := system.outputs(T * j / m, uj, s))["N"], out["F_t"]]
                      for j, uj in enumerate(u)])
    (N_min, _), (N_max, _) = cycles.extremes(loads)
    validity.check_load_cycle(par, par.V0, N_min, N_max,
                              where=f"of the forced response at V0 = {par.V0:.8g} in/s")
    return u, loads


def _describe(system: ForcedSystem, flow, z0, s, multipliers) -> ForcedResponse:
    """The ForcedResponse of the orbit through scaled ``z0`` at ``s``,
    refusing one whose load cycle leaves the validity domain."""
    u, loads = _orbit_loads(system, flow, z0, s, SAMPLES)
    psi = u[:, system.states.index("psi")]
    (N_min, F_min), (N_max, F_max) = cycles.extremes(loads)
    lo, hi = cycles.extremes(psi[:, None])
    return ForcedResponse(params=system.parameters(s), omega_c=system.omega_c(s),
                          period=system.period(s), u0=system.unscale(z0),
                          psi1=complex(first_harmonic(psi[:, None])[0]),
                          max_abs_psi=float(max(-lo[0], hi[0])), N_min=float(N_min),
                          N_max=float(N_max), max_abs_F_t=float(max(-F_min, F_max)),
                          multipliers=np.asarray(multipliers))


def _linear_guess(params: Parameters, system: ForcedSystem) -> np.ndarray:
    """Physical initial states of the linear wobble response (forced.py) at
    t = 0 (``Re Y beta``), steady rolling for eta, eta'."""
    from . import forced
    from .generated import reduced_model

    u = system.u_ref.copy()
    if params.beta != 0:
        Y = forced.wobble_amplitudes(params, params.V0, params.T) * params.beta
        for name, value in zip(reduced_model.Y_NAMES, Y.real):
            u[system.states.index(name)] = value
    return u


def default_state_scale(params: Parameters, states) -> np.ndarray:
    """Typical state sizes for the scaled shooting unknowns: ``beta`` (or
    1e-6 for a wheel without wobble) times the state's unit response (in or
    rad per rad; psi' and eta' times the rotation rate), eta in inches like
    Delta."""
    size = abs(params.beta) or 1e-6
    omega = params.V0 / params.R_e
    rate = {"psi_dot": omega, "eta_dot": omega}
    return np.array([size * rate.get(name, 1.0) for name in states])


def forced_response(params: Parameters, model=None, *, u0=None, flow=None,
                    tol: float = 1e-11) -> ForcedResponse:
    """The steady forced response at ``params`` (V0, T, beta / e1, ... its
    fields) of the variant ``model`` (name or `models.Model`; default the
    paper's): Newton-shooting (`numerics.cycles.forced_orbit`) from ``u0``
    (physical kept states at t = 0) or from the linear response of
    `forced.wobble_amplitudes`.  ``flow`` a callable ``system -> flow``
    (default `CompiledForcedFlow`; `ForcedFlow` is SciPy's Radau).  Raises `numerics.equilibria.
    NoConvergence` if Newton fails (e.g. at a large wobble far from the
    linear guess: continue in beta, `forced_response_at`),
    `validity.LoadRangeError` if the orbit's load cycle leaves the domain,
    and, without ``u0``, `forced.UnstableReferenceError` where steady
    rolling is unstable (there is no linear response to start from).
    """
    system = ForcedSystem(params, (), model)
    fl = (flow or CompiledForcedFlow)(system)
    z0 = system.rescale(_linear_guess(params, system) if u0 is None else u0)
    orbit = cycles.forced_orbit(fl, z0, system.s0, system.period(system.s0), tol=tol,
                                measure=None)
    return _describe(system, fl, orbit.x0, system.s0, orbit.multipliers)


def forced_response_at(params: Parameters, model=None, *, start_beta: float = 1e-5,
                       factor: float = 2.0, flow=None) -> ForcedResponse:
    """`forced_response` at a wobble ``params.beta`` too large for a cold
    start: natural continuation in ``beta`` from ``start_beta`` (same sign),
    multiplying by ``factor`` each step, each response the guess of the
    next (the response curve in beta has no fold where this converges)."""
    beta = params.beta
    if abs(beta) <= start_beta:
        return forced_response(params, model, flow=flow)
    b = math.copysign(start_beta, beta)
    r = forced_response(params.replace(beta=b), model, flow=flow)
    while b != beta:
        b_new = beta if abs(b * factor) >= abs(beta) else b * factor
        r = forced_response(params.replace(beta=b_new), model, u0=_scaled_guess(r, b, b_new),
                            flow=flow)
        b = b_new
    return r


def _scaled_guess(r: ForcedResponse, b_old: float, b_new: float) -> np.ndarray:
    """The response at wobble b_old scaled linearly to b_new about steady
    rolling (eta about eta0)."""
    ref = np.zeros_like(r.u0)
    ref[STATE_ORDER.index("eta")] = r.params.eta0
    return ref + (r.u0 - ref) * (b_new / b_old)


STATE_ORDER = ("Delta", "psi_t", "psi", "eta", "psi_dot", "eta_dot")
"""The kept states of every variant (`ForcedSystem.states`), in order."""


@dataclass(frozen=True)
class ForcedBranch:
    """The forced response continued in V0 (one row per point, ``m`` points):
    ``V0 (m,)`` in/s, ``amplitude (m,)`` ``|psi_1|`` (rad), ``response (m,)``
    ``|psi_1| / beta`` (rad/rad; Fig. 10's ordinate; ``nan`` without a
    wobble), ``u0 (m, 6)`` the orbit's states at t = 0, ``multipliers (m,
    6)`` complex, ``stable (m,)``, ``label (m,)`` "" or "fold", ``folds`` the
    V0 (in/s) of the located folds (jumps), ``stop_reason``; ``model``,
    ``params`` (the fixed fields), ``seconds`` the wall time."""

    V0: np.ndarray
    amplitude: np.ndarray
    response: np.ndarray
    u0: np.ndarray
    multipliers: np.ndarray
    stable: np.ndarray
    label: np.ndarray
    folds: np.ndarray
    stop_reason: str
    model: str
    params: Parameters
    seconds: float

    def to_xarray(self):
        """The branch as an ``xarray.Dataset`` over ``point`` (NetCDF-ready:
        multipliers as real and imaginary parts)."""
        import xarray as xr

        return xr.Dataset(
            {"V0": ("point", self.V0, {"units": "in/s"}),
             "amplitude": ("point", self.amplitude,
                           {"units": "rad", "long_name": "|psi_1|, first harmonic of psi"}),
             "response": ("point", self.response, {"long_name": "|psi_1| / beta"}),
             "u0": (("point", "state"), self.u0),
             "multiplier_re": (("point", "multiplier"), self.multipliers.real),
             "multiplier_im": (("point", "multiplier"), self.multipliers.imag),
             "stable": ("point", self.stable), "label": ("point", self.label.astype(str))},
            coords={"state": ("state", list(STATE_ORDER))},
            attrs={"model": self.model, "beta": self.params.beta, "T": self.params.T,
                   "folds_V0": self.folds, "stop_reason": self.stop_reason,
                   "spin": "theta = -V0 t/R_e, theta' = -V0/R_e held (Eq. 23)"})


def forced_branch(params: Parameters, model=None, V0_range=(200.0, 2500.0), *,
                  start=None, ds: float = 0.05, ds_max: float = 2.0, max_points: int = 400,
                  flow=None, tol: float = 1e-9) -> ForcedBranch:
    """The forced response of ``params`` (its beta, e1, ..., T) continued in
    V0 over ``V0_range`` (in/s) by pseudo-arclength from its lower end
    (`numerics.continuation.continue_forced`), folds located.

    The start is the response at ``V0_range[0]`` (`forced_response_at`) or
    ``start`` (a `ForcedResponse`).  Unknowns: the orbit's scaled states
    (`ForcedSystem`, scaled by beta times the state's rate) and ``V0 /
    V0_range[0]``; ``ds``, ``ds_max`` are steps in those units.  The
    continuation stops when V0 leaves the range, after ``max_points``, or at
    the first orbit whose load cycle leaves the validity domain (its message
    is the ``stop_reason``; the branch keeps the orbits before it).
    """
    import time

    t0 = time.perf_counter()
    lo, hi = (float(v) for v in V0_range)
    if not (0 < lo < hi and math.isfinite(hi)):
        raise ValueError(f"V0_range = {V0_range!r} is out of range: need 0 < V0_start < V0_end")
    base = params.replace(V0=lo)
    if start is None:
        start = forced_response_at(base, model, flow=flow)
    system = ForcedSystem(start.params, ("V0",), model)
    fl = (flow or CompiledForcedFlow)(system)
    psi = system.states.index("psi")
    ustate = system.ustate[psi]

    def amplitude(samples):
        return float(abs(first_harmonic(samples[:, psi:psi + 1])[0]) * ustate)

    z0 = system.rescale(start.u0)
    orbit = cycles.forced_orbit(fl, z0, system.s0, system.period(system.s0), tol=tol * 1e-2,
                                measure=amplitude)
    branch = continuation.continue_forced(
        fl, orbit, 0, system.period, ds=ds, ds_max=ds_max, ds_min=1e-6, max_points=max_points,
        p_range=(lo / system.scale[0] * (1 - 1e-12), hi / system.scale[0]), measure=amplitude,
        tol=tol, name="V0")
    keep, reason = len(branch.parameter), branch.stop_reason
    if reason.startswith("V0 left"):
        reason = f"V0 left [{lo:g}, {hi:g}] in/s"
    for i, (s, z) in enumerate(zip(branch.parameter, branch.x0)):
        try:
            _orbit_loads(system, fl, z, np.array([s]), 64)
        except validity.LoadRangeError as err:
            keep, reason = i, f"left the validity domain: {err}"
            break
    if keep == 0:
        raise validity.LoadRangeError(reason, "N")
    sl = slice(0, keep)
    V0 = branch.parameter[sl] * system.scale[0]
    beta = params.beta
    return ForcedBranch(
        V0=V0, amplitude=branch.amplitude[sl],
        response=branch.amplitude[sl] / abs(beta) if beta else np.full(keep, np.nan),
        u0=system.unscale(branch.x0[sl]), multipliers=branch.multipliers[sl],
        stable=branch.stable[sl], label=branch.label[sl],
        folds=np.array([sp.parameter * system.scale[0] for sp in branch.special
                        if sp.kind == "fold" and sp.index < keep]),
        stop_reason=reason, model=system.model.name, params=params,
        seconds=time.perf_counter() - t0)

