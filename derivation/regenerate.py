"""``make regenerate``: derive the model and write ``generated/``.

Writes ``generated/full_model.py`` (Eq. 21: ``mass_matrix``, ``forcing``,
``rhs``, ``jacobian``, ``outputs``) and ``generated/reduced_model.py``
(Eq. 24: ``matrix``, ``matrix_undropped``, ``wobble_forcing``,
``tire_constants``) and ``generated/loads.py`` (Eqs. 28-30: ``harmonics``,
``frequencies``).  Output is byte-identical from run to run.
"""
import argparse
import sys
import time
from pathlib import Path

import sympy as sp

from . import codegen, linearise, loads, model
from .symbols import ALL_PARAMS, N, STATE_NAMES, T, V0, t, x

ROOT = Path(__file__).resolve().parent.parent
GENERATED = ROOT / "generated"
# The derivation sources that determine the generated code (the audit, the
# paper transcription and the Lagrange cross-check do not).
INPUTS = sorted(Path(__file__).resolve().parent / name for name in (
    "symbols.py", "model.py", "linearise.py", "loads.py", "codegen.py", "regenerate.py"))


def _used(exprs, exclude=()):
    free = set()
    for e in exprs:
        free |= sp.sympify(e).free_symbols
    return [s for s in ALL_PARAMS if s in free and s not in exclude]


def full_model_source(inputs_hash):
    fm = model.full_model()
    outputs = list(fm.outputs.values())
    exprs = list(fm.explicit) + list(fm.mass_matrix) + list(fm.forcing) + outputs
    params = _used(exprs)
    functions = codegen.render_linear_solve_functions(
        t=t, x=x, p=params, explicit=fm.explicit, mass_matrix=fm.mass_matrix,
        forcing=fm.forcing)
    args = [codegen.Arg("t", scalar=t), codegen.Arg("x", tuple(x)), codegen.Arg("p", tuple(params))]
    functions.append(codegen.render_function(
        "outputs", args, sp.Matrix(outputs),
        "Auxiliary quantities OUTPUT_NAMES at (t, x): normal load N (lb, Eq. 4), "
        "cornering force F_t (lb, Eq. 11), aligning torque M_t (in lb, Eq. 8), "
        "camber gamma (rad, Eq. 9), tire deflection delta (in, Eq. 5), road height p (in, Eq. 1)."))
    doc = ("The full 8-state model U(x) x' = f(x, t) of Eq. 21, exact kinematics.\n\n"
           "x = STATE_NAMES (Delta in, psi_t rad, psi rad, eta in, theta rad, psi' rad/s, "
           "eta' in/s, theta' rad/s); p = the Parameters attributes PARAM_NAMES, in order.")
    constants = {"STATE_NAMES": STATE_NAMES, "PARAM_NAMES": [str(s) for s in params],
                 "OUTPUT_NAMES": list(fm.outputs)}
    return codegen.render_module(doc, constants, functions, inputs_hash)


