"""Time simulation of the full 8-state model ``U(x) x' = f(x, t)`` (Eq. 21).

The model is evaluated only through the generated kernels of the model
variant (a `wheelshimmy.models.Model`, the paper's by default):
``full_model.rhs`` (``x' = U^-1 f``) and its analytic ``jacobian``, called
by the variant's compiled integrators (``model.module("integrators")``,
rendered from ``derivation/templates/integrators.py.in``).  `simulate` integrates one run, `simulate_batch` many
(a parameter sweep, in parallel), `growth_rate` measures the exponential
rate and the frequency of ``psi(t)``.

The integrator, and why it is our own
-------------------------------------
The model is stiff: the tire-lag eigenvalue is about
``-(1 + C C_L V0)/C1`` (B22 of Eq. 24; ``C1 ~ 1.1e-6 V0 s/rad``), near
``-1e4 1/s`` at 100 in/s and ``-1.4e3 1/s`` at 1000 in/s, while the shimmy
mode of interest has ``|E_r| ~ 1-10 1/s`` and ``omega_s ~ 80-110 rad/s``:
an explicit method would be held to ``h < ~3/|lambda|`` for seconds of
simulated time.

* SciPy's stiff solvers (``solve_ivp`` with Radau, BDF, LSODA) run their
  step loop in Python: per step tens of microseconds of interpreter work and
  several Python calls of the right-hand side, which is 100x the cost of the
  compiled ``rhs`` itself (0.4 us).  A sweep of 120 runs of several seconds
  each (Fig. 10) is then minutes.
* Compiled libraries callable from numba were checked: ``numbalsoda``
  (LSODA; last release 2022) ships no wheel for this platform (its sdist
  needs a Fortran compiler), takes no user Jacobian and has no event or
  stop test; ``numbakit-ode`` has had no release since 2022.  The SUNDIALS
  bindings (``sundials4py``, ``scikit-sundae``) take the right-hand side as
  a Python callable, so the per-call overhead stays.
* So this module has a compact port of the 5th-order Radau IIA method of
  Hairer & Wanner (Solving ODEs II, Sec. IV.8) exactly as SciPy's
  ``Radau`` implements it (same simplified Newton iteration with the
  real/complex eigen-decomposition of the stage matrix, same 3rd-order error
  estimate, step-size controller and dense output), written with numba so
  that the whole step loop, the analytic Jacobian and the 8x8 real and
  complex LU factorisations run compiled.  Radau IIA is L-stable (the
  tire-lag mode is damped at any step) and of order 5, efficient at the
  tight tolerances (``rtol = 1e-8``) that growth rates of ``0.05 1/s`` need.
  `simulate_batch` runs many integrations in a ``prange`` loop.
  ``method="scipy-Radau"`` (or ``-BDF``, ``-LSODA``) runs SciPy's solver on
  the same generated kernels, as a cross-check.

A run stops early when the state becomes non-finite or ``|psi| > max_psi``
(shimmy divergence); the trajectory up to that time is kept and the
result's message says when and why.

The validity domain, as events
------------------------------
The model holds while the normal load N > 0 and the tire constants C, C1,
K1, C_L, mu1 of Eq. 22 stay > 0 at the instantaneous load and speed
(design.md).  These six quantities (`DOMAIN_QUANTITIES`, the variant's
``integrators.events``: the generated ``outputs`` and ``tire_constants``)
are terminal events of the integrator: after each accepted step their values are compared with those
at the start of the step, and a zero crossing is located on the step's
collocation polynomial by Brent's method to `EVENT_XTOL` + `EVENT_RTOL` |t|.
Where the right-hand side is singular at the boundary (it divides by C1)
no step across it is ever accepted; the step size then collapses in front
of it, and the crossing is located on the last accepted step's polynomial
extrapolated over the failed trial step.  The run stops there
(`LEFT_DOMAIN`), keeps the trajectory up to and including that instant, and
`DomainExit` says which quantity, when, its value and the load at which
Eq. 22 makes it zero.  Checking costs one evaluation of the six quantities
per step and never changes the steps taken.

The integrator (`wheelshimmy.numerics.radau.integrate`) takes the
right-hand side, the Jacobian and the event functions as arguments and
knows nothing of the model; each variant's ``integrators`` module
(``radau5``, ``radau5_batch``, ``events``, ``outputs_along``) binds its
kernels into it at module level, so that numba caches the compiled
integrator on disk per variant (design.md, "Numba caching and variants":
a closure or a compiled function passed as an argument would not be
cached).

Phases: contact = unilateral
----------------------------
For the variant whose tire can leave the ground N = 0 is part of the
domain, and the integrator owns the phase, as is usual for hybrid systems.
The variant has three phases (``full_model.PHASE_NAMES``): contact (N =
K_T delta > N_min, the paper's law), light (0 < N <= N_min, the light-load
law of ``derivation.model.light_load_tire_loads``: the tire at N_min with
its loads faded out as N / N_min) and airborne (delta <= 0: N = F_t = M_t =
0, the tire states relax with Eq. 22 at N_min), each a sign pattern of the
phase events delta (in) and load = K_T delta - N_min (lb), and each with its
own smooth, branch-free generated kernels (``rhs_<phase>``,
``jacobian_<phase>``).  The compiled ``radau5`` integrates with the kernels
of the phase it is in (also at the trial stages of the step that crosses a
boundary), stops at each phase event located on the step's polynomial,
restarts from there in the next phase (the crossed event's sign taken from
the direction it crossed in) and watches each event towards its other
sign, so a run is a loop over its phases inside one compiled call.  The
result's ``events`` name the crossings: ``lift-off`` / ``touchdown``
(delta falls / rises through 0) and ``light load`` / ``full load`` (N falls
/ rises through N_min); ``phases`` are the flights, lift-off to touchdown.
The generated ``rhs`` and ``jacobian``, which every other analysis calls,
pick the phase from the state.  The tire constants of Eq. 22 are checked
in every phase, at the load N_c at which the phase takes them (contact: the
actual load; light and airborne: N_min, where `Parameters` checks them at
V0, ``validity.check_light_load``, and the integrator at the speed of the
moment V0 + a t), N is never an exit, and a sign change of
mu1 in contact is recorded, named in the message and warned about
(``validity.Mu1SignChange``), not an exit: Eq. 24 stays regular there, the
aligning torque only turns the wheel away from the slip for a while (as
issue 11 allows it inside a load cycle).  C, C1, K1 and C_L stay terminal
in contact: the right-hand side divides by C1 and C_L.

Measured on the issue's road case (delta_p = 5 in, lam = 200 in, V0 =
2000 in/s, the paper's tire, N_min = 2800 lb, psi(0) = 0.01 rad, this
module's radau5 at rtol 1e-8; the machine shared): the paper model's N(t)
first falls to N_min at t = 0.0167558 s (SciPy's Radau, rtol 1e-11, an
event on N - N_min), and until then the unilateral run equals the paper
model's to 8e-12 relative; the paper model then stops at mu1 = 0 (N =
2366 lb, t = 0.01774 s) and would stop at C1 = 0 (2187 lb) next, while the
unilateral one lifts off at 0.0236194 s, touches down at 0.0567396 s,
lifts off at 0.120784 s and touches down at 0.158062 s (two flights in
0.2 s, N >= 0 throughout).  The shimmy grows meanwhile (Eq. 24 has E_r =
+1.5 1/s at T = 4 in, and the load cycles drive it harder: about threefold
per road period 0.1 s), |psi| = 0.093 rad at 0.2 s, and passes max_psi =
0.5 rad at t = 0.349 s.  With load-independent tire constants and N_min =
1e-6 lb the run is the paper model's down to N = 0.  The result's
``events`` and ``phases`` list the located instants and the flight phases.
Until its first phase event the run is in the phase contact, on kernels
that are the paper's (the same expressions and generated arithmetic), so
it takes the paper model's steps and its samples are the paper model's,
bitwise; the lift-off instant agrees with the paper model's N = 0 to
3.2e-15 s (measured; the event tolerance is 1.0e-13 s there).

What the friction-limited tire does (measured)
----------------------------------------------
At V0 = 1000 in/s, T = 4 in, where Eq. 24 is unstable (E_r = +5.5 1/s),
the variant lateral_force = friction (mu = 0.8) settles from psi = 0.01
rad into a bounded periodic shimmy: the cornering force saturates at
mu N, the patch slides and the energy fed into the steering per cycle no
longer grows with the amplitude, so the growth stops where it balances the
damping.  Peak |psi| after 5-8 s (this module's radau5, rtol 1e-8):
0.738 rad at about 5.5 Hz with no damper; with a steering damper
C_D = 20 in lb s 0.397 rad, C_D = 50 in lb s 0.250 rad; with a steering
stiffness K_psi = 5e4 in lb/rad 0.343 rad; K_psi = 2e5 in lb/rad decays
(the linear shimmy mode is then stable).  These agree with the earlier runs
of SciPy's Radau on the same kernels (0.738, 0.397, 0.250, 0.343 rad,
decay) to the digits quoted; |Delta| stays within the largest mu N / K1
reached, since the sliding patch cannot deflect further while its force
is limited.
"""
from __future__ import annotations

