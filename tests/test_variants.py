"""Model variants (issue 12): the registry, the paper variant against the
kernels generated before the variants existed, the steering stiffness K_psi,
and the unilateral contact.

* The paper variant gives the numbers of the pre-variant kernels (commit
  eb4dfc1, arrays in tests/data/paper_kernels_pre_variants.npz, computed
  with that code before the derivation changed) to round-off, with K_psi = 0.
* K_psi enters [B] of Eq. 24 as -K_psi / I_psi in the psi'' row and nowhere
  else, with I_psi the steering inertia read off the full model's mass
  matrix; the full model linearised about steady rolling with K_psi > 0 has
  the eigenvalues of [B]; a fork held at a steer angle psi feels
  -K_psi psi more steering torque.
* Unilateral contact: in contact at and above N_min its kernels are the
  paper's; at light load (0 < N < N_min) they are the paper's kernels
  with the tire of Eq. 22 at N_min, its stiffnesses scaled by s = N / N_min
  (a parameter vector built per state: an independent route), but for the
  patch rate, which is checked against Eq. 11 carrying the faded force;
  airborne, N = F_t = M_t = 0, the fork and wheel move as the paper's model
  with the road loads switched off (K_T = K1 = C_L = mu1 = F_x = 0 in its
  parameter vector), and the tire states follow the documented relaxation
  law with Eq. 22 at N_min, the limit N -> 0 of the light-load law.
"""
import subprocess
import sys
import textwrap
import tomllib
from pathlib import Path
from types import SimpleNamespace

import numpy as np
from scipy import integrate, optimize
import pytest

from wheelshimmy import Parameters, models
from wheelshimmy.generated import full_model, reduced_model

ROOT = Path(__file__).resolve().parents[1]
REFERENCE = Path(__file__).parent / "data" / "paper_kernels_pre_variants.npz"
RNG = np.random.default_rng(20261215)
PAPER = models.get("paper")
UNILATERAL = models.get("unilateral")
STATE = {name: i for i, name in enumerate(full_model.STATE_NAMES)}
LATERAL = [STATE[n] for n in ("Delta", "psi_t", "psi", "psi_dot")]


def _call(function, t, x, p, shape):
    out = np.full(shape, np.nan)
    function(t, x, p, out)
    return out


def _central_differences(module, t, x, p):
    """d(rhs)/dx of ``module`` at (t, x) by central differences (step 1e-6 max(1, |x_j|))."""
    fd = np.empty((8, 8))
    for j in range(8):
        h = 1e-6 * max(1.0, abs(x[j]))
        up, down = x.copy(), x.copy()
        up[j] += h
        down[j] -= h
        fd[:, j] = (_call(module.rhs, t, up, p, 8) - _call(module.rhs, t, down, p, 8)) / (2 * h)
    return fd


# -- the registry ---------------------------------------------------------------------
def test_registry_lists_every_generated_variant():
    assert models.names()[0] == models.DEFAULT == "paper"
    assert [m.name for m in models.list()] == list(models.names())
    for model in models.list():
        for module in (model.full_model, model.reduced_model, model.loads):
            assert module.VARIANT == model.name
            assert dict(module.OPTIONS) == dict(model.options)
        assert model.describe().startswith(f"{model.name}: ")
        assert all(f"{k} = {v}" in model.describe() for k, v in model.options.items())
    assert dict(UNILATERAL.options) == {"contact": "unilateral", "lateral_force": "linear",
                                       "spin": "free"}
    assert UNILATERAL.event_names == ("delta", "load") and PAPER.event_names == ()
    assert UNILATERAL.full_model.PHASE_NAMES == ("contact", "light", "airborne")
    assert PAPER.full_model.PHASE_NAMES == ()


def test_default_import_is_the_paper_variant():
    assert full_model is PAPER.full_model and reduced_model is PAPER.reduced_model
    assert models.get() is PAPER


def test_unknown_model_is_refused_in_one_line():
    with pytest.raises(models.UnknownModelError, match=r"^model 'soft' is not a registered "
                                                       r"variant: one of paper, unilateral, friction, rolling"):
        models.get("soft")


def test_pyproject_packages_every_generated_variant():
    config = tomllib.loads((ROOT / "pyproject.toml").read_text(encoding="utf-8"))
    packages = config["tool"]["setuptools"]["packages"]
    assert {f"wheelshimmy.generated.{name}" for name in models.names()} <= set(packages)


def test_registry_and_every_variant_run_without_sympy():
    script = textwrap.dedent("""
        import sys
        sys.modules["sympy"] = None
        import numpy as np
        from wheelshimmy import Parameters, models
        P = Parameters.paper()
        for model in models.list():
            fm = model.full_model
            out = np.full(8, np.nan)
            fm.rhs(0.0, np.array([0, 0, 0, P.eta0, 0, 0, 0, -P.V0 / P.R_e]),
                   P.vector(fm.PARAM_NAMES), out)
            assert np.isfinite(out).all(), model.name
        print("ok")
    """)
    done = subprocess.run([sys.executable, "-c", script], capture_output=True, text=True,
                          timeout=300)
    assert done.returncode == 0, done.stderr
    assert done.stdout.strip() == "ok"


