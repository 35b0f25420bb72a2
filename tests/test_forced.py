"""Steady wobble shimmy (Fig. 10): linear theory checked against a
time-domain integration of the same linear equations and against the full
nonlinear model; the resonance against Eq. 27."""
import math

import numpy as np
import pytest
from scipy.integrate import solve_ivp
from scipy.optimize import minimize_scalar

from wheelshimmy import Parameters
from wheelshimmy.forced import (TRAILS, UnstableReferenceError, steady_shimmy_figure,
                                wobble_response, wobble_response_simulated)
from wheelshimmy.generated import reduced_model
from wheelshimmy.linear import resonance_speed, shimmy_mode

PAPER = Parameters.paper()


def test_linear_response_matches_time_integration_of_the_forced_linear_model():
    """y' = B y + beta (w_c cos(theta) + w_s sin(theta)), theta = -V0 t/R_e,
    integrated until the homogeneous part has died out."""
    V0, T = 1250.0, 7.0
    p = PAPER.vector(reduced_model.PARAM_NAMES)
    B, w = np.empty((4, 4)), np.empty((4, 2))
    reduced_model.matrix_undropped(V0, T, PAPER.N0, p, B)
    reduced_model.wobble_forcing(V0, T, PAPER.N0, p, w)
    omega = V0 / PAPER.R_e
    decay = -np.linalg.eigvals(B).real.max()
    t_end = 14.0 / decay + 4 * 2 * math.pi / omega
    t = np.linspace(t_end - 4 * 2 * math.pi / omega, t_end, 2001)

    def rhs(time, y):
        theta = -omega * time
        return B @ y + w[:, 0] * math.cos(theta) + w[:, 1] * math.sin(theta)

    sol = solve_ivp(rhs, (0.0, t_end), np.zeros(4), method="Radau", jac=lambda *_: B,
                    t_eval=t, rtol=1e-9, atol=1e-12)
    psi = sol.y[2]
    assert (psi.max() - psi.min()) / 2 == pytest.approx(wobble_response(PAPER, V0, T), rel=1e-4)


POINTS = [(6.0, 300.0), (6.0, 1150.0), (6.0, 1194.0), (6.0, 2400.0),
          (7.0, 800.0), (7.0, 1260.0), (8.0, 1300.0), (8.0, 2000.0)]


@pytest.mark.parametrize("T, V0", POINTS)
def test_simulated_full_model_agrees_with_linear_theory(T, V0):
    assert shimmy_mode(PAPER, V0, T).stable
    simulated = wobble_response_simulated(PAPER, V0, T)
    assert simulated == pytest.approx(wobble_response(PAPER, V0, T), rel=0.05)


def peak(T):
    speeds = np.linspace(200.0, 2500.0, 231)
    response = [wobble_response(PAPER, V0, T) for V0 in speeds]
    k = int(np.argmax(response))
    best = minimize_scalar(lambda V0: -wobble_response(PAPER, V0, T),
                           bounds=(speeds[k - 1], speeds[k + 1]), method="bounded")
    return best.x, -best.fun


@pytest.mark.parametrize("T", TRAILS)
def test_peak_lies_near_the_resonance_speed(T):
    V_peak, _ = peak(T)
    assert abs(V_peak / resonance_speed(PAPER, T) - 1) < 0.10


def test_peak_height_falls_as_the_trail_grows():
    heights = [peak(T)[1] for T in TRAILS]
    assert heights[0] > heights[1] > heights[2] > 1.0


def test_unstable_reference_case_has_no_steady_shimmy():
    assert not shimmy_mode(PAPER, 1000.0, 4.0).stable
    with pytest.raises(UnstableReferenceError, match="unstable"):
        wobble_response(PAPER, 1000.0, 4.0)
    with pytest.raises(UnstableReferenceError, match="not stable"):
        wobble_response_simulated(PAPER, 1000.0, 4.0)


@pytest.mark.parametrize("function", [wobble_response, wobble_response_simulated])
@pytest.mark.parametrize("V0, T, name", [(0.0, 6.0, "V0"), (-5.0, 6.0, "V0"),
                                         (1000.0, math.nan, "T")])
def test_bad_inputs_name_the_argument(function, V0, T, name):
    with pytest.raises(ValueError, match=name):
        function(PAPER, V0, T)


def test_zero_wobble_is_rejected():
    with pytest.raises(ValueError, match="beta"):
        wobble_response_simulated(PAPER, 1000.0, 7.0, beta=0.0)


def read_csv(path):
    """A CSV with leading '#' comment lines and a header row, as a record array."""
    lines = [line for line in path.read_text().splitlines() if not line.startswith("#")]
    return np.genfromtxt(lines, delimiter=",", names=True)


def test_figure_10_writes_png_and_csv(tmp_path):
    paths = steady_shimmy_figure(PAPER, tmp_path)
    names = sorted(path.name for path in paths)
    assert names == ["fig10_steady_shimmy.csv", "fig10_steady_shimmy.png",
                     "fig10_steady_shimmy_curves.csv"]
    assert (tmp_path / "fig10_steady_shimmy.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    data = read_csv(tmp_path / "fig10_steady_shimmy.csv")
    assert data.size == 3 * 40
    assert np.all(np.abs(data["simulated"] / data["linear"] - 1) < 0.05)
    assert not list(tmp_path.glob(".*.tmp"))
