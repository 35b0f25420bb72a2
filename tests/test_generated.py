"""The committed generated model (wheelshimmy.generated) against independent
computations and physical laws, for every registered variant
(``wheelshimmy.models``; the tests take the variant as ``model``):

* the mass matrix is symmetric positive definite (kinetic energy > 0);
* rhs solves U x' = forcing (numpy) and jacobian matches finite differences;
* linearised about steady rolling of the perfect wheel it is [B] of Eq. 24
  (exactly before the dropped terms are removed, to 1 % in the eigenvalues
  after);
* steady rolling is an exact equilibrium with tire load N0 (checks
  Parameters.h and Parameters.eta0 through the model's own geometry);
* the mirror z -> -z maps solutions to solutions;
* the generated package runs without SymPy.
"""
import itertools
import subprocess
import sys
import textwrap

import numpy as np
import pytest

from wheelshimmy import Parameters, models
from wheelshimmy.generated import full_model, reduced_model

MODELS = pytest.mark.parametrize("model", models.list(), ids=models.names())
RNG = np.random.default_rng(20240612)
STATE = {name: i for i, name in enumerate(full_model.STATE_NAMES)}
LATERAL = [STATE[n] for n in ("Delta", "psi_t", "psi", "psi_dot")]
MIRROR = np.array([-1.0 if i in LATERAL else 1.0 for i in range(8)])
"""z -> -z: Delta, psi_t, psi, psi' change sign (and the wobble beta)."""
OUTPUT_PARITY = {"N": 1, "F_t": -1, "M_t": -1, "gamma": -1, "delta": 1, "road": 1,
                 "F_x": 1, "kappa": 1, "N_c": 1}
"""Under the mirror z -> -z: even (1) or odd (-1)."""


def _irregular(**extra):
    """Paper parameters with every irregularity and longitudinal load non-zero."""
    return Parameters.paper().replace(
        beta=RNG.uniform(-0.05, 0.05), e1=RNG.uniform(-0.2, 0.2), e2=RNG.uniform(-0.2, 0.2),
        e3=RNG.uniform(-0.2, 0.2), delta_p=RNG.uniform(-0.5, 0.5), lam=RNG.uniform(200, 2000),
        a=RNG.uniform(-100, 100), F_x=RNG.uniform(-500, 500), e=RNG.uniform(-1, 1),
        K_psi=RNG.uniform(0, 1e5), f_r=RNG.uniform(0, 0.05), M_b=RNG.uniform(-2e4, 2e4), **extra)


def _state(params):
    """A random state near rolling: |psi| <= 0.5, any theta, varied eta and rates."""
    return np.array([
        RNG.uniform(-0.5, 0.5),                    # Delta
        RNG.uniform(-0.1, 0.1),                    # psi_t
        RNG.uniform(-0.5, 0.5),                    # psi
        params.eta0 + RNG.uniform(-1, 1),          # eta
        RNG.uniform(0, 2 * np.pi),                 # theta
        RNG.normal() * 10,                         # psi'
        RNG.normal() * 20,                         # eta'
        -params.V0 / params.R_e * RNG.uniform(0.8, 1.2),   # theta'
    ])


def _cases(count, fm=full_model):
    for _ in range(count):
        params = _irregular()
        yield RNG.uniform(0, 5), _state(params), params.vector(fm.PARAM_NAMES)


def _call(function, t, x, p, shape):
    out = np.full(shape, np.nan)
    function(t, x, p, out)
    return out


@MODELS
def test_mass_matrix_symmetric_positive_definite(model):
    full_model = model.full_model
    for t, x, p in _cases(1000, full_model):
        U = _call(full_model.mass_matrix, t, x, p, (8, 8))
        assert np.all(np.isfinite(U))
        assert np.array_equal(U, U.T)
        np.linalg.cholesky(U)                      # raises unless positive definite
        assert np.array_equal(U[:5, :5], np.eye(5)) and not U[:5, 5:].any()


@MODELS
def test_rhs_solves_mass_matrix_and_forcing(model):
    """To rounding: rhs and forcing evaluate the same expressions after
    different CSE passes (the psi_t' row cancels to ~1e-12 relative)."""
    full_model = model.full_model
    for t, x, p in _cases(200, full_model):
        U = _call(full_model.mass_matrix, t, x, p, (8, 8))
        f = _call(full_model.forcing, t, x, p, 8)
        rhs = _call(full_model.rhs, t, x, p, 8)
        np.testing.assert_allclose(rhs, np.linalg.solve(U, f), rtol=1e-10,
                                   atol=1e-12 * np.abs(rhs).max())