# -- the paper variant is the pre-variant model ----------------------------------------------
def test_paper_variant_reproduces_the_pre_variant_kernels():
    ref = np.load(REFERENCE)
    names = list(ref["param_names"])
    assert "K_psi" not in names

    def vector(row, module):
        values = dict(zip(names, row), K_psi=0.0)
        return np.array([values[n] for n in module.PARAM_NAMES])

    fm, rm, lm = PAPER.full_model, PAPER.reduced_model, PAPER.loads
    for i, (t, x, row) in enumerate(zip(ref["t"], ref["x"], ref["params"])):
        p = vector(row, fm)
        for name, shape in (("rhs", 8), ("jacobian", (8, 8)), ("mass_matrix", (8, 8)),
                            ("forcing", 8), ("outputs", 6)):
            new = _call(getattr(fm, name), t, x, p, shape)
            np.testing.assert_allclose(new, ref[name][i], rtol=1e-12,
                                       atol=1e-13 * np.abs(ref[name][i]).max(), err_msg=name)
        q = vector(row, rm)
        V0, T, N = row[names.index("V0")], row[names.index("T")], ref["N"][i]
        for name, shape in (("matrix", (4, 4)), ("matrix_undropped", (4, 4)),
                            ("wobble_forcing", (4, 2))):
            out = np.full(shape, np.nan)
            getattr(rm, name)(V0, T, N, q, out)
            np.testing.assert_allclose(out, ref[name][i], rtol=1e-12,
                                       atol=1e-13 * np.abs(ref[name][i]).max(), err_msg=name)
        out = np.full(6, np.nan)
        rm.tire_constants(V0, N, q, out)
        np.testing.assert_allclose(out, ref["tire_constants"][i], rtol=1e-13)
        l_ = vector(row, lm)
        out = np.full((3, 2), np.nan)
        lm.harmonics(V0, l_, out)
        np.testing.assert_allclose(out, ref["harmonics"][i], rtol=1e-12,
                                   atol=1e-13 * np.abs(ref["harmonics"][i]).max())
        out = np.full(3, np.nan)
        lm.frequencies(V0, l_, out)
        np.testing.assert_allclose(out, ref["frequencies"][i], rtol=1e-14)


# -- K_psi ----------------------------------------------------------------------------
def _steady(params, theta=0.0):
    return np.array([0, 0, 0, params.eta0, theta, 0, 0, -params.V0 / params.R_e])


def _B(function, params, N=None, module=reduced_model):
    out = np.empty((4, 4))
    function(params.V0, params.T, params.N0 if N is None else N,
             params.vector(module.PARAM_NAMES), out)
    return out


def _steering_inertia(params):
    """I_psi of Eq. 12: the revolution mean of the psi entry of the full
    model's mass matrix at steady rolling (psi = beta = 0)."""
    p = params.vector(full_model.PARAM_NAMES)
    entries = [_call(full_model.mass_matrix, 0.0, _steady(params, th), p, (8, 8))[5, 5]
               for th in np.linspace(0, 2 * np.pi, 8, endpoint=False)]
    return np.mean(entries)


@pytest.mark.parametrize("V0, T", [(300.0, 2.0), (1000.0, 4.0), (2500.0, 6.0)])
def test_K_psi_enters_B_as_minus_K_psi_over_I_psi(V0, T):
    base = Parameters.paper().replace(V0=V0, T=T)
    stiff = base.replace(K_psi=2.0e5)
    for N in (2500.0, 3100.0, 3700.0):
        change = _B(reduced_model.matrix, stiff, N) - _B(reduced_model.matrix, base, N)
        expected = np.zeros((4, 4))
        expected[3, 2] = -stiff.K_psi / _steering_inertia(base)
        np.testing.assert_allclose(change, expected, rtol=1e-12, atol=1e-9)


@pytest.mark.parametrize("K_psi", [5.0e4, 4.0e5])
@pytest.mark.parametrize("V0, T", [(300.0, 2.0), (1000.0, 4.0), (2500.0, 6.0)])
def test_linear_stability_with_K_psi_matches_the_full_model(K_psi, V0, T):
    """The full model's Jacobian about steady rolling (lateral block) is
    [B] before the dropped terms, and its eigenvalues those of [B] to 1 %."""
    params = Parameters.paper().replace(V0=V0, T=T, K_psi=K_psi)
    p = params.vector(full_model.PARAM_NAMES)
    B = _B(reduced_model.matrix, params)
    J = _call(full_model.jacobian, 0.0, _steady(params, 1.3), p, (8, 8))[np.ix_(LATERAL, LATERAL)]
    np.testing.assert_allclose(J, _B(reduced_model.matrix_undropped, params), rtol=1e-9,
                               atol=1e-9 * np.abs(J).max())
    ours, theirs = np.sort_complex(np.linalg.eigvals(J)), np.sort_complex(np.linalg.eigvals(B))
    assert np.all(np.abs(ours - theirs) <= 0.01 * np.abs(theirs))


def test_K_psi_is_a_restoring_steering_torque():
    """A fork held at psi (at rest, no tire deflection): the K_psi part of the
    psi'' row times the steering inertia is -K_psi psi."""
    base = Parameters.paper().replace(V0=500.0, C_D=20.0)
    stiff = base.replace(K_psi=3.0e4)
    for psi in (-0.2, 0.05, 0.3):
        x = _steady(base, 0.7)
        x[STATE["psi"]] = psi
        x[STATE["psi_dot"]] = 1.5
        f0 = _call(full_model.forcing, 0.0, x, base.vector(full_model.PARAM_NAMES), 8)
        f1 = _call(full_model.forcing, 0.0, x, stiff.vector(full_model.PARAM_NAMES), 8)
        np.testing.assert_allclose(f1 - f0, [0, 0, 0, 0, 0, -stiff.K_psi * psi, 0, 0],
                                   rtol=1e-12, atol=1e-9)