import math
import warnings
from dataclasses import dataclass, field

import numba
import numpy as np

from . import models
from .numerics.radau import (BOUND_EXCEEDED, EVENT, EVENT_RTOL, EVENT_XTOL, EVENTS, JAC_CALLS,
                             LU_CALLS, MAX_STEPS, N_COUNTS, NEWTON_DIVERGED,
                             NEWTON_NONFINITE, NONFINITE, REASON, REJECTED, RHS_CALLS,
                             RHS_NOT_FINITE, SINGULAR, STEP_TOO_SMALL, STEPS, SUCCESS)
from .params import Parameters
from .validity import Mu1SignChange

__all__ = [
    "STATE_NAMES",
    "SimulationResult",
    "LocatedEvent",
    "DomainExit",
    "LeftDomainError",
    "DOMAIN_QUANTITIES",
    "domain_values",
    "Oscillation",
    "steady_rolling",
    "simulate",
    "simulate_batch",
    "growth_rate",
]

STATE_NAMES = models.get().full_model.STATE_NAMES
"""The state names of every variant (design.md "State vectors")."""
_PSI = STATE_NAMES.index("psi")
_N_STATES = len(STATE_NAMES)

DEFAULT_RTOL = 1e-8
DEFAULT_ATOL = 1e-10
DEFAULT_DT_OUT = 1e-3
"""Spacing (s) of the output samples when neither ``t_eval`` nor ``n_out`` is given."""

# Status codes of `SimulationResult`: those of `integrate`, read for the model.
DIVERGED_PSI = BOUND_EXCEEDED
DIVERGED_NONFINITE = NONFINITE
LEFT_DOMAIN = EVENT

# The validity domain (design.md): these must stay > 0 along the motion.
DOMAIN_QUANTITIES = ("N", "C", "C1", "K1", "C_L", "mu1")
"""The normal load N (Eq. 4) and the tire constants of Eq. 22 that must stay
positive, in the order of the domain events (``integrators.DOMAIN_QUANTITIES``
of every variant)."""
DOMAIN_UNITS = {"N": "lb", "C": "rad/lb", "C1": "s/rad", "K1": "lb/in", "C_L": "lb s/in",
                "mu1": "in lb/rad"}
_N_DOMAIN = len(DOMAIN_QUANTITIES)
_EVENT_CAPACITY = 256
"""Located events recorded per call of the compiled integrator at first (a run
with more is repeated with room for all of them)."""


