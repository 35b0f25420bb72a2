"""Registry of the paper's figures.

`FIGURES` maps a figure's key (the paper's figure number as a string, e.g.
``"9"``) to a function ``(params, out_dir) -> list of written paths``.
Modules that draw figures register them with `figure`; the command line
(``wheelshimmy reproduce``, ``wheelshimmy figures --only 9,10``) runs them.
"""
from __future__ import annotations

from pathlib import Path
from typing import Callable

from .params import Parameters

FigureFunction = Callable[[Parameters, Path], list[Path]]

FIGURES: dict[str, FigureFunction] = {}


def figure(key: str) -> Callable[[FigureFunction], FigureFunction]:
    """Decorator: register ``function`` as the maker of figure ``key``."""
    def register(function: FigureFunction) -> FigureFunction:
        if key in FIGURES:
            raise ValueError(f"figure {key!r} is registered twice")
        FIGURES[key] = function
        return function
    return register


def make_figures(keys: list[str], params: Parameters, out_dir: Path) -> list[Path]:
    """Make the figures ``keys`` (registered keys) in ``out_dir``; the paths written."""
    out_dir.mkdir(parents=True, exist_ok=True)
    written: list[Path] = []
    for key in keys:
        written += FIGURES[key](params, out_dir)
    return written
