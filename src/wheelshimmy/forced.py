"""Steady shimmy of an out-of-true wheel (Section 3, "The Effect of an
Out-of-True Wheel on Wheel Shimmy"; Fig. 10, Eqs. 26-27).

A wheel whose centre plane is tilted by the wobble ``beta`` (Fig. 3) is
forced at the wheel rotation rate ``omega_c = V0/R_e`` (Eq. 26).  Where the
reference case is stable the shimmy settles to a steady oscillation at
``omega_c`` whose amplitude ``|psi_ss|`` is proportional to ``beta`` and
peaks near the resonance ``omega_c = omega_s(V0, T)`` (Eq. 27).

* `wobble_response` -- linear theory: ``y' = B y + beta (w_c cos(theta) +
  w_s sin(theta))``, ``theta = -omega_c t`` (Eq. 23), with ``B`` the lateral
  block of the full linearisation (``reduced_model.matrix_undropped``: Eq. 24
  before the paper drops its small terms) and ``w`` the first-order wobble
  forcing derived from the model (``reduced_model.wobble_forcing``).  With
  ``cos(theta) = Re e^{-i omega_c t}`` and ``sin(theta) = Re(-i e^{-i omega_c t})``
  the forcing is ``beta Re((w_c - i w_s) e^{-i omega_c t})`` and the steady
  solution ``y = beta Re(Y e^{-i omega_c t})`` with
  ``(B + i omega_c I) Y = -(w_c - i w_s)``: one complex 4x4 solve, and
  ``|psi_ss| / beta = |Y_psi|``.  It exists only where the homogeneous
  system is stable (the paper's own remark), so an unstable point raises.
* `wobble_response_simulated` -- the full nonlinear model (Eq. 21,
  `wheelshimmy.simulate`) with a small ``beta`` run from steady rolling until
  the transients have decayed, then ``|psi_ss|`` from a least-squares fit of
  ``c + a cos(omega t) + b sin(omega t)`` (plus the second harmonic) over
  the last periods, ``omega`` the wheel's measured rotation rate.  The settle
  time is ``ln(1/SETTLE_TOLERANCE) / sigma``, ``sigma`` the slowest decay
  rate of the full model's Jacobian at steady rolling (the neutral
  ``theta``, ``theta'`` pair excluded), so the start-up transient is below
  ``SETTLE_TOLERANCE`` of its initial size when the measurement starts.

Why the trails 6, 7 and 8 in
----------------------------
The stability map of the reference case (`wheelshimmy.linear.stability_map`,
Tables 1 and 2, N0 = 3100 lb) is unstable below a boundary trail
``T_crit(V0)`` that rises from about 4.5 in at 200 in/s to its maximum
5.51 in near 870 in/s and falls to 3.7 in at 2500 in/s.  At 6, 7 and 8 in
the reference case is stable over the whole plotted range (200-2500 in/s)
with ``E_r <= -2.25``, ``-6.93`` and ``-11.3 1/s``: the smallest whole-inch
trails with a steady wobble shimmy at every speed, and the closest one to the
boundary (6 in) the least damped, so its resonance peak is the highest.  The
resonance speeds (Eq. 27) are about 1194, 1259 and 1297 in/s.
"""
from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from . import simulate as sim
from .figures import figure, save_csv, write_atomically
from . import models
from .params import Parameters
from .validity import check_speeds

__all__ = [
    "DEFAULT_BETA",
    "TRAILS",
    "V0_RANGE",
    "UnstableReferenceError",
    "WobbleSweep",
    "wobble_amplitudes",
    "wobble_response",
    "slowest_decay_rate",
    "wobble_response_simulated",
    "wobble_sweep",
    "steady_shimmy_figure",
]

