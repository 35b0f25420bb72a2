"""Parameter sweeps: a grid of points cut into chunks, computed on any
executor, resumable, assembled into an xarray Dataset and written to NetCDF.

A sweep evaluates one *quantity* at every point of a grid:

``"shimmy"``
    E_r (1/s) and omega_s (rad/s) of the shimmy mode of [B] (Eq. 24) at the
    mean load N0, the reference case of Fig. 9; point axes ``T``, ``V0``.
    The numbers are those of `linear.stability_map` (same compiled kernel);
    where [B] has not two real eigenvalues and one complex pair they are NaN.
``"floquet"``
    E_max (1/s, Eq. 31) of Eq. 24 with N(t) = N0 + delta_N cos(omega t) for
    the tire-constant ``case`` of Fig. 14 (`floquet.floquet_points`, with
    its a-priori step rule for the accuracy ``e_tol``), its Liouville error
    and the Magnus steps per period; point axes ``delta_N``, ``omega``,
    ``T``, ``V0``.  E_max is NaN where the Liouville error exceeds
    ``liouville_tol`` (where `floquet.shimmy_exponents` would raise).
``"orbit"``
    E_max (1/s, Eq. 31) of the full model along the rolling orbit of a wheel
    with the irregularities e1 / e3 of the parameters
    (`orbit.orbit_exponents`), the rolling resistance F_x (lb) that holds
    its spin and the Liouville error; point axes ``T``, ``V0``.  Each point
    is a shooting problem and a monodromy in Python (~0.1-0.3 s), so the
    parallelism comes from the executor's workers; E_max and F_x are NaN
    where the orbit is not found or the Liouville check fails.

Every quantity is computed for one model variant (``model``: a
`models.Model` or a variant's name; None: ``params.model``, the paper's by
default): "shimmy" and "floquet" evaluate that variant's [B] through its
compiled kernels, "orbit" and "amplitude" simulate its full model.
The variant's name is part of the sweep's definition and digest (a store
computed with another model is never resumed: `StaleStoreError`) and the
Dataset's attribute ``model_variant``.

Any other axis is a field of `Parameters` (``C_D``, ``N0``, ``K_s``, ...):
each of its values is ``params.replace(field=value)``.  The dims of the
result are the field axes in the order given, then the point axes.  A point
axis that is not given is the single value of ``params`` (``V0``, ``T``);
``delta_N`` and ``omega`` have no default.

Chunks and tasks
----------------
The grid is flattened in C order and cut into chunks of ``chunk_points``
consecutive points; one chunk is one task.  Within a chunk the points of
one combination of field values form at most three rectangles of the
(T, V0) plane ("shimmy") or one point list ("floquet"), and each goes to a
compiled batch kernel in a single call: no Python loop over points.  Every
point is computed independently of the others, so the result does not
depend on the chunking, the executor or the number of workers: a parallel
sweep equals the serial one float for float.

Executors
---------
``executor=None`` computes the chunks in this process (numba's threads run
the kernels in parallel).  Otherwise any `concurrent.futures.Executor` (e.g.
`local_executor`, a spawn-context `ProcessPoolExecutor`) or a Dask
``distributed.Client`` (used through its ``get_executor``); at most
``2 x workers`` chunks are in flight at a time, and each task runs the
kernels on one numba thread, the executor providing the parallelism.  The
task function `compute_chunk` is module level (it pickles by name) and the
kernels are module-level numba functions of the variant's rendered modules
(``generated/<variant>/linear_kernels.py``, ``floquet_kernels.py``), cached
on disk (``cache=True``) and loaded once per worker process.

Resuming
--------
With ``out=PATH`` finished chunks go to the chunk store ``PATH.chunks/``
as they arrive (the store is created with the first finished chunk, so a
sweep that fails before leaves nothing): ``manifest.json`` (the sweep's
definition and its SHA-256 digest) and one ``chunk-NNNNNNNN.npz`` per
chunk, each written to a
temporary name and renamed into place (`os.replace`, atomic), so a chunk
file is complete or absent whatever kills the process.  Run again with the
same definition, the sweep computes only the chunks that have no file;
a store whose digest differs (another grid, other parameters or options)
is never reused: `StaleStoreError` (``resume=False`` discards it).  Every
chunk file records the digest, its point range and the id of the run that
computed it.  The finished Dataset is written to PATH the same way (NetCDF
3 by xarray's scipy engine, no extra dependency), with the digest in its
attributes, and the store is removed (``keep_chunks=True`` keeps it);
running the same sweep once more just reads PATH.  One process at a time
may drive a given store.
"""
from __future__ import annotations

import concurrent.futures as cf
import hashlib
import json
import logging
import math
import multiprocessing
import os
import shutil
import time
import uuid
import warnings
import zipfile
from contextlib import contextmanager
from dataclasses import dataclass, field
from functools import cached_property
from pathlib import Path
from typing import Callable

