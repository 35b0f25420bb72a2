"""``make regenerate``: derive every registered variant and write ``generated/``.

For each variant of ``variants.REGISTERED`` writes the package
``generated/<name>/``: ``full_model.py`` (Eq. 21: ``mass_matrix``,
``forcing``, ``rhs``, ``jacobian``, ``outputs``, and where the variant has
phases ``event``, ``phase`` and the kernels of each phase, see
`full_model_source`), ``reduced_model.py`` (Eq. 24: ``matrix``,
``matrix_undropped``, ``wobble_forcing``, ``tire_constants``) and
``loads.py`` (Eqs. 28-30: ``harmonics``, ``frequencies``); every module
carries ``VARIANT`` and ``OPTIONS`` and a banner line naming them.
``generated/__init__.py`` lists the variants (``VARIANTS``) and re-exports
the paper variant's modules, so ``from wheelshimmy.generated import
full_model`` is the paper's model.  Output is byte-identical from run to run.

Templates
---------
Compiled code that is not derived but must be bound to one variant's
kernels (an integrator that calls ``full_model.rhs``) is written once as a
template, ``derivation/templates/<module>.py.in``, and rendered for every
variant into ``generated/<name>/<module>.py``: numba caches a function on
disk only if the compiled functions it calls are module globals, not
arguments, so each variant needs its own module-level entry points.  A
template's first line lists the hand-written sources it binds
(``# binds: numerics/radau.py``, paths under ``src/wheelshimmy/``); the
rendered module's banner carries the sha256 of the template and of those
sources, so the golden test fails when they change without a regenerate
(and the numba cache of the rendered module, keyed on its file, is then
renewed with it).  In the body ``$variant`` is the variant's name.
``--templates-only`` re-renders just these modules (no SymPy derivation,
well under a second).
"""
import argparse
import concurrent.futures
import os
import string
import sys
import time
from pathlib import Path

import sympy as sp

from . import codegen, linearise, loads, model, variants
from .symbols import ALL_PARAMS, N, STATE_NAMES, T, V0, t, x

ROOT = Path(__file__).resolve().parent.parent
GENERATED = ROOT / "generated"
# The derivation sources that determine the generated code (the audit, the
# paper transcription and the Lagrange cross-check do not).
INPUTS = sorted(Path(__file__).resolve().parent / name for name in (
    "symbols.py", "variants.py", "model.py", "linearise.py", "loads.py", "codegen.py",
    "regenerate.py"))
MODULES = ("full_model", "reduced_model", "loads")
"""The derived modules of every variant's package."""
TEMPLATES = Path(__file__).resolve().parent / "templates"
PACKAGE = ROOT / "src" / "wheelshimmy"
BINDS = "# binds:"


def templates() -> list:
    """The template files, sorted by name."""
    return sorted(TEMPLATES.glob("*.py.in"))


def template_sources(spec, inputs_hash):
    """The rendered templates of ``spec``'s package: path -> text."""
    sources = {}
    for path in templates():
        first, _, body = path.read_text(encoding="utf-8").partition("\n")
        if not first.startswith(BINDS):
            raise ValueError(f"{path}: the first line must be '{BINDS} <sources under src/wheelshimmy>'")
        bound = [PACKAGE / name.strip() for name in first[len(BINDS):].split(",") if name.strip()]
        for source in bound:
            if not source.is_file():
                raise ValueError(f"{path}: binds {source}, which does not exist")
        digest = codegen.inputs_hash([path] + bound)
        head = codegen.render_package_init(".", {}, [], inputs_hash, _variant(spec))
        head = head[:head.index('"""')]
        binds = ", ".join(p.relative_to(PACKAGE).as_posix() for p in bound)
        head += (f"# Template derivation/templates/{path.name} binding {binds}; "
                 f"sha256 {digest}\n")
        module = path.name[:-len(".py.in")]
        sources[f"{spec.name}/{module}.py"] = head + string.Template(body).substitute(
            variant=spec.name, integrate_phase=_integrate_phase(spec),
            phase_kernels=_phase_kernels(spec))
    return sources


_INTEGRATE_ARGS = ("q, x0, t0, t_end, t_out, rtol, atol, _PSI, max_psi, h_max, h_first,",
                   "max_steps, direction, TERMINAL, x_out, x_stop, ev_t, ev_x, ev_which, counts)")