DEFAULT_BETA = 1e-4
"""Wobble (rad) of the simulations.  Small, because the full model's wheel
spins freely (no longitudinal tire force, F_x = 0): the road loads on the
wobbling wheel have a mean torque about its spin axis of order beta^2, so
the steady shimmy slowly spins the wheel down and lowers omega_c below
V0/R_e.  Near the sharp T = 6 in resonance, beta = 1e-3 rad loses 0.2 % of
the spin in the 6 s settle time, which moves the flank of the peak by 4 %;
beta = 1e-4 rad loses 0.002 % (0.04 % in |psi_ss|).  |psi_ss| is then
2e-5 to 1.3e-3 rad, far above the absolute tolerance (1e-10)."""
TRAILS = (6.0, 7.0, 8.0)
"""The trails (in) of Fig. 10 (see the module docstring)."""
V0_RANGE = (200.0, 2500.0)
"""Plotted forward speeds (in/s), our choice (the paper's axes are lost)."""
SIMULATED_SPEEDS = 40
"""Speeds per trail simulated with the full model for Fig. 10."""
SETTLE_TOLERANCE = 1e-6
"""The start-up transient has decayed to this fraction when measuring."""
MEASURE_PERIODS = 4
"""Wheel revolutions over which the steady amplitude is fitted."""
SAMPLES_PER_PERIOD = 48
_CURVE_POINTS = 461
_NEUTRAL = 1e-6
"""|lambda| below this fraction of the largest is a neutral (theta) eigenvalue."""


class UnstableReferenceError(ValueError):
    """The reference case is unstable at the point: no steady wobble shimmy."""


def _checked_point(V0, T) -> tuple[float, float]:
    try:
        V0, T = float(V0), float(T)
    except (TypeError, ValueError):
        raise ValueError(f"V0 = {V0!r}, T = {T!r} must be numbers (in/s, in)") from None
    if not (math.isfinite(V0) and V0 > 0):
        raise ValueError(f"V0 = {V0!r} is out of range: must be a finite speed > 0 in/s")
    if not math.isfinite(T):
        raise ValueError(f"T = {T!r} is not finite: expected a trail in in")
    return V0, T


def wobble_amplitudes(params: Parameters, V0: float, T: float, *, model=None) -> np.ndarray:
    """Complex amplitudes ``Y`` (4,) of the steady wobble shimmy per unit
    ``beta``: ``(Delta, psi_t, psi, psi') = beta Re(Y exp(-i omega_c t))``,
    ``omega_c = V0/R_e`` (Eq. 26), at speed V0 (in/s), trail T (in) and the
    mean load ``params.N0`` (see the module docstring), from the generated
    ``reduced_model.matrix_undropped`` and ``wobble_forcing`` of the variant
    ``model`` (a `models.Model`; None: ``params.model``, the paper's by default).  Raises
    `UnstableReferenceError` where the homogeneous system has an eigenvalue
    with a real part >= 0, ValueError for V0 <= 0 or a non-finite T, and
    `validity.OutOfDomainError` (a ValueError) for a tire constant of
    Eq. 22 <= 0 at (N0, V0).
    """
    V0, T = _checked_point(V0, T)
    check_speeds(params, V0, V0, "V0")
    reduced = models.resolve(model, params).reduced_model
    p = params.vector(reduced.PARAM_NAMES)
    B = np.empty((4, 4))
    w = np.empty((4, 2))
    reduced.matrix_undropped(V0, T, params.N0, p, B)
    reduced.wobble_forcing(V0, T, params.N0, p, w)
    growth = np.linalg.eigvals(B).real.max()
    if not growth < 0:
        raise UnstableReferenceError(
            f"V0 = {V0!r} in/s, T = {T!r} in: the {params.perfect_case} is unstable there (largest "
            f"real part of the eigenvalues {growth:.4g} 1/s >= 0), so there is no steady "
            "wobble shimmy (the homogeneous Eq. 24 must be stable)")
    omega_c = V0 / params.R_e
    return np.linalg.solve(B + 1j * omega_c * np.eye(4), -(w[:, 0] - 1j * w[:, 1]))


