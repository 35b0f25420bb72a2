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
# # 03 The out-of-true wheel: steady wobble shimmy (Figs. 10 and 11)
#
# A wheel whose centre plane is tilted by beta (Fig. 3) is forced at the
# wheel rotation rate omega_c = V0/R_e (Eq. 26).  Where the reference case
# is stable the shimmy settles to a steady oscillation whose magnitude
# |psi_ss| is proportional to beta and peaks near omega_c = omega_s (Eq. 27).
#
# Linear theory: `forced.wobble_response` (Eq. 24 plus the derived wobble
# forcing, one complex solve per speed).  Full model: `simulate.simulate`
# (Eq. 21, the generated right-hand side and Jacobian, compiled Radau IIA).
#
# `WHEELSHIMMY_QUICK=1` (the test suite) uses coarse grids.

# %%
import os

import matplotlib.pyplot as plt
import numpy as np

from wheelshimmy import Parameters
from wheelshimmy.claims import evaluate, wobble_peak
from wheelshimmy.forced import (TRAILS, UnstableReferenceError, wobble_response,
                                wobble_response_simulated)
from wheelshimmy.linear import resonance_speed, shimmy_mode
from wheelshimmy.simulate import growth_rate, simulate, steady_rolling

QUICK = os.environ.get("WHEELSHIMMY_QUICK") == "1"
P = Parameters.paper()

# %% [markdown]
# ## |psi_ss| / beta against V0 for three trails (Fig. 10)

# %%
speeds = np.linspace(200.0, 2500.0, 60 if QUICK else 461)
fig, ax = plt.subplots(figsize=(8, 5))
for T in TRAILS:
    line, = ax.plot(speeds, [wobble_response(P, V, T) for V in speeds], label=f"T = {T:g} in")
    ax.axvline(resonance_speed(P, T), color=line.get_color(), ls=":")
ax.set_xlabel("V0 (in/s)")
ax.set_ylabel("|psi_ss| / beta")
ax.legend()
plt.show()

# %% [markdown]
# ## The peaks against the resonance speeds (Eq. 27)

# %%
for T in TRAILS:
    V_peak, height = wobble_peak(P, T, points=61 if QUICK else 231)
    V_res = resonance_speed(P, T)
    print(f"T = {T:g} in: peak {height:.3f} at {V_peak:.1f} in/s, resonance {V_res:.1f} in/s "
          f"({100 * (V_peak / V_res - 1):+.2f} %), E_r there {shimmy_mode(P, V_res, T).E_r:.2f} 1/s")

# %% [markdown]
# ## The full model at the T = 6 in resonance
#
# From steady rolling with a small wobble: the transient decays and psi
# settles to the steady oscillation at omega_c.

# %%
T, V0 = 6.0, resonance_speed(P, 6.0)
wobbly = P.replace(V0=V0, T=T, beta=1e-4)
result = simulate(wobbly, 1.5 if QUICK else 6.0, steady_rolling(wobbly), n_out=3001)
fig, ax = plt.subplots(figsize=(8, 3.5))
ax.plot(result.t, result.state("psi") / wobbly.beta)
ax.set_xlabel("t (s)")
ax.set_ylabel("psi / beta")
plt.show()
print("simulated (settled):", round(wobble_response_simulated(P, V0, T), 4),
      " linear theory:", round(wobble_response(P, V0, T), 4))

# %% [markdown]
# ## No steady shimmy where the reference case is unstable
#
# At (1000 in/s, 4 in) E_r > 0: the shimmy grows whatever the wobble; the
# growth rate of the simulated psi(t) is the E_r of [B].

# %%
try:
    wobble_response(P, 1000.0, 4.0)
except UnstableReferenceError as err:
    print("UnstableReferenceError:", err)
run = simulate(P.replace(V0=1000.0, T=4.0), 1.0, steady_rolling(P.replace(V0=1000.0, T=4.0), 1e-4),
               n_out=2001)
print(f"simulated growth rate {growth_rate(run).rate:.3f} 1/s, E_r {shimmy_mode(P, 1000.0, 4.0).E_r:.3f} 1/s")

# %% [markdown]
# ## The paper's statements about Figs. 10 and 11, measured

# %%
for claim_id in ("fig10-peak-near-resonance", "fig10-peak-falls-with-trail", "fig10-full-model",
                 "fig11-resonance-curve"):
    c = evaluate(claim_id, P)
    print(f"{c.status:4}  {claim_id}: {c.value:.4g} {c.unit} ({c.criterion})")