def _vectors(params: Parameters, model: models.Model, check: bool = True):
    """The full model's parameter vector ``p`` and the events' ``q`` =
    ``[check, *reduced_model parameters]`` (``integrators`` docstring)."""
    p = params.vector(model.full_model.PARAM_NAMES)
    q = np.concatenate([[1.0 if check else 0.0], params.vector(model.reduced_model.PARAM_NAMES)])
    return p, q


# ---------------------------------------------------------------------------
# Results
# ---------------------------------------------------------------------------

@dataclass(frozen=True)
class LocatedEvent:
    """An event located during a run (within `EVENT_XTOL` + `EVENT_RTOL` |t|).

    ``name``: the event function (a phase event of the model's
    ``EVENT_NAMES``, e.g. ``"delta"``, or a quantity of `DOMAIN_QUANTITIES`);
    ``kind``: ``"lift-off"`` / ``"touchdown"`` (the tire deflection delta
    falls / rises through zero), ``"mu1 sign change"`` (recorded, the run
    goes on), or ``"domain exit"`` (the run stopped there); ``t`` (s) and
    ``x`` (8,) the time and state there."""

    name: str
    kind: str
    t: float
    x: np.ndarray


@dataclass(frozen=True, eq=False)
class SimulationResult:
    """A simulated trajectory of the full model of ``model`` (a `models.Model`).

    ``t`` (n,) in s and ``x`` (n, 8) in the order `STATE_NAMES`; when the
    run stopped early (``status != 0``) the last row is the state at the
    stopping time.  ``status``: 0 reached ``t_end``; 1 diverged
    (``|psi| > max_psi``); 2 the state became non-finite; negative: the
    integration failed (-1 step size too small, -2 too many steps, -3 the
    right-hand side is not finite at ``x0``); 3 (`LEFT_DOMAIN`) the motion
    left the model's validity domain: ``domain_exit`` says which quantity,
    when, and its value.  ``message`` says which, when and why.  ``stats``:
    accepted and rejected steps, right-hand-side, Jacobian and event-function
    evaluations, LU factorisations.  ``events``: the located events in time
    order (`LocatedEvent`: lift-offs and touchdowns of a variant with
    contact = unilateral, recorded sign changes of mu1, the domain exit);
    ``phases``: the (start, end) times (s) of each flight phase (the tire
    off the ground; a flight at the start or the end of the run starts at
    ``t[0]`` or ends at the last time); empty for a model without phases.
    """

    t: np.ndarray
    x: np.ndarray
    params: Parameters
    status: int
    message: str
    t_end: float
    stats: dict
    domain_exit: DomainExit | None = None
    model: models.Model = field(default_factory=models.get)
    events: tuple = ()
    phases: tuple = ()

    @property
    def success(self) -> bool:
        """True when the run reached ``t_end``."""
        return self.status == SUCCESS

    @property
    def diverged(self) -> bool:
        """True when the run stopped because the shimmy diverged."""
        return self.status in (DIVERGED_PSI, DIVERGED_NONFINITE)

    @property
    def left_domain(self) -> bool:
        """True when the run stopped where the motion leaves the model's
        validity domain (`domain_exit`)."""
        return self.status == LEFT_DOMAIN

    def state(self, name: str) -> np.ndarray:
        """The samples of state ``name`` (one of `STATE_NAMES`)."""
        if name not in STATE_NAMES:
            raise ValueError(f"state {name!r} is not one of {', '.join(STATE_NAMES)}")
        return self.x[:, STATE_NAMES.index(name)]

    def outputs(self, name: str) -> np.ndarray:
        """The samples of auxiliary quantity ``name`` (the model's
        ``full_model.OUTPUT_NAMES``: N, F_t, M_t, gamma, delta, road, and
        F_x, kappa for spin = rolling), from the generated ``outputs``."""
        names = self.model.full_model.OUTPUT_NAMES
        if name not in names:
            raise ValueError(f"output {name!r} is not one of {', '.join(names)}")
        return self.all_outputs()[:, names.index(name)]

    def all_outputs(self) -> np.ndarray:
        """Every auxiliary quantity at every sample, shape (n, len(OUTPUT_NAMES))."""
        return _outputs(self.model, self.params, self.t, self.x)


def _outputs(model, params, t, x) -> np.ndarray:
    out = np.empty((np.size(t), len(model.full_model.OUTPUT_NAMES)))
    model.module("integrators").outputs_along(
        np.ascontiguousarray(t, dtype=float), np.ascontiguousarray(x, dtype=float),
        params.vector(model.full_model.PARAM_NAMES), out)
    return out


class LeftDomainError(ArithmeticError):
    """An analysis that needs a whole simulated run got one that stopped
    where the motion leaves the model's validity domain; ``result`` is that
    run (its ``domain_exit`` says which quantity, when, and its value)."""

    def __init__(self, message: str, result: SimulationResult):
        super().__init__(message)
        self.result = result


@dataclass(frozen=True)
class DomainExit:
    """Where a simulated motion leaves the model's validity domain.

    ``quantity``: which of `DOMAIN_QUANTITIES` reached zero -- the normal
    load ``"N"`` (lift-off: the tire leaves the ground, which the model's
    contact does not allow) or a tire constant of Eq. 22; ``t`` (s) the
    located crossing (within `EVENT_XTOL` + `EVENT_RTOL` |t| of the zero
    along the integrator's collocation polynomial); ``value`` the quantity
    there (in `DOMAIN_UNITS`, zero up to that tolerance); ``N`` (lb) and
    ``V`` (in/s) the normal load and the speed ``V0 + a t`` there;
    ``N_limit`` (lb) the load at which the quantity is zero at speed ``V``
    (0 for N; Eq. 22 is linear in N), and ``above`` whether the model
    needs ``N > N_limit`` (else ``N < N_limit``); None when the quantity
    does not depend on N.
    """

    quantity: str
    t: float
    value: float
    N: float
    V: float
    N_limit: float | None
    above: bool

    def describe(self) -> str:
        """One sentence: which quantity, when, its value, and the valid range."""
        unit = DOMAIN_UNITS[self.quantity]
        if self.quantity == "N":
            return (f"the normal load N fell to {self.value:.3g} lb at t = {self.t:.9g} s "
                    "(lift-off: the tire leaves the ground, which the model's contact does "
                    "not allow)")
        where = (f"; Eq. 22 keeps {self.quantity} > 0 only for N {'>' if self.above else '<'} "
                 f"{self.N_limit:.6g} lb at this speed" if self.N_limit is not None else "")
        return (f"the tire constant {self.quantity} of Eq. 22 fell to {self.value:.3g} {unit} "
                f"at t = {self.t:.9g} s, where N = {self.N:.6g} lb and V = {self.V:.6g} in/s"
                f"{where}")