def wobble_response(params: Parameters, V0: float, T: float, *, model=None) -> float:
    """``|psi_ss| / beta`` (rad/rad) of the linear forced model at speed V0
    (in/s) and trail T (in): Fig. 10's linear theory (`wobble_amplitudes`,
    for the variant ``model``; None: ``params.model``, the paper's by default)."""
    model = models.resolve(model, params)
    amplitudes = wobble_amplitudes(params, V0, T, model=model)
    return float(abs(amplitudes[model.reduced_model.Y_NAMES.index("psi")]))


def slowest_decay_rate(params: Parameters, *, model=None) -> float:
    """``-max Re(lambda)`` (1/s) over the eigenvalues of the full model's
    Jacobian (Eq. 21, the variant ``model``'s generated ``full_model``; None:
    the paper's) at steady rolling of the perfect wheel at ``params``
    (`simulate.steady_rolling`, theta' = -V0/R_e; the two neutral
    eigenvalues of ``theta``, ``theta'`` excluded); <= 0 when unstable."""
    full = models.resolve(model, params).full_model
    J = np.empty((8, 8))
    full.jacobian(0.0, sim.steady_rolling(params), params.vector(full.PARAM_NAMES), J)
    eigenvalues = np.linalg.eigvals(J)
    moving = eigenvalues[np.abs(eigenvalues) > _NEUTRAL * np.abs(eigenvalues).max()]
    return float(-moving.real.max())


@dataclass(frozen=True)
class _Run:
    """One simulation of the sweep: parameters (with beta, V0, T), the
    settle time, the end time and the output times of the fit window."""
    params: Parameters
    decay_rate: float
    t_settle: float
    t_end: float
    t_eval: np.ndarray


def _plan(params: Parameters, V0: float, T: float, beta: float, model=None) -> _Run:
    V0, T = _checked_point(V0, T)
    beta = float(beta)
    if not (math.isfinite(beta) and beta != 0):
        raise ValueError(f"beta = {beta!r} must be a finite, nonzero wobble (rad)")
    run_params = params.replace(V0=V0, T=T, beta=beta)
    decay = slowest_decay_rate(params.replace(V0=V0, T=T), model=model)
    if not decay > 0:
        raise UnstableReferenceError(
            f"V0 = {V0!r} in/s, T = {T!r} in: the full model is not stable at steady rolling "
            f"(slowest decay rate {decay:.4g} 1/s <= 0), so there is no steady wobble shimmy")
    t_settle = math.log(1.0 / SETTLE_TOLERANCE) / decay
    period = 2 * math.pi * run_params.R_e / V0
    t_end = t_settle + MEASURE_PERIODS * period
    t_eval = np.linspace(t_settle, t_end, MEASURE_PERIODS * SAMPLES_PER_PERIOD + 1)
    return _Run(run_params, decay, t_settle, t_end, t_eval)


def _steady_amplitude(result: sim.SimulationResult) -> float:
    """|psi_ss| from the fit window: least squares of c + first and second
    harmonics of the measured rotation rate ``omega = -d theta / dt``."""
    if not result.success:
        raise RuntimeError(f"wobble simulation at V0 = {result.params.V0!r} in/s, "
                           f"T = {result.params.T!r} in: {result.message}")
    t, psi, theta = result.t, result.state("psi"), result.state("theta")
    omega = -(theta[-1] - theta[0]) / (t[-1] - t[0])
    phase = omega * (t - t[0])
    basis = np.column_stack([np.ones_like(t), np.cos(phase), np.sin(phase),
                             np.cos(2 * phase), np.sin(2 * phase)])
    coef, *_ = np.linalg.lstsq(basis, psi, rcond=None)
    return float(np.hypot(coef[1], coef[2]))