def reduced_model_source(inputs_hash):
    red = linearise.reduced()
    tc = model.tire_constants(N, V0)
    exprs = list(red.B) + list(red.B_undropped) + list(red.wobble) + list(tc.values())
    scalars = (V0, T, N)
    params = _used(exprs, exclude=scalars)
    args = [codegen.Arg("V0", scalar=V0), codegen.Arg("T", scalar=T), codegen.Arg("N", scalar=N),
            codegen.Arg("p", tuple(params))]
    dropped = "; ".join(linearise.DROPPED)
    functions = [
        codegen.render_function(
            "matrix", args, red.B,
            "[B] of Eq. 24 (4 x 4, states Delta, psi_t, psi, psi') at speed V0 (in/s), "
            "trail T (in) and normal load N (lb), tire constants from Eq. 22 at (N, V0).  "
            f"The small terms the paper drops are removed: {dropped}."),
        codegen.render_function(
            "matrix_undropped", args, red.B_undropped,
            "The lateral block of the linearised model before the terms Eq. 24 drops "
            "are removed (reference case: perfect wheel, flat road, theta' = -V0/R_e)."),
        codegen.render_function(
            "wobble_forcing", args, red.wobble,
            "Forcing of the out-of-true wheel: y' = B y + beta (out[:, 0] cos(theta) + "
            "out[:, 1] sin(theta)), theta = -V0 t/R_e (Eq. 23), to first order in beta."),
        codegen.render_function(
            "tire_constants", [codegen.Arg("V0", scalar=V0), codegen.Arg("N", scalar=N),
                               codegen.Arg("p", tuple(params))],
            sp.Matrix(list(tc.values())),
            "Tire constants of Eq. 22 at speed V0 and load N: TIRE_CONSTANT_NAMES."),
    ]
    doc = ("The reduced lateral model of Eq. 24 and the first-order wobble forcing.\n\n"
           "y = Y_NAMES; p = the Parameters attributes PARAM_NAMES, in order (V0, T "
           "and N are arguments).  Geometry (d, I_psi) is at the mean load N0.")
    constants = {"Y_NAMES": linearise.Y_NAMES, "PARAM_NAMES": [str(s) for s in params],
                 "TIRE_CONSTANT_NAMES": list(tc)}
    return codegen.render_module(doc, constants, functions, inputs_hash)


def loads_source(inputs_hash):
    harm = loads.harmonics()
    names = list(harm)
    coefficients = sp.Matrix([[harm[s].N_c, harm[s].N_s] for s in names])
    omegas = sp.Matrix([harm[s].omega for s in names])
    params = _used(list(coefficients) + list(omegas), exclude=(V0,))
    args = [codegen.Arg("V0", scalar=V0), codegen.Arg("p", tuple(params))]
    functions = [
        codegen.render_function(
            "harmonics", args, coefficients,
            "Steady normal-load oscillation of each source in SOURCE_NAMES at speed V0 "
            "(in/s): out[i] = (N_c, N_s) in lb, N = N0 + N_c cos(phi) + N_s sin(phi), "
            "phi = omega t the source's phase (Eqs. 28-30, by harmonic balance of the "
            "eta equation, first order in the irregularity amplitudes)."),
        codegen.render_function(
            "frequencies", args, omegas,
            "Frequency omega (rad/s) of each source in SOURCE_NAMES: omega_c = V0/R_e "
            "(Eq. 26) for the wheel, omega_r = 2 pi V0/lam for the road."),
    ]
    doc = ("Normal-load oscillations of the irregularities (Eqs. 28-30).\n\n"
           "p = the Parameters attributes PARAM_NAMES, in order (V0 is an argument).")
    constants = {"SOURCE_NAMES": names, "PARAM_NAMES": [str(s) for s in params]}
    return codegen.render_module(doc, constants, functions, inputs_hash)


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", type=Path, default=GENERATED,
                        help="folder to write into (default: generated/)")
    out = parser.parse_args(argv).out
    start = time.perf_counter()
    digest = codegen.inputs_hash(INPUTS)
    out.mkdir(parents=True, exist_ok=True)
    sources = {
        "__init__.py": codegen.render_module(
            "Generated model code (see derivation/).  Import full_model and reduced_model.",
            {}, [], digest).replace("import math\n\nimport numba\nimport numpy as np  # noqa: F401  (the kernels take numpy arrays)\n", ""),
        "full_model.py": full_model_source(digest),
        "reduced_model.py": reduced_model_source(digest),
        "loads.py": loads_source(digest),
    }
    for name, text in sources.items():
        changed = codegen.write_if_changed(out / name, text)
        print(f"{'wrote' if changed else 'unchanged'} {out / name}")
    print(f"regenerated in {time.perf_counter() - start:.1f} s")


if __name__ == "__main__":
    sys.exit(main())
