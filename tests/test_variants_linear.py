"""The linear and Floquet layers on the model variants (issue 12,
"Linearisation"): each variant linearised about steady rolling reproduces
the paper's [B] (Eq. 24) within the terms its generated ``reduced_model``
names.

Independent references: the paper variant's own [B] and its eigenvalues
(LAPACK); for the rolling wheel the paper's [B] with the terms the audit names
for the rolling wheel (``derivation/AUDIT.md``, "beyond the paper"): the
longitudinal force of steady rolling F_x = -f_r N - M_b/r (r = R0 - N0/K_T)
and the rolling-resistance torque's part of B43; its other named term, the
steady slip kappa0 of the spin, is left out of [B] by construction
(``matrix_undropped``'s docstring).
"""
import math
import subprocess
import sys
import textwrap

import numpy as np
import pytest

from wheelshimmy import Parameters, floquet, linear, models
from wheelshimmy.loads import normal_load

PAPER = Parameters.paper()
POINTS = [(100.0, 1.0), (1000.0, 4.0), (1500.0, 6.0), (3000.0, 8.0), (600.0, -2.0)]
V0_GRID = np.linspace(100.0, 3000.0, 9)
T_GRID = np.linspace(-1.0, 8.0, 7)


def eigenvalues(model, params, V0, T, N=None):
    """LAPACK on the variant's generated [B] at (V0, T) and load N (default N0)."""
    reduced = model.reduced_model
    B = np.empty((4, 4))
    reduced.matrix(V0, T, params.N0 if N is None else N, params.vector(reduced.PARAM_NAMES), B)
    return np.sort_complex(np.linalg.eigvals(B))


def named_terms(params):
    """The paper's parameters with the terms the rolling wheel adds to [B]
    (``derivation/AUDIT.md``, "beyond the paper"): F_x = -f_r N0 - M_b/r of
    steady rolling, and the rolling-resistance torque's part of B43,
    -f_r N0 r sin(nu) cos(nu) / I_psi, which is that of a steering stiffness
    K_psi = f_r N0 r sin(nu) cos(nu) (B43 has -K_psi/I_psi); r = R0 - N0/K_T."""
    r = params.R0 - params.N0 / params.K_T
    return params.replace(
        F_x=-params.f_r * params.N0 - params.M_b / r,
        K_psi=params.K_psi + params.f_r * params.N0 * r * math.sin(params.nu) * math.cos(params.nu))


@pytest.mark.parametrize("name", ["friction", "unilateral"])
def test_friction_and_unilateral_give_the_papers_eigenvalues(name):
    """Below their thresholds (in contact, |F_t| << mu N) the friction-limited
    tire and the unilateral contact have the paper's [B]: the same
    eigenvalues, shimmy modes and stability map, float for float."""
    model = models.get(name)
    for V0, T in POINTS:
        paper = linear.eigenstability(PAPER, V0, T)
        variant = linear.eigenstability(PAPER, V0, T, model=model)
        assert np.array_equal(variant.eigenvalues, paper.eigenvalues)
        assert np.array_equal(np.sort_complex(variant.eigenvalues),
                              eigenvalues(models.get(), PAPER, V0, T))
    mode, paper_mode = (linear.shimmy_mode(PAPER, 1000.0, 4.0, model=m) for m in (model, None))
    assert (mode.E_r, mode.omega_s) == (paper_mode.E_r, paper_mode.omega_s)
    ours = linear.stability_map(PAPER, V0_GRID, T_GRID, model=model)
    paper_map = linear.stability_map(PAPER, V0_GRID, T_GRID)
    for name_ in ("E_r", "omega_s", "E_max", "instability"):
        assert np.array_equal(ours[name_].values, paper_map[name_].values, equal_nan=True)
    assert ours.attrs["model_variant"] == name and paper_map.attrs["model_variant"] == "paper"


def test_rolling_eigenvalues_within_one_percent_and_the_named_terms():
    """The rolling wheel's [B] is the paper's plus the named terms (F_x of
    steady rolling, the rolling-resistance part of B43; `named_terms`): its
    eigenvalues equal those of the paper's [B] with them to round-off, also
    with a brake torque.  Against the free wheel (F_x = 0) they differ by
    less than 1 % of their size from 200 in/s up (measured: 0.99 % at
    200 in/s, 0.4 % at 3000 in/s over T = 0-8 in; 1.4 % at 100 in/s and
    2.1 % at 50 in/s, where the shimmy is slow and f_r N0 = 62 lb weighs
    more); with f_r = M_b = 0 the variants agree to round-off."""
    rolling = models.get("rolling")
    braked = PAPER.replace(M_b=2.0e4)                 # in lb: F_x of steady rolling ~ -1.6e3 lb
    for params in (PAPER, braked):
        for V0, T in POINTS:
            ours = np.sort_complex(linear.eigenstability(params, V0, T, model=rolling).eigenvalues)
            named = eigenvalues(models.get(), named_terms(params), V0, T)
            assert np.allclose(ours, named, rtol=1e-10, atol=1e-10 * np.abs(named).max())
    for V0 in (200.0, 600.0, 3000.0):
        for T in (0.0, 2.0, 4.0, 8.0):
            ours, free = eigenvalues(rolling, PAPER, V0, T), eigenvalues(models.get(), PAPER, V0, T)
            assert np.all(np.abs(ours - free) <= 0.01 * np.abs(free))
            assert not np.array_equal(ours, free)      # the terms are there
    rolling_map = linear.stability_map(braked, V0_GRID, T_GRID, model=rolling)
    named_map = linear.stability_map(named_terms(braked), V0_GRID, T_GRID)
    for name in ("E_r", "omega_s", "E_max"):
        assert np.allclose(rolling_map[name].values, named_map[name].values, rtol=1e-9,
                           atol=1e-9, equal_nan=True), name
    without = PAPER.replace(f_r=0.0)
    assert np.allclose(eigenvalues(rolling, without, 1000.0, 4.0),
                       eigenvalues(models.get(), without, 1000.0, 4.0), rtol=1e-12)


