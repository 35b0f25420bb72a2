"""Normal-load oscillations (Eqs. 28-30) against the full nonlinear model and
against closed-form limits of a one-degree-of-freedom suspension."""
import math

import numpy as np
import pytest
from scipy.integrate import solve_ivp

from wheelshimmy import Parameters
from wheelshimmy.generated import full_model
from wheelshimmy.loads import normal_load


def _simulated_load(params, periods_measure, omega):
    """N(t) - N0 of the full model started from static rest, over whole
    periods after the suspension transient (decay rate C_s / 2m ~ 100 1/s)
    has died out.

    The wheel spins freely (the model has no longitudinal tire force that
    would enforce rolling), and the imbalance exerts a mean torque of second
    order on the spin (m_w e1 eta'' has a mean), so theta' drifts slowly; the
    measurement starts as soon as the transient is gone (20 decay times)."""
    p = params.vector(full_model.PARAM_NAMES)
    x0 = np.array([0, 0, 0, params.eta0, 0, 0, 0, -params.V0 / params.R_e])

    def f(t, x):
        out = np.empty(8)
        full_model.rhs(t, x, p, out)
        return out

    def jac(t, x):
        out = np.empty((8, 8))
        full_model.jacobian(t, x, p, out)
        return out

    period = 2 * math.pi / omega
    settle = 20 * 2 * (params.m_f + params.m_w) / params.C_s
    t0 = math.ceil(settle / period) * period
    t1 = t0 + periods_measure * period
    t_eval = np.linspace(t0, t1, 64 * periods_measure, endpoint=False)
    sol = solve_ivp(f, (0, t1), x0, method="Radau", jac=jac, rtol=1e-10, atol=1e-12,
                    t_eval=t_eval)
    assert sol.success, sol.message
    out = np.empty(len(full_model.OUTPUT_NAMES))
    loads = []
    for t, x in zip(sol.t, sol.y.T):
        full_model.outputs(t, x, p, out)
        loads.append(out[full_model.OUTPUT_NAMES.index("N")])
    loads = np.array(loads) - params.N0
    return sol.t, loads


@pytest.mark.parametrize("source, change", [
    ("imbalance", dict(e1=0.25)),
    ("imbalance", dict(e1=0.1, e2=-0.2)),
    ("out_of_round", dict(e3=0.05)),
    ("road", dict(delta_p=0.1, lam=300.0)),
])
def test_amplitude_matches_full_model_simulation(source, change):
    """The simulated N(t) amplitude agrees with normal_load within 2 %
    (issue 4); the suspension transient decays at C_s/(2 m) ~ 100 1/s."""
    params = Parameters.paper().replace(V0=900.0, **change)
    load = normal_load(params, source)
    t, dn = _simulated_load(params, periods_measure=4, omega=load.omega)
    amplitude = 0.5 * (dn.max() - dn.min())
    assert abs(amplitude - load.delta_N) <= 0.02 * load.delta_N
    # the oscillation is centred on N0 to first order
    assert abs(dn.mean()) <= 0.02 * load.delta_N


def test_out_of_round_quasi_static_limit():
    """At low speed the suspension and the tire act as springs in series: an
    out-of-round e3 changes the load by K_T e3 K_s / (K_s + K_T cos^2 nu).
    (e3 = 0.02 in: below 69 in/s C1 of Eq. 22 falls with the load, and at
    1 in/s the 28 lb cycle of e3 = 0.05 in would reach C1 < 0 above 3113 lb.)"""
    params = Parameters.paper().replace(V0=1.0, e3=0.02)
    load = normal_load(params, "out_of_round")
    c2 = math.cos(params.nu) ** 2
    expected = params.K_T * params.e3 * params.K_s / (params.K_s + params.K_T * c2)
    assert load.delta_N == pytest.approx(expected, rel=1e-4)


def test_road_high_speed_limit():
    """Far above the suspension resonance the fork cannot follow the road:
    the tire alone takes the road's height, delta_N -> K_T delta_p."""
    params = Parameters.paper().replace(V0=3000.0, delta_p=0.1, lam=20.0)
    load = normal_load(params, "road")
    assert load.delta_N == pytest.approx(params.K_T * params.delta_p, rel=2e-2)


def test_imbalance_is_a_forced_oscillator():
    """The imbalance forces the suspension with the centrifugal force
    m_w omega_c^2 e, so delta_N = K_T cos(nu) m_w omega^2 e / |k - m omega^2 + i c omega|."""
    params = Parameters.paper().replace(V0=700.0, e1=0.25, e2=0.1)
    load = normal_load(params, "imbalance")
    w = params.V0 / params.R_e
    e = math.hypot(params.e1, params.e2)
    k = params.K_s + params.K_T * math.cos(params.nu) ** 2
    m = params.m_f + params.m_w
    expected = params.K_T * math.cos(params.nu) * params.m_w * w**2 * e / abs(k - m * w**2 + 1j * params.C_s * w)
    assert load.omega == pytest.approx(w, rel=1e-12)
    assert load.delta_N == pytest.approx(expected, rel=1e-9)


def test_unknown_source_is_named():
    with pytest.raises(ValueError, match="source"):
        normal_load(Parameters.paper(), "pothole")