def _central_difference(rhs, t, x, p, j, h):
    up, down = x.copy(), x.copy()
    up[j] += h
    down[j] -= h
    return (_call(rhs, t, up, p, 8) - _call(rhs, t, down, p, 8)) / (2 * h)


@MODELS
def test_jacobian_matches_central_differences(model):
    """Against central differences with one Richardson step (error O(h^4)):
    the tire constants of Eq. 22 make rhs strongly curved in eta where a
    random state's load brings C1 near zero."""
    full_model = model.full_model
    for t, x, p in _cases(50, full_model):
        J = _call(full_model.jacobian, t, x, p, (8, 8))
        fd = np.empty((8, 8))
        for j in range(8):
            h = 1e-5 * max(1.0, abs(x[j]))
            fd[:, j] = (4 * _central_difference(full_model.rhs, t, x, p, j, h / 2)
                        - _central_difference(full_model.rhs, t, x, p, j, h)) / 3
        scale = np.abs(J).max(axis=1, keepdims=True)       # per row
        excess = np.abs(J - fd) - (1e-6 * scale + 1e-9)
        worst = np.unravel_index(excess.argmax(), excess.shape)
        assert excess.max() <= 0, (worst, J[worst], fd[worst], x)


def _steady(params, theta=0.0):
    return np.array([0, 0, 0, params.eta0, theta, 0, 0, -params.V0 / params.R_e])


def _reduced(function, params, module=reduced_model):
    out = np.empty((4, 4))
    function(params.V0, params.T, params.N0, params.vector(module.PARAM_NAMES), out)
    return out


def _matched_relative_error(a, b):
    """max_i |a_i - b_pi(i)| / |b_pi(i)| for the best pairing pi."""
    return min(max(abs(a[i] - b[k]) / abs(b[k]) for i, k in enumerate(perm))
               for perm in itertools.permutations(range(len(b))))


@MODELS
@pytest.mark.parametrize("V0", [200.0, 1000.0, 2500.0])
@pytest.mark.parametrize("T", [1.0, 4.0, 7.0])
def test_linearisation_about_steady_rolling_is_reduced_model(model, V0, T):
    """Every variant, about steady rolling below its thresholds (in contact),
    has the paper's [B] (the variant's reduced_model is checked equal to the
    paper's too).  The rolling wheel without rolling resistance and brake
    (f_r = M_b = 0) rolls steadily at theta' = -V0/R_e with F_x = 0, which is
    the paper's reference case; test_variants checks it with f_r > 0."""
    full_model = model.full_model
    params = Parameters.paper().replace(V0=V0, T=T, f_r=0.0, M_b=0.0)
    np.testing.assert_allclose(_reduced(model.reduced_model.matrix, params, model.reduced_model),
                               _reduced(reduced_model.matrix, params), rtol=1e-13, atol=1e-13)
    p = params.vector(full_model.PARAM_NAMES)
    B = _reduced(reduced_model.matrix, params)
    B_undropped = _reduced(reduced_model.matrix_undropped, params)
    for theta in (0.0, 1.0, 4.0):
        J = _call(full_model.jacobian, 0.0, _steady(params, theta), p, (8, 8))
        lateral = J[np.ix_(LATERAL, LATERAL)]
        # The lateral motion decouples from eta and theta (mirror symmetry).
        others = [i for i in range(8) if i not in LATERAL]
        assert np.abs(J[np.ix_(LATERAL, others)]).max() <= 1e-9 * np.abs(lateral).max()
        assert np.abs(J[np.ix_(others, LATERAL)]).max() <= 1e-9 * np.abs(lateral).max()
        np.testing.assert_allclose(lateral, B_undropped, rtol=1e-9,
                                   atol=1e-9 * np.abs(B_undropped).max())
        assert _matched_relative_error(np.linalg.eigvals(lateral), np.linalg.eigvals(B)) < 0.01


