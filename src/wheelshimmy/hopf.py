"""Equilibria and Hopf points of the full model (Eq. 21): where steady rolling
loses stability, the first Lyapunov coefficient there, and the exact
stability boundary in the (V0, T) plane (issue 13, section 1).

The autonomous model and the wheel's spin
-----------------------------------------
The full model's state is ``x = [Delta, psi_t, psi, eta, theta, psi',
eta', theta']`` (design.md).  For the perfect wheel on a flat road at
constant speed (``beta = e1 = e2 = e3 = delta_p = 0``, ``a = 0``) the
generated ``rhs`` and ``jacobian`` do not depend on the wheel angle
``theta`` (checked numerically on every model this module is given, see
`RollingSystem`), so ``theta`` is cyclic and is dropped.  The spin rate
``theta'`` is then a neutral direction: steady rolling is an equilibrium
for every spin rate (the Jacobian has a zero eigenvalue in ``theta'``,
Newton on the 7 remaining states is singular).  It is *not* an exactly
conserved quantity: off steady rolling the aligning torque ``M_t`` has a
component along the tilted axle and changes the spin at second order in
the shimmy amplitude (``theta'' = O(psi psi_t)``), and no longitudinal slip
law (``F_x`` is a prescribed force) restores it.  We hold it at
``theta' = -V0/R_e`` (Eq. 23, the rolling condition the paper itself imposes
to obtain Eq. 24), as a parameter: the wheel rolls without longitudinal
slip at the imposed speed.  That leaves the 6-state autonomous system
``[Delta, psi_t, psi, eta, psi', eta']`` with the corresponding rows and
columns of the generated Jacobian.  At the linear level this is exact: by
the mirror symmetry z -> -z the lateral states decouple from ``theta'`` at
steady rolling, so the Hopf points and the stability boundary are those of
the full 8-state linearisation; the choice matters only for the nonlinear
terms (l1, the cycles), where it is the paper's rolling condition.

Parameters
----------
Any numeric field of `Parameters` can be free (``V0``, ``T``, ``C_D``,
``N0``, ``K_psi``, ``mu``...): the generated kernels take the flat vector
``Parameters.vector(PARAM_NAMES)``, so a field such as ``T`` or ``N0`` acts
through the derived ``d`` (Eq. 25), ``h``, ``R_e`` and the tire constants
(Eq. 22).  Internally each free field is scaled by a reference value (its
value in the given parameters) so that the continuation steps are
comparable in V0 (in/s) and T (in).  Every parameter value is validated
(`Parameters.replace`, which runs `validity.check_operating_point`); a
value outside the validity domain (C, C1, K1, C_L, mu1 > 0 at N0, V0)
stops the computation with its one-line message.  At steady rolling the
load is N0 exactly, so that check is the whole domain there.

Numbers (paper model; measured by tests/test_hopf.py, shared machine)
---------------------------------------------------------------------
* Steady rolling is ``[0, 0, 0, eta0, 0, 0]`` to 1e-12 (load N0).
* Hopf points (defining system of `numerics.equilibria`): V0 = 118.1728 and
  2345.153 in/s at T = 4 in (omega 59.09, 84.60 rad/s), T = 5.50757 in at
  V0 = 1000 in/s, C_D = 93.807 in lb s and N0 = 4284.0 lb at (1000 in/s,
  4 in).  The bisection of the largest real part of the eigenvalues of the
  generated Jacobian agrees to ~1e-14 relative; so does the E_r = 0 of
  ``reduced_model.matrix_undropped`` (the lateral block of the
  linearisation, from the derivation).  Fig. 9's [B] (Eq. 24) differs only
  by the gravity steering moment the paper drops (``derivation/linearise.py``
  ``DROPPED``): +0.17 % at 118 in/s, -0.013 % at 2345 in/s, -1.8e-5 relative at
  T = 5.51 in; along the whole boundary (`stability_boundary`) at most
  2.8e-3 in in T (at V0 = 50 in/s), each time within 5 % of the first-order
  shift that term predicts.
* l1 > 0 at every Hopf point of the paper's model (subcritical: unstable
  cycles where rolling is stable; confirmed by simulation of the 8-state
  model).  The tire law is linear, so l1 comes from the exact kinematics.
  From the differences of the analytic Jacobian (`numerics.system`) it
  agrees with third differences of the rhs to ~1e-8 relative (those
  converge as h^2 towards it).  The steer amplitude of the unstable cycle
  follows ``psi_coefficient sqrt|p - p_H|`` (0.529 rad/sqrt(in) in T at
  V0 = 1000 in/s) within 0.7 % at 1 % distance (shooting, `cycle_branch`).
* Holding theta': along that cycle (0.12 rad at T = 1.01 T_H) the free
  8-state model spins down by 0.17 % of V0/R_e per shimmy period, while
  its lateral states return to 1.6e-11 after one period.

Numbers (friction-limited variant)
----------------------------------
``models.get("friction")``; measured by tests/test_cycles_friction.py,
tests/test_cycles_cli.py and ``wheelshimmy continue`` (shared machine).

* The Hopf points are the paper model's (the tire law is linear at zero
  slip): V0 = 118.1728 and 2345.153 in/s at T = 4 in, T = 5.507570 in at
  V0 = 1000 in/s, each within 1e-10 of the eigenvalue crossing of the
  generated 8 x 8 Jacobian.  The saturation changes l1: -1.83e-3 at
  118 in/s and -1.58e-4 at T = 5.5076 in (supercritical: stable cycles where
  rolling is unstable), +1.05e-4 at 2345 in/s (subcritical).
* The Hopf curve in (V0, T) (`stability_boundary`, ``wheelshimmy continue
  hopf-curve --model friction``) is the paper model's (peak T = 5.5135 in)
  and carries one Bautin point, V0 = 1623.92 in/s, T = 5.06324 in: below
  that speed the boundary is supercritical, above it subcritical, so a
  bistable band (between the boundary and a fold of cycles) runs along the
  high-speed part of the boundary.
* Reference gear at V0 = 1000 in/s: the stable cycle grows from the Hopf
  point at T = 5.5076 in as T falls, 0.736 rad at 5.42 Hz at T = 4.00 in
  (the SciPy simulation of the last session: 0.738 rad, ~5.5 Hz), max abs(F_t)
  2191 lb; below T = 3.9657 in its load cycle reaches N = 2366 lb, where mu1
  of Eq. 22 vanishes, and the branch ends there (the validity domain).
* Bistable range at T = 4 in: the cycles born at 2345.153 in/s are unstable
  and turn at a fold of cycles at V0 = 2469.588 in/s (0.242 rad), then come
  back stable (0.318 rad at 2420 in/s, 0.73 rad at 1740 in/s) to a second
  fold at V0 = 1718.29 in/s (0.801 rad, 4.95 Hz; `bench/bench_cycles.py`): for 2345 <
  V0 < 2469.6 in/s straight rolling is linearly stable, yet a disturbance
  beyond the unstable cycle (0.152 rad at 2420 in/s) grows to a 0.318 rad
  shimmy (long simulations of the free 8-state model started at 0.8 and
  1.2 times the unstable cycle decay and grow to it, within 0.5 %).
* A steering damper narrows and then removes the bistable range at
  T = 4 in (``wheelshimmy continue cycles --set C_D=...``): C_D = 10 in lb s,
  Hopf points 130.85 (super) and 2201.26 in/s (sub, l1 = +7.0e-5), fold at
  2246.34 in/s, one branch joining both points, at most 0.487 rad and
  280 in lb of damper torque; C_D = 30 in lb s, both supercritical (1916.74
  in/s: l1 = -9.9e-6, close to a Bautin point, so the branch starts at
  1e-5 relative distance), every cycle stable, no fold, at most 0.339 rad
  and 656 in lb.
* Stable cycles against long simulations of the free 8-state model (spin
  free; `simulate_cycles`): amplitude and period within 1e-8 .. 1e-3
  relative (worst where the cycle's multipliers are near 1 and the 6 s run
  has not fully settled).  The free spin speeds up along the cycle
  (theta' +67 % in 20 s at 0.318 rad) without measurable effect on the
  lateral motion: holding it at -V0/R_e changes amplitude and period by less
  than 1e-8.

The compiled flow (`RollingSystem.flow`, derivation/templates/flows.py.in)
agrees with SciPy's DOP853 on x(T) and Phi(T) to 1e-10 relative; a 200-point
branch and its baseline are in bench/bench_cycles.py.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field
from types import ModuleType

import numpy as np

from . import models
from .numerics import equilibria
from .numerics.system import System
from . import validity
from .params import FIELD_INFO, Parameters

CYCLIC = "theta"
"""The wheel angle, cyclic for the perfect wheel on a flat road: dropped."""
MAX_PSI = 0.8
"""Default largest steer amplitude (rad) at which a cycle branch stops
(`continue cycles`, `check --cycles`)."""
SPIN = "theta_dot"
"""The spin rate, held at -V0/R_e (Eq. 23) as a parameter."""
AUTONOMY = ("beta", "e1", "e2", "e3", "delta_p", "a", "F_x")
"""Fields that must be 0 for steady rolling to exist: the wobble, the
imbalance, the out-of-round tire and the road make the model depend on theta
or t; a constant acceleration makes the speed vary; a longitudinal force F_x
spins the held wheel up or down."""


def check_fields(params: Parameters, names, zero, *, free: str, fixed: str) -> None:
    """ValueError unless every one of ``names`` is a field of Parameters and
    none of ``zero``, and every field of ``zero`` is 0 in ``params``;
    ``free`` and ``fixed`` say what needs it in the message ("{free} needs
    NAME = 0", "{fixed} needs NAME = 0")."""
    for name in names:
        if name not in FIELD_INFO:
            raise ValueError(f"{name!r} is not a field of Parameters")
        if name in zero:
            raise ValueError(f"{name} cannot be free: {free} needs {name} = 0")
    for name in zero:
        if getattr(params, name) != 0:
            raise ValueError(f"{name} = {getattr(params, name)!r} is out of range: "
                             f"{fixed} needs {name} = 0")


def _kernels(model, params: Parameters) -> ModuleType:
    """The generated full-model module of ``model`` (a module, a registry
    ``Model`` or a variant's name; None: ``params.model``, the paper's by
    default)."""
    if model is None or isinstance(model, str):
        return models.resolve(model, params).full_model
    return getattr(model, "full_model", model)


def _flows(kernels) -> ModuleType:
    """The rendered ``flows`` module (derivation/templates/flows.py.in) of the
    variant whose ``full_model`` is ``kernels``."""
    import importlib

    package, _, leaf = getattr(kernels, "__name__", "").rpartition(".")
    if leaf != "full_model" or not package:
        raise ValueError(f"model {getattr(kernels, '__name__', kernels)!r} has no compiled "
                         "flows (derivation/templates/flows.py.in renders them per variant)")
    return importlib.import_module(f"{package}.flows")


class RollingSystem:
    """The autonomous system of steady rolling with free fields ``names``.

    ``system`` is the `numerics.System` ``u' = f(u, s)`` on the states
    ``states`` (the model's STATE_NAMES without ``theta`` and ``theta_dot``)
    in the scaled parameters ``s = values / scale``; ``s0`` the scaled
    values in ``params``.  ``f`` and ``jac`` are the generated ``rhs`` and
    ``jacobian`` rows and columns of those states, evaluated with
    ``theta = 0`` and ``theta' = -V0/R_e``.  With ``time_scale`` (s) the
    time is measured in units of ``time_scale`` (``f`` and ``jac`` are
    multiplied by it): frequencies then come out in units of
    ``1/time_scale``, so that a continuation that includes the frequency
    among its unknowns steps evenly (l1 does not depend on it).

    Raises ValueError if a field of `AUTONOMY` is non-zero or free, a name
    is not a field of Parameters, or the model's kernels depend on theta.
    """

    def __init__(self, params: Parameters, names, model=None, time_scale: float = 1.0):
        self.params, self.names, self.time_scale = params, tuple(names), float(time_scale)
        self.kernels = _kernels(model, params)
        self.model_name = str(getattr(model, "name", None)
                              or getattr(self.kernels, "__name__", type(self.kernels).__name__))
        check_fields(params, self.names, AUTONOMY, free="steady rolling",
                     fixed="steady rolling of the perfect wheel on a flat road")
        full = self.kernels.STATE_NAMES
        self.states = tuple(s for s in full if s not in (CYCLIC, SPIN))
        self._keep = np.array([full.index(s) for s in self.states])
        self._n_full = len(full)
        self._theta = full.index(CYCLIC) if CYCLIC in full else None
        self._spin = full.index(SPIN) if SPIN in full else None
        self.scale = np.array([abs(getattr(params, n)) or 1.0 for n in self.names])
        self.s0 = np.array([getattr(params, n) for n in self.names]) / self.scale
        self._cache: dict[bytes, tuple[Parameters, np.ndarray]] = {}
        self.system = System(f=self._f, jac=self._jac)
        self._check_cyclic()

    # -- parameters ---------------------------------------------------------

    def parameters(self, s) -> Parameters:
        """The validated Parameters at scaled values ``s``."""
        return self._at(s)[0]

    def _at(self, s) -> tuple[Parameters, np.ndarray]:
        s = np.asarray(s, dtype=float)
        key = s.tobytes()
        hit = self._cache.get(key)
        if hit is None:
            if len(self._cache) > 256:
                self._cache.clear()
            values = dict(zip(self.names, (float(v) for v in s * self.scale)))
            par = self.params.replace(**values)   # validity.check_operating_point
            hit = self._cache[key] = (par, par.vector(self.kernels.PARAM_NAMES))
        return hit

    def full_state(self, u, s, theta: float = 0.0) -> np.ndarray:
        """The model's state vector for reduced state ``u`` at scaled ``s``:
        ``theta`` as given, ``theta' = -V0/R_e`` (Eq. 23)."""
        par = self._at(s)[0]
        x = np.zeros(self._n_full)
        x[self._keep] = u
        if self._theta is not None:
            x[self._theta] = theta
        if self._spin is not None:
            x[self._spin] = -par.V0 / par.R_e
        return x

    # -- the vector field ------------------------------------------------------

    def _f(self, u, s):
        out = np.empty(self._n_full)
        self.kernels.rhs(0.0, self.full_state(u, s), self._at(s)[1], out)
        return self.time_scale * out[self._keep]

    def _jac(self, u, s):
        out = np.empty((self._n_full, self._n_full))
        self.kernels.jacobian(0.0, self.full_state(u, s), self._at(s)[1], out)
        return self.time_scale * out[np.ix_(self._keep, self._keep)]

    def _check_cyclic(self):
        """Refuse a model whose kernels depend on theta at these parameters."""
        if self._theta is None:
            return
        rng = np.random.default_rng(13)
        u = self.rolling_guess() + rng.uniform(-0.1, 0.1, len(self.states))
        p = self._at(self.s0)[1]
        values = []
        for theta in (0.0, 2.0):
            x = self.full_state(u, self.s0, theta)
            f, J = np.empty(self._n_full), np.empty((self._n_full, self._n_full))
            self.kernels.rhs(0.0, x, p, f)
            self.kernels.jacobian(0.0, x, p, J)
            values.append(np.concatenate([f, J.ravel()]))
        if np.abs(values[1] - values[0]).max() > 1e-11 * np.abs(values[0]).max():
            raise ValueError(f"model {self.model_name} depends on the wheel angle theta "
                             "at these parameters: no steady rolling equilibrium")

    def flow(self, rtol: float = 1e-11, atol: float | None = None, atol_phi: float | None = None):
        """The compiled flow of this system (`numerics.variational.CompiledFlow`
        over the variant's rendered ``flows`` module, Radau IIA on the state and
        the variational equation): the `numerics.cycles` interface
        ``flow(u0, s, T) -> (u(T), Phi(T))`` with ``.samples`` and ``.state``,
        in this system's scaled parameters and time unit.  ``atol`` defaults to
        ``rtol``, ``atol_phi`` to ``atol``.  ValueError for kernels that have no
        rendered flows (a model given as a bare object)."""
        from .numerics.variational import CompiledFlow

        flows = _flows(self.kernels)
        if tuple(flows.ROLLING_STATES) != self.states:
            raise ValueError(f"model {self.model_name}: its flows' states {flows.ROLLING_STATES} "
                             f"are not {self.states}")
        atol = rtol if atol is None else atol

        def vector(s):
            par, p = self._at(s)
            return np.append(p, -par.V0 / par.R_e), self.time_scale

        return CompiledFlow(flows.rolling_flow, flows.rolling_states, vector, rtol=rtol,
                            atol=atol, atol_phi=atol_phi)

    def rolling_guess(self) -> np.ndarray:
        """Straight rolling at the static suspension deflection: ``eta = eta0``."""
        u = np.zeros(len(self.states))
        if "eta" in self.states:
            u[self.states.index("eta")] = self.params.eta0
        return u


def steady_rolling(params: Parameters, model=None) -> np.ndarray:
    """The steady rolling equilibrium of the full model at ``params``, on
    the reduced states `RollingSystem.states` (Delta in, psi_t rad, psi rad,
    eta in, psi' rad/s, eta' in/s), by Newton on the generated rhs with its
    analytic Jacobian from straight rolling at ``eta0``."""
    rs = RollingSystem(params, (), model)
    return equilibria.equilibrium(rs.system, rs.rolling_guess(), rs.s0)


@dataclass(frozen=True)
class ShimmyHopf:
    """A Hopf point of steady rolling in the field ``name`` (value ``value``,
    the field's units) with the other fields as in ``params``.

    ``omega`` (rad/s) the shimmy frequency there; ``dE_r`` = d Re(lambda) /
    d value (1/s per unit of the field); ``l1`` the first Lyapunov
    coefficient of `numerics.equilibria` (normalisation ``<q, q> = 1`` over
    the reduced states in their units, in, rad, rad/s, in/s: its value
    depends on those units, its sign does not); ``psi_coefficient`` (rad per sqrt(unit)) the normal-form law
    of the steer amplitude, ``max |psi| ~ psi_coefficient sqrt(|value' -
    value|)`` on the side ``cycle_side`` (+1: above ``value``, -1: below) —
    this number does not depend on the normalisation.  ``point`` is the
    `numerics.equilibria.HopfPoint` in the scaled parameter (``system``).
    """

    name: str
    value: float
    params: Parameters = field(repr=False)
    omega: float
    dE_r: float
    l1: float
    psi_coefficient: float
    cycle_side: int
    x: np.ndarray = field(repr=False)
    point: equilibria.HopfPoint = field(repr=False)
    system: RollingSystem = field(repr=False)

    @property
    def supercritical(self) -> bool:
        """l1 < 0: the cycles are stable and exist where rolling is unstable."""
        return self.l1 < 0

    def psi_amplitude(self, value: float) -> float:
        """The normal-form steer amplitude max |psi| (rad) at ``value``."""
        s = value / self.system.scale[self.point.k]
        return float(self.point.amplitude(s)[self.system.states.index("psi")])


def _shimmy_hopf(rs: RollingSystem, h: equilibria.HopfPoint) -> ShimmyHopf:
    scale = rs.scale[h.k]
    rho2_per_unit = -h.dmu / (h.omega * h.l1) / scale
    psi = rs.states.index("psi")
    return ShimmyHopf(
        name=rs.names[h.k], value=float(h.parameter * scale), params=rs.parameters(h.p),
        omega=h.omega / rs.time_scale, dE_r=float(h.dmu / scale / rs.time_scale), l1=h.l1,
        psi_coefficient=float(2 * abs(h.q[psi]) * math.sqrt(abs(rho2_per_unit))),
        cycle_side=int(np.sign(rho2_per_unit)), x=h.x, point=h, system=rs)


def hopf_points(params: Parameters, name: str, values, model=None) -> list[ShimmyHopf]:
    """The Hopf points of steady rolling as the field ``name`` runs over
    the increasing grid ``values`` (the other fields as in ``params``).

    The equilibrium is followed along the grid; a change in the number of
    unstable complex eigenvalues brackets a crossing, which is refined by
    Newton on the defining system (`numerics.equilibria.hopf_points`;
    crossings closer than one grid interval are missed).  Each point carries
    l1 and the normal-form amplitude law (`ShimmyHopf`).
    """
    rs = RollingSystem(params, (name,), model)
    grid = np.asarray(values, dtype=float) / rs.scale[0]
    x0 = equilibria.equilibrium(rs.system, rs.rolling_guess(), grid[:1])
    return [_shimmy_hopf(rs, h) for h in equilibria.hopf_points(rs.system, x0, grid[:1], 0, grid)]


def hopf_point(params: Parameters, name: str, guess: float, model=None) -> ShimmyHopf:
    """The Hopf point nearest (in the Newton sense) to ``name = guess``."""
    rs = RollingSystem(params.replace(**{name: guess}), (name,), model)
    x0 = equilibria.equilibrium(rs.system, rs.rolling_guess(), rs.s0)
    return _shimmy_hopf(rs, equilibria.hopf_point(rs.system, x0, rs.s0, 0))


def stability_boundary(params: Parameters, V0_range=(50.0, 3000.0), T_range=(0.0, 8.0),
                       T_start: float = 4.0, ds_max: float = 0.05, model=None):
    """The full model's exact stability boundary in the (V0, T) plane: the
    Hopf curve of steady rolling, as an ``xarray.Dataset`` over ``point``
    (ordered along the curve) with ``V0`` (in/s), ``T`` (in), ``omega``
    (rad/s), ``l1`` and the equilibrium ``x``.

    Started from the lowest-speed Hopf point in V0 at trail ``T_start`` (a
    scan of ``V0_range``), it is continued in (V0, T) by pseudo-arclength on
    the defining system (`numerics.equilibria.hopf_curve`) in both
    directions until it leaves the box ``V0_range x T_range``, with V0 and T
    scaled by their values in ``params`` (V0) and ``T_start``, time by the
    shimmy period at the start, and steps up to ``ds_max`` in those units.
    Generalised Hopf (Bautin) points, where l1 changes sign, are located on
    the way and listed in the attribute ``bautin_V0_T``.  This is the curve
    of Fig. 9's E_r = 0 contour for the full model; it differs from [B]'s
    (Eq. 24) by the gravity steering moment Eq. 24 drops
    (tests/test_hopf.py measures the difference).
    """
    import xarray as xr

    base = params.replace(T=T_start)
    found = hopf_points(base, "V0", np.linspace(V0_range[0], V0_range[1], 60), model)
    if not found:
        raise ValueError(f"no Hopf point for V0 in {V0_range} at T = {T_start!r} in: "
                         "steady rolling does not change stability there")
    start = found[0]
    rs = RollingSystem(base, ("V0", "T"), model, time_scale=1.0 / start.omega)
    h = equilibria.hopf_point(rs.system, start.x,
                              np.array([start.value / rs.scale[0], rs.s0[1]]), 0)
    bounds = (tuple(np.asarray(V0_range) / rs.scale[0]), tuple(np.asarray(T_range) / rs.scale[1]))
    # hopf_curve also computes each point's transversality, which it does not
    # use; there the parameter derivative of the equilibrium has lateral
    # entries ~1e-170 (zero up to round-off) whose squares underflow, so
    # numerics.system's difference step divides by a zero norm (nan in that
    # unused number only).  l1 is checked below.
    with np.errstate(divide="ignore", invalid="ignore"):
        pieces = [equilibria.hopf_curve(rs.system, h, 1, bounds, ds=ds_max / 4, ds_max=ds_max,
                                        max_points=5000, direction=direction)
                  for direction in (-1.0, 1.0)]
    for c in pieces:
        if not np.all(np.isfinite(c.l1)):
            raise ValueError("stability_boundary: l1 is not finite along the Hopf curve")

    def table(c):
        return np.column_stack([c.p1 * rs.scale[0], c.p2 * rs.scale[1], c.omega / rs.time_scale,
                                c.l1, c.x])

    data = np.vstack([table(pieces[0])[::-1], table(pieces[1])[1:]])
    bautin = [(float(b.p[0] * rs.scale[0]), float(b.p[1] * rs.scale[1]))
              for c in pieces for b in c.bautin]
    return xr.Dataset(
        {"T": ("point", data[:, 1], {"units": "in", "long_name": "trail T (Eq. 25)"}),
         "omega": ("point", data[:, 2], {"units": "rad/s", "long_name": "shimmy frequency"}),
         "l1": ("point", data[:, 3], {"long_name": "first Lyapunov coefficient",
                                      "normalisation": "Kuznetsov <q,q>=1 over the states"}),
         "x": (("point", "state"), data[:, 4:], {"long_name": "steady rolling equilibrium"})},
        coords={"V0": ("point", data[:, 0], {"units": "in/s", "long_name": "forward speed V0"}),
                "state": ("state", list(rs.states))},
        attrs={"model": rs.model_name, "spin": "theta' = -V0/R_e held (Eq. 23)",
               "stop_reasons": "; ".join(c.stop_reason for c in pieces),
               "bautin_V0_T": str(bautin)})


def rolling_stability(params: Parameters, name: str, grid, model=None):
    """E_max (1/s), the largest real part of the eigenvalues of the rolling
    system's Jacobian at steady rolling (`RollingSystem`, Newton from point
    to point), over the values ``grid`` of the field ``name``: an
    ``xarray.Dataset`` with the variable ``E_max`` on the dimension ``name``."""
    import xarray as xr

    rs = RollingSystem(params, (name,), model)
    x = rs.rolling_guess()
    E = []
    for v in grid:
        s = np.array([v / rs.scale[0]])
        x = equilibria.equilibrium(rs.system, x, s)
        E.append(np.linalg.eigvals(rs.system.jac(x, s)).real.max())
    return xr.Dataset({"E_max": (name, np.array(E), {"units": "1/s"})}, coords={name: grid})


def cycle_branch(point: ShimmyHopf, distance: float = 0.01, max_points: int = 10,
                 rtol: float = 1e-11, flow=None, **kw):
    """The branch of cycles born at the Hopf point ``point``, by branch
    switching with the normal form and pseudo-arclength continuation of
    single shooting (`numerics.continuation.cycles_from_hopf`).

    The first cycle is the normal-form one at ``distance`` (relative) from
    the Hopf value, on the side where l1 puts the cycles, corrected by
    shooting.  ``flow="radau"`` (or a `numerics.variational.CompiledFlow`
    from `RollingSystem.flow`) uses the compiled Radau IIA on the state and
    its variational equation, with the chord corrector of
    `numerics.arclength` (one monodromy per branch point): measured 0.2 s
    per point on the friction variant at rtol 1e-10 (loaded 2-core
    machine), about 3x fewer flows than Newton.  By default (``flow=None``)
    the flow is SciPy's DOP853 on the state and the variational
    equation with the generated rhs and Jacobian (`numerics.cycles.ScipyFlow`,
    ``rtol = atol``): an explicit method, which the tire-lag eigenvalue
    (~ -1e4 1/s at 100 in/s) holds to small steps, yet measured (shared
    2-core machine) 0.04 s per shimmy period at V0 = 1000-2345 in/s and 0.25 s
    at 118 in/s, against 0.75-1.3 s for SciPy's Radau (its Python step loop
    and the 42 x 42 block Jacobian).  The amplitude is the half peak-to-peak
    of psi (rad); the returned branch's ``parameter`` is in the field's units.
    Keywords go to `numerics.continuation.continue_cycles` (steps in the
    scaled parameter, ``max_amplitude`` in rad...).  The branch ends at the
    first cycle whose load cycle leaves the validity domain
    (`validity.check_load_cycle`; ``stop_reason`` gives its message), and
    `validity.LoadRangeError` is raised if the first cycle already does.

    With the paper's linear tire the bifurcation is subcritical and the
    cycles are unstable and grow with the distance from the Hopf point
    without a fold (V0 = 1000 in/s: 0.12 rad at T = 5.56 in, 0.37 rad at
    6.07 in, 0.51 rad at 6.77 in), until the load cycle reaches
    N = 2366 lb, where mu1 (Eq. 22) vanishes: the branch ends there (101
    points in 54 s on the loaded machine).  Nothing in the linear law bounds
    the motion: every perturbation beyond the unstable cycle grows; the
    friction-limited tire is what can give a stable outer cycle.  A flow
    that fails on a predictor (DOP853 near 0.56 rad, beyond the domain:
    "required step size is less than spacing between numbers") raises
    `numerics.equilibria.NoConvergence` out of the continuation, which
    halves the step only on ContinuationError / LinAlgError; keep
    ``max_amplitude`` below such a failure.
    """
    import dataclasses

    from .numerics import continuation, cycles

    rs = point.system
    psi = rs.states.index("psi")

    def psi_amplitude(samples):
        lo, hi = cycles.extremes(samples)
        return float((hi[psi] - lo[psi]) / 2)

    h = point.point
    target = point.value * (1 + distance * point.cycle_side) / rs.scale[h.k]
    rho = math.sqrt(-h.dmu * (target - h.parameter) / (h.omega * h.l1))
    if flow is None:
        flow = cycles.ScipyFlow(rs.system, method="DOP853", rtol=rtol, atol=rtol)
    elif flow == "radau":
        flow = rs.flow(rtol=rtol)
    if not isinstance(flow, cycles.ScipyFlow):
        kw.setdefault("chord", True)
    branch = continuation.cycles_from_hopf(rs.system, flow, h, rho, measure=psi_amplitude,
                                           max_points=max_points, name=point.name,
                                           unit=rs.scale[h.k], **kw)
    keep, reason = _inside_domain(rs, flow, branch)
    if keep == 0:
        raise validity.LoadRangeError(reason, "N")
    cut = {f: getattr(branch, f)[:keep] for f in ("parameter", "period", "amplitude", "x0",
                                                  "multipliers", "trivial_error", "unstable",
                                                  "label")}
    cut["parameter"] = cut["parameter"] * rs.scale[h.k]
    return dataclasses.replace(branch, **cut, stop_reason=reason or branch.stop_reason,
                               special=[dataclasses.replace(sp, parameter=sp.parameter * rs.scale[h.k])
                                        for sp in branch.special if sp.index < keep])


def _inside_domain(rs: RollingSystem, flow, branch, samples: int = 200) -> tuple[int, str]:
    """How many leading cycles of ``branch`` stay in the validity domain
    (N > 0 and the tire constants of Eq. 22 > 0 over the load cycle, which
    `validity.check_load_cycle` decides exactly from its extreme loads), and
    the message of the first that does not ("" if all do).  The loads are
    the generated ``outputs`` along ``samples`` states per period, their
    extremes refined by the parabola through the neighbours."""
    from .numerics import cycles

    N_index = rs.kernels.OUTPUT_NAMES.index("N")
    out = np.empty(len(rs.kernels.OUTPUT_NAMES))
    for i, (s, x0, period) in enumerate(zip(branch.parameter, branch.x0, branch.period)):
        s = np.array([s])
        par, p = rs._at(s)
        loads = []
        for u in flow.samples(x0, s, period, samples):
            rs.kernels.outputs(0.0, rs.full_state(u, s), p, out)
            loads.append(out[N_index])
        (N_min,), (N_max,) = cycles.extremes(np.array(loads)[:, None])
        try:
            validity.check_load_cycle(par, par.V0, N_min, N_max,
                                      where=f"of the shimmy cycle at {rs.names[0]} = "
                                            f"{float(s[0] * rs.scale[0]):.8g} "
                                            f"{FIELD_INFO[rs.names[0]].units}")
        except validity.LoadRangeError as err:
            return i, f"left the validity domain: {err}"
    return len(branch.parameter), ""


def branch_dataset(point: ShimmyHopf, branch, flow, samples: int = 400):
    """The cycle branch ``branch`` of `cycle_branch` (born at ``point``) as an
    ``xarray.Dataset`` over ``point``, with per cycle the quantities an
    engineer sizes a gear with, from ``samples`` states per period of
    ``flow`` (the flow the branch was computed with) and the generated
    ``outputs``, the extremes refined by the parabola through the
    neighbours (`numerics.cycles.extremes`):

    the free field (its units), ``period`` (s), ``frequency`` (Hz),
    ``max_psi`` (rad, max abs(psi)), ``max_psi_dot`` (rad/s), ``max_F_t``
    (lb, max abs(F_t), the cornering force of Eq. 11 or its friction-limited
    form), ``min_N`` and ``max_N`` (lb, the load cycle), ``damper_torque``
    (in lb, the peak steering-damper torque C_D max abs(psi')), the Floquet
    multipliers (``multiplier_re``, ``multiplier_im``, decreasing modulus),
    ``trivial_error`` (``|mu_trivial - 1|``), ``unstable`` (number of
    non-trivial multipliers outside the unit circle), ``stable``, ``label``
    ("" or the special point: fold, period-doubling, torus, value).
    Attributes: the Hopf point (value, omega, l1, criticality), the special
    points and the stop reason.
    """
    import xarray as xr

    from .numerics import cycles

    rs = point.system
    k = point.point.k
    psi, psi_dot = rs.states.index("psi"), rs.states.index("psi_dot")
    names = rs.kernels.OUTPUT_NAMES
    i_F, i_N = names.index("F_t"), names.index("N")
    out = np.empty(len(names))
    rows = []
    for value, x0, period in zip(branch.parameter, branch.x0, branch.period):
        s = rs.s0.copy()
        s[k] = value / rs.scale[k]
        par, p = rs._at(s)
        u = flow.samples(x0, s, period, samples)
        loads = np.empty((len(u), 2))
        for j, uj in enumerate(u):
            rs.kernels.outputs(0.0, rs.full_state(uj, s), p, out)
            loads[j] = out[i_F], out[i_N]
        lo, hi = cycles.extremes(np.column_stack([u[:, psi], u[:, psi_dot], loads]))
        peak = np.maximum(np.abs(lo), np.abs(hi))
        rows.append((period * rs.time_scale, peak[0], peak[1], peak[2], lo[3], hi[3],
                     par.C_D * peak[1]))
    rows = np.array(rows).reshape(-1, 7)
    info = FIELD_INFO[point.name]
    special = "; ".join(f"{sp.kind} at {point.name} = {sp.parameter:.10g} "
                        f"{info.units} (max |psi| {sp.orbit.amplitude:.6g} rad)"
                        for sp in branch.special)
    point_vars = {
        "period": (rows[:, 0], "s", "period of the cycle"),
        "frequency": (1.0 / rows[:, 0], "Hz", "shimmy frequency"),
        "max_psi": (rows[:, 1], "rad", "max |psi|, the steer amplitude"),
        "max_psi_dot": (rows[:, 2], "rad/s", "max |psi'|"),
        "max_F_t": (rows[:, 3], "lb", "max |F_t|, the lateral tire force"),
        "min_N": (rows[:, 4], "lb", "least normal load along the cycle"),
        "max_N": (rows[:, 5], "lb", "largest normal load along the cycle"),
        "damper_torque": (rows[:, 6], "in lb", "peak steering-damper torque C_D max |psi'|"),
        "trivial_error": (branch.trivial_error, "1", "|trivial multiplier - 1|"),
        "unstable": (branch.unstable, "1", "non-trivial multipliers outside the unit circle"),
        "stable": (branch.stable, "1", "the cycle is orbitally stable"),
        "label": (branch.label.astype(str), "", "special point"),
    }
    data = {name: ("point", v, {"units": units, "long_name": long})
            for name, (v, units, long) in point_vars.items()}
    data["multiplier_re"] = (("point", "multiplier"), branch.multipliers.real)
    data["multiplier_im"] = (("point", "multiplier"), branch.multipliers.imag)
    data["x0"] = (("point", "state"), branch.x0, {"long_name": "a point of the cycle"})
    return xr.Dataset(
        data,
        coords={point.name: ("point", np.asarray(branch.parameter, float),
                             {"units": info.units, "long_name": point.name}),
                "state": ("state", list(rs.states))},
        attrs={"model": rs.model_name, "parameter": point.name,
               "hopf_value": point.value, "hopf_omega": point.omega, "hopf_l1": point.l1,
               "criticality": "supercritical" if point.supercritical else "subcritical",
               "special_points": special, "stop_reason": branch.stop_reason,
               "spin": "theta' = -V0/R_e held (Eq. 23)"})


def long_simulation(system: RollingSystem, s, u0, t_end: float, dt: float = 2e-4,
                    rtol: float = 1e-9, atol: float = 1e-11):
    """A long simulation of the free 8-state model (Eq. 21, the spin free,
    not held) at the scaled parameters ``s`` of ``system``, started at the
    rolling system's state ``u0`` (theta = 0, theta' = -V0/R_e): the
    independent check of the cycles.  The compiled Radau IIA of the
    variant's rendered ``flows`` (``full_states``), states every ``dt``
    seconds; returns ``(t, x)`` with ``x`` of shape (len(t), 8) in the
    model's STATE_NAMES.  `numerics.equilibria.NoConvergence` if the
    integration fails."""
    from .numerics import radau

    flows = _flows(system.kernels)
    p = system._at(np.asarray(s, float))[1]
    t = np.arange(0.0, t_end + 0.5 * dt, dt)
    x = np.empty((len(t), len(system.kernels.STATE_NAMES)))
    counts = np.zeros(radau.N_COUNTS, dtype=np.int64)
    status = flows.full_states(p, system.full_state(u0, s), t, rtol, atol, 10_000_000, x, counts)
    if status != radau.SUCCESS:
        raise equilibria.NoConvergence(f"long_simulation: radau status {status} after "
                                       f"{counts[radau.STEPS]} steps")
    return t, x


def oscillation(t, y, periods: int = 20) -> tuple[float, float]:
    """The amplitude (max abs(y)) and the period of the oscillation ``y(t)``
    over its last ``periods`` periods: the period from the upward zero
    crossings (linear interpolation between samples), the amplitude from
    the extremes of each of those periods refined by the parabola through
    the neighbouring samples, their largest absolute value.  ValueError if ``y``
    crosses zero fewer than ``periods + 1`` times."""
    up = np.flatnonzero((y[:-1] < 0) & (y[1:] >= 0))
    if len(up) < periods + 1:
        raise ValueError(f"oscillation: {len(up)} upward zero crossings, "
                         f"fewer than {periods + 1}")
    up = up[-(periods + 1):]
    tc = t[up] - y[up] * (t[up + 1] - t[up]) / (y[up + 1] - y[up])
    period = float((tc[-1] - tc[0]) / periods)
    seg = y[up[0]:up[-1] + 2]

    def refine(j):
        a, b, c = seg[j - 1], seg[j], seg[j + 1]
        den = a - 2 * b + c
        return b if den == 0 else b - (c - a) ** 2 / (8 * den)

    inner = np.abs(seg[1:-1])
    j = int(np.argmax(inner)) + 1
    return float(abs(refine(j))), period


def simulate_cycles(point: ShimmyHopf, data, indices, t_end: float = 6.0, periods: int = 20,
                    offset: float = 1e-3) -> np.ndarray:
    """Long simulations of the free 8-state model (`long_simulation`) started
    near the cycles ``indices`` of the branch dataset ``data``
    (`branch_dataset`): at the cycle's point moved away from steady rolling
    by the fraction ``offset``, for ``t_end`` seconds.  Returns rows
    (parameter, max abs(psi) (rad), period (s)) of the last ``periods``
    periods (`oscillation`); for a stable cycle they must agree with the
    branch (0.5 % is the issue's criterion)."""
    rs = point.system
    k = point.point.k
    psi = rs.states.index("psi")
    rows = []
    for i in indices:
        s = rs.s0.copy()
        s[k] = float(data[point.name].values[i]) / rs.scale[k]
        eq = equilibria.equilibrium(rs.system, rs.rolling_guess(), s)
        u0 = data.x0.values[i]
        t, x = long_simulation(rs, s, u0 + offset * (u0 - eq), t_end)
        amplitude, period = oscillation(t, x[:, rs._keep[psi]], periods)
        rows.append((s[k] * rs.scale[k], amplitude, period))
    return np.array(rows).reshape(-1, 3)
