"""Cross-check of ``wheelshimmy.numerics`` against AUTO-07p (optional, not a test).

Two textbook systems, continued by both codes from their Hopf points:

* Bautin normal form ``r' = r (mu + r^2 - r^4), theta' = 1``: the fold of
  cycles (AUTO's LP label) against ours, and the cycle there.
* Brusselator ``x' = a - (b + 1) x + x^2 y, y' = b x - x^2 y`` at ``a = 1``:
  the Hopf point (AUTO's HB) and the cycle branch in ``b`` up to 3 -- at each
  of AUTO's branch points our shooting solves for the cycle at the same
  ``b`` and compares the period and AUTO's L2-NORM ``sqrt(int_0^1 |u|^2 dtau)``.

AUTO-07p works by orthogonal collocation (NTST mesh intervals, NCOL = 4) and
prints 11 significant digits in its b-file; ours is single shooting with
SciPy's DOP853 at rtol = atol = 1e-12.

Usage: ``python bench/auto_crosscheck.py`` (needs the Debian package
``auto-07p`` and ``gfortran``; AUTO's Python interface lives in
/usr/lib/auto-07p/python).  Prints the agreement; writes nothing here.
"""

import os
import sys
import tempfile
from pathlib import Path

import numpy as np

from wheelshimmy.numerics import continuation as co
from wheelshimmy.numerics import cycles as cy
from wheelshimmy.numerics import equilibria as eq
from wheelshimmy.numerics.system import System

AUTO_DIR = Path(os.environ.get("AUTO_DIR", "/usr/lib/auto-07p"))

_C_TAIL = """
int bcnd () { return 0; }
int icnd () { return 0; }
int fopt () { return 0; }
int pvls (integer ndim, const doublereal *u, doublereal *par) { return 0; }
"""

BAUTIN_C = """#include "auto_f2c.h"
int func (integer ndim, const doublereal *u, const integer *icp, const doublereal *par,
          integer ijac, doublereal *f, doublereal *dfdu, doublereal *dfdp)
{
  doublereal r2 = u[0]*u[0] + u[1]*u[1], g = par[0] + r2 - r2*r2;
  f[0] = g*u[0] - u[1];
  f[1] = u[0] + g*u[1];
  return 0;
}
int stpnt (integer ndim, doublereal t, doublereal *u, doublereal *par)
{ par[0] = -0.5; u[0] = 0.0; u[1] = 0.0; return 0; }
""" + _C_TAIL

BRUSSELATOR_C = """#include "auto_f2c.h"
int func (integer ndim, const doublereal *u, const integer *icp, const doublereal *par,
          integer ijac, doublereal *f, doublereal *dfdu, doublereal *dfdp)
{
  doublereal a = par[0], b = par[1], x = u[0], y = u[1];
  f[0] = a - (b + 1.0)*x + x*x*y;
  f[1] = b*x - x*x*y;
  return 0;
}
int stpnt (integer ndim, doublereal t, doublereal *u, doublereal *par)
{ par[0] = 1.0; par[1] = 1.5; u[0] = 1.0; u[1] = 1.5; return 0; }
""" + _C_TAIL


def _bautin():
    def f(x, p):
        r2 = x[0] ** 2 + x[1] ** 2
        g = p[0] + r2 - r2 * r2
        return np.array([g * x[0] - x[1], x[0] + g * x[1]])

    def jac(x, p):
        X, Y = x
        r2 = X * X + Y * Y
        g, dg = p[0] + r2 - r2 * r2, 1 - 2 * r2
        return np.array([[g + 2 * X * X * dg, -1 + 2 * X * Y * dg],
                         [1 + 2 * X * Y * dg, g + 2 * Y * Y * dg]])
    return System(f, jac)


def _brusselator():
    def f(x, p):
        a, b = p
        return np.array([a - (b + 1) * x[0] + x[0] ** 2 * x[1], b * x[0] - x[0] ** 2 * x[1]])

    def jac(x, p):
        a, b = p
        X, Y = x
        return np.array([[-(b + 1) + 2 * X * Y, X * X], [b - 2 * X * Y, -X * X]])
    return System(f, jac)


def _b_file_rows(path):
    """Rows of an AUTO b-file: (point, type, label, columns...) of the last branch."""
    rows = []
    for line in Path(path).read_text().splitlines():
        parts = line.split()
        if len(parts) > 4 and parts[0] != "0":
            rows.append((int(parts[1]), int(parts[2]), int(parts[3]),
                         [float(v.replace("D", "E")) for v in parts[4:]]))
    return rows


