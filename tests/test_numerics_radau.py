"""The model-free Radau IIA integrator with event location
(``wheelshimmy.numerics.radau.integrate``) on textbook problems that know
nothing of shimmy.

Checked against closed forms (y'' = -y; a projectile's crossing and impact
times; Prothero-Robinson's stiff y' = L (y - sin t) + cos t, solution sin t;
the conserved mass of Robertson's kinetics), against SciPy's ``Radau`` on
the same problem at tight tolerance (Van der Pol with mu = 1e3, Robertson),
and against SciPy's ``Radau`` where the right-hand side is singular at the
boundary (a lag whose time constant vanishes at t = 1).
"""
import math

import numba
import numpy as np
from scipy.integrate import solve_ivp

from wheelshimmy.numerics import radau

# -- the problems ---------------------------------------------------------------------------
# One right-hand side for every problem (p[0] selects), so that the integrator is
# compiled once for the whole file.
#   0  y'' = -y, y(0) = 1, y'(0) = 0: y = cos t;
#      events: y (either way), y' - 1/2 (upward: t = 7 pi/6).
#   1  y' = (sin t - y)/sqrt(z), z' = -1, z(0) = 1: z = 1 - t, a lag whose time
#      constant sqrt(z) vanishes at t = 1 (as C1 of Eq. 22), where the
#      right-hand side is singular and beyond which it is not defined (NaN);
#      event z (downward), found when the step size collapses in front of it.
#   2  Van der Pol: y1' = y2, y2' = mu (1 - y1^2) y2 - y1, mu = p[1].
#   3  Robertson's kinetics (Hairer & Wanner II, Sec. IV.1): stiff, y1 + y2 + y3 = 1.
#   4  a projectile y'' = -g (g = p[1]): events y - p[2] (the height H, direction as
#      asked) and y (the impact).
#   5  Prothero-Robinson: y' = L (y - sin t) + cos t, L = p[1] < 0: y = sin t.

@numba.njit(cache=True, error_model="numpy")
def _rhs(t, x, p, out):
    k = p[0]
    if k == 0.0:
        out[0] = x[1]
        out[1] = -x[0]
    elif k == 1.0:
        out[0] = (math.sin(t) - x[0]) / math.sqrt(x[1])
        out[1] = -1.0
    elif k == 2.0:
        out[0] = x[1]
        out[1] = p[1] * (1.0 - x[0] * x[0]) * x[1] - x[0]
    elif k == 3.0:
        out[0] = -0.04 * x[0] + 1e4 * x[1] * x[2]
        out[1] = 0.04 * x[0] - 1e4 * x[1] * x[2] - 3e7 * x[1] * x[1]
        out[2] = 3e7 * x[1] * x[1]
    elif k == 4.0:
        out[0] = x[1]
        out[1] = -p[1]
    else:
        out[0] = p[1] * (x[0] - math.sin(t)) + math.cos(t)


@numba.njit(cache=True, error_model="numpy")
def _jacobian(t, x, p, out):
    k = p[0]
    out[:, :] = 0.0
    if k == 0.0:
        out[0, 1], out[1, 0] = 1.0, -1.0
    elif k == 1.0:
        out[0, 0] = -1.0 / math.sqrt(x[1])
        out[0, 1] = -0.5 * (math.sin(t) - x[0]) / x[1] ** 1.5
    elif k == 2.0:
        out[0, 1] = 1.0
        out[1, 0] = -2.0 * p[1] * x[0] * x[1] - 1.0
        out[1, 1] = p[1] * (1.0 - x[0] * x[0])
    elif k == 3.0:
        out[0, 0], out[0, 1], out[0, 2] = -0.04, 1e4 * x[2], 1e4 * x[1]
        out[1, 0], out[1, 1], out[1, 2] = 0.04, -1e4 * x[2] - 6e7 * x[1], -1e4 * x[1]
        out[2, 1] = 6e7 * x[1]
    elif k == 4.0:
        out[0, 1] = 1.0
    else:
        out[0, 0] = p[1]