# -- unilateral contact --------------------------------------------------------------
def _random_params():
    return Parameters.paper().replace(
        beta=RNG.uniform(-0.05, 0.05), e1=RNG.uniform(-0.2, 0.2), e2=RNG.uniform(-0.2, 0.2),
        e3=RNG.uniform(-0.2, 0.2), delta_p=RNG.uniform(-0.5, 0.5), lam=RNG.uniform(200, 2000),
        a=RNG.uniform(-100, 100), F_x=RNG.uniform(-500, 500), e=RNG.uniform(-1, 1),
        C_D=RNG.uniform(0, 50), K_psi=RNG.uniform(0, 1e5))


def _states(lift, count):
    """(t, x, params) with the suspension extended by ``lift`` (in) from static."""
    for _ in range(count):
        params = _random_params()
        x = np.array([RNG.uniform(-0.5, 0.5), RNG.uniform(-0.1, 0.1), RNG.uniform(-0.5, 0.5),
                      params.eta0 + RNG.uniform(*lift), RNG.uniform(0, 2 * np.pi),
                      RNG.normal() * 10, RNG.normal() * 20,
                      -params.V0 / params.R_e * RNG.uniform(0.8, 1.2)])
        yield RNG.uniform(0, 5), x, params


def _outputs(module, t, x, p):
    return dict(zip(module.OUTPUT_NAMES, _call(module.outputs, t, x, p, len(module.OUTPUT_NAMES))))


def test_unilateral_in_contact_is_the_paper_model():
    """At and above N_min (default 2800 lb) the paper's kernels; N_c = N."""
    uni, pap = UNILATERAL.full_model, PAPER.full_model
    assert set(pap.PARAM_NAMES) | {"N_min"} == set(uni.PARAM_NAMES)
    n_pap = len(pap.OUTPUT_NAMES)
    assert uni.OUTPUT_NAMES == (*pap.OUTPUT_NAMES, "N_c")
    checked = 0
    for t, x, params in _states((-1.0, 1.0), 300):
        pu, pp = params.vector(uni.PARAM_NAMES), params.vector(pap.PARAM_NAMES)
        delta = _call(uni.event, t, x, pu, 2)[0]
        assert delta == pytest.approx(_outputs(pap, t, x, pp)["delta"], rel=1e-13)
        if params.K_T * delta < params.N_min:
            continue
        checked += 1
        for name, shape in (("rhs", 8), ("jacobian", (8, 8)), ("forcing", 8),
                            ("mass_matrix", (8, 8)), ("outputs", n_pap)):
            ours, theirs = _call(getattr(uni, name), t, x, pu, shape), \
                _call(getattr(pap, name), t, x, pp, shape)
            if name == "outputs":
                ours = _call(uni.outputs, t, x, pu, n_pap + 1)
                assert ours[-1] == ours[0]                           # N_c = N
                ours = ours[:n_pap]
            np.testing.assert_allclose(ours, theirs, rtol=1e-13,
                                       atol=1e-13 * np.abs(theirs).max(), err_msg=name)
    assert checked > 150


def _light_load_paper_vector(params, pap, N, V):
    """The paper model's parameter vector whose tire, at any load, is the
    light-load tire: Eq. 22 at N_min, K1, C_L, mu1 scaled by s = N / N_min
    (so F_t = s F_c, M_t = s mu1 psi_t); C, C1, C2 those at N_min (so psi_t'
    is Eq. 7 with the faded force); F_x scaled by s."""
    tc = params.tire_constants(params.N_min, V)
    s = N / params.N_min
    light = params.replace(
        C_f=tc.C, C_v=0.0, C1f=tc.C1, C1v=0.0, C1fv=0.0, C1vv=0.0, C2f=tc.C2, C2v=0.0,
        mu1f=s * tc.mu1, mu1v=0.0, K1f=s * tc.K1, K1v=0.0, CLf=s * tc.C_L, CLv=0.0,
        F_x=s * params.F_x)
    return light.vector(pap.PARAM_NAMES)


def test_unilateral_light_load_is_the_tire_at_N_min_faded():
    """0 < N < N_min: the paper's kernels with the light-load tire (an
    independent route: the paper's generated code, a parameter vector per
    state) give the mechanics (rows 2..7), psi_t' and the loads; the patch
    rate is Eq. 11 carrying the faded force, K1 Delta + C_L Delta' = F_t."""
    uni, pap = UNILATERAL.full_model, PAPER.full_model
    checked = 0
    for t, x, params in _states((0.5, 2.2), 200):
        pu = params.vector(uni.PARAM_NAMES)
        out = _outputs(uni, t, x, pu)
        if not 0.0 < out["N"] < params.N_min:
            continue
        checked += 1
        V = params.V0 + params.a * t
        assert out["N_c"] == params.N_min
        pp = _light_load_paper_vector(params, pap, out["N"], V)
        rhs, theirs = _call(uni.rhs, t, x, pu, 8), _call(pap.rhs, t, x, pp, 8)
        np.testing.assert_allclose(rhs[1:], theirs[1:], rtol=1e-11,
                                   atol=1e-12 * np.abs(theirs[1:]).max())
        loads = _outputs(pap, t, x, pp)
        for name in ("N", "F_t", "M_t"):
            assert out[name] == pytest.approx(loads[name], rel=1e-11, abs=1e-9)
        tc = params.tire_constants(params.N_min, V)
        assert tc.K1 * x[0] + tc.C_L * rhs[0] == pytest.approx(out["F_t"], rel=1e-9, abs=1e-9)
    assert checked > 50


