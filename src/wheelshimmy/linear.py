"""Linear stability of the reference case: the eigenvalues of [B] (Eq. 24).

For the reference case (perfect wheel, flat road, constant normal load N0)
the lateral motion obeys dY/dt = [B] Y, Y = (Delta, psi_t, psi, psi'),
Eq. 24, with [B] taken from the derivation (the model's generated
``reduced_model.matrix``).  The
paper states that at every point of the V0-T plane [B] has two real,
negative eigenvalues and one complex-conjugate pair E_r +- i omega_s: the
shimmy mode.  E_r (1/s) is its growth (> 0) or decay (< 0) rate and
omega_s (rad/s) its frequency (Section 3, "The Reference Case", Fig. 9).

Stability is decided by every eigenvalue: E_max (1/s), the largest real
part of all four, is < 0 for a stable point, and `Instability` names the
mode that grows otherwise -- the shimmy oscillation (the complex pair) or a
static divergence (a real eigenvalue >= 0, e.g. +32.88 1/s at V0 = 1000
in/s with a negative trail T = -5 in, where the pair decays).  On the
paper's plane the real eigenvalues are negative, so E_max has the sign of
E_r there (and equals it wherever the pair is the rightmost).  Every point
must lie in the validity domain (`validity.check_speeds`: the tire
constants of Eq. 22 > 0 at N0 and the speed).

`shimmy_mode` evaluates one point with LAPACK (numpy.linalg.eigvals),
`eigenstability` too, whatever the structure of the eigenvalues;
`stability_map` evaluates a grid in a compiled, parallel kernel that finds
the roots of the characteristic polynomial of [B] (`numerics.quartic`:
Ferrari, checked by Vieta, LAPACK where that fails); `resonance_speed`
solves Eq. 27 (wheel rotation rate = harmonic x shimmy frequency; speeds
where [B] has no complex pair have no shimmy frequency and no resonance).

Every function takes the model variant (``model``: a `models.Model`, or
None for ``params.model`` (the paper's, `models.DEFAULT`, by default); see `wheelshimmy.models`): its
[B] is that variant's ``reduced_model.matrix``, linearised about steady
rolling (friction-limited and unilateral contact give the paper's [B] below
their thresholds; the rolling wheel adds the terms its ``reduced_model``
docstrings name).  The grid kernel is compiled and cached per variant:
`stability_row` is generic (the matrix function is an argument, inlined),
bound to each variant's [B] in ``generated/<variant>/linear_kernels.py``
(rendered from ``derivation/templates/linear_kernels.py.in``).

Units: V0 in/s, T in, N lb, E_r 1/s, omega_s rad/s.
"""
from __future__ import annotations

import math
from dataclasses import dataclass
from enum import IntEnum

import numba
import numpy as np
import xarray as xr
from scipy.optimize import brentq

from . import models
from .numerics.quartic import characteristic_polynomial, roots_match, two_real_and_pair
from .params import Parameters
from .validity import check_speeds


class EigenstructureError(ValueError):
    """[B] (Eq. 24) does not have two real eigenvalues and one complex pair."""


class NoResonanceError(ValueError):
    """Eq. 27 has no root in the speed range searched."""


class Instability(IntEnum):
    """Which mode of [B] (Eq. 24) is unstable: the one of the rightmost
    eigenvalue when its real part E_max is >= 0."""

    NONE = 0
    SHIMMY = 1
    DIVERGENCE = 2

    @property
    def description(self) -> str:
        return {Instability.NONE: "none (every eigenvalue of [B] has a negative real part)",
                Instability.SHIMMY: "shimmy oscillation (the complex pair grows)",
                Instability.DIVERGENCE: "static divergence (a real eigenvalue >= 0: the wheel "
                                        "turns away without oscillating)"}[self]


def instability_attrs() -> dict:
    """Attributes of an ``instability`` variable (CF flags, one line per code)."""
    return {"long_name": "unstable mode of [B] (Eq. 24)",
            "flag_values": np.array([int(m) for m in Instability], dtype=np.int8),
            "flag_meanings": " ".join(m.name.lower() for m in Instability),
            "description": "; ".join(f"{int(m)}: {m.description}" for m in Instability)}