@dataclass(frozen=True)
class Oscillation:
    """``psi(t) ~ c + A exp(rate t) cos(frequency t + phase)`` fitted after ``t_skip``.

    ``rate`` in 1/s (growth > 0 > decay), ``frequency`` in rad/s,
    ``amplitude`` the fitted ``A`` at ``t_skip``, ``residual`` the RMS of the
    fit's residual relative to the RMS of the signal (small: a clean single
    mode), ``n_samples`` the samples used.
    """

    rate: float
    frequency: float
    amplitude: float
    t_skip: float
    residual: float
    n_samples: int


# ---------------------------------------------------------------------------
# Public functions
# ---------------------------------------------------------------------------

def steady_rolling(params: Parameters, psi: float = 0.0) -> np.ndarray:
    """The state of steady rolling of the perfect wheel on a flat road,
    ``[0, 0, psi, eta0, 0, 0, 0, -V0/R_e]`` (Eq. 23); with ``psi = 0`` an
    exact equilibrium of the full model (except ``theta' = -V0/R_e``)."""
    x = np.zeros(_N_STATES)
    x[_PSI] = psi
    x[STATE_NAMES.index("eta")] = params.eta0
    x[STATE_NAMES.index("theta_dot")] = -params.V0 / params.R_e
    return x


METHODS = ("radau5", "scipy-Radau", "scipy-BDF", "scipy-LSODA")


def simulate(params: Parameters, t_end: float, x0=None, *, model=None,
             rtol: float = DEFAULT_RTOL, atol=DEFAULT_ATOL, max_psi: float = 0.5,
             method: str = "radau5", t_eval=None, n_out: int | None = None,
             max_step: float = math.inf, max_steps: int = 10_000_000,
             progress: bool = False) -> SimulationResult:
    """Integrate the full model (Eq. 21) of ``model`` (a `models.Model` or
    a registered name; None: ``params.model``, the paper's by default) from ``t = 0`` to ``t_end`` (s).

    ``x0`` (8,) defaults to steady rolling with ``psi = 0.01 rad``
    (`steady_rolling`).  Output samples: ``t_eval`` (increasing, within
    [0, t_end]) or ``n_out`` equally spaced samples, by default one per
    millisecond.  ``rtol``/``atol`` (scalar or (8,)) are the usual
    mixed error tolerances.  The run stops with ``status`` 1 when
    ``|psi| > max_psi`` (rad) and 2 when the state becomes non-finite,
    keeping the trajectory up to that time.  It stops with ``status`` 3
    (`LEFT_DOMAIN`) at the first instant the motion leaves the model's
    validity domain -- the normal load N or one of the tire constants C, C1,
    K1, C_L, mu1 of Eq. 22 (at the instantaneous load and speed) reaches
    zero -- located within the step (`EVENT_XTOL`); the trajectory is kept
    up to and including that instant and ``domain_exit`` says which
    quantity, when, and its value.  A start outside the domain stops at
    ``t = 0``.  For a model with phases (contact = unilateral) N = 0 is a
    phase change, not an exit: lift-off and touchdown are located events,
    the run restarts at each, the tire constants are checked only in
    contact and a sign change of mu1 there is recorded, not an exit (module
    docstring); ``events`` and ``phases`` of the result list them.
    ``method``: ``"radau5"`` (compiled Radau IIA, see the module docstring)
    or ``"scipy-Radau"``, ``"scipy-BDF"``, ``"scipy-LSODA"`` (SciPy's
    ``solve_ivp`` on the same generated kernels; models without phases).
    ``progress=True`` shows a progress bar (the run is done in pieces;
    radau5 only).
    """
    model = models.resolve(model, params)
    x0 = steady_rolling(params, 0.01) if x0 is None else _checked_x0(x0)
    t_end = _checked_t_end(t_end)
    t_eval = _output_times(t_end, t_eval, n_out)
    rtol, atol = _checked_tolerances(rtol, atol)
    max_psi = _checked_positive("max_psi", max_psi)
    max_step = _checked_positive("max_step", max_step, allow_inf=True)
    if method not in METHODS:
        raise ValueError(f"method = {method!r} is not one of {', '.join(METHODS)}")
    p, q = _vectors(params, model)
    if method != "radau5":
        if model.event_names:
            raise ValueError(f"method = {method!r} does not restart at the phase events of "
                             f"model {model.name} ({', '.join(model.event_names)}); use radau5")
        return _simulate_scipy(model, params, p, q, x0, t_end, t_eval, rtol, atol, max_psi,
                               max_step, method.removeprefix("scipy-"))
    integrators = model.module("integrators")
    pieces = _progress_pieces(t_end, t_eval) if progress else [(t_end, t_eval.size)]
    x_out = np.empty((t_eval.size, _N_STATES))
    counts = np.zeros(N_COUNTS, dtype=np.int64)
    totals = np.zeros(N_COUNTS, dtype=np.int64)
    x_stop = np.empty(_N_STATES)
    t_start, y, h, filled, status = 0.0, x0, 0.0, 0, SUCCESS
    located = []
    bar = _progress_bar(t_end) if progress else None
    for t_piece, k_piece in pieces:
        capacity = _EVENT_CAPACITY
        while True:
            ev_t, ev_x = np.empty(capacity), np.empty((capacity, _N_STATES))
            ev_which = np.empty(capacity, dtype=np.int64)
            status, k, t_last, h_last, found = integrators.radau5(
                p, q, y, t_start, t_piece, t_eval[filled:k_piece], rtol, atol, max_psi,
                max_step, h, max_steps - int(totals[STEPS]), x_out[filled:k_piece], x_stop,
                ev_t, ev_x, ev_which, counts)
            if found <= capacity:
                break
            capacity = int(found)                   # run the piece again with room for all
        filled += k
        totals += counts
        located += [(int(ev_which[i]), float(ev_t[i]), ev_x[i].copy()) for i in range(found)]
        if bar is not None:
            bar.update(t_last - t_start)
        t_start, y, h = t_last, x_stop.copy(), h_last
        if status != SUCCESS:
            break
    if bar is not None:
        bar.close()
    totals[REASON] = counts[REASON]
    return _result(model, params, t_eval, x_out, filled, status, t_start, x_stop, t_end,
                   max_psi, max_steps, totals, x0, located)


