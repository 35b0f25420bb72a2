"""The amplitude map over (V0, T) (issue 13, section 4): the stable shimmy
cycle's steer amplitude of the perfect wheel, 0 where the gear rolls
straight, with the bistable points marked, as the sweep quantity
``"amplitude"`` (`wheelshimmy.sweep`: chunked, resumable, Dask).

Per point: simulation to steady state
-------------------------------------
Each point is settled by simulation, independently of its neighbours (so a
sweep is the same whatever its chunking), twice: from steady rolling with a
small steer angle ``psi_small`` and with a large one ``psi_large``.  The
system is the full model of the chosen variant with the spin held at
``theta' = -V0/R_e`` (Eq. 23; `forced_cycles.ForcedSystem` with
``forced=False``, the time-dependent form of `hopf.RollingSystem`),
integrated by the compiled Radau IIA of the variant's ``forced_flow``
module in pieces of ``CHUNK_PERIODS`` periods of the linear shimmy
frequency omega_s of [B] (Eq. 24), ``SAMPLES_PER_PERIOD`` samples each.
A piece's amplitude is its half peak-to-peak of psi (extremes refined by
the parabola through their neighbours).  A run ends

* ``decayed`` when the amplitude is below ``floor`` (rad) and has shrunk
  over two consecutive pieces: rolling straight (at that size the motion
  is linear to ~1e-6 and decays at the linear rate, which near the
  stability boundary would take minutes to reach round-off);
* ``cycle`` when two consecutive pieces' amplitudes agree within ``tol``
  (relative): a stable cycle of that amplitude (the criterion bounds the
  change per piece, not the distance to the cycle: near a fold or a Hopf
  point, where the approach is slow, the error can be larger);
* ``runaway`` when |psi| exceeds ``psi_bound`` (rad): no bounded motion below it;
* ``not settled`` after ``t_max`` (s); ``left domain`` when the normal
  load or a tire constant of Eq. 22 leaves the validity domain along the
  piece (`validity.check_load_cycle` on its extreme loads).

The point's ``amplitude`` is that of the large start (the largest stable
motion), ``amplitude_small`` that of the small one; ``bistable`` where the
small start decays and the large one settles on a cycle.  The outcome codes
are in ``OUTCOMES``.

Numbers (friction variant, paper gear, N0 = 3100 lb, mu = 0.8; shared
2-core machine): a 9 x 12 map, T = 3-7 in, V0 = 200-2400 in/s, 216 runs,
took 97 s in one process.  Stable cycles of 0.08-0.74 rad between the
linear boundary of Fig. 9 and T = 4 in; below T = 4 in most runs exceed
|psi| = 1 rad (runaway), and at T = 4 in, 1200-1600 in/s the cycle takes
the normal load to 0 (left domain); "not settled" within 30 s at T = 5.5
in, 800-1000 in/s, just inside the boundary (T_crit = 5.51 in near 870 in/s)
where the supercritical cycle grows slowly.  One bistable point, T = 4 in,
V0 = 2400 in/s, just beyond the high-speed Hopf point (E_r = -0.245 1/s):
the small start decays, the large one settles on a 0.333 rad cycle, which
shooting confirms as a stable periodic orbit (tests/test_forced_cycles.py).
At V0 = 1000 in/s the settled cycle of T = 5 in (0.2642 rad) is the shooting
orbit to 5e-8.

Why simulation and not continuation along V0: each point is independent
(a sweep's chunks are), stable cycles are what a long simulation finds, and
the two starts decide bistability directly.  For branches with their
unstable cycles and folds, use the continuation of `hopf.cycle_branch`.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from . import linear, validity
from .forced_cycles import CompiledForcedFlow, ForcedSystem, PsiBoundExceeded
from .numerics import cycles
from .params import Parameters

CHUNK_PERIODS = 10
SAMPLES_PER_PERIOD = 64
OUTCOMES = ("decayed", "cycle", "runaway", "not settled", "left domain")
"""Outcome codes 0..4 of one settled run (module docstring)."""
DEFAULTS = {"psi_small": 0.01, "psi_large": 0.3, "psi_bound": 1.0,
            "floor": 1e-3, "tol": 1e-4, "t_max": 30.0}
"""The options of the sweep quantity ``amplitude`` and of `settled_shimmy`."""


@dataclass(frozen=True)
class Settled:
    """One run to steady state: ``outcome`` (index into `OUTCOMES`),
    ``amplitude`` (rad; 0 when decayed, NaN unless decayed or cycle),
    ``t`` the simulated time (s), ``u`` the last state (`ForcedSystem.states`,
    physical units), ``message`` why it stopped."""

    outcome: int
    amplitude: float
    t: float
    u: np.ndarray
    message: str = ""


def settled_shimmy(params: Parameters, psi0: float, *, model=None,
                   psi_bound=DEFAULTS["psi_bound"], floor=DEFAULTS["floor"],
                   tol=DEFAULTS["tol"], t_max=DEFAULTS["t_max"]) -> Settled:
    """Simulate the perfect wheel at ``params`` (its V0, T) from steady
    rolling with ``psi = psi0`` (rad) to steady state (module docstring), with the
    variant ``model`` (a `models.Model` or a name; None: ``params.model``)."""
    system = ForcedSystem(params, (), model, state_scale=np.ones(6), forced=False)
    flow = CompiledForcedFlow(system, rtol=1e-8, atol=1e-10, psi_bound=psi_bound)
    omega = linear.shimmy_mode(params, params.V0, params.T, model=system.model).omega_s
    piece = CHUNK_PERIODS * 2 * math.pi / omega
    m = CHUNK_PERIODS * SAMPLES_PER_PERIOD
    t_out = piece * np.arange(m) / m
    psi = system.states.index("psi")
    z = np.zeros(len(system.states))
    z[psi] = psi0
    t, previous, shrinking = 0.0, None, 0
    while t < t_max:
        try:
            samples, z = flow._run(z, system.s0, piece, t_out)
        except PsiBoundExceeded as err:
            return Settled(2, math.nan, t, system.unscale(z), str(err))
        loads = np.array([system.outputs(t + tj, system.unscale(zj), system.s0)["N"]
                          for tj, zj in zip(t_out, samples)])
        try:
            validity.check_load_cycle(params, params.V0, loads.min(), loads.max())
        except validity.LoadRangeError as err:
            return Settled(4, math.nan, t, system.unscale(z), str(err))
        t += piece
        lo, hi = cycles.extremes(samples[:, psi:psi + 1])
        amplitude = float(hi[0] - lo[0]) / 2
        if previous is not None:
            shrinking = shrinking + 1 if amplitude < previous else 0
            if amplitude < floor and shrinking >= 2:
                return Settled(0, 0.0, t, system.unscale(z))
            if abs(amplitude - previous) <= tol * amplitude:
                return Settled(1, amplitude, t, system.unscale(z))
        previous = amplitude
    return Settled(3, math.nan, t, system.unscale(z), f"not settled after {t:.3g} s")


def _amplitude_block(definition, params: Parameters, start: int, stop: int):
    """The amplitude map at points [start, stop) of the (T, V0) plane,
    point by point (`settled_shimmy` from the two starts)."""
    V0, T = definition.coord("V0"), definition.coord("T")
    options = definition.option_dict
    kw = {k: options[k] for k in ("psi_bound", "floor", "tol", "t_max")}
    kw["model"] = definition.model
    n = stop - start
    values = {"amplitude": np.full(n, np.nan), "amplitude_small": np.full(n, np.nan),
              "outcome": np.zeros(n, np.int8), "outcome_small": np.zeros(n, np.int8),
              "bistable": np.zeros(n, np.int8),
              "status": np.full(n, validity.Status.OK, np.int8)}
    for k, flat in enumerate(range(start, stop)):
        j, i = divmod(flat, V0.size)
        point = params.replace(V0=float(V0[i]), T=float(T[j]))
        try:
            large = settled_shimmy(point, options["psi_large"], **kw)
            small = settled_shimmy(point, options["psi_small"], **kw)
        except (validity.OutOfDomainError, linear.EigenstructureError) as err:
            values["status"][k] = validity.status_of(err)
            continue
        values["amplitude"][k], values["outcome"][k] = large.amplitude, large.outcome
        values["amplitude_small"][k], values["outcome_small"][k] = small.amplitude, small.outcome
        values["bistable"][k] = int(small.outcome == 0 and large.outcome == 1)
    return values


def quantity():
    """The sweep quantity ``amplitude`` (`sweep.Quantity`)."""
    from .sweep import Quantity

    codes = {"flag_values": np.arange(len(OUTCOMES), dtype=np.int8),
             "flag_meanings": " ".join(o.replace(" ", "_") for o in OUTCOMES)}
    return Quantity(
        "amplitude", "steer amplitude of the stable shimmy cycle of the perfect wheel (spin "
                     "held at -V0/R_e), by simulation to steady state from a small and a large "
                     "steer angle",
        ("T", "V0"),
        {"amplitude": (np.float64, {"units": "rad", "long_name": "stable shimmy amplitude",
                                    "description": "half peak-to-peak of psi settled from "
                                                   "psi_large; 0 where the gear rolls straight"}),
         "amplitude_small": (np.float64, {"units": "rad",
                                          "long_name": "amplitude settled from psi_small"}),
         "outcome": (np.int8, {"long_name": "outcome from psi_large", **codes}),
         "outcome_small": (np.int8, {"long_name": "outcome from psi_small", **codes}),
         "bistable": (np.int8, {"long_name": "bistable: rolling straight and a shimmy cycle "
                                             "are both stable"}),
         "status": (np.int8, validity.status_attrs())},
        dict(DEFAULTS), 8, _amplitude_block)


def check(definition, params: Parameters) -> None:
    """Refuse a grid where the map is undefined: V0 <= 0 or a tire constant
    of Eq. 22 <= 0 at N0 over the speeds (`validity.check_speeds`), or a
    non-positive bound, floor, tolerance or time."""
    from .params import ParameterError

    V0 = definition.coord("V0")
    if not V0[0] > 0:
        raise ParameterError(f"V0 = {float(V0[0])!r} in/s is out of range: must be > 0")
    validity.check_speeds(params, float(V0[0]), float(V0[-1]), "V0")
    options = definition.option_dict
    for name in ("psi_small", "psi_large", "psi_bound", "floor", "tol", "t_max"):
        value = options[name]
        if isinstance(value, bool) or not isinstance(value, (int, float)) or not value > 0:
            raise ParameterError(f"{name} = {value!r} must be a number > 0")