import numba
import numpy as np
import xarray as xr
from tqdm import tqdm

from . import floquet, linear, models, orbit, shimmy_map, validity
from .figures import write_atomically
from .params import FIELD_INFO, ParameterError, Parameters

__all__ = ["QUANTITIES", "SweepDefinition", "SweepRun", "StaleStoreError", "compute_chunk",
           "define", "local_executor", "run_sweep", "sweep"]

STORE_FORMAT = 2
"""Version of the chunk-store layout; part of every digest."""


class StaleStoreError(ValueError):
    """The chunk store next to the output belongs to a different sweep."""


# -- quantities -------------------------------------------------------------------

@dataclass(frozen=True)
class Quantity:
    """What a sweep computes: its point axes (innermost dims, in order), its
    variables (name -> dtype, attrs), its options (name -> default), the
    default chunk size and the block function ``block(definition, params,
    start, stop) -> {variable: values}`` over points [start, stop) of the
    C-ordered grid of the point axes."""

    name: str
    description: str
    point_axes: tuple[str, ...]
    variables: dict[str, tuple[type, dict]]
    options: dict[str, object]
    default_chunk_points: int
    block: Callable = field(repr=False)


POINT_AXES: dict[str, tuple[str, str]] = {
    "V0": ("in/s", "forward speed V0"),
    "T": ("in", "trail T (Eq. 25)"),
    "delta_N": ("lb", "normal-load amplitude delta_N (Eq. 30)"),
    "omega": ("rad/s", "normal-load frequency omega (Eq. 30)"),
}
"""Axes that are coordinates of the points rather than `Parameters` fields:
units, long name."""


def _rectangles(start: int, stop: int, width: int):
    """Points [start, stop) of a C-ordered plane with rows of ``width`` as at
    most three blocks (row0, row1, col0, col1), in order: the end of a first
    partial row, whole rows, the start of a last partial row."""
    blocks = []
    row, col = divmod(start, width)
    if col:
        end = min(stop, (row + 1) * width)
        blocks.append((row, row + 1, col, end - row * width))
        start, row = end, row + 1
    rows = (stop - start) // width
    if rows:
        blocks.append((row, row + rows, 0, width))
        start, row = start + rows * width, row + rows
    if start < stop:
        blocks.append((row, row + 1, 0, stop - start))
    return blocks


def _shimmy_block(definition: SweepDefinition, params: Parameters, start: int, stop: int):
    """E_r, omega_s, E_max, instability, status at points [start, stop) of
    the (T, V0) plane: the kernel of `linear.stability_map`, one call per
    rectangle; E_r, omega_s NaN (status EIGENSTRUCTURE) where [B] has not
    two real eigenvalues and one complex pair."""
    V0, T = definition.coord("V0"), definition.coord("T")
    names = ("E_r", "omega_s", "E_max", "instability", "status")
    values = {name: np.empty(stop - start, QUANTITIES["shimmy"].variables[name][0]) for name in names}
    offset = 0
    for j0, j1, i0, i1 in _rectangles(start, stop, V0.size):
        out = linear.stability_grid(params, V0[i0:i1], T[j0:j1], model=definition.model)
        n = out["E_r"].size
        for name in names[:4]:
            values[name][offset:offset + n] = out[name].ravel()
        values["status"][offset:offset + n] = np.where(
            out["ok"], validity.Status.OK,
            np.where(np.isfinite(out["E_max"]), validity.Status.EIGENSTRUCTURE,
                     validity.Status.NOT_FINITE)).ravel()
        offset += n
    return values


def _floquet_block(definition: SweepDefinition, params: Parameters, start: int, stop: int):
    """E_max, Liouville error, steps at points [start, stop) of the
    (delta_N, omega, T, V0) grid: one `floquet.floquet_points` call."""
    axes = ("delta_N", "omega", "T", "V0")
    index = np.unravel_index(np.arange(start, stop), tuple(definition.coord(a).size for a in axes))
    dN, omega, T, V0 = (definition.coord(a)[i] for a, i in zip(axes, index))
    options = definition.option_dict
    with warnings.catch_warnings():           # recorded in mu1_zero instead
        warnings.simplefilter("ignore", validity.Mu1SignChange)
        e_max, error, steps = floquet.floquet_points(
            params, V0, T, dN, omega, options["case"], e_tol=options["e_tol"], liouville_tol=np.inf,
            model=definition.model)
    mu1_zero = validity.check_shimmy_cycle(floquet.case_parameters(params, options["case"]),
                                           V0, T, dN, omega, options["case"]).mu1_zero
    accurate = error <= options["liouville_tol"]
    finite = np.isfinite(e_max)
    status = np.where(~finite, validity.Status.NOT_FINITE,
                      np.where(accurate, validity.Status.OK, validity.Status.LIOUVILLE))
    return {"E_max": np.where(accurate & finite, e_max, np.nan),
            "liouville_error": error,
            "n_steps": steps.astype(np.int32),
            "mu1_zero": np.broadcast_to(mu1_zero, e_max.shape).astype(np.float64),
            "status": status.astype(np.int8)}