def simulate_batch(params_list, t_end, x0=None, *, t_eval, model=None,
                   rtol: float = DEFAULT_RTOL, atol=DEFAULT_ATOL, max_psi: float = 0.5,
                   max_step: float = math.inf,
                   max_steps: int = 10_000_000) -> list[SimulationResult]:
    """`simulate` (method radau5) of ``model`` (None: ``params.model``, the paper's by default) for each of
    ``params_list``, in parallel (numba ``prange`` over the runs).

    ``t_end``: scalar or one per run; ``x0``: None (steady rolling with
    ``psi = 0.01``), (8,) or (n, 8); ``t_eval``: (m,) shared or (n, m), one
    row of output times per run, each within [0, t_end of that run].  Each
    run stops where it leaves the validity domain, as in `simulate`.
    """
    params_list = list(params_list)
    n = len(params_list)
    if n == 0:
        raise ValueError("params_list is empty: nothing to simulate")
    others = {q.model for q in params_list} - {params_list[0].model}
    if model is None and others:
        raise ValueError(f"params_list mixes the models {params_list[0].model!r} and "
                         f"{sorted(others)[0]!r}: give model=, or simulate each model apart")
    model = models.resolve(model, params_list[0])
    t_end = np.broadcast_to(np.asarray(t_end, dtype=float), (n,)).copy()
    for value in t_end:
        _checked_t_end(value)
    if x0 is None:
        X0 = np.array([steady_rolling(par, 0.01) for par in params_list])
    else:
        x0 = np.asarray(x0, dtype=float)
        rows = [x0] * n if x0.ndim == 1 else list(x0)
        if len(rows) != n:
            raise ValueError(f"x0 has {len(rows)} rows, expected one per run ({n})")
        X0 = np.array([_checked_x0(row) for row in rows])
    T_out = np.asarray(t_eval, dtype=float)
    T_out = np.broadcast_to(T_out, (n, T_out.shape[-1])).copy() if T_out.ndim == 1 else T_out.copy()
    if T_out.shape[0] != n:
        raise ValueError(f"t_eval has {T_out.shape[0]} rows, expected one per run ({n})")
    for i in range(n):
        _output_times(t_end[i], T_out[i], None)
    rtol, atol = _checked_tolerances(rtol, atol)
    max_psi = _checked_positive("max_psi", max_psi)
    max_step = _checked_positive("max_step", max_step, allow_inf=True)
    vectors = [_vectors(par, model) for par in params_list]
    P = np.array([v[0] for v in vectors])
    Q = np.array([v[1] for v in vectors])
    X_out = np.empty((n, T_out.shape[1], _N_STATES))
    X_stop = np.empty((n, _N_STATES))
    status = np.empty(n, dtype=np.int64)
    filled = np.empty(n, dtype=np.int64)
    t_stop = np.empty(n)
    found = np.zeros(n, dtype=np.int64)
    counts = np.zeros((n, N_COUNTS), dtype=np.int64)
    capacity = _EVENT_CAPACITY
    integrators = model.module("integrators")
    while True:
        EV_t, EV_x = np.empty((n, capacity)), np.empty((n, capacity, _N_STATES))
        EV_which = np.empty((n, capacity), dtype=np.int64)
        integrators.radau5_batch(P, Q, X0, t_end, T_out, rtol, atol, max_psi, max_step,
                                 max_steps, X_out, X_stop, EV_t, EV_x, EV_which, status, filled,
                                 t_stop, found, counts)
        if found.max() <= capacity:
            break
        capacity = int(found.max())
    return [_result(model, params_list[i], T_out[i], X_out[i], filled[i], status[i], t_stop[i],
                    X_stop[i], t_end[i], max_psi, max_steps, counts[i], X0[i],
                    [(int(EV_which[i, k]), float(EV_t[i, k]), EV_x[i, k].copy())
                     for k in range(found[i])]) for i in range(n)]


