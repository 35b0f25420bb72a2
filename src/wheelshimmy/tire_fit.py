"""The tire constants of Eq. 22 fitted to measurements.

The paper's tire law (Eqs. 7, 8, 11) has six load- and speed-dependent
constants, each assumed linear in the load about the pivot ``N_ref``
(Eq. 22; 3100 lb in the paper) and, for C1, bilinear in load and speed:

    C   = C_f  + C_v  (N - N_ref)
    C1  = C1f  + C1v  (N - N_ref) + (C1fv + C1vv (N - N_ref)) V
    C2  = C2f  + C2v  (N - N_ref)
    mu1 = mu1f + mu1v (N - N_ref)
    K1  = K1f  + K1v  (N - N_ref)
    C_L = CLf  + CLv  (N - N_ref)

`fit_tire` finds the coefficients by linear least squares
(`numpy.linalg.lstsq`, columns scaled to unit size) from constants measured
at several loads N (lb) and speeds V (in/s), with the standard error of each
coefficient from the residual variance, s^2 (X^T X)^-1, s^2 = RSS/(n - p).

Which test measures each constant (paper units; the sign conventions of
`FIELD_INFO`):

* ``C`` (rad/lb): steady cornering at small slip angles on a flat-track,
  drum or towed tire tester: the slip angle per pound of lateral force,
  the inverse slope of lateral force against slip angle (Eq. 7 at steady
  state, no camber).
* ``C1`` (s): the transient of the same test: the lag of the lateral force
  behind a step or a sinusoidal yaw of the wheel while rolling (Eq. 7,
  C1 multiplies psi_t'); measured at several speeds, since Eq. 22 lets it
  vary with V.
* ``C2`` (-): camber thrust: lateral force against camber angle at zero slip,
  C2 = -C dF_t/dgamma (Eq. 7).
* ``mu1`` (in lb/rad): aligning torque against slip angle in the steady
  cornering test (Eq. 8).
* ``K1`` (lb/in): lateral stiffness: the non-rolling tire, loaded, pushed
  sideways at the contact patch, lateral force against the patch's
  lateral deflection relative to the wheel (Eq. 11).
* ``C_L`` (lb s/in): lateral damping: the same test done dynamically
  (sinusoidal lateral motion, the force component in phase with the
  deflection rate) or from the decay of the patch's lateral vibration (Eq. 11).

The data file is CSV with a header row naming the columns ``N``, ``V`` and
any of ``C, C1, C2, mu1, K1, C_L`` (paper units); lines starting with ``#``
are comments; an empty cell means "not measured in this row".  Bad data
raises `TireDataError` naming the row and the reason.
"""
from __future__ import annotations

import csv
import math
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from .params import ParameterError, Parameters

CONSTANTS = ("C", "C1", "C2", "mu1", "K1", "C_L")
"""The measured constants of Eq. 22, the columns of a data file."""

COEFFICIENTS = {
    "C": ("C_f", "C_v"),
    "C1": ("C1f", "C1v", "C1fv", "C1vv"),
    "C2": ("C2f", "C2v"),
    "mu1": ("mu1f", "mu1v"),
    "K1": ("K1f", "K1v"),
    "C_L": ("CLf", "CLv"),
}
"""Each constant's coefficients of Eq. 22 (fields of `Parameters`), in the
order of the columns of its design matrix: 1, N - N_ref, V, (N - N_ref) V."""

UNITS = {"N": "lb", "V": "in/s", "C": "rad/lb", "C1": "s/rad", "C2": "rad", "mu1": "in lb/rad",
         "K1": "lb/in", "C_L": "lb s/in"}
"""Units of the columns of a data file (paper units)."""

POSITIVE = ("C", "C1", "mu1", "K1", "C_L")
"""Constants that must be > 0 where the model holds (design.md, validity)."""


class TireDataError(ParameterError):
    """A tire data file is unusable; the message names the row and the reason."""


@dataclass(frozen=True)
class TireData:
    """Measured tire constants: ``N`` and ``V`` (n,) and, per constant, an
    (n,) array with NaN where that row did not measure it."""

    path: str
    N: np.ndarray
    V: np.ndarray
    values: dict[str, np.ndarray]
    rows: np.ndarray        # the line number in the file of each row

    def measured(self, name: str) -> np.ndarray:
        """Mask of the rows that measured constant ``name``."""
        return ~np.isnan(self.values[name])