def _classify(eigenvalues: np.ndarray) -> tuple[float, Instability]:
    """E_max (1/s), the largest real part of all eigenvalues, and the
    unstable mode (that of the rightmost eigenvalue when E_max >= 0)."""
    k = int(np.argmax(eigenvalues.real))
    E_max = float(eigenvalues[k].real)
    if E_max < 0:
        return E_max, Instability.NONE
    return E_max, Instability.SHIMMY if eigenvalues[k].imag != 0 else Instability.DIVERGENCE


@dataclass(frozen=True)
class Eigenstability:
    """Stability of [B] (Eq. 24) at one operating point from all its
    eigenvalues: ``E_max`` (1/s), the largest real part of all of them;
    ``instability`` names the unstable mode (`Instability.NONE` when
    E_max < 0); ``eigenvalues`` (1/s, complex, shape (4,)) in LAPACK's
    order; ``stable`` is E_max < 0."""

    V0: float
    T: float
    E_max: float
    instability: Instability
    eigenvalues: np.ndarray

    @property
    def stable(self) -> bool:
        return self.E_max < 0


@dataclass(frozen=True)
class ShimmyMode:
    """The shimmy mode of [B] (Eq. 24) at one operating point.

    ``E_r`` (1/s) and ``omega_s`` (rad/s, > 0) are the real part and the
    magnitude of the imaginary part of the complex pair; ``eigenvalues``
    (1/s, complex, shape (4,)) are all four eigenvalues of [B]: the two real
    ones in increasing order, then E_r + i omega_s, E_r - i omega_s.
    ``E_max`` (1/s) is the largest real part of all four: the stability
    verdict, ``stable`` is E_max < 0 (E_max = E_r where the shimmy pair is
    the rightmost, as everywhere on the paper's plane; a negative trail makes
    a real eigenvalue positive: static divergence).  ``instability`` names
    the unstable mode.
    """

    V0: float
    T: float
    E_r: float
    omega_s: float
    eigenvalues: np.ndarray
    stable: bool
    E_max: float
    instability: Instability


# -- validation ---------------------------------------------------------------
#
# [B] also divides by the steering inertia I_psi (Eq. 12); it needs no check:
# for the perfect wheel I_psi >= min(I_XXw, I_YYw) + I_YYf, which
# `Parameters` already requires to be > 0.

def _check_speed(name: str, value) -> float:
    """A forward speed V0 (in/s): finite and > 0 (C1 of Eq. 22 vanishes
    at V0 = 0 for the paper's tire and Eq. 20 divides by C1)."""
    value = _real(name, value, "in/s")
    if not value > 0:
        raise ValueError(f"{name} = {value!r} in/s is out of range: must be > 0 "
                         f"(C1 of Eq. 22 vanishes at V0 = 0 and Eq. 20 divides by C1)")
    return value


def _real(name: str, value, units: str) -> float:
    """``value`` as a finite float, or a ValueError naming ``name``."""
    try:
        value = float(value)
    except (TypeError, ValueError):
        raise ValueError(f"{name} = {value!r} is not a real number ({units})") from None
    if not math.isfinite(value):
        raise ValueError(f"{name} = {value!r} is not finite ({units})")
    return value


def _check_grid(name: str, values, units: str, positive: bool = False) -> np.ndarray:
    """A 1-D, non-empty, finite, strictly increasing grid as float64."""
    try:
        grid = np.asarray(values, dtype=np.float64)
    except (TypeError, ValueError):
        raise ValueError(f"{name} is not an array of real numbers ({units})") from None
    if grid.ndim != 1:
        raise ValueError(f"{name} must be one-dimensional, got shape {grid.shape}")
    if grid.size == 0:
        raise ValueError(f"{name} is empty: give at least one value ({units})")
    if not np.all(np.isfinite(grid)):
        raise ValueError(f"{name} has a non-finite value: {float(grid[~np.isfinite(grid)][0])!r} ({units})")
    if np.any(np.diff(grid) <= 0):
        k = int(np.nonzero(np.diff(grid) <= 0)[0][0])
        raise ValueError(f"{name} is not strictly increasing: {name}[{k}] = {float(grid[k])!r}, "
                         f"{name}[{k + 1}] = {float(grid[k + 1])!r} ({units})")
    if positive:
        _check_speed(f"{name}[0]", grid[0])
    return grid


# -- one point: LAPACK ----------------------------------------------------------

def _matrix(params: Parameters, V0: float, T: float, model) -> np.ndarray:
    """[B] of Eq. 24 of ``model`` at (V0, T) and the mean load, after the domain checks."""
    V0 = _check_speed("V0", V0)
    T = _real("T", T, "in")
    check_speeds(params, V0, V0, "V0")
    reduced = models.resolve(model, params).reduced_model
    B = np.empty((4, 4))
    reduced.matrix(V0, T, params.N0, params.vector(reduced.PARAM_NAMES), B)
    return B