@numba.njit(cache=True)
def _events(t, x, p, q, out):
    k = p[0]
    if k == 0.0:
        out[0] = x[0]
        out[1] = x[1] - 0.5
    elif k == 1.0:
        out[0] = x[1]
        out[1] = 1.0                     # never crosses
    elif k == 4.0:
        out[0] = x[0] - p[2]
        out[1] = x[0]
    else:
        out[0] = 1.0
        out[1] = 1.0


@numba.njit          # not cached: numba would not see a change of numerics/radau.py
def _integrate(p, x0, t_end, t_out, rtol, atol, ev_direction, ev_terminal, x_out, x_stop,
               ev_t, ev_x, ev_which, counts):
    return radau.integrate(_rhs, _jacobian, _events, p, p, x0, 0.0, t_end, t_out, rtol, atol,
                           0, 1e300, math.inf, 0.0, 10_000_000, ev_direction, ev_terminal,
                           x_out, x_stop, ev_t, ev_x, ev_which, counts)


def integrate(problem, x0, t_end, direction=(), terminal=(), rtol=1e-12, atol=None, params=(),
              t_out=None):
    """Run ``problem`` (see above) from x0 at t = 0 to t_end; a dict of what came back."""
    x0 = np.array(x0, dtype=float)
    t_out = np.linspace(0.0, t_end, 101) if t_out is None else np.asarray(t_out, dtype=float)
    x_out, x_stop = np.empty((t_out.size, x0.size)), np.empty(x0.size)
    ev_t, ev_x, ev_which = np.empty(8), np.empty((8, x0.size)), np.empty(8, dtype=np.int64)
    counts = np.zeros(radau.N_COUNTS, dtype=np.int64)
    atol = np.full(x0.size, 1e-2 * rtol if atol is None else atol)
    p = np.array([float(problem), *params, 0.0, 0.0])
    status, filled, t_stop, _, found = _integrate(
        p, x0, t_end, t_out, rtol, atol, np.array(direction, dtype=float),
        np.array(terminal, dtype=np.bool_), x_out, x_stop, ev_t, ev_x, ev_which, counts)
    return dict(status=status, t=t_out[:filled], x=x_out[:filled], t_stop=t_stop, x_stop=x_stop,
                ev_t=ev_t[:found], ev_x=ev_x[:found], ev_which=ev_which[:found], counts=counts)


def scipy_reference(problem, x0, t_end, t_eval, rtol, atol, params=()):
    p = np.array([float(problem), *params, 0.0, 0.0])

    def fun(t, x):
        out = np.empty(len(x0))
        _rhs(t, np.ascontiguousarray(x), p, out)
        return out

    def jac(t, x):
        out = np.empty((len(x0), len(x0)))
        _jacobian(t, np.ascontiguousarray(x), p, out)
        return out

    sol = solve_ivp(fun, (0.0, t_end), x0, method="Radau", jac=jac, rtol=rtol, atol=atol,
                    dense_output=True)
    return sol, sol.sol(t_eval)


# -- stiff problems ----------------------------------------------------------------------------

def test_van_der_pol_mu_1e3_matches_scipy_radau():
    # through the first relaxation jump (at t ~ 0.8 mu); SciPy's Radau at rtol 1e-10 is
    # the same method and controller, so it takes (nearly) the same steps
    x0, t_end, mu = [2.0, 0.0], 1000.0, 1e3
    t_out = np.linspace(0.0, t_end, 11)
    ours = integrate(2, x0, t_end, rtol=1e-10, atol=1e-12, params=(mu,), t_out=t_out)
    sol, ref = scipy_reference(2, x0, t_end, t_out, 1e-10, 1e-12, params=(mu,))
    assert ours["status"] == radau.SUCCESS and sol.status == 0
    assert ours["x"][:, 0].min() < -1.5                       # the jump happened
    assert np.abs(ours["x"][:, 0] - ref[0]).max() < 1e-6
    steps = sol.t.size - 1
    assert abs(ours["counts"][radau.STEPS] - steps) <= 0.05 * steps
    # a tighter run agrees with SciPy's to SciPy's tolerance
    tight = integrate(2, x0, t_end, rtol=1e-12, atol=1e-14, params=(mu,), t_out=t_out)
    assert np.abs(tight["x"][:, 0] - ref[0]).max() < 1e-6


