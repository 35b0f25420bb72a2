"""Steady normal-load oscillations caused by the irregularities (Eqs. 28-30).

The coefficients come from a variant's generated ``loads`` module (the paper's,
``wheelshimmy.generated.paper.loads``, by default; see `wheelshimmy.models`): the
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

from . import models
from .params import Parameters
from .validity import check_load_cycle

SOURCES = tuple(models.get().loads.SOURCE_NAMES)
"""The irregularities with a load oscillation (the same in every variant)."""


@dataclass(frozen=True)
class NormalLoad:
    """N(t) = N0 + delta_N cos(omega t - phase) (Eq. 30)."""
    source: str
    N0: float        # static load (lb)
    delta_N: float   # amplitude of the oscillation (lb)
    omega: float     # its frequency (rad/s)
    phase: float     # Phi (rad)
    mu1_zero: float = math.nan   # load (lb) where mu1 (Eq. 22) changes sign in the cycle, else NaN

    def __call__(self, t):
        """The load at time(s) t (s), lb."""
        return self.N0 + self.delta_N * np.cos(self.omega * np.asarray(t) - self.phase)


def normal_load(params: Parameters, source: str, *, model=None) -> NormalLoad:
    """Steady normal-load oscillation of one source (Eqs. 28-30).

    ``source`` is ``"imbalance"`` (uses e1, e2), ``"out_of_round"`` (e3) or
    ``"road"`` (delta_p, lam); the speed is ``params.V0``.  The amplitude is
    first order in the irregularity (harmonic balance of the linearised eta
    equation); the other sources' amplitudes in ``params`` are ignored.
    ``model``: the variant whose generated ``loads`` module is used (a
    `models.Model`; None: ``params.model``, the paper's by default).

    The cycle N0 - |delta_N| <= N <= N0 + |delta_N| must lie in the validity
    domain (`validity.check_load_cycle`): ``LoadRangeError`` if N or a tire
    constant C, C1, K1, C_L of Eq. 22 reaches zero or below on it (e.g. a
    road of delta_p = 5 in, lam = 200 in at 2000 in/s: delta_N = 6387 lb >
    N0); mu1 changing sign, which Eq. 24 allows, is reported in ``mu1_zero``.
    """
    if source not in SOURCES:
        raise ValueError(f"source = {source!r} is not one of {', '.join(SOURCES)}")
    i = SOURCES.index(source)
    loads = models.resolve(model, params).loads
    p = params.vector(loads.PARAM_NAMES)
    coefficients = np.empty((len(SOURCES), 2))
    omegas = np.empty(len(SOURCES))
    loads.harmonics(params.V0, p, coefficients)
    loads.frequencies(params.V0, p, omegas)
    n_c, n_s = coefficients[i]
    delta_N = math.hypot(n_c, n_s)
    amplitude = {"imbalance": "e1, e2", "out_of_round": "e3", "road": "delta_p, lam"}[source]
    cycle = check_load_cycle(
        params, params.V0, params.N0 - delta_N, params.N0 + delta_N, allow_mu1=True,
        where=f"(the {source.replace('_', '-')} load N0 +- delta_N = {params.N0:.6g} +- {delta_N:.6g} lb "
              f"of {amplitude} at V0 = {params.V0:.6g} in/s, Eqs. 28-30)")
    return NormalLoad(source=source, N0=params.N0, delta_N=delta_N, omega=float(omegas[i]),
                      phase=math.atan2(n_s, n_c), mu1_zero=cycle.mu1_zero)
