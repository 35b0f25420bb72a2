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
# # 01 The derivation and the audit
#
# The equations of motion are not typed in: `derivation/` builds the model
# with `sympy.physics.mechanics` (frames, points and bodies of `design.md`),
# applies Kane's method, linearises it and emits numba code into
# `generated/`.  `derivation/paper.py` transcribes the paper's printed
# equations symbol for symbol, and the audit (`make audit`, writing
# `derivation/AUDIT.md`) compares the two term by term; every difference is
# explained in `derivation/errata.toml`.
#
# This notebook walks through the pieces that run in seconds.  The full
# linearisation and reduction (`derivation.linearise.reduced()`) and the
# full audit take minutes; set `WHEELSHIMMY_FULL=1` to run them here too.
# Needs the `derive` extra (SymPy).

# %%
import os
import sys
from pathlib import Path

import numpy as np
import sympy as sp

ROOT = next(p for p in [Path.cwd(), *Path.cwd().parents] if (p / "derivation").is_dir())
sys.path.insert(0, str(ROOT))

from derivation import dimensions, model, paper  # noqa: E402
from wheelshimmy import Parameters  # noqa: E402
from wheelshimmy.generated import full_model, reduced_model  # noqa: E402
from wheelshimmy.report import load_errata  # noqa: E402

FULL = os.environ.get("WHEELSHIMMY_FULL") == "1"

# %% [markdown]
# ## Frames and points
#
# `N` inertial, `K` the caster frame, `F` the fork (steer angle psi about the
# steering axis), `Theta` the spinning wheel, `W` the wobbling wheel plane.
# The axle height of Eq. 6 follows from the positions.

# %%
geo = model.geometry()
axle = geo.A.pos_from(geo.O)
print("axle position in N:")
print(sp.simplify(axle.dot(geo.N.y).subs({model.psi: 0})), "(height, psi = 0)")

# %% [markdown]
# ## Kane's equations (Eqs. 12-14 before the tire laws)

# %%
eq = model.equations()
print(type(eq).__name__, "fields:", [f for f in vars(eq)])
print("full model states (Eq. 21):", full_model.STATE_NAMES)
print("reduced model states (Eq. 24):", reduced_model.Y_NAMES)

# %% [markdown]
# ## The printed [B] of Eq. 24 against the derived one
#
# Evaluate the paper's printed entries (`derivation.paper.B`) and the
# generated matrix (`reduced_model.matrix`, from the derivation) at one
# operating point.  For the perfect wheel I_psi = I_YYw + I_YYf + d^2 m_w +
# e^2 m_f (I_XXw = I_YYw, so theta drops out).

# %%
P = Parameters.paper()
V0, T = 1000.0, 4.0
tc = P.tire_constants(P.N0, V0)
I_psi = P.I_YYw + P.I_YYf + P.d**2 * P.m_w + P.e**2 * P.m_f
values = {paper.C: tc.C, paper.C1: tc.C1, paper.C2: tc.C2, paper.mu1: tc.mu1, paper.K1: tc.K1,
          paper.C_L: tc.C_L, paper.I_psi: I_psi, paper.N0: P.N0, paper.V0: V0, paper.T: T,
          paper.nu: P.nu, paper.C_D: P.C_D}
printed = np.array([[float(paper.B[(i, j)].expr.subs(values)) for j in range(4)] for i in range(4)])
derived = np.empty((4, 4))
reduced_model.matrix(V0, T, P.N0, P.vector(reduced_model.PARAM_NAMES), derived)
for i in range(4):
    for j in range(4):
        if not np.isclose(printed[i, j], derived[i, j], rtol=1e-9, atol=1e-12):
            print(f"B{i + 1}{j + 1}: printed {printed[i, j]:.6g}, derived {derived[i, j]:.6g}"
                  f"   [{paper.B[(i, j)].line}]")
print("eigenvalues, printed:", np.round(np.linalg.eigvals(printed), 3))
print("eigenvalues, derived:", np.round(np.linalg.eigvals(derived), 3))

# %% [markdown]
# ## A dimensional check of the printed terms
#
# The audit also checks the physical dimension of every printed term
# (`derivation.dimensions`).  A printed entry whose terms differ in
# dimension cannot be right as printed.

# %%
for key in [(3, 0), (3, 1), (3, 2), (3, 3)]:
    dim, problems = dimensions.dimension(dimensions.plain(paper.B[key].expr))
    verdict = "; ".join(p.what for p in problems) if problems else f"consistent: {dim}"
    print(f"B{key[0] + 1}{key[1] + 1}: {verdict}")

# %% [markdown]
# ## The errata
#
# What the audit found, as the report shows it (`wheelshimmy.report.load_errata`).

# %%
errata = load_errata(ROOT / "derivation" / "errata.toml")
for e in errata.errata:
    equations = ", ".join(map(str, e.get("equations") or [e.get("equation")]))
    print(f"{e.get('id')} (Eq. {equations}, {e.get('class')}): {e.get('reason')}")
if errata.note:
    print(errata.note)
audit_report = ROOT / "derivation" / "AUDIT.md"
if audit_report.exists():
    print("\n".join(line for line in audit_report.read_text().splitlines() if line.startswith("**Status")))
else:
    print("derivation/AUDIT.md is not there yet: run `make audit`.")

# %% [markdown]
# ## The full reduction and audit (minutes; `WHEELSHIMMY_FULL=1`)

# %%
if FULL:
    from derivation import audit, linearise

    reduced = linearise.reduced()
    print("derived B43:", sp.simplify(reduced.B[3, 2]))
    result = audit.run()
    print("audit clean:", result.clean)
    print("\n".join(result.problems()))