def test_robertson_conserves_mass_and_matches_scipy_radau():
    x0, t_end = [1.0, 0.0, 0.0], 40.0
    t_out = np.array([0.0, 0.4, 4.0, 40.0])
    ours = integrate(3, x0, t_end, rtol=1e-10, atol=np.array([1e-12, 1e-16, 1e-12]),
                     t_out=t_out)
    _, ref = scipy_reference(3, x0, t_end, t_out, 1e-11, [1e-13, 1e-17, 1e-13])
    assert ours["status"] == radau.SUCCESS
    assert np.allclose(ours["x"].sum(axis=1), 1.0, rtol=0, atol=1e-12)
    assert np.allclose(ours["x"], ref.T, rtol=1e-7, atol=1e-14)
    assert 0.7 < ours["x"][-1, 0] < 0.72                      # y1(40) = 0.7158 (H&W)


def test_prothero_robinson_stiff_solution_within_the_tolerance():
    # y = sin t with L = -1e6 (stiffness ratio 1e6); compared at the end of the run
    # (a step point: the steps are long here, ~1 s, and the collocation polynomial
    # between them is not meant to be accurate for the stiff part -- SciPy's neither)
    errors = []
    for rtol in (1e-4, 1e-6, 1e-8):
        worst = 0.0
        for t_end in (2.0, 5.0, 10.0):
            run = integrate(5, [0.0], t_end, rtol=rtol, atol=rtol, params=(-1e6,),
                            t_out=[t_end])
            assert run["status"] == radau.SUCCESS
            worst = max(worst, abs(run["x"][0, 0] - math.sin(t_end)))
        errors.append(worst)
    # below the tolerance at every one (L-stable: the stiff mode is damped at steps
    # of ~1e6 times its time constant); the error does not scale cleanly with rtol
    # here (order reduction to the stage order on Prothero-Robinson, H&W IV.15)
    assert errors[0] < 1e-4 and errors[1] < 1e-6 and errors[2] < 1e-8


def test_harmonic_oscillator_accuracy_scales_with_the_tolerance():
    t_out = np.linspace(0.0, 20.0, 101)
    errors, steps = [], []
    for rtol in (1e-6, 1e-8, 1e-10):
        run = integrate(0, [1.0, 0.0], 20.0, rtol=rtol, t_out=t_out)
        errors.append(np.abs(run["x"][:, 0] - np.cos(t_out)).max())
        steps.append(run["counts"][radau.STEPS])
    assert errors[0] / errors[2] > 1e3 and errors[2] < 1e-8
    # order 5: 100x tighter tolerance costs about 100^(1/6)...100^(1/5) ~ 2.2-2.5x the steps
    # (the controller's exponent is 1/4 of the 3rd-order estimate, so at most 100^(1/4))
    for a, b in zip(steps, steps[1:]):
        assert 1.8 < b / a < 100 ** 0.25 + 0.3


# -- events ---------------------------------------------------------------------------------

def test_events_of_the_harmonic_oscillator_at_their_exact_times():
    run = integrate(0, [1.0, 0.0], 10.0, [0, 1], [False, True])
    assert run["status"] == radau.EVENT
    # y = cos t is zero at pi/2 (recorded, not terminal); y' = -sin t rises through
    # 1/2 at 7 pi/6 (terminal) -- before the next zero of y at 3 pi/2
    assert list(run["ev_which"]) == [0, 1]
    exact = np.array([math.pi / 2, 7 * math.pi / 6])
    assert np.allclose(run["ev_t"], exact, rtol=0, atol=1e-11)
    assert run["t_stop"] == run["ev_t"][-1]
    assert np.allclose(run["ev_x"], [[0.0, -1.0], [-math.sqrt(3) / 2, 0.5]], atol=1e-11)
    assert np.array_equal(run["x_stop"], run["ev_x"][-1])
    # the samples stop at the terminal event
    assert run["t"][-1] <= run["t_stop"] < run["t"][-1] + 0.1 + 1e-12
    assert np.allclose(run["x"][:, 0], np.cos(run["t"]), atol=1e-10)
    # located to the event tolerance: the event function at the returned state
    # (|g'| = 1 here) is zero to EVENT_XTOL + EVENT_RTOL t
    assert abs(run["ev_x"][0, 0]) <= radau.EVENT_XTOL + radau.EVENT_RTOL * math.pi / 2 + 1e-15
    assert abs(run["ev_x"][1, 1] - 0.5) <= 2 * (radau.EVENT_XTOL + radau.EVENT_RTOL * 4)