def test_unilateral_law_is_continuous_at_N_min_and_at_lift_off():
    """rhs and the loads on either side of N = N_min and of delta = 0 (the
    suspension moved by 1e-9 in around the state where they are reached)."""
    uni = UNILATERAL.full_model
    eta = STATE["eta"]
    for t, x, params in _states((0.0, 0.0), 20):
        p = params.vector(uni.PARAM_NAMES)
        for load in (params.N_min, 0.0):
            def gap(z):
                y = x.copy()
                y[eta] = z
                return _outputs(uni, t, y, p)["delta"] * params.K_T - load
            z = optimize.brentq(gap, params.eta0 - 2.0, params.eta0 + 6.0, xtol=1e-13)
            sides = []
            for dz in (-1e-9, 1e-9):
                y = x.copy()
                y[eta] = z + dz
                out = _outputs(uni, t, y, p)
                sides.append(np.r_[_call(uni.rhs, t, y, p, 8), out["F_t"], out["M_t"]])
            scale = np.abs(sides[0]).max()
            assert np.abs(sides[0] - sides[1]).max() <= 1e-6 * scale


def test_unilateral_airborne_has_no_road_loads():
    uni, pap = UNILATERAL.full_model, PAPER.full_model
    off = [pap.PARAM_NAMES.index(n) for n in ("K_T", "K1f", "K1v", "CLf", "CLv", "mu1f", "mu1v",
                                              "F_x")]
    for t, x, params in _states((3.5, 6.0), 200):
        pu = params.vector(uni.PARAM_NAMES)
        out = _outputs(uni, t, x, pu)
        assert out["delta"] < 0
        assert out["N"] == 0 and out["F_t"] == 0 and out["M_t"] == 0
        # the paper's model with every road load switched off
        pp = params.vector(pap.PARAM_NAMES)
        pp[off] = 0.0
        rhs = _call(uni.rhs, t, x, pu, 8)
        theirs = _call(pap.rhs, t, x, pp, 8)
        np.testing.assert_allclose(rhs[2:], theirs[2:], rtol=1e-11,
                                   atol=1e-12 * np.abs(theirs[2:]).max())
        # airborne tire law: Eq. 11 and Eq. 7 with F_t = 0, Eq. 22 at N_min
        assert out["N_c"] == params.N_min
        tc = params.tire_constants(params.N_min, params.V0 + params.a * t)
        assert rhs[0] == pytest.approx(-tc.K1 / tc.C_L * x[0], rel=1e-12)
        assert rhs[1] == pytest.approx((tc.C2 * out["gamma"] - x[1]) / tc.C1, rel=1e-12)


def test_unilateral_normal_load_is_never_negative():
    uni = UNILATERAL.full_model
    for t, x, params in _states((-2.0, 6.0), 300):
        pu = params.vector(uni.PARAM_NAMES)
        out = _outputs(uni, t, x, pu)
        assert out["N"] == pytest.approx(params.K_T * max(out["delta"], 0.0), rel=1e-13)


@pytest.mark.parametrize("lift", [(-1.0, 1.0), (3.5, 6.0)])
def test_unilateral_jacobian_matches_central_differences(lift):
    uni = UNILATERAL.full_model
    for t, x, params in _states(lift, 30):
        p = params.vector(uni.PARAM_NAMES)
        delta = _call(uni.event, t, x, p, 2)[0]
        if abs(delta) < 1e-3 or abs(params.K_T * delta - params.N_min) < 1.0:
            continue                                   # too close to a switch
        J = _call(uni.jacobian, t, x, p, (8, 8))
        fd = _central_differences(uni, t, x, p)
        scale = np.abs(J).max(axis=1, keepdims=True)
        assert np.all(np.abs(J - fd) <= 1e-6 * scale + 1e-9)


def _phase_by_load(params, delta):
    """The phase of the unilateral contact at the tire deflection ``delta``
    (in), from its definition: N = K_T delta > N_min in contact, 0 < N <=
    N_min light load, delta <= 0 airborne."""
    N = params.K_T * delta
    return "contact" if N > params.N_min else "light" if delta > 0 else "airborne"


def test_unilateral_phase_kernels_are_the_state_dispatched_ones_in_their_phase():
    """Each phase's kernels (what the integrator calls) are, in that phase,
    the ``rhs``, ``jacobian`` and ``forcing`` every other analysis calls,
    which pick the phase from the state; and the event functions are delta
    and K_T delta - N_min."""
    uni = UNILATERAL.full_model
    names = uni.PHASE_NAMES
    assert uni.EVENT_KINDS == (("lift-off", "touchdown"), ("light load", "full load"))
    seen = set()
    for t, x, params in _states((-1.0, 6.0), 400):
        p = params.vector(uni.PARAM_NAMES)
        delta, load = _call(uni.event, t, x, p, 2)
        assert delta == pytest.approx(_outputs(uni, t, x, p)["delta"], rel=1e-13)
        assert load == pytest.approx(params.K_T * delta - params.N_min, rel=1e-12,
                                     abs=1e-9 * params.N_min)
        phase = _phase_by_load(params, delta)
        seen.add(phase)
        assert names[uni.phase(t, x, p)] == phase
        for kernel, shape in (("rhs", 8), ("jacobian", (8, 8)), ("forcing", 8)):
            ours = _call(getattr(uni, f"{kernel}_{phase}"), t, x, p, shape)
            assert np.array_equal(ours, _call(getattr(uni, kernel), t, x, p, shape)), kernel
            others = [_call(getattr(uni, f"{kernel}_{k}"), t, x, p, shape) for k in names
                      if k != phase]
            assert all(not np.array_equal(ours, other) for other in others), kernel
    assert seen == set(names)