def growth_rate(result: SimulationResult, t_skip: float | None = None, *,
                state: str = "psi") -> Oscillation:
    """Exponential rate (1/s) and frequency (rad/s) of ``psi(t)`` (or another
    state) after the transients, from the samples with ``t >= t_skip``
    (default: after the first quarter of the record).

    Method: linear prediction (Prony's method for one damped sinusoid).  A
    sum ``y_k = c + Re(a z^k)`` with ``z = exp((rate + i frequency) dt)``
    satisfies exactly ``y_{k+2m} = a1 y_{k+m} + a2 y_k + b`` with
    ``z^m`` and its conjugate the roots of ``w^2 - a1 w - a2``.  The three
    coefficients are fitted by linear least squares over every sample after
    ``t_skip``; ``rate = ln|z^m| / (m dt)``, ``frequency = arg(z^m) / (m dt)``.
    The lag ``m`` is chosen (from a zero-crossing estimate of the frequency)
    so that ``z^m`` turns by about 60 degrees, which keeps the fit well
    conditioned.  Faster modes that have decayed by ``t_skip`` do not bias
    it; a constant offset ``c`` is allowed.  The samples must be equally
    spaced (the final sample of an early-stopped run is dropped).
    ``Oscillation.residual`` measures how well one damped sinusoid explains
    the data.
    """
    t, y = result.t, result.state(state)
    if not result.success and t.size > 2:
        t, y = t[:-1], y[:-1]
    if t_skip is None:
        t_skip = t[0] + 0.25 * (t[-1] - t[0])
    keep = t >= t_skip
    t, y = t[keep], y[keep]
    if t.size < 16:
        raise ValueError(f"t_skip = {t_skip!r} s leaves {t.size} samples: need at least 16")
    dt = np.diff(t)
    if np.ptp(dt) > 1e-6 * dt.mean():
        raise ValueError("growth_rate needs equally spaced samples (simulate with n_out or a "
                         "uniform t_eval)")
    dt = (t[-1] - t[0]) / (t.size - 1)
    centred = y - y.mean()
    crossings = np.count_nonzero(np.signbit(centred[1:]) != np.signbit(centred[:-1]))
    if crossings < 4:
        raise ValueError(f"{state} does not oscillate after t_skip = {t_skip:.6g} s "
                         f"({crossings} zero crossings): no frequency to fit")
    omega_rough = math.pi * crossings / (t[-1] - t[0])
    lag = max(1, int(round((math.pi / 3) / (omega_rough * dt))))
    if 2 * lag + 3 > y.size:
        raise ValueError(f"too few samples after t_skip = {t_skip:.6g} s for one period")
    A = np.column_stack([y[lag:-lag], y[:-2 * lag], np.ones(y.size - 2 * lag)])
    (a1, a2, _), *_ = np.linalg.lstsq(A, y[2 * lag:], rcond=None)
    roots = np.roots([1.0, -a1, -a2])
    if abs(roots[0].imag) == 0.0:
        raise ValueError(f"{state} after t_skip = {t_skip:.6g} s is not a damped sinusoid "
                         "(the prediction polynomial has real roots)")
    w = roots[np.argmax(roots.imag)]
    rate = math.log(abs(w)) / (lag * dt)
    frequency = math.atan2(w.imag, w.real) / (lag * dt)
    tau = t - t[0]
    envelope = np.exp(rate * tau)
    basis = np.column_stack([envelope * np.cos(frequency * tau),
                             envelope * np.sin(frequency * tau), np.ones_like(tau)])
    coef, *_ = np.linalg.lstsq(basis, y, rcond=None)
    resid = y - basis @ coef
    rms = math.sqrt(np.mean(centred ** 2))
    return Oscillation(rate=rate, frequency=frequency, amplitude=float(np.hypot(*coef[:2])),
                       t_skip=float(t_skip),
                       residual=float(math.sqrt(np.mean(resid ** 2)) / rms) if rms else 0.0,
                       n_samples=int(t.size))


# ---------------------------------------------------------------------------
# Helpers
# ---------------------------------------------------------------------------

def _checked_t_end(t_end) -> float:
    try:
        value = float(t_end)
    except (TypeError, ValueError):
        raise ValueError(f"t_end = {t_end!r} is not a number (s)") from None
    if not (math.isfinite(value) and value > 0):
        raise ValueError(f"t_end = {t_end!r} must be a finite time > 0 s")
    return value


def _checked_x0(x0) -> np.ndarray:
    x = np.asarray(x0, dtype=float)
    if x.shape != (_N_STATES,):
        raise ValueError(f"x0 must have shape ({_N_STATES},) (states {', '.join(STATE_NAMES)}), "
                         f"got shape {x.shape}")
    if not np.all(np.isfinite(x)):
        bad = STATE_NAMES[int(np.argmin(np.isfinite(x)))]
        raise ValueError(f"x0 is not finite: x0[{bad}] = {x[STATE_NAMES.index(bad)]!r}")
    return x.copy()


def _checked_positive(name: str, value, *, allow_inf: bool = False) -> float:
    value = float(value)
    if not (value > 0 and (allow_inf or math.isfinite(value))):
        raise ValueError(f"{name} = {value!r} must be > 0")
    return value


def _checked_tolerances(rtol, atol):
    rtol = _checked_positive("rtol", rtol)
    atol = np.broadcast_to(np.asarray(atol, dtype=float), (_N_STATES,)).copy() \
        if np.ndim(atol) == 0 else np.asarray(atol, dtype=float)
    if atol.shape != (_N_STATES,) or not np.all((atol > 0) & np.isfinite(atol)):
        raise ValueError(f"atol must be > 0, a scalar or one per state ({_N_STATES}), got {atol!r}")
    return rtol, atol


def _output_times(t_end: float, t_eval, n_out) -> np.ndarray:
    if t_eval is not None and n_out is not None:
        raise ValueError("give t_eval or n_out, not both")
    if t_eval is None:
        if n_out is None:
            n_out = int(round(t_end / DEFAULT_DT_OUT)) + 1
        if int(n_out) != n_out or n_out < 2:
            raise ValueError(f"n_out = {n_out!r} must be an integer >= 2")
        return np.linspace(0.0, t_end, int(n_out))
    t_eval = np.asarray(t_eval, dtype=float)
    if t_eval.ndim != 1 or t_eval.size == 0:
        raise ValueError(f"t_eval must be a non-empty 1-D array, got shape {t_eval.shape}")
    if not np.all(np.isfinite(t_eval)) or np.any(np.diff(t_eval) < 0):
        raise ValueError("t_eval must be finite and increasing")
    if t_eval[0] < 0 or t_eval[-1] > t_end:
        raise ValueError(f"t_eval must lie within [0, t_end = {t_end!r}] s, "
                         f"got [{t_eval[0]!r}, {t_eval[-1]!r}]")
    return np.ascontiguousarray(t_eval)