def wobble_response_simulated(params: Parameters, V0: float, T: float,
                              beta: float = DEFAULT_BETA, *, rtol: float = sim.DEFAULT_RTOL,
                              atol: float = sim.DEFAULT_ATOL, model=None) -> float:
    """``|psi_ss| / beta`` from the full nonlinear model (Eq. 21) of the
    variant ``model`` (None: ``params.model``, the paper's by default) with
    wobble ``beta`` (rad) at speed V0 (in/s) and trail T (in), started from
    steady rolling (psi = 0) and run until the transients have decayed (see
    the module docstring).  Raises `UnstableReferenceError` where steady
    rolling is unstable."""
    run = _plan(params, V0, T, beta, model)
    x0 = sim.steady_rolling(run.params)
    result = sim.simulate(run.params, run.t_end, x0, rtol=rtol, atol=atol, t_eval=run.t_eval,
                          model=model)
    return _steady_amplitude(result) / abs(run.params.beta)


@dataclass(frozen=True)
class WobbleSweep:
    """Fig. 10 data: for each of ``trails`` (in) and ``speeds`` (in/s) the
    linear and the simulated ``|psi_ss| / beta``, shape (trails, speeds);
    ``decay_rate`` (1/s) and ``t_end`` (s) of each simulation."""
    trails: np.ndarray
    speeds: np.ndarray
    beta: float
    linear: np.ndarray
    simulated: np.ndarray
    decay_rate: np.ndarray
    t_end: np.ndarray


def wobble_sweep(params: Parameters, trails=TRAILS, speeds=None, *, beta: float = DEFAULT_BETA,
                 progress: bool = True, chunk: int = 8, model=None) -> WobbleSweep:
    """`wobble_response` and `wobble_response_simulated` at every (trail,
    speed) of the variant ``model`` (None: ``params.model``, the paper's by
    default); the simulations run in parallel batches of ``chunk``
    (`simulate.simulate_batch`) with a progress bar."""
    trails = np.atleast_1d(np.asarray(trails, dtype=float))
    speeds = (np.linspace(*V0_RANGE, SIMULATED_SPEEDS) if speeds is None
              else np.atleast_1d(np.asarray(speeds, dtype=float)))
    points = [(T, V0) for T in trails for V0 in speeds]
    runs = [_plan(params, V0, T, beta, model) for T, V0 in points]
    linear = np.array([wobble_response(params, V0, T, model=model) for T, V0 in points])
    simulated = np.empty(len(runs))
    order = np.argsort([-run.t_end for run in runs])     # long runs first: balanced batches
    from tqdm import tqdm
    with tqdm(total=len(runs), desc="Fig. 10 simulations", unit="run", disable=not progress or None) as bar:
        for start in range(0, len(runs), chunk):
            batch = [runs[k] for k in order[start:start + chunk]]
            results = sim.simulate_batch(
                [run.params for run in batch], [run.t_end for run in batch],
                np.array([sim.steady_rolling(run.params) for run in batch]),
                t_eval=np.array([run.t_eval for run in batch]), model=model)
            for k, result in zip(order[start:start + chunk], results):
                simulated[k] = _steady_amplitude(result) / abs(beta)
            bar.update(len(batch))
    shape = (trails.size, speeds.size)
    return WobbleSweep(trails=trails, speeds=speeds, beta=float(beta),
                       linear=linear.reshape(shape), simulated=simulated.reshape(shape),
                       decay_rate=np.array([run.decay_rate for run in runs]).reshape(shape),
                       t_end=np.array([run.t_end for run in runs]).reshape(shape))


# -- Fig. 10 -----------------------------------------------------------------