def test_unilateral_phase_jacobians_match_central_differences_of_their_rhs():
    """Each phase's analytic Jacobian is the derivative of its own rhs, in its
    phase and beyond its boundaries (where the integrator's trial stages of
    a step across a phase event evaluate it): the phase kernels are smooth,
    with no switch.  The contact law is checked down to 2500 lb, where
    Eq. 22 still has C1 > 0 (it vanishes at 2187 lb at 2000 in/s).  States
    are drawn until every phase has been checked in and beyond its range."""
    uni = UNILATERAL.full_model
    checked = dict.fromkeys(uni.PHASE_NAMES, 0)
    across = dict.fromkeys(uni.PHASE_NAMES, 0)
    for t, x, params in _states((-1.0, 6.0), 600):
        if min(checked.values()) > 30 and min(across.values()) > 10:
            break
        p = params.vector(uni.PARAM_NAMES)
        delta = _call(uni.event, t, x, p, 2)[0]
        for phase in uni.PHASE_NAMES:
            if phase == "contact" and params.K_T * delta < 2500.0:
                continue
            module = SimpleNamespace(rhs=getattr(uni, f"rhs_{phase}"))
            J = _call(getattr(uni, f"jacobian_{phase}"), t, x, p, (8, 8))
            fd = _central_differences(module, t, x, p)
            scale = np.abs(J).max(axis=1, keepdims=True)
            assert np.all(np.abs(J - fd) <= 1e-6 * scale + 1e-9), phase
            checked[phase] += 1
            across[phase] += _phase_by_load(params, delta) != phase
    assert min(checked.values()) > 30 and min(across.values()) > 10


# -- rolling wheel ------------------------------------------------------------------
ROLLING = models.get("rolling")


def _rolling_equilibrium(params, theta=0.7):
    """Steady rolling of the rolling variant: upright, perfect wheel, flat
    road, constant speed; eta and theta' from eta'' = theta'' = 0."""
    fm = ROLLING.full_model
    p = params.vector(fm.PARAM_NAMES)

    def residual(z):
        x = np.array([0, 0, 0, z[0], theta, 0, 0, z[1]])
        rhs = _call(fm.rhs, 0.0, x, p, 8)
        return [rhs[STATE["eta_dot"]] / 1e3, rhs[STATE["theta_dot"]] / 1e3]

    solution = optimize.root(residual, [params.eta0, -params.V0 / params.R_e], tol=1e-13)
    assert np.abs(solution.fun).max() < 1e-11, solution.message      # eta'', theta'' < 1e-8
    return np.array([0, 0, 0, solution.x[0], theta, 0, 0, solution.x[1]])


@pytest.mark.parametrize("f_r, M_b", [(0.0, 0.0), (0.02, 0.0), (0.02, 1.0e4), (0.0, -5.0e3)])
def test_rolling_wheel_spins_at_the_ground_speed(f_r, M_b):
    """The spin balance: the slip force holds the rolling-resistance torque
    f_r rho N and the brake torque, rho F_x = -f_r rho N - M_b (rho = R0 -
    delta); the spin is the one whose slip ratio kappa = 1 + theta' R_e/V0
    gives F_x = -C_kappa kappa; without f_r and M_b it is -V0/R_e (Eq. 23)."""
    params = Parameters.paper().replace(f_r=f_r, M_b=M_b)
    fm = ROLLING.full_model
    x = _rolling_equilibrium(params)
    out = _outputs(fm, 0.0, x, params.vector(fm.PARAM_NAMES))
    rho = params.R0 - out["delta"]
    assert out["F_x"] == pytest.approx(-f_r * out["N"] - M_b / rho, rel=1e-9, abs=1e-9)
    theta_dot = x[STATE["theta_dot"]]
    assert out["kappa"] == pytest.approx(1 + theta_dot * params.R_e / params.V0, rel=1e-9, abs=1e-12)
    assert out["F_x"] == pytest.approx(-params.C_kappa * out["kappa"], rel=1e-12, abs=1e-12)
    if f_r == 0 and M_b == 0:
        assert theta_dot == pytest.approx(-params.V0 / params.R_e, rel=1e-12)


def _lateral_jacobian(fm, x, params):
    J = _call(fm.jacobian, 0.0, x, params.vector(fm.PARAM_NAMES), (8, 8))
    return J[np.ix_(LATERAL, LATERAL)]


@pytest.mark.parametrize("M_b", [5.0e3, 2.0e4])
def test_brake_torque_steers_like_its_contact_force(M_b):
    """A brake torque is internal to fork and wheel: its only steering moment
    is that of the contact force F_x it calls up.  So without rolling
    resistance the rolling model braked by M_b, linearised about its steady
    braked rolling, is the paper's model with F_x prescribed at that force
    (-M_b / rho) and the same spin."""
    params = Parameters.paper().replace(f_r=0.0, M_b=M_b, T=3.0)
    x = _rolling_equilibrium(params)
    out = _outputs(ROLLING.full_model, 0.0, x, params.vector(ROLLING.full_model.PARAM_NAMES))
    paper = params.replace(F_x=out["F_x"])
    ours, theirs = _lateral_jacobian(ROLLING.full_model, x, params), \
        _lateral_jacobian(PAPER.full_model, x, paper)
    np.testing.assert_allclose(ours, theirs, rtol=1e-10, atol=1e-10 * np.abs(theirs).max())