def _progress_pieces(t_end: float, t_eval: np.ndarray, pieces: int = 50):
    """(end time, number of output samples up to it) of each piece of a run."""
    ends = np.linspace(0.0, t_end, pieces + 1)[1:]
    return [(float(end), int(np.searchsorted(t_eval, end, side="right"))) for end in ends]


def _progress_bar(t_end: float):
    from tqdm import tqdm
    return tqdm(total=t_end, unit="s", desc="simulate", disable=None,
                bar_format="{l_bar}{bar}| {n:.3g}/{total:.3g} s simulated [{elapsed}]")


def _located_events(model, params, x0, located):
    """The `LocatedEvent` s, the flight phases that ended, and the start of
    the one still going on (or None), from the compiled integrator's records
    (index into the model's ``integrators.EVENT_LABELS``, t, x) of a run
    from ``x0`` at t = 0.  A phase event is named by the generated
    ``full_model.EVENT_KINDS`` (its downward and upward zero); each event's
    crossings alternate, starting from its sign at ``x0``.  A flight is the
    interval from a lift-off to the next touchdown."""
    integrators = model.module("integrators")
    labels = integrators.EVENT_LABELS
    kinds = dict(zip(model.event_names, model.full_model.EVENT_KINDS))
    positive = {}
    if model.event_names:
        g = _event_values(model, params, 0.0, x0)
        positive = {name: bool(g[_N_DOMAIN + j] > 0.0) for j, name in enumerate(model.event_names)}
    flight = next((name for name, pair in kinds.items() if pair[0] == "lift-off"), None)
    events, phases = [], []
    start = 0.0 if flight is not None and not positive[flight] else None
    for which, t, x in located:
        name = labels[which]
        if which >= _N_DOMAIN:
            kind = kinds[name][0 if positive[name] else 1]
            positive[name] = not positive[name]
            if kind == "lift-off":
                start = t
            elif kind == "touchdown":
                phases.append((start, t))
                start = None
        else:
            kind = "mu1 sign change" if not integrators.TERMINAL[which] else "domain exit"
        events.append(LocatedEvent(name, kind, t, x))
    return events, phases, start


def _result(model, params, t_eval, x_out, filled, status, t_stop, x_stop, t_end, max_psi,
            max_steps, counts, x0=None, located=()) -> SimulationResult:
    filled = int(filled)
    t, x = t_eval[:filled].copy(), x_out[:filled].copy()
    if status != SUCCESS and (filled == 0 or t_stop > t[-1]):
        t = np.append(t, t_stop)
        x = np.vstack([x, x_stop])
    stats = {"steps": int(counts[STEPS]), "rejected": int(counts[REJECTED]),
             "rhs": int(counts[RHS_CALLS]), "jacobian": int(counts[JAC_CALLS]), "lu": int(counts[LU_CALLS]),
             "events": int(counts[EVENTS])}
    events, phases, flying = (_located_events(model, params, x0, located) if x0 is not None
                              else ([], [], None))
    if flying is not None:
        phases.append((flying, float(max(t_stop, t[-1] if t.size else 0.0))))
    exit_ = (domain_exit(params, float(t_stop), x_stop, DOMAIN_QUANTITIES[int(counts[REASON])],
                         model=model)
             if status == LEFT_DOMAIN else None)
    message = _message(int(status), float(t_stop), x_stop, t_end, max_psi, max_steps,
                       int(counts[REASON]), stats["steps"], exit_)
    if phases:
        message += (f"; {len(phases)} flight phase{'s' if len(phases) > 1 else ''} "
                    f"(tire off the ground {sum(b - a for a, b in phases):.6g} s in all)")
    signs = [e for e in events if e.kind == "mu1 sign change"]
    if signs:
        note = (f"mu1 (Eq. 22) changed sign {len(signs)} times in contact (first at "
                f"t = {signs[0].t:.6g} s): the aligning torque turned the wheel away from "
                "the slip for a while")
        message += "; " + note
        warnings.warn(f"model {model.name}: {note}", Mu1SignChange, stacklevel=3)
    return SimulationResult(t=t, x=x, params=params, status=int(status), message=message,
                            t_end=float(t_end), stats=stats, domain_exit=exit_, model=model,
                            events=tuple(events), phases=tuple(phases))


def _event_values(model, params, t, x):
    """Every event value of ``model`` at (t, x) with the validity domain checked."""
    integrators = model.module("integrators")
    g = np.empty(integrators.N_EVENTS)
    p, q = _vectors(params, model)
    integrators.events(float(t), np.ascontiguousarray(x, dtype=float), p, q, g)
    return g


def domain_values(params: Parameters, t: float, x, *, model=None) -> dict[str, float]:
    """The quantities of `DOMAIN_QUANTITIES` at time ``t`` (s) and state
    ``x``: N (lb) from the generated ``outputs`` and the tire constants of
    Eq. 22 at that load and the speed ``V0 + a t`` (generated
    ``tire_constants``); the model holds while all are > 0.  For a model
    with phases, N is reported as +1 (not checked: N = 0 is a phase change)
    and, off the ground, every quantity as +1 (checked only in contact)."""
    g = _event_values(models.resolve(model, params), params, t, x)
    return dict(zip(DOMAIN_QUANTITIES, (float(v) for v in g[:_N_DOMAIN])))


