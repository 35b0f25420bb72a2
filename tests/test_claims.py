"""The claims registry (`wheelshimmy.claims`): every registered claim comes
out as the registry expects (the same evaluation the report's claims table
shows), and the measured numbers agree with computations done here
independently (LAPACK and scipy on the generated matrices)."""
import math

import numpy as np
import pytest
from scipy.integrate import solve_ivp
from scipy.optimize import brentq

from wheelshimmy import Parameters
from wheelshimmy.claims import (CLAIMS, PLANE_T, PLANE_V0, Measurement, claim, evaluate,
                                floquet_effect, load_claim_modules, wobble_peak)
from wheelshimmy.generated import reduced_model

PAPER = Parameters.paper()
load_claim_modules()


def B_matrix(params, V0, T, N=None):
    B = np.empty((4, 4))
    reduced_model.matrix(V0, T, params.N0 if N is None else N,
                         params.vector(reduced_model.PARAM_NAMES), B)
    return B


@pytest.fixture(scope="module")
def results():
    return {claim_id: evaluate(claim_id, PAPER) for claim_id in CLAIMS}


@pytest.mark.parametrize("claim_id", list(CLAIMS))
def test_claim_comes_out_as_expected(results, claim_id):
    """A confirmed claim passes; a known deviation still fails."""
    result = results[claim_id]
    assert result.error is None, result.error
    assert result.passed == CLAIMS[claim_id].expected, result.detail
    assert result.as_expected
    assert math.isfinite(result.value) and result.criterion


def test_every_figure_of_the_paper_has_a_claim():
    assert {str(k) for k in range(9, 18)} <= {spec.figure for spec in CLAIMS.values()}


def test_real_eigenvalues_claim_against_lapack(results):
    largest = -math.inf
    for V0 in PLANE_V0:
        for T in PLANE_T:
            z = np.linalg.eigvals(B_matrix(PAPER, V0, T))
            largest = max(largest, z[z.imag == 0].real.max())
    assert results["fig9-real-negative"].value == pytest.approx(largest, rel=1e-10)


def test_resonance_curve_claim_against_an_independent_root_finder(results):
    """Eq. 27 solved here with brentq on LAPACK's eigenvalues of [B]."""
    def omega_s(V0, T):
        return np.linalg.eigvals(B_matrix(PAPER, V0, T)).imag.max()

    speeds = []
    for T in np.linspace(0.0, 8.0, 9):
        grid = np.linspace(50.0, 3000.0, 400)
        f = grid / PAPER.R_e - np.array([omega_s(v, T) for v in grid])
        k = np.nonzero(np.diff(np.sign(f)))[0][0]
        speeds.append(brentq(lambda v: v / PAPER.R_e - omega_s(v, T), grid[k], grid[k + 1], xtol=1e-10))
    assert results["fig11-resonance-curve"].value == pytest.approx(np.diff(speeds).min(), rel=1e-6)


def test_wobble_peak_is_a_maximum():
    from wheelshimmy.forced import wobble_response

    V_peak, height = wobble_peak(PAPER, 7.0)
    assert height == pytest.approx(wobble_response(PAPER, V_peak, 7.0), rel=1e-12)
    assert wobble_response(PAPER, V_peak - 1.0, 7.0) < height > wobble_response(PAPER, V_peak + 1.0, 7.0)


def test_floquet_effect_against_a_direct_integration_of_the_monodromy():
    """E_max of Eq. 24 with N(t) = N0 + delta_N cos(omega t) from W' = B(t) W
    integrated by scipy's Radau over one period (Eq. 31)."""
    V0, T, delta_N = 2000.0, 5.0, 310.0
    z = np.linalg.eigvals(B_matrix(PAPER, V0, T))
    E_r, omega_s = z[z.imag > 0][0].real, z[z.imag > 0][0].imag
    omega = 2.0 * omega_s
    period = 2 * math.pi / omega

    def rhs(t, w):
        return (B_matrix(PAPER, V0, T, PAPER.N0 + delta_N * math.cos(omega * t))
                @ w.reshape(4, 4)).ravel()

    sol = solve_ivp(rhs, (0.0, period), np.eye(4).ravel(), method="Radau", rtol=1e-11, atol=1e-13)
    E_max = np.log(np.abs(np.linalg.eigvals(sol.y[:, -1].reshape(4, 4)))).max() / period
    assert floquet_effect(PAPER, V0, T, delta_N, [2.0])[0] == pytest.approx(E_max - E_r, abs=1e-5)


def test_registry_rules():
    with pytest.raises(ValueError, match="registered twice"):
        claim("fig9-eigenstructure", figure="9", text="again")(lambda params: None)
    with pytest.raises(ValueError, match="deviation"):
        claim("x-no-reason", figure=None, text="t", expected=False)
    with pytest.raises(ValueError, match="kind"):
        claim("x-kind", figure=None, text="t", kind="rumour")


def test_a_claim_that_raises_is_reported_not_hidden():
    @claim("test-broken", figure=None, kind="model", text="raises")
    def _broken(params):
        raise ValueError("no root in the range")

    @claim("test-fine", figure=None, kind="model", text="holds")
    def _fine(params):
        return Measurement(1.5, "1/s", "> 1", True, "here")

    try:
        broken, fine = evaluate("test-broken"), evaluate("test-fine")
    finally:
        del CLAIMS["test-broken"], CLAIMS["test-fine"]
    assert broken.status == "ERROR" and "no root in the range" in broken.error and not broken.passed
    assert (fine.status, fine.value, fine.unit, fine.detail) == ("PASS", 1.5, "1/s", "here")
