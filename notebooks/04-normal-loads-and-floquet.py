# ---
# jupyter:
#   jupytext:
#     formats: py:percent
#     text_representation:
#       extension: .py
#       format_name: percent
#   kernelspec:
#     display_name: Python 3
#     language: python
#     name: python3
# ---

# %% [markdown]
# # 04 Normal-load oscillations and Floquet theory (Figs. 12-17)
#
# An unbalanced wheel (e1, e2), an out-of-round tire (e3) or a rough road
# (delta_p, lam) make the normal load oscillate, N(t) = N0 + delta_N
# cos(omega t - Phi) (Eqs. 28-30, `loads.normal_load`).  Eq. 24 then has
# periodic coefficients; its Floquet exponents E_i = ln|xi_i| / P (Eq. 31,
# `floquet.shimmy_exponents`) decide the stability: E_max > 0 is unstable.
#
# `WHEELSHIMMY_QUICK=1` (the test suite) uses coarse grids.

# %%
import os

import matplotlib.pyplot as plt
import numpy as np

from wheelshimmy import Parameters
from wheelshimmy.claims import evaluate, floquet_effect, peak_floquet_effect, unbalanced_on_resonance
from wheelshimmy.floquet import CASE_DESCRIPTIONS, floquet_map, shimmy_exponents
from wheelshimmy.linear import resonance_speed, shimmy_mode
from wheelshimmy.loads import normal_load
from wheelshimmy.orbit import orbit_exponents

QUICK = os.environ.get("WHEELSHIMMY_QUICK") == "1"
P = Parameters.paper()

# %% [markdown]
# ## The load oscillation of each source against speed (Eq. 29)

# %%
speeds = np.linspace(100.0, 3000.0, 30 if QUICK else 300)
sources = {"imbalance": dict(e1=0.25), "out_of_round": dict(e3=0.05),
           "road": dict(delta_p=0.1, lam=300.0)}
fig, ax = plt.subplots(figsize=(8, 4))
for source, irregularity in sources.items():
    amplitude = [normal_load(P.replace(V0=V, **irregularity), source).delta_N for V in speeds]
    ax.plot(speeds, amplitude, label=f"{source} {irregularity}")
ax.set_xlabel("V0 (in/s)")
ax.set_ylabel("delta_N (lb)")
ax.legend()
plt.show()
load = normal_load(P.replace(V0=2000.0, e1=0.25), "imbalance")
print(f"imbalance at 2000 in/s: delta_N = {load.delta_N:.1f} lb at omega = {load.omega:.1f} rad/s")

# %% [markdown]
# ## E_max against omega/omega_s (Fig. 12) and against delta_N (Fig. 13)
#
# At (V0, T) = (2000 in/s, 5 in), a slightly stable point.

# %%
V0, T = 2000.0, 5.0
mode = shimmy_mode(P, V0, T)
ratios = np.concatenate([np.linspace(0.5, 3.0, 26 if QUICK else 251), np.linspace(1.98, 2.02, 21)])
ratios.sort()
effect = floquet_effect(P, V0, T, 0.1 * P.N0, ratios)
fig, (left, right) = plt.subplots(1, 2, figsize=(10, 4))
left.plot(ratios, mode.E_r + effect)
left.axhline(mode.E_r, color="0.5", ls=":")
left.set_xlabel("omega / omega_s")
left.set_ylabel("E_max (1/s)")
fractions = np.linspace(0.0, 0.2, 5 if QUICK else 21)
right.plot(fractions, [shimmy_exponents(P, V0, T, f * P.N0, 2 * mode.omega_s).e_max for f in fractions])
right.set_xlabel("delta_N / N0 (omega = 2 omega_s)")
plt.show()

# %% [markdown]
# ## Which load dependence matters (Fig. 14)
#
# Peak loss of stability E_max - E_r near omega = 2 omega_s for the seven
# tire-constant cases at (500 in/s, 6.5 in).

# %%
for case, text in CASE_DESCRIPTIONS.items():
    print(f"{case} ({text}): {peak_floquet_effect(P, 500.0, 6.5, 0.1 * P.N0, case):.3f} 1/s")

# %% [markdown]
# ## The unbalanced wheel along omega_c = 2 omega_s (Figs. 15, 16)
#
# e1 = 0.25 in; the load follows from `normal_load`, its frequency is omega_c.

# %%
for T in np.linspace(0.0, 8.0, 5 if QUICK else 17):
    V0, E_r, E_max = unbalanced_on_resonance(P, T)
    print(f"T = {T:4.1f} in, V0 = {V0:7.1f} in/s: E_r = {E_r:7.3f}, E_max = {E_max:7.3f} 1/s")

# %% [markdown]
# The same curve in the full model (`orbit`): its periodic rolling orbit with
# the imbalance, and the Floquet exponents of its lateral equation along it.

# %%
for T in (3.0, 4.5) if QUICK else (2.0, 3.0, 4.0, 4.5, 5.0, 6.0):
    V0, E_r, E_max = unbalanced_on_resonance(P, T)
    full = orbit_exponents(P.replace(V0=V0, T=T, e1=0.25))
    print(f"T = {T:4.1f} in: E_max Eq. 24 = {E_max:7.3f}, full model = {full.e_max:7.3f} 1/s "
          f"(F_x = {full.orbit.F_x:.2f} lb holds the spin)")

# %% [markdown]
# ## A piece of Fig. 15: E_max near the band (compiled, parallel `floquet_map`)

# %%
T_res = 4.4
V_res = resonance_speed(P, T_res, 2)
unbalanced = P.replace(e1=0.25)
V_grid = np.linspace(0.97 * V_res, 1.03 * V_res, 7 if QUICK else 61)
T_grid = np.linspace(4.0, 4.8, 3 if QUICK else 33)


def delta_N(V, T):
    return normal_load(unbalanced.replace(V0=V, T=T), "imbalance").delta_N


ds = floquet_map(unbalanced, V_grid, T_grid, delta_N, lambda V, T: V / P.R_e)
fig, ax = plt.subplots(figsize=(7, 4))
mesh = ax.pcolormesh(V_grid, T_grid, ds["E_max"].values, shading="nearest", cmap="coolwarm",
                     vmin=-2, vmax=2)
ax.contour(V_grid, T_grid, ds["E_max"].values, levels=[0], colors="k")
fig.colorbar(mesh, label="E_max (1/s)")
ax.set_xlabel("V0 (in/s)")
ax.set_ylabel("T (in)")
plt.show()
print(f"largest Liouville error {float(ds['liouville_error'].max()):.2e}; "
      f"E_max from {float(ds['E_max'].min()):.3f} to {float(ds['E_max'].max()):.3f} 1/s")

# %% [markdown]
# ## The paper's statements about Figs. 12-17, measured

# %%
for claim_id in ("fig12-only-near-twice", "fig13-grows-with-amplitude", "fig14-load-alone-small",
                 "fig14-cornering-greatest", "fig15-new-instability", "fig15-unchanged-elsewhere",
                 "fig16-loss-along-curve", "fig17-peak-at-resonance"):
    c = evaluate(claim_id, P)
    print(f"{c.status:4}  {claim_id}: {c.value:.4g} {c.unit} ({c.criterion})")
