"""Kane's equations (derivation/model.py) against a second, independent route
(derivation/lagrange.py): Lagrange's equations from the kinetic and potential
energy of the same geometry, and the generalised forces of the dampers and
road loads by virtual power.

The mass matrices and the conservative equations are compared symbolically
(their difference reduces to zero modulo sin^2 + cos^2 = 1) and at random
states; the full forcing, whose road-load part holds square roots of the
contact geometry, at random states.
"""
import numpy as np
import pytest

sp = pytest.importorskip("sympy")

from derivation import lagrange, model, variants  # noqa: E402
from derivation.linearise import trig_reduce  # noqa: E402
from derivation.symbols import beta, nu, t  # noqa: E402

RNG = np.random.default_rng(20240611)
ANGLES = (lagrange.Q[0], lagrange.Q[2], beta, nu)
SIGNED = {"beta", "e1", "e2", "e3", "delta_p", "a", "d", "e", "I_XYf", "h", "F_x", "F_t",
          "M_t", "N", "M_b"}
"""Parameters and loads drawn with either sign (the rest are positive)."""


def _is_zero(expr):
    expr = sp.expand(expr)
    return expr == 0 or trig_reduce(expr, ANGLES) == 0


def _states(count):
    """Random (Q, U, A, Delta, t): |psi| <= 0.5, any theta, eta, rates."""
    for _ in range(count):
        yield (np.array([RNG.uniform(-0.5, 0.5), RNG.uniform(-3, 3), RNG.uniform(0, 2 * np.pi)]),
               RNG.normal(size=3) * [5.0, 20.0, 100.0],
               RNG.normal(size=3) * [200.0, 500.0, 500.0],
               RNG.normal(), RNG.uniform(0, 10))


def _values(symbols):
    """Random parameter values (irregularities non-zero), in ``symbols`` order."""
    return [RNG.uniform(-0.3, 0.3) if s.name in SIGNED else RNG.uniform(0.5, 2.0)
            for s in symbols]


def _lambdify(*exprs):
    free = set()
    for e in exprs:
        free |= sp.sympify(e).free_symbols
    symbols = sorted(free - set(lagrange.Q) - set(lagrange.U) - set(lagrange.A)
                     - {t, lagrange.DELTA}, key=str)
    args = [list(lagrange.Q), list(lagrange.U), list(lagrange.A), lagrange.DELTA, t, symbols]
    return symbols, sp.lambdify(args, list(exprs), cse=True)


@pytest.fixture(scope="module")
def lag():
    return lagrange.equations()


@pytest.fixture(scope="module")
def kane():
    return lagrange.kane_conservative()


def test_angular_velocities_from_dcm_match_sympy():
    geo = model.geometry()
    for body in (geo.F, geo.W):
        ours = lagrange.body_angular_velocity(body, geo.N)
        theirs = [body.ang_vel_in(geo.N).dot(axis) for axis in (body.x, body.y, body.z)]
        assert all(sp.simplify(a - b) == 0 for a, b in zip(ours, theirs))


def test_kane_conservative_part_has_no_road_or_damper_terms(kane):
    _, forcing = kane
    assert not forcing.has(lagrange.DELTA)
    assert not any(forcing.has(s) for s in lagrange.NONCONSERVATIVE)


def test_mass_matrix_is_hessian_of_kinetic_energy_symbolically(lag, kane):
    M_kane, _ = kane
    for i in range(3):
        for j in range(3):
            assert _is_zero(lag.mass_matrix[i, j] - M_kane[i, j]), (i, j)
            assert _is_zero(M_kane[i, j] - M_kane[j, i]), (i, j)


def test_conservative_equations_agree_symbolically(lag, kane):
    _, f_kane = kane
    for i in range(3):
        assert _is_zero(lag.forcing[i] - f_kane[i]), i


def test_sympy_lagranges_method_agrees_symbolically(kane):
    M_lm, f_lm = lagrange.sympy_lagranges_method()
    M_kane, f_kane = kane
    assert all(_is_zero(M_lm[i, j] - M_kane[i, j]) for i in range(3) for j in range(3))
    assert all(_is_zero(f_lm[i] - f_kane[i]) for i in range(3))


def test_potential_energy_matches_model(lag):
    assert _is_zero(lag.V - lagrange.to_plain(model.potential_energy(model.geometry())))


def test_conservative_equations_agree_at_random_states(lag, kane):
    """M A - f of both routes at 100 random states, rheonomic (a != 0, t random)."""
    M_kane, f_kane = kane
    symbols, both = _lambdify(lag.mass_matrix, lag.forcing, M_kane, f_kane)
    for Q, U, A, Delta, time in _states(100):
        p = _values(symbols)
        M_l, f_l, M_k, f_k = (np.array(v, dtype=float) for v in both(Q, U, A, Delta, time, p))
        scale = np.abs(M_l @ A).max() + np.abs(f_l).max()
        assert np.abs(M_l - M_k).max() <= 1e-12 * np.abs(M_l).max()
        assert np.abs((M_l @ A - f_l.ravel()) - (M_k @ A - f_k.ravel())).max() <= 1e-12 * scale


@pytest.mark.parametrize("spin", ["free", "rolling"])
def test_full_kane_forcing_is_lagrange_plus_virtual_power(lag, spin):
    """Kane's forcing with all loads (N, F_t, M_t, F_x as free symbols, the
    dampers) = Lagrange's conservative forcing + the generalised forces of
    the dampers and road loads at the wheel's material contact point; for
    the rolling wheel also of its brake torque (on wheel and fork) and
    rolling-resistance torque.  The other options of the variants change
    only the laws substituted for the load symbols, not the mechanics."""
    full = lagrange.to_plain(model.equations(variants.ModelSpec(spin=spin)).forcing)
    ours = lag.forcing + lagrange.nonconservative_forces(spin=spin)
    symbols, both = _lambdify(ours, full)
    for Q, U, A, Delta, time in _states(100):
        p = _values(symbols)
        f_ours, f_kane = (np.array(v, dtype=float).ravel() for v in both(Q, U, A, Delta, time, p))
        assert np.abs(f_ours - f_kane).max() <= 1e-12 * np.abs(f_kane).max()