def eigenstability(params: Parameters, V0: float, T: float, *, model=None) -> Eigenstability:
    """Stability of the reference case at speed V0 (in/s) and trail T (in)
    from every eigenvalue of [B] (Eq. 24, LAPACK), whatever their structure
    (``params.V0``, ``params.T`` are not used), for the variant ``model``
    (None: ``params.model``, the paper's by default).  Raises ValueError for
    V0 <= 0, a non-finite T, or a tire constant of Eq. 22 <= 0 at (N0, V0)
    (`validity.OutOfDomainError`)."""
    eigenvalues = np.linalg.eigvals(_matrix(params, V0, T, model))
    E_max, instability = _classify(eigenvalues)
    return Eigenstability(float(V0), float(T), E_max, instability, eigenvalues)


def shimmy_mode(params: Parameters, V0: float, T: float, *, model=None) -> ShimmyMode:
    """The shimmy mode of the reference case at speed V0 (in/s) and trail
    T (in): the complex pair E_r +- i omega_s of [B] (Eq. 24) at the mean
    normal load ``params.N0`` (``params.V0`` and ``params.T`` are not used),
    and E_max, the largest real part of all eigenvalues (the verdict), for
    the variant ``model`` (None: ``params.model``, the paper's by default).

    The eigenvalues are LAPACK's (numpy.linalg.eigvals), which returns the
    real ones with an imaginary part of exactly zero.  Raises ValueError
    for V0 <= 0, a non-finite T or a tire constant of Eq. 22 <= 0 at
    (N0, V0), and `EigenstructureError` when [B] does not have exactly two
    real eigenvalues and one complex pair (`eigenstability` then still
    gives E_max).
    """
    V0 = _check_speed("V0", V0)
    T = _real("T", T, "in")
    eigenvalues = np.linalg.eigvals(_matrix(params, V0, T, model))
    real = np.sort(eigenvalues[eigenvalues.imag == 0].real)
    upper = eigenvalues[eigenvalues.imag > 0]
    if real.size != 2 or upper.size != 1:
        listed = ", ".join(f"{z:.6g}" for z in np.sort_complex(eigenvalues))
        raise EigenstructureError(
            f"at V0 = {V0:.6g} in/s, T = {T:.6g} in the eigenvalues of [B] (Eq. 24) are {listed}: "
            f"not two real eigenvalues and one complex pair, so there is no single shimmy mode")
    pair = upper[0]
    ordered = np.array([real[0], real[1], pair, pair.conjugate()])
    E_max, instability = _classify(ordered)
    return ShimmyMode(V0=V0, T=T, E_r=float(pair.real), omega_s=float(pair.imag),
                      eigenvalues=ordered, stable=E_max < 0, E_max=E_max, instability=instability)


# -- a grid: compiled roots of the characteristic polynomial -----------------------

@numba.njit(cache=True)
def _point_stability(B, E_max, instability, E_r, omega_s):
    """E_r, omega_s of the shimmy pair of [B] (Ferrari on its characteristic
    polynomial), E_max over all eigenvalues and the unstable mode (an
    `Instability` code), written into index 0 of the 1-element outputs;
    returns False (E_r, omega_s NaN) where [B] has not two real eigenvalues
    and a complex pair, E_max then from LAPACK (complex eigvals; a rightmost
    eigenvalue with |Im| <= 1e-8 max|z| counts as real).  Where [B] is not
    finite (an overflow at an absurd speed) everything is NaN, code 0."""
    if not np.isfinite(B).all():
        E_r[0], omega_s[0], E_max[0], instability[0] = np.nan, np.nan, np.nan, 0
        return False
    c3, c2, c1, c0 = characteristic_polynomial(B)
    ok, r1, r2, er, om = two_real_and_pair(c3, c2, c1, c0)
    if ok and not roots_match(c3, c2, c1, c0, r1, r2, er, om):
        ok = False  # Ferrari lost the roots (eigenvalues ~1e12 apart, V0 -> 0): LAPACK
        z = np.linalg.eigvals(B.astype(np.complex128))
        tol = 1e-8 * np.abs(z).max()
        upper = z[z.imag > tol]
        if upper.size == 1 and (np.abs(z.imag) <= tol).sum() == 2:
            ok, er, om = True, upper[0].real, upper[0].imag
            r2 = z[np.abs(z.imag) <= tol].real.max()
    if ok:
        E_r[0], omega_s[0] = er, om
        real = r2 > er
        E_max[0] = r2 if real else er
    else:
        E_r[0], omega_s[0] = np.nan, np.nan
        z = np.linalg.eigvals(B.astype(np.complex128))
        k = np.argmax(z.real)
        E_max[0] = z[k].real
        # complex LAPACK leaves round-off in the imaginary part of a real eigenvalue
        real = abs(z[k].imag) <= 1e-8 * np.abs(z).max()
    instability[0] = 0 if E_max[0] < 0.0 else (2 if real else 1)
    return ok