def _E_r(B):
    return np.linalg.eigvals(B).real.max()


@pytest.mark.parametrize("V0, T", [(500.0, 2.0), (1000.0, 4.0), (2000.0, 6.0)])
def test_rolling_B_is_the_braking_study_with_the_force_of_the_torque(V0, T):
    """[B] of the rolling variant braked by M_b is the paper's [B] with
    F_x = -f_r N - M_b/r (r = R0 - N0/K_T) plus the steering moment of the
    rolling-resistance torque (the one term the rolling law adds; zero for
    f_r = 0).  The braking study's F_x = -M_b/R_e differs by the moment arm
    (R_e instead of the loaded radius r): the effect on E_r scales by r/R_e."""
    M_b = 1.0e4
    base = Parameters.paper().replace(V0=V0, T=T, f_r=0.0)
    r = base.R0 - base.N0 / base.K_T
    rolling = _B(ROLLING.reduced_model.matrix, base.replace(M_b=M_b), module=ROLLING.reduced_model)
    as_force = _B(PAPER.reduced_model.matrix, base.replace(F_x=-M_b / r))
    np.testing.assert_allclose(rolling, as_force, rtol=1e-12, atol=1e-12 * np.abs(as_force).max())
    E0 = _E_r(_B(PAPER.reduced_model.matrix, base))
    effect_study = _E_r(_B(PAPER.reduced_model.matrix, base.replace(F_x=-M_b / base.R_e))) - E0
    effect_torque = _E_r(rolling) - E0
    assert effect_torque == pytest.approx(effect_study * base.R_e / r, rel=0.02)
    # With rolling resistance the torque f_r N r n adds a steering moment: the
    # axle direction n turns with psi by cos(nu) psi in the horizontal plane,
    # and the steering axis has the component -sin(nu) along the travel:
    # -f_r N r sin(nu) cos(nu) psi, a restoring stiffness, in B43 only.
    f_r = 0.02
    resisted = _B(ROLLING.reduced_model.matrix, base.replace(M_b=M_b, f_r=f_r),
                  module=ROLLING.reduced_model)
    as_force = _B(PAPER.reduced_model.matrix, base.replace(F_x=-f_r * base.N0 - M_b / r))
    expected = np.zeros((4, 4))
    expected[3, 2] = -f_r * base.N0 * r * np.sin(base.nu) * np.cos(base.nu) / _steering_inertia(base)
    np.testing.assert_allclose(resisted - as_force, expected, rtol=1e-9,
                               atol=1e-12 * np.abs(as_force).max())


@pytest.mark.parametrize("M_b", [0.0, 1.0e4])
@pytest.mark.parametrize("V0, T", [(500.0, 2.0), (1000.0, 4.0), (2000.0, 6.0)])
def test_rolling_linearisation_reproduces_its_B(V0, T, M_b):
    """The rolling model (default rolling resistance f_r = 0.02; free and
    braked) linearised about its own steady rolling at its load N: the
    eigenvalues of its [B] (before the dropped terms) within 1 %, or within
    the steady slip kappa0 when braking makes that larger: [B] leaves out
    the spin shift -V0 kappa0 / R_e and keeps the geometry at N0 (kappa0 =
    0.25 % free, 3.9 % braked by M_b = 1e4 in lb)."""
    params = Parameters.paper().replace(V0=V0, T=T, f_r=0.02, M_b=M_b)
    x = _rolling_equilibrium(params)
    kappa0 = _outputs(ROLLING.full_model, 0.0, x,
                      params.vector(ROLLING.full_model.PARAM_NAMES))["kappa"]
    J = _lateral_jacobian(ROLLING.full_model, x, params)
    N = _outputs(ROLLING.full_model, 0.0, x, params.vector(ROLLING.full_model.PARAM_NAMES))["N"]
    B = _B(ROLLING.reduced_model.matrix_undropped, params, N=N, module=ROLLING.reduced_model)
    ours, theirs = np.sort_complex(np.linalg.eigvals(J)), np.sort_complex(np.linalg.eigvals(B))
    assert np.all(np.abs(ours - theirs) <= max(0.01, kappa0) * np.abs(theirs))


# -- friction-limited tire -----------------------------------------------------------
FRICTION = models.get("friction")


def _friction_cases(count, scale=1.0):
    """Random states near rolling, the lateral states scaled by ``scale``
    (large ones saturate the tire)."""
    for t, x, params in _states((-0.3, 0.3), count):
        x = x.copy()
        x[LATERAL] *= scale
        yield t, x, params


def _limits(params, N, t=0.0):
    tc = params.tire_constants(N, params.V0 + params.a * t)
    return params.mu * N, abs(params.mu * N * tc.mu1 * tc.C)


def test_friction_limits_the_cornering_force_and_aligning_torque():
    """|F_t| < mu N and |M_t| < mu N mu1 C at every state, and F_t is the
    paper's force F_lin (the paper's kernel at the same state) limited
    smoothly, mu N tanh(F_lin / (mu N))."""
    fr, pap = FRICTION.full_model, PAPER.full_model
    saturated = 0
    for scale in (1.0, 5.0, 30.0):
        for t, x, params in _friction_cases(100, scale):
            ours = _outputs(fr, t, x, params.vector(fr.PARAM_NAMES))
            theirs = _outputs(pap, t, x, params.vector(pap.PARAM_NAMES))
            F_max, M_max = _limits(params, ours["N"], t)
            assert abs(ours["F_t"]) <= F_max * (1 + 1e-14) and abs(ours["M_t"]) <= M_max * (1 + 1e-12)
            assert ours["F_t"] == pytest.approx(F_max * np.tanh(theirs["F_t"] / F_max), rel=1e-12)
            assert ours["M_t"] == pytest.approx(
                M_max * np.tanh(theirs["M_t"] / M_max), rel=1e-12, abs=1e-12 * M_max)
            saturated += abs(theirs["F_t"]) > 2 * F_max
    assert saturated > 50