def test_floquet_map_of_the_variants():
    """Floquet exponents of Eq. 24 with N(t) (Eq. 30): the friction-limited
    tire gives the paper's map float for float; the rolling wheel's
    differs only by its named terms with N(t) (F_x = -f_r N(t) and the
    rolling-resistance part of B43: with f_r = 0 it is the paper's to
    round-off), by little (E_max moves by about 0.1 1/s, as E_r does)."""
    V0, T = np.array([600.0, 1500.0]), np.array([2.0, 6.0])
    paper = floquet.floquet_map(PAPER, V0, T, 300.0, 120.0)
    friction = floquet.floquet_map(PAPER, V0, T, 300.0, 120.0, model=models.get("friction"))
    assert np.array_equal(friction["E_max"].values, paper["E_max"].values)
    assert friction.attrs["model_variant"] == "friction"
    rolling = models.get("rolling")
    free = floquet.floquet_map(PAPER.replace(f_r=0.0), V0, T, 300.0, 120.0, model=rolling)
    assert np.allclose(free["E_max"].values, paper["E_max"].values, rtol=0, atol=1e-9)
    rolled = floquet.floquet_map(PAPER, V0, T, 300.0, 120.0, model=rolling)
    change = np.abs(rolled["E_max"].values - paper["E_max"].values)
    assert np.all(change > 0) and np.all(change < 0.5)


def test_load_oscillation_is_the_same_in_every_variant():
    """Eqs. 28-30 do not depend on the variant's contact, friction or spin
    options (the load harmonics are those of the paper's suspension)."""
    params = PAPER.replace(V0=1200.0, e1=0.25)
    paper = normal_load(params, "imbalance")
    for model in models.list():
        load = normal_load(params, "imbalance", model=model)
        assert (load.delta_N, load.omega, load.phase) == (paper.delta_N, paper.omega, paper.phase)


def test_a_fresh_process_loads_the_rolling_kernels_from_the_cache():
    """With a warm cache (this process compiles and saves it) a fresh process
    runs ``stability_map(..., model=models.get("rolling"))`` and
    ``shimmy_exponents`` without compiling: numba's dispatchers report a
    cache hit and no miss."""
    rolling = models.get("rolling")
    linear.stability_map(PAPER, V0_GRID[:2], T_GRID[:2], model=rolling)
    floquet.shimmy_exponents(PAPER, 1500.0, 6.0, 300.0, 120.0, model=rolling, n_steps=64)
    script = textwrap.dedent("""
        import numpy as np
        from wheelshimmy import Parameters, floquet, linear, models
        model = models.get("rolling")
        linear.stability_map(Parameters.paper(), np.array([500.0, 900.0]), np.array([3.0]),
                             model=model)
        floquet.shimmy_exponents(Parameters.paper(), 1000.0, 3.0, 200.0, 100.0, model=model,
                                 n_steps=64)
        for kernel in (model.module("linear_kernels").stability_kernel,
                       model.module("floquet_kernels").monodromy):
            stats = kernel.stats
            print(sum(stats.cache_hits.values()), sum(stats.cache_misses.values()))
    """)
    run = subprocess.run([sys.executable, "-c", script], capture_output=True, text=True,
                         timeout=300, check=True)
    assert [line.split() for line in run.stdout.splitlines()] == [["1", "0"], ["1", "0"]]


def test_forced_response_and_design_check_take_the_model():
    """The wobble response (Fig. 10's linear theory) and the design check's
    margin evaluate the variant's [B]: the friction tire gives the paper's
    numbers exactly; the rolling wheel's margin is that of the paper's [B]
    with the named terms (to round-off), its wobble response within 1 %."""
    from wheelshimmy import check, forced

    friction, rolling = models.get("friction"), models.get("rolling")
    shifted = named_terms(PAPER)
    for V0, T in ((1500.0, 7.0), (2200.0, 6.0)):
        paper = forced.wobble_amplitudes(PAPER, V0, T)
        assert np.array_equal(forced.wobble_amplitudes(PAPER, V0, T, model=friction), paper)
        # [B] of the forced response (matrix_undropped) carries the named terms;
        # the rolling-resistance torque of the wobbling wheel adds to the
        # forcing's psi' row: the response moves by less than 1 %
        ours = forced.wobble_response(PAPER, V0, T, model=rolling)
        assert ours == pytest.approx(forced.wobble_response(shifted, V0, T), rel=1e-2)
        assert ours != forced.wobble_response(PAPER, V0, T)
    speeds = check.speed_grid(0.0, 3000.0, 61)
    ours = check.stability_margin(PAPER, speeds, 4.0, model=rolling)
    named = check.stability_margin(shifted, speeds, 4.0)
    assert ours.max_E_max == pytest.approx(named.max_E_max, rel=1e-8)
    assert ours.max_E_max != check.stability_margin(PAPER, speeds, 4.0).max_E_max


def test_a_bad_model_is_refused_naming_it():
    """An unknown variant name or something that is not a model is refused
    before anything is computed."""
    with pytest.raises(models.UnknownModelError, match="'tandem' is not a registered variant"):
        linear.shimmy_mode(PAPER, 1000.0, 4.0, model="tandem")
    with pytest.raises(TypeError, match="got int"):
        floquet.floquet_points(PAPER, 1000.0, 4.0, 300.0, 120.0, model=3)