@numba.njit(inline="always")
def stability_row(matrix, V0_grid, T, N, p, E_r, omega_s, E_max, instability, ok):
    """E_r, omega_s, E_max, instability, ok (shape (V0,)) of [B] (Eq. 24)
    along V0_grid (in/s) at trail T (in) and load N (lb), ``matrix(V0, T, N,
    p, out)`` a compiled [B] (a variant's ``reduced_model.matrix``); ``ok``
    is False (E_r, omega_s NaN) where [B] has not two real eigenvalues and a
    complex pair.  Generic and inlined: ``generated/<variant>/linear_kernels.py``
    binds it to each variant's [B] (``stability_kernel``, cached on disk)."""
    B = np.empty((4, 4))
    er, om, em = np.empty(1), np.empty(1), np.empty(1)
    mode = np.empty(1, dtype=np.int8)
    for i in range(V0_grid.size):
        matrix(V0_grid[i], T, N, p, B)
        ok[i] = _point_stability(B, em, mode, er, om)
        E_r[i], omega_s[i], E_max[i], instability[i] = er[0], om[0], em[0], mode[0]


def stability_grid(params: Parameters, V0_grid: np.ndarray, T_grid: np.ndarray, *,
                   model=None) -> dict:
    """The arrays of `stability_map` (no checks): E_r, omega_s, E_max,
    instability, ok on dims (T, V0), for the variant ``model`` (None: the
    paper's), by its compiled ``linear_kernels.stability_kernel``."""
    model = models.resolve(model, params)
    shape = (T_grid.size, V0_grid.size)
    out = {"E_r": np.empty(shape), "omega_s": np.empty(shape), "E_max": np.empty(shape),
           "instability": np.empty(shape, dtype=np.int8), "ok": np.empty(shape, dtype=np.bool_)}
    model.module("linear_kernels").stability_kernel(
        V0_grid, T_grid, params.N0, params.vector(model.reduced_model.PARAM_NAMES),
        out["E_r"], out["omega_s"], out["E_max"], out["instability"], out["ok"])
    return out


def stability_map(params: Parameters, V0_grid, T_grid, *, model=None) -> xr.Dataset:
    """Stability of the reference case over the V0-T plane at the mean load
    ``params.N0``: the data of Fig. 9, for the variant ``model`` (None: the
    paper's; its name is the attribute ``model_variant``).

    ``V0_grid`` (in/s, > 0) and ``T_grid`` (in) are 1-D, non-empty, finite
    and strictly increasing.  Returns a Dataset on dims (T, V0) with
    ``E_r`` (1/s) and ``omega_s`` (rad/s) of the shimmy mode (NaN where [B]
    has not two real eigenvalues and one complex pair), ``E_max`` (1/s), the
    largest real part of all eigenvalues of [B] -- the stability verdict,
    stable where E_max < 0 -- and ``instability``, the `Instability` code of
    the unstable mode; with coordinates and ``units`` attributes.  The grid
    is evaluated by a compiled parallel kernel (roots of the characteristic
    polynomial of [B], LAPACK where it has no shimmy pair); it agrees with
    `shimmy_mode`.  Raises ValueError for a bad grid or a tire constant of
    Eq. 22 <= 0 at a speed (`validity.OutOfDomainError`).
    """
    V0_grid = _check_grid("V0_grid", V0_grid, "in/s", positive=True)
    T_grid = _check_grid("T_grid", T_grid, "in")
    check_speeds(params, float(V0_grid[0]), float(V0_grid[-1]), "V0_grid")
    model = models.resolve(model, params)
    out = stability_grid(params, V0_grid, T_grid, model=model)
    overflow = ~np.isfinite(out["E_max"])
    if overflow.any():
        j, i = np.argwhere(overflow)[0]
        raise ValueError(f"[B] (Eq. 24) is not finite at V0 = {V0_grid[i]:g} in/s, T = {T_grid[j]:g} in: "
                         "the speed or trail is beyond what floating point evaluates")
    dims = ("T", "V0")
    return xr.Dataset(
        {"E_r": (dims, out["E_r"], {"units": "1/s", "long_name": "shimmy growth rate E_r",
                                    "description": "real part of the complex eigenvalue pair of [B], "
                                                   "Eq. 24; NaN where [B] has no single such pair"}),
         "omega_s": (dims, out["omega_s"], {"units": "rad/s", "long_name": "shimmy frequency omega_s",
                                            "description": "imaginary part of the complex eigenvalue "
                                                           "pair of [B], Eq. 24; NaN where [B] has no "
                                                           "single such pair"}),
         "E_max": (dims, out["E_max"], {"units": "1/s", "long_name": "largest real part E_max",
                                        "description": "largest real part of all eigenvalues of [B], "
                                                       "Eq. 24: stable where E_max < 0"}),
         "instability": (dims, out["instability"], instability_attrs())},
        coords={"T": ("T", T_grid, {"units": "in", "long_name": "trail T (Eq. 25)"}),
                "V0": ("V0", V0_grid, {"units": "in/s", "long_name": "forward speed V0"})},
        attrs={"N0": params.N0, "N0_units": "lb", "model": f"{params.perfect_case}, [B] of Eq. 24",
               "model_variant": model.name, "parameter_set": params.header})