def test_friction_patch_slides_so_the_tire_states_stay_bounded():
    """The carcass law holds with the limited force (K1 Delta + C_L Delta' =
    F_t), so a patch deflected beyond mu N / K1 moves back (Delta Delta' < 0),
    and psi_t relaxes to C F_t + C2 gamma, bounded (Eq. 7)."""
    fr = FRICTION.full_model
    outside = 0
    for t, x, params in _friction_cases(300, 20.0):
        p = params.vector(fr.PARAM_NAMES)
        out, rhs = _outputs(fr, t, x, p), _call(fr.rhs, t, x, p, 8)
        tc = params.tire_constants(out["N"], params.V0 + params.a * t)
        assert tc.K1 * x[0] + tc.C_L * rhs[0] == pytest.approx(out["F_t"], rel=1e-9,
                                                              abs=1e-9 * abs(tc.K1 * x[0]))
        if abs(tc.K1 * x[0]) > params.mu * out["N"]:
            outside += 1
            assert x[0] * rhs[0] < 0
        target = tc.C * out["F_t"] + tc.C2 * out["gamma"]
        assert (x[1] - target) * rhs[1] * tc.C1 <= 0
    assert outside > 100


def test_friction_reduces_to_the_paper_at_small_force():
    """Where the paper's |F_t| <= 1e-3 mu N and |M_t| <= 1e-3 mu N mu1 C, the
    friction-limited kernels are the paper's to 1e-6 relative."""
    fr, pap = FRICTION.full_model, PAPER.full_model
    checked = 0
    for t, x, params in _friction_cases(200):
        params = params.replace(beta=0.0)        # no lateral forcing at zero lateral state
        pf, pp = params.vector(fr.PARAM_NAMES), params.vector(pap.PARAM_NAMES)
        theirs = _outputs(pap, t, x, pp)
        F_max, M_max = _limits(params, theirs["N"], t)
        for _ in range(2):          # the forces are linear in the lateral states to first order
            shrink = 0.9e-3 / max(abs(theirs["F_t"]) / F_max, abs(theirs["M_t"]) / M_max)
            x[LATERAL] *= min(1.0, shrink)
            theirs = _outputs(pap, t, x, pp)
        theirs = _outputs(pap, t, x, pp)
        ours = _outputs(fr, t, x, pf)
        assert abs(theirs["F_t"]) <= 1e-3 * F_max and abs(theirs["M_t"]) <= 1e-3 * M_max
        for name in ("F_t", "M_t"):
            assert ours[name] == pytest.approx(theirs[name], rel=1e-6, abs=1e-300)
        rhs_f, rhs_p = _call(fr.rhs, t, x, pf, 8), _call(pap.rhs, t, x, pp, 8)
        tc = params.tire_constants(theirs["N"], params.V0 + params.a * t)
        # Delta' to 1e-6 of the force rate scale |F_t| / C_L, the others of their own size
        assert abs(rhs_f[0] - rhs_p[0]) <= 1e-6 * abs(theirs["F_t"]) / tc.C_L
        np.testing.assert_allclose(rhs_f[1:], rhs_p[1:], rtol=1e-6,
                                   atol=1e-6 * np.abs(rhs_p[1:]).max())
        checked += 1
    assert checked == 200


@pytest.mark.parametrize("scale", [1.0, 8.0])
def test_friction_jacobian_matches_central_differences(scale):
    """The law is smooth (C^inf while N > 0): the analytic Jacobian is the
    derivative of rhs, in the linear and in the sliding range."""
    fr = FRICTION.full_model
    for t, x, params in _friction_cases(25, scale):
        p = params.vector(fr.PARAM_NAMES)
        J = _call(fr.jacobian, t, x, p, (8, 8))
        fd = _central_differences(fr, t, x, p)
        scale_ = np.abs(J).max(axis=1, keepdims=True)
        assert np.all(np.abs(J - fd) <= 1e-6 * scale_ + 1e-9)


