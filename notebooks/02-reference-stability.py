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
# # 02 The reference case: linear stability (Figs. 9 and 11)
#
# Perfect wheel, flat road, constant normal load N0 = 3100 lb: the lateral
# motion obeys dY/dt = [B] Y, Y = (Delta, psi_t, psi, psi') (Eq. 24), with
# [B] generated from the derivation.  The shimmy mode is the complex pair
# E_r +- i omega_s of [B]: stable where E_r < 0.
#
# `WHEELSHIMMY_QUICK=1` (the test suite) uses coarse grids.

# %%
import os

import matplotlib.pyplot as plt
import numpy as np

from wheelshimmy import Parameters
from wheelshimmy.check import design_check, format_check
from wheelshimmy.claims import evaluate
from wheelshimmy.linear import resonance_speed, shimmy_mode, stability_map

QUICK = os.environ.get("WHEELSHIMMY_QUICK") == "1"
P = Parameters.paper()
print(f"R_e = {P.R_e:.4f} in, d = {P.d:.4f} in (T = {P.T} in), h = {P.h:.3f} in")

# %% [markdown]
# ## One point

# %%
mode = shimmy_mode(P, 1000.0, 4.0)
print("eigenvalues of [B] (1/s):", np.round(mode.eigenvalues, 3))
print(f"E_r = {mode.E_r:.4f} 1/s, omega_s = {mode.omega_s:.3f} rad/s ->",
      "stable" if mode.stable else "unstable")

# %% [markdown]
# ## The stability diagram (Fig. 9)

# %%
V0 = np.linspace(50.0, 3000.0, 60 if QUICK else 201)
T = np.linspace(0.0, 8.0, 41 if QUICK else 161)
ds = stability_map(P, V0, T)
fig, ax = plt.subplots(figsize=(8, 5))
ax.contourf(V0, T, ds["E_r"].values, levels=[-np.inf, 0, np.inf], colors=["#cfe3f5", "#f7d0c8"])
ax.contour(V0, T, ds["E_r"].values, levels=[0], colors="k")
cs = ax.contour(V0, T, ds["omega_s"].values, levels=range(20, 110, 10), colors="tab:blue",
                linestyles="--", linewidths=0.8)
ax.clabel(cs, fmt="%g", fontsize=7)
ax.set_xlabel("V0 (in/s)")
ax.set_ylabel("T (in)")
ax.set_title("E_r = 0 (black), omega_s (rad/s, dashed); unstable shaded red")
plt.show()

# %% [markdown]
# ## The paper's statements about Fig. 9, measured
#
# The same claim functions the report and the tests use.  omega_s does not
# rise monotonically with V0 everywhere: a known deviation.

# %%
for claim_id in ("fig9-eigenstructure", "fig9-real-negative", "fig9-omega-rises-with-T",
                 "fig9-omega-rises-with-V0"):
    c = evaluate(claim_id, P)
    print(f"{c.status:4}  {claim_id}: {c.value:.4g} {c.unit} ({c.criterion}); {c.detail}")

# %% [markdown]
# ## Resonance curves (Fig. 11): V0/R_e = k omega_s(V0, T), Eq. 27

# %%
trails = np.linspace(0.0, 8.0, 9 if QUICK else 41)
first = [resonance_speed(P, t, 1) for t in trails]
second = [resonance_speed(P, t, 2) for t in trails]
fig, ax = plt.subplots(figsize=(8, 5))
ax.contour(V0, T, ds["E_r"].values, levels=[0], colors="k")
ax.plot(first, trails, label="omega_c = omega_s")
ax.plot(second, trails, "-.", label="omega_c = 2 omega_s")
ax.set_xlabel("V0 (in/s)")
ax.set_ylabel("T (in)")
ax.legend()
plt.show()
print("at T = 4 in:", round(first[4], 2), "and", round(second[4], 2), "in/s")

# %% [markdown]
# ## A design check: the gear over 0-3000 in/s at T = 4 in
#
# `wheelshimmy check --speeds 0:3000` does the same: resonance speeds, the
# smallest stability margin, and the smallest steering damper C_D that
# makes the reference case stable over the whole range with a margin.

# %%
result = design_check(P, (0.0, 3000.0), points=301 if QUICK else 601)
print(format_check(result))
damped = P.replace(C_D=result.damper.C_D)
E_r = stability_map(damped, V0, [4.0])["E_r"].values[0]
print(f"with C_D = {result.damper.C_D:g} in lb s: max E_r on the plot grid = {E_r.max():.3f} 1/s")