# -- resonance: Eqs. 26-27 --------------------------------------------------------

_SCAN_POINTS = 256
"""Speeds scanned to bracket the lowest root of Eq. 27."""


def resonance_speed(params: Parameters, T: float, harmonic: float = 1,
                    V0_range: tuple[float, float] = (50.0, 3000.0), *, model=None) -> float:
    """The lowest speed V0 (in/s) in ``V0_range`` at which the wheel
    rotation rate omega_c = V0/R_e (Eq. 26) equals ``harmonic`` times the
    shimmy frequency: V0/R_e = harmonic * omega_s(V0, T) (Eq. 27), at trail
    T (in) and the mean load ``params.N0``; R_e is ``params.R_e``; omega_s
    is that of the variant ``model`` (None: ``params.model``, the paper's by default).

    The range is scanned at 256 speeds for the first sign change of
    V0/R_e - harmonic * omega_s, which is then refined by Brent's method
    to a relative residual far below 1e-6.  Raises ValueError for a bad
    T, harmonic or range, and `NoResonanceError` (a ValueError) when Eq. 27
    has no root in the range.
    """
    T = _real("T", T, "in")
    harmonic = _real("harmonic", harmonic, "1")
    if not harmonic > 0:
        raise ValueError(f"harmonic = {harmonic!r} is out of range: must be > 0")
    try:
        low, high = V0_range
    except (TypeError, ValueError):
        raise ValueError(f"V0_range = {V0_range!r} must be a pair (low, high) in in/s") from None
    low, high = _check_speed("V0_range[0]", low), _check_speed("V0_range[1]", high)
    if not low < high:
        raise ValueError(f"V0_range = ({low!r}, {high!r}) in/s is empty: must have low < high")
    speeds = np.linspace(low, high, _SCAN_POINTS)
    omega_s = stability_map(params, speeds, [T], model=model)["omega_s"].values[0]
    mismatch = speeds / params.R_e - harmonic * omega_s
    crossings = np.nonzero(np.sign(mismatch[:-1]) * np.sign(mismatch[1:]) <= 0)[0]
    if crossings.size == 0:
        raise NoResonanceError(
            f"T = {T!r} in: V0/R_e = {harmonic!r} * omega_s (Eq. 27) has no root for V0 in "
            f"[{low!r}, {high!r}] in/s (V0/R_e - {harmonic!r} omega_s goes from "
            f"{mismatch[0]:.4g} to {mismatch[-1]:.4g} rad/s without changing sign)")
    k = crossings[0]
    if mismatch[k] == 0:
        return float(speeds[k])

    def equation(V0: float) -> float:
        return V0 / params.R_e - harmonic * shimmy_mode(params, V0, T, model=model).omega_s

    return float(brentq(equation, speeds[k], speeds[k + 1], xtol=1e-10, rtol=1e-14))
