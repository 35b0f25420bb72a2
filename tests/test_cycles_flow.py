"""The compiled flow (numerics.variational, Radau IIA on the state and the
variational equation) against independent routes:

* the van der Pol oscillator at mu = 1 (kernels compiled here, bound like a
  rendered template): the literature period 6.663286859323130 to 1e-9 by
  shooting, the trivial multiplier 1 to 1e-8 and the other one
  exp(int trace) (Liouville);
* the rolling system of the friction-limited variant (its rendered
  ``flows`` module): x(T) and Phi(T) against SciPy's DOP853 on the same
  generated rhs and Jacobian (numerics.cycles.ScipyFlow), an explicit method
  of another family, at tight tolerances; Phi(T) also against central
  differences of the compiled state flow.
"""
import numba
import numpy as np
import pytest

from numerics_textbook import van_der_pol
from wheelshimmy import Parameters, hopf, models
from wheelshimmy.numerics import cycles, variational


@numba.njit(cache=True)
def _vdp_rhs(t, x, p, out):
    out[0] = x[1]
    out[1] = p[0] * (1 - x[0] ** 2) * x[1] - x[0]


@numba.njit(cache=True)
def _vdp_jac(t, x, p, out):
    out[0, 0], out[0, 1] = 0.0, 1.0
    out[1, 0], out[1, 1] = -2 * p[0] * x[0] * x[1] - 1, p[0] * (1 - x[0] ** 2)


@numba.njit(cache=True)
def _vdp_aug_rhs(t, z, p, out):
    variational.augmented_rhs(_vdp_rhs, _vdp_jac, t, z, p, out)


@numba.njit(cache=True)
def _vdp_aug_jac(t, z, p, out):
    variational.augmented_jacobian(_vdp_jac, t, z, p, out)


@numba.njit(cache=True)
def _vdp_flow(p, x0, T, rtol, atol, atol_phi, max_steps, out, counts):
    return variational.flow(_vdp_aug_rhs, _vdp_aug_jac, p, x0, T, rtol, atol, atol_phi,
                            max_steps, out, counts)


@numba.njit(cache=True)
def _vdp_states(p, x0, t_out, rtol, atol, max_steps, x_out, counts):
    return variational.trajectory(_vdp_rhs, _vdp_jac, p, x0, t_out, rtol, atol, max_steps,
                                  x_out, counts)


def test_van_der_pol_period_by_compiled_flow():
    vdp = van_der_pol()
    flow = variational.CompiledFlow(_vdp_flow, _vdp_states, lambda p: (np.asarray(p), 1.0),
                                    rtol=1e-12, atol=1e-12)
    orbit = cycles.periodic_orbit(vdp, flow, [2.0, 0.0], 6.6, np.array([1.0]))
    assert orbit.T == pytest.approx(6.663286859323130, rel=1e-9)
    assert orbit.trivial_error < 1e-8 and orbit.stable
    xs = flow.samples(orbit.x0, orbit.p, orbit.T, 2000)
    trace_integral = np.mean(1 - xs[:, 0] ** 2) * orbit.T
    assert abs(orbit.nontrivial[0]) == pytest.approx(np.exp(trace_integral), rel=1e-6)


def test_rolling_flow_agrees_with_scipy():
    """Friction variant, V0 = 1000 in/s, T = 4 in, a 0.1 rad steer offset,
    one shimmy period (0.18 s): |Phi| ~ 1e2."""
    model = models.get("friction")
    par = Parameters.paper().replace(V0=1000.0, T=4.0)
    rs = hopf.RollingSystem(par, ("T",), model)
    u0 = hopf.steady_rolling(par, model)
    u0[rs.states.index("psi")] += 0.1
    flow = rs.flow(rtol=1e-11)
    x1, P1 = flow(u0, rs.s0, 0.18)
    x2, P2 = cycles.ScipyFlow(rs.system, rtol=1e-13, atol=1e-13)(u0, rs.s0, 0.18)
    assert np.abs(x1 - x2).max() < 1e-10 * (1 + np.abs(x2).max())
    assert np.abs(P1 - P2).max() < 1e-10 * np.abs(P2).max()
    assert np.abs(flow.state(u0, rs.s0, 0.18) - x2).max() < 1e-10 * (1 + np.abs(x2).max())
    # the columns of Phi are the derivatives of the state flow (central differences)
    h = 1e-6
    for j in (rs.states.index("psi"), rs.states.index("Delta")):
        e = np.zeros(len(u0))
        e[j] = h
        column = (flow.state(u0 + e, rs.s0, 0.18) - flow.state(u0 - e, rs.s0, 0.18)) / (2 * h)
        assert np.abs(column - P1[:, j]).max() < 1e-6 * np.abs(P1).max()
