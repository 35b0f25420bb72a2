"""Steady normal-load oscillations caused by the irregularities (Eqs. 28-30).

The coefficients come from the generated ``wheelshimmy.generated.loads``: the
eta equation of the derived model, linearised about static rest and solved by
harmonic balance for each source (``derivation/loads.py``).  Under steady
operation the load is (Eq. 30)

    N(t) = N0 + delta_N cos(omega t - Phi),

with omega = omega_c = V0/R_e (Eq. 26) for the imbalance (e1, e2) and the
out-of-round tire (e3), and omega = omega_r = 2 pi V0/lam for the road
(delta_p, lam).  Phi is measured from the source's own phase: for the wheel
sources from theta = 0 (theta = -omega_c t), for the road from the crest of
the road under the contact point.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from .generated import loads as _loads
from .params import Parameters

SOURCES = tuple(_loads.SOURCE_NAMES)


@dataclass(frozen=True)
class NormalLoad:
    """N(t) = N0 + delta_N cos(omega t - phase) (Eq. 30)."""
    source: str
    N0: float        # static load (lb)
    delta_N: float   # amplitude of the oscillation (lb)
    omega: float     # its frequency (rad/s)
    phase: float     # Phi (rad)

    def __call__(self, t):
        """The load at time(s) t (s), lb."""
        return self.N0 + self.delta_N * np.cos(self.omega * np.asarray(t) - self.phase)


def normal_load(params: Parameters, source: str) -> NormalLoad:
    """Steady normal-load oscillation of one source (Eqs. 28-30).

    ``source`` is ``"imbalance"`` (uses e1, e2), ``"out_of_round"`` (e3) or
    ``"road"`` (delta_p, lam); the speed is ``params.V0``.  The amplitude is
    first order in the irregularity (harmonic balance of the linearised eta
    equation); the other sources' amplitudes in ``params`` are ignored.
    """
    if source not in SOURCES:
        raise ValueError(f"source = {source!r} is not one of {', '.join(SOURCES)}")
    i = SOURCES.index(source)
    p = params.vector(_loads.PARAM_NAMES)
    coefficients = np.empty((len(SOURCES), 2))
    omegas = np.empty(len(SOURCES))
    _loads.harmonics(params.V0, p, coefficients)
    _loads.frequencies(params.V0, p, omegas)
    n_c, n_s = coefficients[i]
    return NormalLoad(source=source, N0=params.N0, delta_N=math.hypot(n_c, n_s),
                      omega=float(omegas[i]), phase=math.atan2(n_s, n_c))