@dataclass(frozen=True)
class ConstantFit:
    """The least-squares fit of one constant of Eq. 22."""

    constant: str
    coefficients: dict[str, float]       # field name -> value (paper units)
    standard_errors: dict[str, float]    # field name -> standard error
    N: np.ndarray                        # the loads (lb) and speeds (in/s) used
    V: np.ndarray
    measured: np.ndarray
    residuals: np.ndarray                # measured - fitted
    rows: np.ndarray

    @property
    def rms_residual(self) -> float:
        return float(np.sqrt(np.mean(self.residuals ** 2)))


@dataclass(frozen=True)
class TireFit:
    """The fit of every constant measured in a data file, about ``N_ref``."""

    N_ref: float
    fits: dict[str, ConstantFit]
    load_range: tuple[float, float]      # lb, over every measured row
    speed_range: tuple[float, float]     # in/s, of the C1 rows (the only speed-dependent one)

    def coefficients(self) -> dict[str, float]:
        """Every fitted coefficient, with ``N_ref``: fields of `Parameters`."""
        out = {"N_ref": self.N_ref}
        for fit in self.fits.values():
            out.update(fit.coefficients)
        return out


def read_tire_data(path: str | Path) -> TireData:
    """Read a tire data file (see the module docstring); a `TireDataError`
    names the row and the reason for any problem."""
    path = Path(path)
    try:
        text = path.read_text(encoding="utf-8")
    except FileNotFoundError:
        raise TireDataError(f"{path}: no such tire data file") from None
    except (OSError, UnicodeDecodeError) as err:
        raise TireDataError(f"{path}: cannot read: {getattr(err, 'strerror', None) or err}") from None
    lines = [(number, line) for number, line in enumerate(text.splitlines(), start=1)
             if line.strip() and not line.lstrip().startswith("#")]
    if not lines:
        raise TireDataError(f"{path}: no header row (N, V and some of {', '.join(CONSTANTS)})")
    (header_line, header), *body = [(number, row) for (number, _), row in
                                    zip(lines, csv.reader(line for _, line in lines))]
    header = [name.strip() for name in header]
    for name in header:
        if name not in ("N", "V", *CONSTANTS):
            raise TireDataError(f"{path}: line {header_line}: unknown column {name!r} "
                                f"(known: N, V, {', '.join(CONSTANTS)})")
    if len(set(header)) != len(header):
        raise TireDataError(f"{path}: line {header_line}: a column appears twice")
    for name in ("N", "V"):
        if name not in header:
            raise TireDataError(f"{path}: line {header_line}: missing column {name!r} "
                                f"({'load, lb' if name == 'N' else 'speed, in/s'})")
    measured = [name for name in CONSTANTS if name in header]
    if not measured:
        raise TireDataError(f"{path}: line {header_line}: no constant columns "
                            f"(any of {', '.join(CONSTANTS)})")
    columns = {name: [] for name in header}
    rows = []
    for number, row in body:
        if len(row) != len(header):
            raise TireDataError(f"{path}: line {number}: {len(row)} cells, the header has {len(header)}")
        for name, cell in zip(header, row):
            columns[name].append(_cell(path, number, name, cell.strip()))
        rows.append(number)
    if not rows:
        raise TireDataError(f"{path}: no data rows after the header")
    data = TireData(str(path), np.array(columns["N"]), np.array(columns["V"]),
                    {name: np.array(columns[name]) for name in measured}, np.array(rows))
    return data


def _cell(path: Path, number: int, name: str, cell: str) -> float:
    where = f"{path}: line {number}, column {name}"
    if cell == "":
        if name in ("N", "V"):
            raise TireDataError(f"{where}: empty; every row needs its load N and speed V")
        return math.nan
    try:
        value = float(cell)
    except ValueError:
        raise TireDataError(f"{where}: {cell!r} is not a number ({UNITS[name]})") from None
    if not math.isfinite(value):
        raise TireDataError(f"{where}: {cell!r} is not finite (leave the cell empty if not measured)")
    if name in ("N", "V") and not value > 0:
        raise TireDataError(f"{where}: {value!r} must be > 0 ({UNITS[name]})")
    if name in POSITIVE and not value > 0:
        raise TireDataError(f"{where}: {value!r} is not positive: the model needs {name} > 0 "
                            f"({UNITS[name]}; Eq. 22's constants keep their physical sign)")
    return value


def _design(constant: str, dN: np.ndarray, V: np.ndarray) -> np.ndarray:
    columns = [np.ones_like(dN), dN]
    if constant == "C1":
        columns += [V, dN * V]
    return np.column_stack(columns)