@figure("10")
def steady_shimmy_figure(params: Parameters, out_dir: Path) -> list[Path]:
    """Fig. 10: ``|psi_ss| / beta`` against V0 for the trails `TRAILS`:
    linear theory (lines) and full-model simulations (markers), with the
    resonance speeds of Eq. 27 marked.  Writes ``fig10_steady_shimmy.png``,
    ``fig10_steady_shimmy.csv`` (the simulated points) and
    ``fig10_steady_shimmy_curves.csv`` (the linear curves)."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from .linear import resonance_speed

    sweep = wobble_sweep(params)
    curve_speeds = np.linspace(*V0_RANGE, _CURVE_POINTS)
    curves = np.array([[wobble_response(params, V0, T) for V0 in curve_speeds]
                       for T in sweep.trails])
    resonance = np.array([resonance_speed(params, T) for T in sweep.trails])

    fig, ax = plt.subplots(figsize=(9.0, 5.6), layout="constrained")
    colours = ("tab:red", "tab:blue", "tab:green")
    markers = ("o", "s", "^")
    for k, T in enumerate(sweep.trails):
        colour, marker = colours[k % len(colours)], markers[k % len(markers)]
        ax.plot(curve_speeds, curves[k], color=colour, lw=1.8,
                label=f"T = {T:g} in, linear theory")
        ax.plot(sweep.speeds, sweep.simulated[k], marker, color=colour, ms=4.5, mfc="none",
                mew=1.2, label=f"T = {T:g} in, full-model simulation")
        ax.axvline(resonance[k], color=colour, lw=0.9, ls=":")
    ax.plot([], [], color="0.3", lw=0.9, ls=":", label=r"resonance $V_0/R_e = \omega_s$ (Eq. 27)")
    ax.set_xlim(*V0_RANGE)
    ax.set_ylim(0, None)
    ax.set_xlabel("forward speed $V_0$ (in/s)")
    ax.set_ylabel(r"steady shimmy magnitude $|\psi_{ss}|\,/\,\beta$ (rad/rad)")
    ax.set_title("Fig. 10  Steady state shimmy magnitude, out-of-true wheel")
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8.5, loc="upper right")
    fig.text(0.5, 0.005,
             f"$N_0$ = {params.N0:g} lb, $R_e$ = {params.R_e:.4g} in; simulations: full model "
             f"(Eq. 21) with $\\beta$ = {sweep.beta:g} rad; $V_0$ range our choice",
             ha="center", va="bottom", fontsize=7.5)
    fig.get_layout_engine().set(h_pad=0.25)

    T_grid, V_grid = np.meshgrid(sweep.trails, sweep.speeds, indexing="ij")
    relative = sweep.simulated / sweep.linear - 1
    points = np.column_stack([T_grid.ravel(), V_grid.ravel(),
                              V_grid.ravel() / params.R_e, sweep.linear.ravel(),
                              sweep.simulated.ravel(), relative.ravel(),
                              sweep.decay_rate.ravel(), sweep.t_end.ravel()])
    header = (f"Fig. 10: steady wobble shimmy |psi_ss|/beta, N0 = {params.N0!r} lb, "
              f"R_e = {params.R_e!r} in, simulations with beta = {sweep.beta!r} rad\n"
              "columns: T (in), V0 (in/s), omega_c = V0/R_e (rad/s), linear theory, "
              "full-model simulation, simulated/linear - 1, slowest decay rate of the full "
              "model (1/s), simulated time (s)\n"
              "resonance speeds (Eq. 27): "
              + ", ".join(f"T = {T:g} in: {V:.6g} in/s" for T, V in zip(sweep.trails, resonance)))
    T_curve, V_curve = np.meshgrid(sweep.trails, curve_speeds, indexing="ij")
    curve_header = (f"Fig. 10 linear-theory curves |psi_ss|/beta, N0 = {params.N0!r} lb\n"
                    "columns: T (in), V0 (in/s), |psi_ss|/beta (rad/rad)")
    png = out_dir / "fig10_steady_shimmy.png"
    try:
        write_atomically(png, lambda tmp: fig.savefig(tmp, format="png", dpi=150))
    finally:
        plt.close(fig)
    return [png,
            save_csv(out_dir / "fig10_steady_shimmy.csv", header,
                      ["T_in", "V0_in_per_s", "omega_c_rad_per_s", "linear", "simulated",
                       "relative_difference", "decay_rate_per_s", "t_end_s"], points),
            save_csv(out_dir / "fig10_steady_shimmy_curves.csv", curve_header,
                      ["T_in", "V0_in_per_s", "linear"],
                      np.column_stack([T_curve.ravel(), V_curve.ravel(), curves.ravel()]))]