def test_unilateral_with_the_papers_tire_runs_through_lift_off_and_touchdown():
    """Large road waves (delta_p = 5 in, lam = 200 in, V0 = 2000 in/s) on the
    paper's tire, integrated with SciPy's Radau (an integrator independent of
    ours) and the generated rhs, jacobian and event kernels: the unilateral
    model follows the paper's to 1e-9 until the paper's N(t) first falls to
    N_min (where the paper's run would go on to C1 = 0 at 2187 lb), lifts off
    later (its event delta = 0), flies with N = F_t = M_t = 0 and touches
    down again (upward zero of delta)."""
    params = Parameters.paper().replace(delta_p=5.0, lam=200.0, V0=2000.0, model="unilateral")
    x0 = np.array([0, 0, 0.01, params.eta0, 0, 0, 0, -params.V0 / params.R_e])

    def kernels(fm):
        p = params.vector(fm.PARAM_NAMES)
        return (lambda t, x: _call(fm.rhs, t, x, p, 8),
                lambda t, x: _call(fm.jacobian, t, x, p, (8, 8)),
                lambda t, x: _outputs(fm, t, x, p))

    def event(function, direction):
        function.terminal, function.direction = True, direction
        return function

    rhs, jac, outputs = kernels(PAPER.full_model)
    paper = integrate.solve_ivp(rhs, (0, 0.1), x0, method="Radau", jac=jac, rtol=1e-11,
                                atol=1e-12, dense_output=True,
                                events=event(lambda t, x: outputs(t, x)["N"] - params.N_min, -1))
    uni = UNILATERAL.full_model
    p = params.vector(uni.PARAM_NAMES)
    rhs, jac, outputs = kernels(uni)
    delta = lambda t, x: _call(uni.event, t, x, p, 2)[0]  # noqa: E731
    ground = integrate.solve_ivp(rhs, (0, 0.1), x0, method="Radau", jac=jac, rtol=1e-11,
                                 atol=1e-12, dense_output=True, events=event(delta, -1))
    assert paper.status == ground.status == 1                   # both stopped at their event
    light, lift_off = paper.t_events[0][0], ground.t_events[0][0]
    assert light < lift_off
    ts = np.linspace(0, light, 100)
    assert np.abs(ground.sol(ts) - paper.sol(ts)).max() <= 1e-9 * np.abs(paper.sol(ts)).max()
    for t in np.linspace(light, lift_off, 20)[1:-1]:             # the light-load range
        assert 0 < outputs(t, ground.sol(t))["N"] < params.N_min
    flight = integrate.solve_ivp(rhs, (lift_off, 0.1), ground.y[:, -1], method="Radau", jac=jac,
                                 rtol=1e-10, atol=1e-12, events=event(delta, 1),
                                 first_step=1e-6)
    assert flight.status == 1                                   # touched down again
    for t, x in zip(flight.t[1:-1], flight.y.T[1:-1]):
        out = outputs(t, x)
        assert out["delta"] < 0 and out["N"] == out["F_t"] == out["M_t"] == 0


@pytest.mark.parametrize("V_start, V_end, a", [(100.0, 900.0, 200.0), (2200.0, 1000.0, -200.0)])
def test_rolling_spin_follows_the_ground_speed_on_the_acceleration_paths(V_start, V_end, a):
    """Take-off and landing paths of ref. [15] (+-200 in/s^2), integrated
    with SciPy's Radau and the generated kernels, without any calibrated
    F_x: after 0.1 s the spin stays within 0.5 % of V/R_e (the slip that
    drives the wheel's spin acceleration and holds the rolling resistance is
    I_ZZw a / (R_e rho C_kappa) + f_r N / C_kappa ~ 3e-3)."""
    params = Parameters.paper().replace(V0=V_start, a=a)
    fm = ROLLING.full_model
    p = params.vector(fm.PARAM_NAMES)
    x0 = np.array([0, 0, 0, params.eta0, 0, 0, 0, -V_start / params.R_e])
    run = integrate.solve_ivp(lambda t, x: _call(fm.rhs, t, x, p, 8), (0, (V_end - V_start) / a),
                              x0, method="Radau", jac=lambda t, x: _call(fm.jacobian, t, x, p, (8, 8)),
                              rtol=1e-8, atol=1e-10)
    assert run.status == 0
    later = run.t > 0.1
    spin = -run.y[STATE["theta_dot"], later] * params.R_e / (V_start + a * run.t[later])
    assert np.abs(spin - 1).max() < 5e-3


def test_friction_limited_shimmy_stays_bounded():
    """V0 = 1000 in/s, T = 4 in, where Eq. 24 is unstable (E_r = +5.5 1/s:
    a factor 15 per 0.5 s), integrated with SciPy's Radau and the generated
    kernels: the cornering force saturates at mu N, the patch slides and the
    shimmy settles into a bounded oscillation (amplitude about 0.7 rad, see
    the report of issue 12) instead of growing exponentially; |F_t| <= mu N
    at every sample, and the patch deflection stays within the largest
    mu N / K1 of the run (it relaxes towards +-mu N(t) / K1 in C_L/K1 ~ 5 ms
    while sliding, so it may lag a falling load briefly)."""
    params = Parameters.paper().replace(V0=1000.0, T=4.0)
    assert _E_r(_B(PAPER.reduced_model.matrix, params)) == pytest.approx(5.5, abs=0.1)
    fm = FRICTION.full_model
    p = params.vector(fm.PARAM_NAMES)
    x0 = np.array([0, 0, 0.01, params.eta0, 0, 0, 0, -params.V0 / params.R_e])
    run = integrate.solve_ivp(lambda t, x: _call(fm.rhs, t, x, p, 8), (0, 2.0), x0,
                              method="Radau", jac=lambda t, x: _call(fm.jacobian, t, x, p, (8, 8)),
                              rtol=1e-7, atol=1e-9, max_step=2e-3)
    assert run.status == 0
    psi = run.y[STATE["psi"]]
    amplitude = [np.abs(psi[(run.t >= t0) & (run.t < t0 + 0.5)]).max() for t0 in (1.0, 1.5)]
    assert 0.3 < amplitude[1] < 1.2 and amplitude[1] / amplitude[0] < 1.2
    reach = 0.0
    for t, x in zip(run.t, run.y.T):
        out = _outputs(fm, t, x, p)
        assert abs(out["F_t"]) <= params.mu * out["N"]
        reach = max(reach, params.mu * out["N"] / params.tire_constants(out["N"], params.V0).K1)
    assert np.abs(run.y[STATE["Delta"]]).max() <= reach