def _integrate_phase(spec):
    """The body of the integrators template's ``_integrate``: the one call of
    ``integrate`` on ``rhs`` and ``jacobian`` for a variant without phases;
    with phases, the call on ``_phase_rhs`` and ``_phase_jacobian``
    (`_phase_kernels`) with the phase's index appended to the parameter
    vector, so that one compiled copy of `integrate` serves every phase."""
    def call(rhs, jacobian, p):
        return "\n".join([f"    return integrate({rhs}, {jacobian}, events, {p},"]
                         + [f"                     {line}" for line in _INTEGRATE_ARGS])

    if not model.phases(spec):
        return call("full_model.rhs", "full_model.jacobian", "p")
    return "\n".join(["    pp = np.empty(p.size + 1)", "    pp[:p.size] = p",
                      "    pp[p.size] = phase",
                      call("_phase_rhs", "_phase_jacobian", "pp")])


def _phase_kernels(spec):
    """The integrators template's ``_phase_rhs`` and ``_phase_jacobian`` of a
    variant with phases: the kernels of the phase whose index (into
    PHASE_NAMES) is the last entry of the extended parameter vector ``pp``
    (the generated kernels read only its leading PARAM_NAMES entries).  The
    phase's kernels are compile-time globals (numba caches a function only
    if the compiled functions it calls are).  Empty without phases."""
    names = list(model.phases(spec))
    if not names:
        return ""
    lines = []
    for kernel, what in (("rhs", "x'"), ("jacobian", "d x' / d x")):
        lines += ["", "", "@numba.njit(cache=True)", f"def _phase_{kernel}(t, x, pp, out):",
                  f'    """{what} by ``full_model.{kernel}_<phase>`` of the phase '
                  f'PHASE_NAMES[pp[-1]]."""',
                  "    phase = pp[pp.size - 1]"]
        for index, name in enumerate(names):
            test = "if" if index == 0 else "elif"
            if index < len(names) - 1:
                lines += [f"    {test} phase == {float(index)!r}:"]
            else:
                lines += ["    else:"]
            lines += [f"        full_model.{kernel}_{name}(t, x, pp, out)"]
    return "\n".join(lines)


def _used(exprs, exclude=()):
    free = set()
    for e in exprs:
        free |= sp.sympify(e).free_symbols
    return [s for s in ALL_PARAMS if s in free and s not in exclude]


def _variant(spec):
    return spec.name, spec.options()


def _variant_constants(spec):
    return {"VARIANT": spec.name, "OPTIONS": spec.options()}


EVENT_DOCS = {
    "delta": "delta (in): the tire deflection (Eq. 5); the tire is in contact where delta > 0, "
             "so a downward zero is a lift-off and an upward one a touchdown",
    "load": "load (lb) = K_T delta - N_min: the light-load range (0 < N <= N_min) begins at "
            "a downward zero and ends at an upward one",
}
"""The docstring of each phase event function."""