@MODELS
@pytest.mark.parametrize("V0, T", [(200.0, 1.0), (1000.0, 4.0), (2500.0, 7.0)])
def test_steady_rolling_is_exact_equilibrium_with_load_N0(model, V0, T):
    full_model = model.full_model
    params = Parameters.paper().replace(V0=V0, T=T, a=0.0, F_x=0.0, f_r=0.0, M_b=0.0)
    p = params.vector(full_model.PARAM_NAMES)
    for t, theta in ((0.0, 0.0), (3.7, 2.5)):
        x = _steady(params, theta)
        rhs = _call(full_model.rhs, t, x, p, 8)
        expected = np.zeros(8)
        expected[STATE["theta"]] = x[STATE["theta_dot"]]
        # eta'' balances spring, weight and N0 cos(nu) ~ 1e4 in/s^2 each.
        np.testing.assert_allclose(rhs, expected, rtol=0, atol=1e-12 * 1e4)
        out = dict(zip(full_model.OUTPUT_NAMES,
                       _call(full_model.outputs, t, x, p, len(full_model.OUTPUT_NAMES))))
        assert out["N"] == pytest.approx(params.N0, rel=1e-13)
        assert out["delta"] == pytest.approx(params.N0 / params.K_T, rel=1e-13)
        assert out["F_t"] == 0 and out["M_t"] == 0 and out["gamma"] == 0


@MODELS
def test_mirror_symmetry_maps_solutions_to_solutions(model):
    """rhs(t, P x; -beta) = P rhs(t, x; beta), likewise the Jacobian
    (P J P) and the outputs (N, delta, road even; F_t, M_t, gamma odd)."""
    full_model = model.full_model
    for t, x, p in _cases(200, full_model):
        q = p.copy()
        q[full_model.PARAM_NAMES.index("beta")] *= -1
        xm = MIRROR * x
        rhs = _call(full_model.rhs, t, x, p, 8)
        scale = np.abs(rhs).max()
        np.testing.assert_allclose(_call(full_model.rhs, t, xm, q, 8), MIRROR * rhs,
                                   rtol=1e-12, atol=1e-12 * scale)
        J = _call(full_model.jacobian, t, x, p, (8, 8))
        np.testing.assert_allclose(_call(full_model.jacobian, t, xm, q, (8, 8)),
                                   MIRROR[:, None] * J * MIRROR[None, :],
                                   rtol=1e-12, atol=1e-12 * np.abs(J).max())
        n_out = len(full_model.OUTPUT_NAMES)
        parity = np.array([OUTPUT_PARITY[n] for n in full_model.OUTPUT_NAMES], dtype=float)
        out = _call(full_model.outputs, t, x, p, n_out)
        np.testing.assert_allclose(_call(full_model.outputs, t, xm, q, n_out), parity * out,
                                   rtol=1e-12, atol=1e-12 * np.abs(out).max())


def test_generated_runs_without_sympy():
    script = textwrap.dedent("""
        import sys
        sys.modules["sympy"] = None          # any import of sympy now fails
        import numpy as np
        from wheelshimmy import Parameters
        from wheelshimmy.generated import full_model, reduced_model
        P = Parameters.paper()
        p = P.vector(full_model.PARAM_NAMES)
        x = np.array([0.01, 0.0, 0.02, P.eta0, 0.0, 0.0, 0.0, -P.V0 / P.R_e])
        for f, shape in ((full_model.rhs, 8), (full_model.forcing, 8),
                         (full_model.mass_matrix, (8, 8)), (full_model.jacobian, (8, 8)),
                         (full_model.outputs, len(full_model.OUTPUT_NAMES))):
            out = np.full(shape, np.nan)
            f(0.0, x, p, out)
            assert np.isfinite(out).all(), f
        q = P.vector(reduced_model.PARAM_NAMES)
        for f in (reduced_model.matrix, reduced_model.matrix_undropped):
            out = np.full((4, 4), np.nan)
            f(P.V0, P.T, P.N0, q, out)
            assert np.isfinite(out).all()
        out = np.full((4, 2), np.nan)
        reduced_model.wobble_forcing(P.V0, P.T, P.N0, q, out)
        out = np.full(len(reduced_model.TIRE_CONSTANT_NAMES), np.nan)
        reduced_model.tire_constants(P.V0, P.N0, q, out)
        assert np.isfinite(out).all()
        assert sys.modules["sympy"] is None
        print("ok")
    """)
    done = subprocess.run([sys.executable, "-c", script], capture_output=True, text=True,
                          timeout=300)
    assert done.returncode == 0, done.stderr
    assert done.stdout.strip() == "ok"