def _orbit_block(definition: SweepDefinition, params: Parameters, start: int, stop: int):
    """E_max, F_x, Liouville error at points [start, stop) of the (T, V0)
    plane: `orbit.orbit_exponents` point by point; NaN where the point
    cannot be computed, with its `validity.Status`: the orbit leaves the
    validity domain (LoadRangeError: lift-off, tire constant), is not found
    (RuntimeError), fails the Liouville check, or is not finite."""
    V0, T = definition.coord("V0"), definition.coord("T")
    e_tol = definition.option_dict["e_tol"]
    values = {name: np.full(stop - start, np.nan) for name in ("E_max", "F_x", "liouville_error")}
    values["status"] = np.full(stop - start, validity.Status.OK, dtype=np.int8)
    for k, flat in enumerate(range(start, stop)):
        j, i = divmod(flat, V0.size)
        try:
            result = orbit.orbit_exponents(params.replace(V0=float(V0[i]), T=float(T[j])),
                                           e_tol=e_tol, model=definition.model)
        except (validity.LoadRangeError, RuntimeError, floquet.LiouvilleError,
                FloatingPointError) as err:
            values["status"][k] = validity.status_of(err)
            continue
        values["E_max"][k] = result.e_max
        values["F_x"][k] = result.orbit.F_x
        values["liouville_error"][k] = result.floquet.liouville_error
    return values


QUANTITIES: dict[str, Quantity] = {
    "shimmy": Quantity(
        "shimmy", "shimmy mode of [B] (Eq. 24) at the mean load N0 (perfect wheel, flat road)",
        ("T", "V0"),
        {"E_r": (np.float64, {"units": "1/s", "long_name": "shimmy growth rate E_r",
                              "description": "real part of the complex eigenvalue pair of [B], "
                                             "Eq. 24; NaN where [B] has no such pair"}),
         "omega_s": (np.float64, {"units": "rad/s", "long_name": "shimmy frequency omega_s",
                                  "description": "imaginary part of the complex eigenvalue pair "
                                                 "of [B], Eq. 24; NaN where [B] has no such pair"}),
         "E_max": (np.float64, {"units": "1/s", "long_name": "largest real part E_max",
                                "description": "largest real part of all eigenvalues of [B], Eq. 24: "
                                               "stable where E_max < 0"}),
         "instability": (np.int8, linear.instability_attrs()),
         "status": (np.int8, validity.status_attrs())},
        {}, 1 << 18, _shimmy_block),
    "floquet": Quantity(
        "floquet", "Floquet exponent of Eq. 24 with N(t) = N0 + delta_N cos(omega t)",
        ("delta_N", "omega", "T", "V0"),
        {"E_max": (np.float64, {"units": "1/s", "long_name": "largest Floquet exponent E_max (Eq. 31)",
                                "description": "NaN where the Liouville error exceeds liouville_tol"}),
         "liouville_error": (np.float64, {"units": "1", "long_name": "relative Liouville error"}),
         "n_steps": (np.int32, {"units": "1", "long_name": "Magnus steps per period"}),
         "mu1_zero": (np.float64, {"units": "lb",
                                   "long_name": "load where mu1 (Eq. 22) changes sign in the cycle",
                                   "description": "NaN where mu1 keeps its sign over the load cycle "
                                                  "(a sign change is allowed by Eq. 24)"}),
         "status": (np.int8, validity.status_attrs())},
        {"case": "A", "e_tol": 1e-6, "liouville_tol": 1e-8}, 1 << 11, _floquet_block),
    "orbit": Quantity(
        "orbit", "Floquet exponent of the full model along the rolling orbit of a wheel with "
                 "the irregularities e1, e3",
        ("T", "V0"),
        {"E_max": (np.float64, {"units": "1/s", "long_name": "largest Floquet exponent E_max (Eq. 31)",
                                "description": "lateral variational equation of the full model "
                                               "along its rolling orbit (orbit.orbit_exponents); "
                                               "NaN where the point cannot be computed (see status)"}),
         "F_x": (np.float64, {"units": "lb", "long_name": "contact-point force holding the spin",
                              "description": "constant rolling resistance that keeps the mean "
                                             "spin at V0/R_e on the orbit"}),
         "liouville_error": (np.float64, {"units": "1", "long_name": "relative Liouville error"}),
         "status": (np.int8, validity.status_attrs())},
        {"e_tol": 1e-6}, 16, _orbit_block),
    "amplitude": shimmy_map.quantity(),
}
"""The quantities a sweep can compute, by name."""