def domain_exit(params: Parameters, t: float, x, quantity: str, *, model=None) -> DomainExit:
    """The `DomainExit` of ``quantity`` at (t, x): its value, the load and
    speed there and, for a tire constant, the load where it is zero."""
    model = models.resolve(model, params)
    values = domain_values(params, t, x, model=model)
    names = model.full_model.OUTPUT_NAMES
    out = _outputs(model, params, [t], np.atleast_2d(x))[0]
    N = float(out[names.index("N")])
    V = params.V0 + params.a * t
    if quantity == "N":
        return DomainExit("N", t, values["N"], N, V, 0.0, True)
    # Eq. 22 is linear in N: the zero from the values at two loads, about the
    # load at which the variant takes Eq. 22 (N_c = max(N, N_min) for contact =
    # unilateral: below N_min the constants do not change with N)
    load = float(out[names.index("N_c")]) if "N_c" in names else N
    k0 = getattr(params.tire_constants(load, V), quantity)
    k1 = getattr(params.tire_constants(load + 1.0, V), quantity)
    slope = k1 - k0 if load == N else 0.0
    limit = None if slope == 0 else N - k0 / slope
    return DomainExit(quantity, t, values[quantity], N, V, limit, slope > 0)


def _message(status, t_stop, x_stop, t_end, max_psi, max_steps, reason, steps,
             exit_=None) -> str:
    if status == LEFT_DOMAIN:
        return (f"stopped where the motion leaves the model's validity domain: "
                f"{exit_.describe()}; trajectory kept up to that time")
    if status == SUCCESS:
        return f"reached t_end = {t_end:.6g} s" + (f" in {steps} steps" if steps else "")
    if status == DIVERGED_PSI:
        return (f"diverged at t = {t_stop:.6g} s: |psi| = {abs(x_stop[_PSI]):.4g} rad exceeds "
                f"max_psi = {max_psi:.4g} rad (the shimmy grows that far; a larger max_psi "
                f"follows it on, e.g. to a bounded cycle of the friction-limited tire); "
                f"trajectory kept up to that time")
    if status == DIVERGED_NONFINITE:
        return (f"diverged at t = {t_stop:.6g} s: the next state is not finite (NaN or inf); "
                f"trajectory kept up to the last finite state at t = {t_stop:.6g} s")
    if status == STEP_TOO_SMALL:
        why = {NEWTON_NONFINITE: "the right-hand side is not finite at the trial stages "
                                  "(the state left the model's domain)",
               SINGULAR: "the Newton matrix is singular",
               NEWTON_DIVERGED: "the Newton iteration of the implicit stages does not "
                                 "converge"}.get(reason, "the error test keeps failing")
        return (f"failed to converge at t = {t_stop:.6g} s: the step size fell below the "
                f"smallest allowed at that time because {why}")
    if status == MAX_STEPS:
        return (f"failed to converge at t = {t_stop:.6g} s: max_steps = {max_steps} steps "
                f"used before t_end = {t_end:.6g} s (step size collapsed or tolerances too tight)")
    if status == RHS_NOT_FINITE:
        return "failed at t = 0 s: the right-hand side is not finite at x0"
    return f"failed at t = {t_stop:.6g} s (status {status})"


def _simulate_scipy(model, params, p, q, x0, t_end, t_eval, rtol, atol, max_psi, max_step,
                    method):
    """SciPy's solve_ivp on the generated rhs and Jacobian of ``model``
    (cross-check), with the same stops: ``|psi| > max_psi`` and the domain
    events (as solve_ivp events: crossings within accepted steps only)."""
    from scipy.integrate import solve_ivp

    fm = model.full_model
    integrators = model.module("integrators")

    def fun(t, x):
        out = np.empty(_N_STATES)
        fm.rhs(t, np.ascontiguousarray(x), p, out)
        return out

    def jac(t, x):
        out = np.empty((_N_STATES, _N_STATES))
        fm.jacobian(t, np.ascontiguousarray(x), p, out)
        return out

    def escape(t, x):
        return max_psi - abs(x[_PSI])
    escape.terminal = True

    def domain_event(i):
        def value(t, x):
            g = np.empty(integrators.N_EVENTS)
            integrators.events(t, np.ascontiguousarray(x), p, q, g)
            return g[i]
        value.terminal, value.direction = True, -1.0
        return value

    counts = np.zeros(N_COUNTS, dtype=np.int64)
    start = domain_values(params, 0.0, x0, model=model)
    outside = [i for i, name in enumerate(DOMAIN_QUANTITIES) if not start[name] > 0]
    if outside:
        counts[REASON] = outside[0]
        return _result(model, params, t_eval, np.empty((0, _N_STATES)), 0, LEFT_DOMAIN, 0.0,
                       x0, t_end, max_psi, 0, counts)
    sol = solve_ivp(fun, (0.0, t_end), x0, method=method, t_eval=t_eval, rtol=rtol, atol=atol,
                    jac=jac, events=[escape] + [domain_event(i) for i in range(_N_DOMAIN)],
                    max_step=max_step)
    t, x = sol.t, sol.y.T
    counts[RHS_CALLS], counts[JAC_CALLS], counts[LU_CALLS] = sol.nfev, sol.njev, sol.nlu
    if sol.status == 1:
        fired = min((times[0], k) for k, times in enumerate(sol.t_events) if times.size)[1]
        t_stop, x_stop = sol.t_events[fired][0], sol.y_events[fired][0]
        status = DIVERGED_PSI if fired == 0 else LEFT_DOMAIN
        counts[REASON] = fired - 1
    elif sol.status == 0:
        t_stop, x_stop, status = t_end, (x[-1] if t.size else x0), SUCCESS
    else:
        t_stop = t[-1] if t.size else 0.0
        x_stop = x[-1] if t.size else x0
        result = _result(model, params, t, x, t.size, STEP_TOO_SMALL, t_stop, x_stop, t_end,
                         max_psi, 0, counts)
        return SimulationResult(t=result.t, x=result.x, params=params, status=STEP_TOO_SMALL,
                                message=f"failed to converge: scipy {method}: {sol.message}",
                                t_end=t_end, stats=result.stats, model=model)
    return _result(model, params, t, x, t.size, status, t_stop, x_stop, t_end, max_psi, 0,
                   counts)