def fit_constant(data: TireData, constant: str, N_ref: float) -> ConstantFit:
    """The least-squares coefficients of one constant of Eq. 22 and their
    standard errors.  Needs at least three distinct loads (and, for C1,
    two distinct speeds and two more rows than coefficients)."""
    mask = data.measured(constant)
    N, V, y, rows = data.N[mask], data.V[mask], data.values[constant][mask], data.rows[mask]
    names = COEFFICIENTS[constant]
    loads = np.unique(N)
    if len(loads) < 3:
        raise TireDataError(
            f"{data.path}: {constant}: too few loads ({len(loads)} distinct: "
            f"{', '.join(f'{n:g}' for n in loads) or 'none'} lb); Eq. 22's linear load "
            "dependence with a standard error needs at least 3")
    if constant == "C1":
        if len(np.unique(V)) < 2:
            raise TireDataError(f"{data.path}: C1: measured at one speed only ({V[0]:g} in/s); "
                                "its speed dependence (C1fv, C1vv) needs at least 2 speeds")
        if len(y) < len(names) + 1:
            raise TireDataError(f"{data.path}: C1: {len(y)} rows; its 4 coefficients with "
                                "standard errors need at least 5")
    X = _design(constant, N - N_ref, V)
    scale = np.max(np.abs(X), axis=0)
    scale[scale == 0] = 1.0
    Xs = X / scale
    solution, _, rank, _ = np.linalg.lstsq(Xs, y, rcond=None)
    if rank < X.shape[1]:
        raise TireDataError(f"{data.path}: {constant}: the loads and speeds do not determine "
                            f"the {len(names)} coefficients (rank {rank})")
    residuals = y - Xs @ solution
    dof = len(y) - X.shape[1]
    variance = float(residuals @ residuals) / dof
    covariance = variance * np.linalg.inv(Xs.T @ Xs)
    coefficients = solution / scale
    errors = np.sqrt(np.diag(covariance)) / scale
    return ConstantFit(constant, dict(zip(names, map(float, coefficients))),
                       dict(zip(names, map(float, errors))), N, V, y, residuals, rows)


def fit_tire(data: TireData, N_ref: float) -> TireFit:
    """Fit every constant of Eq. 22 measured in ``data`` about ``N_ref`` (lb)."""
    if not (math.isfinite(N_ref) and N_ref > 0):
        raise TireDataError(f"N_ref = {N_ref!r} must be > 0 (lb)")
    fits = {name: fit_constant(data, name, N_ref) for name in data.values}
    c1 = data.V[data.measured("C1")] if "C1" in data.values else data.V
    return TireFit(N_ref, fits, (float(data.N.min()), float(data.N.max())),
                   (float(c1.min()), float(c1.max())))


def fitted_parameters(params: Parameters, fit: TireFit, name: str, tire_source: str) -> Parameters:
    """``params`` with the fitted coefficients (the constants not measured
    keep their values), validated like any parameter set; a fit that
    leaves the model's domain (a coefficient out of range, a tire constant
    <= 0 at the operating point) raises `TireDataError` saying so."""
    try:
        return params.replace(**fit.coefficients(), name=name, tire_source=tire_source)
    except ParameterError as err:
        raise TireDataError(f"{tire_source} (about N_ref = {fit.N_ref:g} lb, measured loads "
                            f"{fit.load_range[0]:g}-{fit.load_range[1]:g} lb) gives {err}") from None


def operating_loads(params: Parameters) -> tuple[float, float]:
    """The range of normal load (lb) the gear's tire sees at V0: N0 minus
    and plus the sum of the load oscillations of its irregularities
    (imbalance, out-of-round, road; `loads.normal_load`, Eqs. 28-30)."""
    from .loads import SOURCES, normal_load
    swing = sum(normal_load(params, source).delta_N for source in SOURCES)
    return params.N0 - swing, params.N0 + swing


def extrapolation_warnings(params: Parameters, fit: TireFit) -> list[str]:
    """Warnings when the gear's operating loads (`operating_loads`) or its
    speed V0 (for C1) leave the measured range: Eq. 22 is extrapolated."""
    low, high = operating_loads(params)
    warnings = []
    N_min, N_max = fit.load_range
    if low < N_min or high > N_max:
        warnings.append(
            f"the operating loads {low:.6g}-{high:.6g} lb (N0 = {params.N0:g} lb plus and minus the "
            f"load oscillation of the irregularities at V0 = {params.V0:g} in/s) leave the measured "
            f"range {N_min:g}-{N_max:g} lb: Eq. 22 is extrapolated")
    if "C1" in fit.fits:
        V_min, V_max = fit.speed_range
        if not V_min <= params.V0 <= V_max:
            warnings.append(f"V0 = {params.V0:g} in/s is outside the speeds of the C1 data "
                            f"{V_min:g}-{V_max:g} in/s: C1's speed dependence is extrapolated")
    return warnings