# a ball thrown up from just above the ground (so that the impact, y = 0 downward,
# is a crossing): y = Y0 + V_UP t - G t^2 / 2
G, V_UP, H, Y0 = 386.088, 200.0, 30.0, 1e-9     # in/s^2, in/s, in, in
T_UP = (V_UP - math.sqrt(V_UP ** 2 - 2 * G * (H - Y0))) / G     # passes y = H going up
T_DOWN = (V_UP + math.sqrt(V_UP ** 2 - 2 * G * (H - Y0))) / G   # and coming down
T_IMPACT = (V_UP + math.sqrt(V_UP ** 2 + 2 * G * Y0)) / G


def projectile(direction, terminal):
    return integrate(4, [Y0, V_UP], 2.0, direction, terminal, rtol=1e-10, params=(G, H))


def test_projectile_non_terminal_events_in_either_direction_then_the_impact():
    run = projectile([0, -1], [False, True])
    assert run["status"] == radau.EVENT
    assert list(run["ev_which"]) == [0, 0, 1]
    assert np.allclose(run["ev_t"], [T_UP, T_DOWN, T_IMPACT], rtol=0, atol=1e-12)
    assert run["t_stop"] == run["ev_t"][-1] and abs(run["x_stop"][0]) < 1e-10
    assert abs(run["x_stop"][1] + G * T_IMPACT - V_UP) < 1e-8          # v = V_UP - G t


def test_projectile_direction_filter_and_a_terminal_crossing():
    down_only = projectile([-1, -1], [False, True])
    assert list(down_only["ev_which"]) == [0, 1]
    assert abs(down_only["ev_t"][0] - T_DOWN) < 1e-12
    up_terminal = projectile([1, -1], [True, True])
    assert up_terminal["status"] == radau.EVENT and list(up_terminal["ev_which"]) == [0]
    assert abs(up_terminal["t_stop"] - T_UP) < 1e-12
    assert abs(up_terminal["x_stop"][0] - H) < 1e-9
    assert abs(T_IMPACT - down_only["t_stop"]) < 1e-12


def lag_at_the_boundary():
    sol = solve_ivp(lambda t, x: [(math.sin(t) - x[0]) / math.sqrt(max(x[1], 0.0)), -1.0],
                    (0.0, 1.0), [0.0, 1.0], method="Radau", rtol=1e-12, atol=1e-14)
    assert sol.t[-1] > 1.0 - 1e-9
    return sol.y[0, -1]


def test_a_boundary_where_the_rhs_is_singular_is_found_when_the_step_collapses():
    for rtol in (1e-8, 1e-12):
        run = integrate(1, [0.0, 1.0], 2.0, [-1, -1], [True, True], rtol=rtol)
        assert run["status"] == radau.EVENT, run
        assert list(run["ev_which"]) == [0]
        assert abs(run["t_stop"] - 1.0) < 1e-13
        assert abs(run["x_stop"][1]) < 1e-13
        # y there as SciPy's Radau finds it (up to where its step size collapses)
        assert abs(run["x_stop"][0] - lag_at_the_boundary()) < 1e-6
        # found beyond the last accepted step, within the failed trial step
        assert run["counts"][radau.EVENTS] > run["counts"][radau.STEPS] + 1
    # without events the integrator fails there (the step size collapses)
    bare = integrate(1, [0.0, 1.0], 2.0, rtol=1e-8)
    assert bare["status"] == radau.STEP_TOO_SMALL
    assert abs(bare["t_stop"] - 1.0) < 1e-12


def test_events_do_not_change_the_steps():
    with_events = integrate(0, [1.0, 0.0], 3.0, [0, 1], [False, False])
    without = integrate(0, [1.0, 0.0], 3.0)
    assert with_events["status"] == without["status"] == radau.SUCCESS
    assert with_events["ev_t"].size == 1                       # pi/2 only before t = 3
    assert np.array_equal(with_events["x"], without["x"])
    assert np.array_equal(with_events["counts"][:5], without["counts"][:5])