def run_auto(workdir):
    sys.path.insert(0, str(AUTO_DIR / "python"))
    os.environ.setdefault("AUTO_DIR", str(AUTO_DIR))
    import auto  # noqa: E402  (AUTO-07p's own Python interface)

    tight = dict(EPSL=1e-12, EPSU=1e-12, EPSS=1e-10, ITNW=10, NWTN=5, NBC=0, NINT=0,
                 JAC=0, NPR=10000, ISW=1)
    os.chdir(workdir)
    Path("bt.c").write_text(BAUTIN_C)
    eqb = auto.run(e="bt", NDIM=2, IPS=1, ICP=[1], IRS=0, ILP=1, ISP=1, NMX=100, DS=0.01,
                   DSMIN=1e-6, DSMAX=0.05, UZSTOP={1: 0.5}, sv="bte", **tight)
    auto.run(eqb("HB"), IPS=2, ICP=[1, 11], ISP=2, ILP=1, NTST=40, NCOL=4, NMX=300,
             DS=0.01, DSMIN=1e-6, DSMAX=0.05, UZSTOP={1: 0.4}, sv="bt", **tight)
    Path("br.c").write_text(BRUSSELATOR_C)
    eqr = auto.run(e="br", NDIM=2, IPS=1, ICP=[2], IRS=0, ILP=0, ISP=1, NMX=200, DS=0.01,
                   DSMIN=1e-6, DSMAX=0.05, UZSTOP={2: 2.5}, sv="bre", **tight)
    auto.run(eqr("HB"), IPS=2, ICP=[2, 11], ISP=2, ILP=1, NTST=80, NCOL=4, NMX=400,
             DS=0.01, DSMIN=1e-6, DSMAX=0.05, UZSTOP={2: 3.0}, sv="br", **tight)
    return {name: _b_file_rows(f"b.{name}") for name in ("bte", "bt", "bre", "br")}


def main():
    if not (AUTO_DIR / "python" / "auto").is_dir():
        print(f"auto_crosscheck: AUTO-07p not found in {AUTO_DIR} (apt-get install auto-07p "
              "gfortran)", file=sys.stderr)
        return 2
    here = os.getcwd()
    with tempfile.TemporaryDirectory() as tmp:
        rows = run_auto(tmp)
        os.chdir(here)
    hb_auto = {name: [r[3] for r in rows[name] if r[1] == 3][0] for name in ("bte", "bre")}

    # --- Bautin fold of cycles
    bt = _bautin()
    h = eq.hopf_point(bt, [0.0, 0.0], [-0.1], 0)
    branch = co.cycles_from_hopf(bt, cy.ScipyFlow(bt), h, rho=0.05, ds=0.05, max_amplitude=1.0)
    fold = [s for s in branch.special if s.kind == "fold"][0]
    auto_lp = [r for r in rows["bt"] if r[1] == 5][0][3]   # TY: 3 = HB, 5 = LP of cycles
    r_ours = float(np.linalg.norm(fold.orbit.x0))
    print(f"Bautin Hopf point (exact 0): AUTO-07p {hb_auto['bte'][0]:.3g}, ours {h.parameter:.3g}")
    print("Bautin fold of cycles (exact mu = -0.25, r = 0.70710678119)")
    print(f"  AUTO-07p : mu = {auto_lp[0]:.11g}  L2-norm = {auto_lp[1]:.11g}  "
          f"T = {auto_lp[-1]:.11g}")
    print(f"  ours     : mu = {fold.parameter:.14g}  r = {r_ours:.14g}  T = {fold.orbit.T:.14g}")
    print(f"  |difference| in mu: {abs(auto_lp[0] - fold.parameter):.2g}, in r: "
          f"{abs(auto_lp[1] - r_ours):.2g}")

    # --- Brusselator: Hopf point and the cycle branch
    bs = _brusselator()
    hb = eq.hopf_point(bs, [1.0, 2.0], [1.0, 1.9], 1)
    periodic = [r[3] for r in rows["br"] if r[1] in (0, 4, -4, 9, -9)]
    auto_b = np.array([r[0] for r in periodic if r[0] > hb.parameter + 1e-3])
    ours = co.cycles_from_hopf(bs, cy.ScipyFlow(bs), hb, rho=0.05, ds=0.05, ds_max=0.3,
                               p_range=(1.9, 3.05), values=tuple(auto_b), name="b")
    at = {round(s.parameter, 9): s.orbit for s in ours.special if s.kind == "value"}
    flow = cy.ScipyFlow(bs)
    dT, dL2 = [], []
    for b, l2, *_, T in periodic:
        orbit = at.get(round(b, 9))
        if orbit is None:
            continue            # AUTO's first point is the Hopf point itself
        xs = flow.samples(orbit.x0, orbit.p, orbit.T, 2000)
        dT.append(abs(orbit.T / T - 1))
        dL2.append(abs(np.sqrt(np.mean(np.sum(xs**2, axis=1))) / l2 - 1))
    print("Brusselator a = 1: Hopf point (exact b = 2, omega = 1)")
    print(f"  AUTO-07p : b_H = {hb_auto['bre'][0]:.11g}")
    print(f"  ours     : b_H = {hb.parameter:.14g}  omega = {hb.omega:.14g}  l1 = {hb.l1:.10g}")
    print(f"  cycle branch b in (2, 3], {len(dT)} of AUTO's {len(periodic)} points located on "
          f"ours: max relative difference period {max(dT):.2g}, L2-norm {max(dL2):.2g}")
    print(f"  special points: AUTO {[r[1] for r in rows['br'] if r[1] not in (0, 4, -4, 9, -9)]}"
          f", ours {[s.kind for s in ours.special if s.kind != 'value']} (none expected)")
    return 0


if __name__ == "__main__":
    sys.exit(main())