# -- the definition of a sweep -------------------------------------------------------

@dataclass(frozen=True, eq=False)
class SweepDefinition:
    """Everything that determines a sweep's numbers and its chunks: the
    quantity, the dims and their coordinates (field axes first, then the
    quantity's point axes), the parameters, the quantity's options and the
    chunk size, and the model variant's name (``model``).  Built and
    validated by `define`; pickled with every task."""

    quantity: str
    dims: tuple[str, ...]
    coords: tuple[np.ndarray, ...]
    params: Parameters
    options: tuple[tuple[str, object], ...]
    chunk_points: int
    model_name: str = models.DEFAULT

    @property
    def model(self) -> models.Model:
        """The model variant of the sweep (`wheelshimmy.models`)."""
        return models.get(self.model_name)

    @property
    def shape(self) -> tuple[int, ...]:
        return tuple(c.size for c in self.coords)

    @property
    def size(self) -> int:
        return math.prod(self.shape)

    @property
    def n_chunks(self) -> int:
        return -(-self.size // self.chunk_points)

    @property
    def field_dims(self) -> tuple[str, ...]:
        """The dims that are `Parameters` fields (the outer ones)."""
        return self.dims[:len(self.dims) - len(QUANTITIES[self.quantity].point_axes)]

    @property
    def option_dict(self) -> dict[str, object]:
        return dict(self.options)

    def coord(self, dim: str) -> np.ndarray:
        return self.coords[self.dims.index(dim)]

    def chunk_range(self, index: int) -> tuple[int, int]:
        """Flat (C-order) point range [start, stop) of chunk ``index``."""
        start = index * self.chunk_points
        return start, min(start + self.chunk_points, self.size)

    def combo_parameters(self, combo: int) -> Parameters:
        """The parameters of the ``combo``-th combination of field values
        (C order over the field dims)."""
        fields = self.field_dims
        if not fields:
            return self.params
        index = np.unravel_index(combo, tuple(self.coord(d).size for d in fields))
        return self.params.replace(**{d: float(self.coord(d)[i]) for d, i in zip(fields, index)})

    def describe(self) -> dict:
        """The definition as JSON-able data (floats exact: JSON floats round-trip)."""
        return {"format": STORE_FORMAT, "quantity": self.quantity, "dims": list(self.dims),
                "coords": {d: c.tolist() for d, c in zip(self.dims, self.coords)},
                "params": {name: getattr(self.params, name) for name in FIELD_INFO},
                "options": self.option_dict, "chunk_points": self.chunk_points,
                "model": self.model_name}

    @cached_property
    def digest(self) -> str:
        """SHA-256 of the canonical JSON of `describe`."""
        text = json.dumps(self.describe(), sort_keys=True, separators=(",", ":"))
        return hashlib.sha256(text.encode()).hexdigest()


def _axis(name: str, values) -> np.ndarray:
    """A coordinate: scalar or 1-D, non-empty, finite, strictly increasing."""
    units = POINT_AXES[name][0] if name in POINT_AXES else FIELD_INFO[name].units
    try:
        axis = np.atleast_1d(np.asarray(values, dtype=np.float64))
    except (TypeError, ValueError):
        raise ParameterError(f"axis {name} is not an array of real numbers ({units})") from None
    if axis.ndim != 1:
        raise ParameterError(f"axis {name} must be one-dimensional, got shape {axis.shape}")
    if axis.size == 0:
        raise ParameterError(f"axis {name} is empty: give at least one value ({units})")
    if not np.all(np.isfinite(axis)):
        raise ParameterError(f"axis {name} has a non-finite value "
                             f"{float(axis[~np.isfinite(axis)][0])!r} ({units})")
    if np.any(np.diff(axis) <= 0):
        k = int(np.nonzero(np.diff(axis) <= 0)[0][0])
        raise ParameterError(f"axis {name} is not strictly increasing: "
                             f"{name}[{k}] = {float(axis[k])!r}, "
                             f"{name}[{k + 1}] = {float(axis[k + 1])!r} ({units})")
    return axis


def define(quantity: str, axes: dict, params: Parameters | None = None, *,
           chunk_points: int | None = None, model=None, **options) -> SweepDefinition:
    """The validated `SweepDefinition` of a sweep (arguments as for `sweep`).

    Raises `ParameterError` (one line, naming the axis or field) for an
    unknown quantity, axis or option, a bad axis, a combination of field
    values that is not valid `Parameters`, and, checked exactly at the
    corners of the grid (the tire constants of Eq. 22 are linear in N and
    in V0), for a grid where the quantity is undefined: V0 <= 0 or C1 <= 0
    ("shimmy"; Eq. 20 divides by C1), omega <= 0 or N, C, C1, K1 <= 0 over
    the load cycle ("floquet", as `floquet.floquet_points` checks again).
    ``model``: a `models.Model`, a variant's name or None (``params.model``,
    the paper's by default);
    `models.UnknownModelError` for an unknown name.
    """
    if quantity not in QUANTITIES:
        raise ParameterError(f"unknown quantity {quantity!r} (known: {', '.join(QUANTITIES)})")
    spec = QUANTITIES[quantity]
    params = Parameters.paper() if params is None else params
    model = models.resolve(model, params)
    for name in options:
        if name not in spec.options:
            known = ", ".join(spec.options) or "none"
            raise ParameterError(f"unknown option {name!r} of quantity {quantity} "
                                 f"(its options: {known})")
    option_values = {**spec.options, **options}
    if not isinstance(axes, dict):
        raise ParameterError(f"axes must be a dict of axis name -> values, got {type(axes).__name__}")
    for name in axes:
        if name in POINT_AXES and name not in spec.point_axes:
            raise ParameterError(f"axis {name} does not apply to quantity {quantity} (its point "
                                 f"axes: {', '.join(spec.point_axes)}; or a Parameters field)")
        if name not in POINT_AXES and name not in FIELD_INFO:
            raise ParameterError(f"unknown axis {name!r}: not one of {', '.join(spec.point_axes)} "
                                 f"nor a field of Parameters")
    coords = {}
    for name in spec.point_axes:
        if name in axes:
            coords[name] = _axis(name, axes[name])
        elif name in FIELD_INFO:
            coords[name] = _axis(name, getattr(params, name))
        else:
            raise ParameterError(f"quantity {quantity} needs the axis {name} "
                                 f"({POINT_AXES[name][0]}; a single value is allowed)")
    fields = [name for name in axes if name not in POINT_AXES]
    dims = (*fields, *spec.point_axes)
    if chunk_points is None:
        chunk_points = spec.default_chunk_points
    if (isinstance(chunk_points, bool) or not isinstance(chunk_points, (int, np.integer))
            or chunk_points < 1):
        raise ParameterError(f"chunk_points = {chunk_points!r} must be an integer >= 1")
    definition = SweepDefinition(
        quantity, dims, tuple(_axis(d, axes[d]) if d in fields else coords[d] for d in dims),
        params, tuple(sorted(option_values.items())), int(chunk_points), model.name)
    _check_definition(definition)
    return definition


def _combo_label(definition: SweepDefinition, combo: int) -> str:
    fields = definition.field_dims
    index = np.unravel_index(combo, tuple(definition.coord(d).size for d in fields))
    return ", ".join(f"{d} = {float(definition.coord(d)[i])!r}" for d, i in zip(fields, index))


def _check_definition(definition: SweepDefinition) -> None:
    """Every combination of field values is valid, and the quantity is
    defined on the whole grid (see `define`)."""
    if definition.quantity == "floquet":
        _check_floquet_options(definition)
    if definition.quantity == "orbit":
        _check_tolerance(definition.option_dict, "e_tol")
    check = {"shimmy": _check_shimmy, "floquet": _check_floquet,
             "orbit": _check_orbit, "amplitude": shimmy_map.check}[definition.quantity]
    n_combos = math.prod(definition.coord(d).size for d in definition.field_dims)
    for combo in range(n_combos):
        try:
            check(definition, definition.combo_parameters(combo))
        except ParameterError as err:
            if not definition.field_dims:
                raise
            raise ParameterError(f"at {_combo_label(definition, combo)}: {err}") from None


def _check_shimmy(definition: SweepDefinition, params: Parameters) -> None:
    V0 = definition.coord("V0")
    low, high = float(V0[0]), float(V0[-1])
    if not low > 0:
        raise ParameterError(f"V0 = {low:.6g} in/s is out of range: must be > 0 "
                             f"(C1 of Eq. 22 vanishes at V0 = 0 and Eq. 20 divides by C1)")
    validity.check_speeds(params, low, high, "V0")


def _check_floquet_options(definition: SweepDefinition) -> None:
    options = definition.option_dict
    case = options["case"]
    if not isinstance(case, str) or case not in floquet.CASES:
        raise ParameterError(f"case = {case!r} is not one of {', '.join(floquet.CASES)}")
    zeroed = [d for d in definition.field_dims if d in floquet.CASES[case]]
    if zeroed:
        raise ParameterError(f"axis {zeroed[0]} is set to 0 by case {case}: sweeping it changes nothing")
    for name in ("e_tol", "liouville_tol"):
        _check_tolerance(options, name)


def _check_tolerance(options: dict, name: str) -> None:
    value = options[name]
    if isinstance(value, bool) or not isinstance(value, (int, float)) or not value > 0:
        raise ParameterError(f"{name} = {value!r} must be a number > 0")


def _check_orbit(definition: SweepDefinition, params: Parameters) -> None:
    low = float(definition.coord("V0")[0])
    if not low > 0:
        raise ParameterError(f"V0 = {low!r} in/s is out of range: the rolling orbit needs V0 > 0")
    orbit.check_symmetric(params.replace(V0=low))


def _check_floquet(definition: SweepDefinition, params: Parameters) -> None:
    options = definition.option_dict
    model = floquet.case_parameters(params, options["case"])
    V0, omega, dN = (definition.coord(a).take([0, -1]).tolist() for a in ("V0", "omega", "delta_N"))
    for name, ends, units in (("V0", V0, "in/s"), ("omega", omega, "rad/s")):
        if not ends[0] > 0:
            raise ParameterError(f"{name} = {ends[0]!r} {units} is out of range: must be > 0")
    amplitude = max(abs(dN[0]), abs(dN[1]))
    if not model.N0 - amplitude > 0:
        raise ParameterError(f"delta_N = {amplitude:.6g} lb is out of range: the normal load "
                             f"N0 - |delta_N| = {model.N0 - amplitude:.6g} lb must be > 0")
    # exact at the corners: the constants are linear in N and, at a given N, in V0
    validity.check_load_cycle(model, np.array(V0), model.N0 - amplitude, model.N0 + amplitude,
                              allow_mu1=True,
                              where=f"(delta_N up to {amplitude:.6g} lb, case {options['case']})")


# -- the task ----------------------------------------------------------------------------

def compute_chunk(definition: SweepDefinition, index: int, numba_threads: int | None = None):
    """The task: chunk ``index`` of a sweep -> ``(index, {variable: values})``,
    flat arrays over the chunk's points.  ``numba_threads`` (if given) is
    the number of threads the kernels use in this (worker) thread."""
    if numba_threads is not None:
        numba.set_num_threads(numba_threads)
    spec = QUANTITIES[definition.quantity]
    start, stop = definition.chunk_range(index)
    plane = math.prod(definition.coord(a).size for a in spec.point_axes)
    values = {name: np.empty(stop - start, dtype) for name, (dtype, _) in spec.variables.items()}
    position = start
    while position < stop:
        combo, offset = divmod(position, plane)
        end = min(stop - combo * plane, plane)
        block = spec.block(definition, definition.combo_parameters(combo), offset, end)
        for name, array in values.items():
            array[position - start:position - start + end - offset] = block[name]
        position += end - offset
    return index, values


# -- executors ---------------------------------------------------------------------------

def _dask_available() -> bool:
    try:
        import distributed  # noqa: F401
    except ImportError:
        return False
    return True


@contextmanager
def local_executor(n_workers: int, dask: bool | None = None):
    """``n_workers`` worker processes on this machine: a Dask LocalCluster
    and its ``Client`` (one thread per worker, loopback, no dashboard) when
    the ``dask`` extra is installed (``dask=None``) or asked for
    (``dask=True``), otherwise a `ProcessPoolExecutor` with the ``spawn``
    start method (numba's OpenMP threads do not survive ``fork``)."""
    if dask is None:
        dask = _dask_available()
    if not dask:
        with cf.ProcessPoolExecutor(n_workers, mp_context=multiprocessing.get_context("spawn")) as pool:
            yield pool
        return
    from distributed import Client, LocalCluster

    with LocalCluster(n_workers=n_workers, threads_per_worker=1, processes=True, host="127.0.0.1",
                      dashboard_address=None, silence_logs=logging.ERROR) as cluster, \
            Client(cluster) as client:
        yield client


def _as_executor(executor) -> tuple[cf.Executor, int]:
    """A `concurrent.futures.Executor` for ``executor`` (a Dask Client is
    wrapped by its ``get_executor``) and how many chunks to keep in flight."""
    if not isinstance(executor, cf.Executor) and hasattr(executor, "get_executor"):
        workers = sum(executor.nthreads().values())
        return executor.get_executor(pure=False), 2 * max(workers, 1)
    if not hasattr(executor, "submit"):
        raise TypeError(f"executor must be a concurrent.futures.Executor or a Dask Client, "
                        f"got {type(executor).__name__}")
    workers = getattr(executor, "_max_workers", None) or os.cpu_count() or 1
    return executor, 2 * workers


def _run_chunks(definition, indices, executor, on_done) -> None:
    """Compute the chunks ``indices`` and call ``on_done(index, values)`` for
    each as it finishes (in completion order)."""
    if executor is None:
        for index in indices:
            on_done(*compute_chunk(definition, index))
        return
    executor, window = _as_executor(executor)
    queue = iter(indices)
    pending = set()
    try:
        while True:
            for index in queue:
                pending.add(executor.submit(compute_chunk, definition, index, 1))
                if len(pending) >= window:
                    break
            if not pending:
                return
            done, pending = cf.wait(pending, return_when=cf.FIRST_COMPLETED)
            for future in done:
                on_done(*future.result())
    finally:
        for future in pending:
            future.cancel()


# -- the chunk store ------------------------------------------------------------------

class ChunkStore:
    """The folder of finished chunks of one sweep (see the module docstring)."""

    def __init__(self, path: Path, definition: SweepDefinition, resume: bool):
        self.path = path
        self.definition = definition
        self.run = uuid.uuid4().hex
        manifest = path / "manifest.json"
        self._manifest = None
        if path.exists() and not resume:
            shutil.rmtree(path)
        for leftover in path.glob(".*.tmp"):
            leftover.unlink()
        if manifest.exists() or self.done():
            try:
                digest = json.loads(manifest.read_text())["digest"]
            except (OSError, ValueError, KeyError, TypeError):
                digest = None
            if digest != definition.digest:
                raise StaleStoreError(
                    f"{path} holds chunks of a different sweep (digest {str(digest)[:12]}, this sweep "
                    f"{definition.digest[:12]}): repeat that sweep's arguments to resume it, "
                    f"discard it (resume=False, --restart) or write to another output")
        else:
            # written with the first chunk: a sweep that fails before leaves nothing
            self._manifest = json.dumps({"digest": definition.digest, "shape": list(definition.shape),
                                         "n_chunks": definition.n_chunks,
                                         "definition": definition.describe()}, indent=1)

    def chunk_path(self, index: int) -> Path:
        return self.path / f"chunk-{index:08d}.npz"

    def done(self) -> set[int]:
        """Indices of the chunks that have a file."""
        return {int(p.name[6:14]) for p in self.path.glob("chunk-????????.npz")}

    def write(self, index: int, values: dict) -> None:
        start, stop = self.definition.chunk_range(index)
        if self._manifest is not None:
            self.path.mkdir(parents=True, exist_ok=True)
            text, self._manifest = self._manifest, None
            write_atomically(self.path / "manifest.json", lambda temporary: temporary.write_text(text))

        def save(temporary: Path) -> None:
            with open(temporary, "wb") as file:  # a file object: np.savez adds no suffix
                np.savez(file, start=start, stop=stop, digest=self.definition.digest,
                         run=self.run, **values)

        write_atomically(self.chunk_path(index), save)

    def read(self, index: int) -> dict:
        """The values of a chunk file, checked against the definition; a
        file that is unreadable or does not belong is deleted (so that the
        next run recomputes it) and raises OSError."""
        path = self.chunk_path(index)
        start, stop = self.definition.chunk_range(index)
        names = QUANTITIES[self.definition.quantity].variables
        try:
            with np.load(path) as data:
                values = {name: data[name] for name in names}
                belongs = (str(data["digest"]) == self.definition.digest
                           and (int(data["start"]), int(data["stop"])) == (start, stop)
                           and all(v.shape == (stop - start,) for v in values.values()))
        except (OSError, ValueError, KeyError, EOFError, zipfile.BadZipFile):
            belongs = False
        if not belongs:
            path.unlink(missing_ok=True)
            raise OSError(f"{path}: chunk file unreadable or not of this sweep (deleted): "
                          f"run the same sweep again to recompute it")
        return values


# -- the sweep -------------------------------------------------------------------------------

@dataclass(frozen=True)
class SweepRun:
    """A finished sweep: the Dataset, and what this run did.

    ``chunks_computed`` of ``chunks`` were computed by this run in
    ``seconds`` (wall time of computing and storing them), the others were
    read from the chunk store (``chunks_reused``) or, if ``from_output``,
    the whole result was read from the output file.
    """

    dataset: xr.Dataset
    chunks: int
    chunks_computed: int
    chunks_reused: int
    points_computed: int
    seconds: float
    from_output: bool

    @property
    def points_per_second(self) -> float:
        return self.points_computed / self.seconds if self.seconds > 0 else math.nan


def _dataset(definition: SweepDefinition, values: dict) -> xr.Dataset:
    spec = QUANTITIES[definition.quantity]
    coords = {}
    for dim, coord in zip(definition.dims, definition.coords):
        if dim in POINT_AXES:
            units, long_name = POINT_AXES[dim]
        else:
            units, long_name = FIELD_INFO[dim].units, f"Parameters.{dim}"
        coords[dim] = (dim, coord, {"units": units, "long_name": long_name})
    data = {name: (definition.dims, values[name].reshape(definition.shape), dict(attrs))
            for name, (_, attrs) in spec.variables.items()}
    attrs = {"quantity": definition.quantity, "description": spec.description,
             "sweep_digest": definition.digest, "chunk_points": definition.chunk_points,
             "parameters": definition.params.toml_text(), "model_variant": definition.model_name,
             **definition.option_dict}
    return xr.Dataset(data, coords=coords, attrs=attrs)


def _output_digest(path: Path) -> str | None:
    try:
        with xr.open_dataset(path, engine="scipy") as dataset:
            return dataset.attrs.get("sweep_digest")
    except (OSError, ValueError, TypeError):
        return None


def run_sweep(quantity: str, axes: dict, params: Parameters | None = None, *,
              executor=None, chunk_points: int | None = None, out: str | os.PathLike | None = None,
              resume: bool = True, keep_chunks: bool = False, progress: bool | None = False,
              model=None, **options) -> SweepRun:
    """`sweep`, returning a `SweepRun` (the Dataset and what the run did)."""
    definition = define(quantity, axes, params, chunk_points=chunk_points, model=model, **options)
    spec = QUANTITIES[quantity]
    flat = {name: np.empty(definition.size, dtype) for name, (dtype, _) in spec.variables.items()}

    def keep(index, values):
        start, stop = definition.chunk_range(index)
        for name, array in flat.items():
            array[start:stop] = values[name]

    indices = range(definition.n_chunks)
    store = None
    if out is not None:
        out = Path(out)
        if resume and out.exists() and _output_digest(out) == definition.digest:
            dataset = xr.load_dataset(out, engine="scipy")
            return SweepRun(dataset, definition.n_chunks, 0, 0, 0, 0.0, True)
        store = ChunkStore(out.with_name(out.name + ".chunks"), definition, resume)
        done = store.done()
        indices = [k for k in indices if k not in done]
    bar = tqdm(total=definition.n_chunks, initial=definition.n_chunks - len(indices),
               unit="chunk", disable=None if progress is None else not progress)

    def finish(index, values):
        if store is None:
            keep(index, values)
        else:
            store.write(index, values)
        bar.update()

    began = time.perf_counter()
    with bar:
        _run_chunks(definition, indices, executor, finish)
    seconds = time.perf_counter() - began
    points = sum(stop - start for start, stop in map(definition.chunk_range, indices))
    if store is not None:
        for index in range(definition.n_chunks):
            keep(index, store.read(index))
    dataset = _dataset(definition, flat)
    if store is not None:
        write_atomically(out, lambda temporary: dataset.to_netcdf(temporary, engine="scipy"))
        if not keep_chunks:
            shutil.rmtree(store.path)
    return SweepRun(dataset, definition.n_chunks, len(indices), definition.n_chunks - len(indices),
                    points, seconds, False)


def sweep(quantity: str, axes: dict, params: Parameters | None = None, *,
          executor=None, chunk_points: int | None = None, out: str | os.PathLike | None = None,
          resume: bool = True, keep_chunks: bool = False, progress: bool | None = False,
          model=None, **options) -> xr.Dataset:
    """``quantity`` ("shimmy" or "floquet", see `QUANTITIES`) at every point
    of the grid ``axes`` (axis name -> values), as an xarray Dataset.

    axes : point axes of the quantity (``V0`` in/s, ``T`` in; for
        "floquet" also ``delta_N`` lb, ``omega`` rad/s) and any `Parameters`
        fields; each a scalar or a 1-D, finite, strictly increasing array.
    params : the base parameters (default `Parameters.paper`).
    executor : None (this process), a `concurrent.futures.Executor`, or a
        Dask ``distributed.Client``.
    chunk_points : points per chunk, i.e. per task (default 262144 for
        "shimmy", 2048 for "floquet": about 0.1-2 s of work, far above
        Dask's ~1 ms per-task overhead).
    out : NetCDF file to write; enables the resumable chunk store
        ``out.chunks/``.  resume : reuse the store (or a finished ``out``)
        of the same sweep; False discards them.  keep_chunks : keep the
        store after writing ``out``.  progress : tqdm bar over chunks
        (None: only on a terminal).
    model : the model variant (a `models.Model`, a variant's name, or None
        for the paper's); in the digest (a store of another model is
        refused) and in the attribute ``model_variant``.
    options : of the quantity: "floquet" takes ``case`` ("A"-"G", Fig. 14),
        ``e_tol`` (1/s) and ``liouville_tol``.

    Raises `ParameterError` for a bad definition (see `define`),
    `StaleStoreError` when ``out.chunks/`` belongs to another sweep.
    """
    return run_sweep(quantity, axes, params, executor=executor, chunk_points=chunk_points, out=out,
                     resume=resume, keep_chunks=keep_chunks, progress=progress, model=model,
                     **options).dataset