def full_model_source(spec, inputs_hash):
    """``full_model.py`` of ``spec``.  For a variant with phases
    (``model.phases``) each phase gets its own smooth kernels
    ``forcing_<phase>``, ``rhs_<phase>``, ``jacobian_<phase>``, derived from
    ``model.full_model(spec, phase)``; ``forcing``, ``rhs`` and ``jacobian``
    are dispatchers that evaluate the event functions and call the kernels
    of the phase at the state (``phase``), so they keep the meaning of the
    Piecewise model ``model.full_model(spec)``, whose outputs and events
    are generated as they are."""
    fm = model.full_model(spec)
    phases = model.phases(spec)
    by_phase = {name: model.full_model(spec, name) for name in phases}
    outputs = list(fm.outputs.values())
    events = list(fm.events.values())
    laws = list(by_phase.values()) or [fm]
    exprs = [e for law in laws for e in list(law.explicit) + list(law.forcing)]
    exprs += list(fm.mass_matrix) + outputs + events
    params = _used(exprs)
    kane = dict(t=t, x=x, p=params, mass_matrix=fm.mass_matrix)
    if phases:
        functions = codegen.render_linear_solve_functions(
            **kane, explicit=laws[0].explicit, forcing=laws[0].forcing, kernels=("mass_matrix",))
        for name, law in by_phase.items():
            functions += codegen.render_linear_solve_functions(
                **kane, explicit=law.explicit, forcing=law.forcing, suffix=f"_{name}",
                kernels=("forcing", "rhs", "jacobian"),
                docs={"forcing": f"``forcing`` in the phase {name} (smooth in x; valid where "
                                 f"the events have the signs PHASE_SIGNS[{list(phases).index(name)}]).",
                      "rhs": f"``rhs`` in the phase {name}: x' = U^-1 forcing, shape (8,), "
                             "by LDL^T; smooth in x, also beyond the phase's boundaries.",
                      "jacobian": f"Analytic Jacobian of ``rhs_{name}``, shape (8, 8), "
                                  "out[i, j] = d x'_i / d x_j."})
    else:
        functions = codegen.render_linear_solve_functions(
            **kane, explicit=fm.explicit, forcing=fm.forcing)
    args = [codegen.Arg("t", scalar=t), codegen.Arg("x", tuple(x)), codegen.Arg("p", tuple(params))]
    functions.append(codegen.render_function(
        "outputs", args, sp.Matrix(outputs),
        "Auxiliary quantities OUTPUT_NAMES at (t, x): normal load N (lb, Eq. 4), "
        "cornering force F_t (lb, Eq. 11), aligning torque M_t (in lb, Eq. 8), "
        "camber gamma (rad, Eq. 9), tire deflection delta (in, Eq. 5), road height p (in, Eq. 1)"
        + ("; longitudinal force F_x = -C_kappa kappa (lb) and slip ratio kappa (1, > 0 braking)"
           if spec.spin == "rolling" else "")
        + ("; N_c (lb), the load at which Eq. 22 is taken: max(N, N_min) in contact, N_min "
           "airborne." if spec.contact == "unilateral" else ".")))
    if events:
        functions.append(codegen.render_function(
            "event", args, sp.Matrix(events),
            "Event functions EVENT_NAMES at (t, x): each is zero where the model changes "
            "phase and the right-hand side is smooth on either side of it.  "
            + ";  ".join(EVENT_DOCS[name] for name in fm.events) + "."))
    if phases:
        functions += codegen.render_phase_dispatch(
            phases, len(events), doc_kernel={
                kernel: f"``{kernel}_<phase>`` of the phase at (t, x) (``phase``): the model "
                        "with its law picked from the state, as the other analyses see it."
                for kernel in ("forcing", "rhs", "jacobian")})
    doc = (f"The full 8-state model U(x) x' = f(x, t) of Eq. 21, exact kinematics; variant "
           f"{spec.describe()}.\n\n"
           "x = STATE_NAMES (Delta in, psi_t rad, psi rad, eta in, theta rad, psi' rad/s, "
           "eta' in/s, theta' rad/s); p = the Parameters attributes PARAM_NAMES, in order."
           + ("\n\nPhases PHASE_NAMES, each where the event functions EVENT_NAMES have the "
              "signs PHASE_SIGNS (+1: > 0, -1: <= 0, 0: either); each has its own smooth "
              "kernels (forcing_<phase>, rhs_<phase>, jacobian_<phase>) for an integrator that "
              "owns the phase; forcing, rhs and jacobian pick the phase from the state."
              if phases else ""))
    constants = {**_variant_constants(spec), "STATE_NAMES": STATE_NAMES,
                 "PARAM_NAMES": [str(s) for s in params], "OUTPUT_NAMES": list(fm.outputs),
                 "EVENT_NAMES": list(fm.events),
                 "EVENT_KINDS": [list(model.EVENT_KINDS[name]) for name in fm.events],
                 "PHASE_NAMES": list(phases),
                 "PHASE_SIGNS": [list(signs) for signs in phases.values()]}
    return codegen.render_module(doc, constants, functions, inputs_hash, _variant(spec))


def reduced_model_source(spec, inputs_hash):
    red = linearise.reduced(spec)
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
            "are removed (reference case: perfect wheel, flat road, theta' = -V0/R_e)."
            + (f"  Not included: {linearise.ROLLING_SPIN_SHIFT}." if spec.spin == "rolling" else "")),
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
    same = ("the paper's [B] with the rolling loads and F_x = -f_r N - M_b/r of steady rolling"
            if spec.spin == "rolling" else "below its thresholds, in contact, the paper's [B]")
    doc = (f"The reduced lateral model of Eq. 24 and the first-order wobble forcing; variant "
           f"{spec.name} ({same}).\n\n"
           "y = Y_NAMES; p = the Parameters attributes PARAM_NAMES, in order (V0, T "
           "and N are arguments).  Geometry (d, I_psi) is at the mean load N0.")
    constants = {**_variant_constants(spec), "Y_NAMES": linearise.Y_NAMES,
                 "PARAM_NAMES": [str(s) for s in params], "TIRE_CONSTANT_NAMES": list(tc)}
    return codegen.render_module(doc, constants, functions, inputs_hash, _variant(spec))


