"""The ``wheelshimmy fit-tire`` command: Eq. 22's tire constants fitted to
measured data (`tire_fit`), reported with standard errors and residuals,
written as the ``[tire]`` table of a parameter file."""
from __future__ import annotations

import argparse
import sys
from pathlib import Path

from .cli import KEEPS, command
from .params import FIELD_INFO, Parameters
from .tire_fit import (COEFFICIENTS, UNITS, extrapolation_warnings, fit_tire,
                       fitted_parameters, read_tire_data)


def _arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("data", metavar="DATA.csv", type=Path,
                        help="measured tire constants: columns N (lb), V (in/s) and any of "
                             "C, C1, C2, mu1, K1, C_L (paper units); '#' lines are comments")
    parser.add_argument("--N-ref", dest="N_ref", type=float, metavar="LB",
                        help="pivot load of Eq. 22 (lb; default: N_ref of the parameters)")
    parser.add_argument("--write", metavar="FILE.toml", type=Path,
                        help="write the parameters of --params with the fitted tire as its "
                             "[tire] table (a complete parameter file)")


@command("fit-tire", "fit the load (and, for C1, speed) dependence of Eq. 22 to measured tire "
         "constants by least squares", _arguments, model=KEEPS)
def _fit_tire(args: argparse.Namespace, params: Parameters) -> int:
    data = read_tire_data(args.data)
    fit = fit_tire(data, params.N_ref if args.N_ref is None else args.N_ref)
    gear_name = "the paper's gear" if params.is_paper else params.label
    name = args.write.stem if args.write else f"{gear_name} with the tire of {args.data.name}"
    gear = fitted_parameters(params, fit, name, f"fit of {args.data.name}")
    print(f"fit-tire: {args.data} ({len(data.N)} rows), Eq. 22 about N_ref = {fit.N_ref:g} lb; "
          f"gear: {params.label}")
    print(f"measured loads {fit.load_range[0]:g}-{fit.load_range[1]:g} lb"
          + (f", C1 speeds {fit.speed_range[0]:g}-{fit.speed_range[1]:g} in/s" if "C1" in fit.fits else ""))
    print(f"\n{'coefficient':<12} {'value':>14} {'std. error':>11}  units")
    for constant, constant_fit in fit.fits.items():
        for coefficient in COEFFICIENTS[constant]:
            print(f"{coefficient:<12} {constant_fit.coefficients[coefficient]:>14.6g} "
                  f"{constant_fit.standard_errors[coefficient]:>11.3g}  {FIELD_INFO[coefficient].units}")
    print("\nresiduals (measured - fitted):")
    for constant, constant_fit in fit.fits.items():
        worst = int(abs(constant_fit.residuals).argmax())
        print(f"  {constant:<4} {len(constant_fit.residuals)} rows, rms {constant_fit.rms_residual:.3g}, "
              f"largest {constant_fit.residuals[worst]:.3g} {UNITS[constant]} "
              f"(line {constant_fit.rows[worst]}, N = {constant_fit.N[worst]:g} lb, "
              f"V = {constant_fit.V[worst]:g} in/s)")
    missing = [c for c in COEFFICIENTS if c not in fit.fits]
    if missing:
        print(f"not measured, kept from {params.label}: "
              + ", ".join(f"{c} ({', '.join(COEFFICIENTS[c])})" for c in missing))
    for warning in extrapolation_warnings(gear, fit):
        print(f"wheelshimmy: warning: {warning}", file=sys.stderr)
    text = gear.toml_text(header=f"gear: {params.label}; tire fitted by wheelshimmy fit-tire "
                                 f"from {args.data.name} (K_T kept: not part of Eq. 22)",
                          tire_table=True)
    print("\n" + text[text.index("[tire]"):], end="")
    if args.write:
        args.write.write_text(text, encoding="utf-8")
        print(f"\nwrote {args.write}")
    return 0