def loads_source(spec, inputs_hash):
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
    doc = (f"Normal-load oscillations of the irregularities (Eqs. 28-30); variant {spec.name} "
           "(the paper's: in contact, F_x = 0 in the balance of the suspension).\n\n"
           "p = the Parameters attributes PARAM_NAMES, in order (V0 is an argument).")
    constants = {**_variant_constants(spec), "SOURCE_NAMES": names,
                 "PARAM_NAMES": [str(s) for s in params]}
    return codegen.render_module(doc, constants, functions, inputs_hash, _variant(spec))


def variant_sources(spec, inputs_hash):
    """The files of the package ``generated/<spec.name>/``: path -> text."""
    makers = {"full_model": full_model_source, "reduced_model": reduced_model_source,
              "loads": loads_source}
    sources = {f"{spec.name}/__init__.py": codegen.render_package_init(
        f"The generated kernels of the model variant {spec.describe()}.",
        {**_variant_constants(spec), "DESCRIPTION": spec.describe()},
        [f"from . import {', '.join(MODULES)}  # noqa: F401"],
        inputs_hash, _variant(spec))}
    for name in MODULES:
        sources[f"{spec.name}/{name}.py"] = makers[name](spec, inputs_hash)
    return sources


def package_init_source(inputs_hash):
    """``generated/__init__.py``: the registered variants and the paper's modules."""
    names = [spec.name for spec in variants.REGISTERED]
    return codegen.render_package_init(
        "Generated model code (see derivation/): one package per model variant, VARIANTS.\n\n"
        "full_model, reduced_model and loads here are the paper variant's "
        "(generated/paper/); wheelshimmy.models finds the others.",
        {"VARIANTS": names, "DEFAULT": variants.PAPER.name},
        [f"from .{variants.PAPER.name} import {', '.join(MODULES)}  # noqa: F401"], inputs_hash)


def _derived(spec, inputs_hash):
    began = time.perf_counter()
    return spec.name, variant_sources(spec, inputs_hash), time.perf_counter() - began


def _derive_all(inputs_hash, jobs):
    """Every variant's derived modules; the variants are independent, so with
    ``jobs`` > 1 they are derived in that many processes (the output does not
    depend on it: each derivation starts from the same frames and symbols, and
    SymPy's caches only memoise)."""
    sources = {}
    if jobs > 1:
        with concurrent.futures.ProcessPoolExecutor(jobs) as pool:
            done = list(pool.map(_derived, variants.REGISTERED,
                                 [inputs_hash] * len(variants.REGISTERED)))
    else:
        done = [_derived(spec, inputs_hash) for spec in variants.REGISTERED]
    for name, files, seconds in done:
        sources.update(files)
        print(f"derived {name} in {seconds:.1f} s")
    return sources


def _is_generated(path):
    with path.open(encoding="utf-8") as fh:
        return fh.readline() == f"# {codegen.BANNER}.\n"


def _is_template(path):
    with path.open(encoding="utf-8") as fh:
        return any(line.startswith("# Template derivation/templates/") for line in fh.readlines()[:5])


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", type=Path, default=GENERATED,
                        help="folder to write into (default: generated/)")
    parser.add_argument("--jobs", type=int, default=min(len(variants.REGISTERED), os.cpu_count() or 1),
                        help="variants derived in parallel processes (default: one per core)")
    parser.add_argument("--templates-only", action="store_true",
                        help="re-render only the template modules (derivation/templates/)")
    args = parser.parse_args(argv)
    out = args.out
    start = time.perf_counter()
    digest = codegen.inputs_hash(INPUTS)
    out.mkdir(parents=True, exist_ok=True)
    sources = {} if args.templates_only else {"__init__.py": package_init_source(digest)}
    if not args.templates_only:
        sources.update(_derive_all(digest, args.jobs))
    for spec in variants.REGISTERED:
        sources.update(template_sources(spec, digest))
    for name, text in sources.items():
        changed = codegen.write_if_changed(out / name, text)
        print(f"{'wrote' if changed else 'unchanged'} {out / name}")
    for path in sorted(out.rglob("*.py")):
        if args.templates_only and not _is_template(path):
            continue
        if path.relative_to(out).as_posix() not in sources and _is_generated(path):
            path.unlink()
            print(f"removed {path} (no longer generated)")
    print(f"regenerated in {time.perf_counter() - start:.1f} s")


if __name__ == "__main__":
    sys.exit(main())
