"""Registry of the figures.

`FIGURES` maps a figure's key (the paper's figure number as a string, e.g.
``"9"``, or a name such as ``"acceleration"``) to a function ``(params,
out_dir) -> list of written paths``.  Modules that draw figures register
them with `figure`; the command line (``wheelshimmy reproduce``,
``wheelshimmy figures --only 9,10``) runs them.  Figures that go beyond the
paper (the model variants of issues 12-13: limit cycles, the nonlinear
forced response) are registered with ``beyond=True``: they are in
`FIGURES` like the others and their keys, in registration order, in
`BEYOND_THE_PAPER`; the report shows them in its own section, after the
paper's parts.  Every PNG and CSV a registered figure writes names the
parameter set it was made from (`Parameters.header`).
"""
from __future__ import annotations

import contextvars
import errno
import functools
import os
from pathlib import Path
from typing import Callable

import numpy as np

from .params import Parameters

FigureFunction = Callable[[Parameters, Path], list[Path]]

FIGURES: dict[str, FigureFunction] = {}

BEYOND_THE_PAPER: list[str] = []
"""Keys of the registered figures that go beyond the paper (``beyond=True``)."""

_PARAMETER_SET = contextvars.ContextVar("parameter_set", default="")
"""`Parameters.header` of the figure being made ('' outside one)."""


def figure(key: str, *, beyond: bool = False) -> Callable[[FigureFunction], FigureFunction]:
    """Decorator: register ``function`` as the maker of figure ``key``; its
    PNGs and CSVs are stamped with the parameter set's name and tire.
    ``beyond``: the figure goes beyond the paper (`BEYOND_THE_PAPER`)."""
    def register(function: FigureFunction) -> FigureFunction:
        if key in FIGURES:
            raise ValueError(f"figure {key!r} is registered twice")

        @functools.wraps(function)
        def labelled(params: Parameters, out_dir: Path) -> list[Path]:
            token = _PARAMETER_SET.set(params.header)
            try:
                return function(params, out_dir)
            finally:
                _PARAMETER_SET.reset(token)

        FIGURES[key] = labelled
        if beyond:
            BEYOND_THE_PAPER.append(key)
        return labelled
    return register


def make_figures(keys: list[str], params: Parameters, out_dir: Path) -> list[Path]:
    """Make the figures ``keys`` (registered keys) in ``out_dir``; the paths
    written.  ``out_dir`` is created if missing, but not its parents."""
    out_dir = Path(out_dir)
    out_dir.mkdir(exist_ok=True)
    written: list[Path] = []
    for key in keys:
        written += FIGURES[key](params, out_dir)
    return written


def write_atomically(path: Path, write: Callable[[Path], None]) -> Path:
    """Call ``write(temporary)`` and move the temporary file onto ``path``
    (``os.replace``: a reader sees the old file or the new one, never half of
    one, even after Ctrl-C).

    An `OSError` names ``path``, never the temporary file: ``path`` being a
    directory is refused before anything is written, and an error about
    the temporary file (a missing directory, a full disk) is raised again
    with ``path`` as its file name.
    """
    path = Path(path)
    if path.is_dir():
        raise IsADirectoryError(errno.EISDIR, "is a directory, expected a file name", str(path))
    temporary = path.with_name(f".{path.name}.{os.getpid()}.tmp")
    try:
        write(temporary)
        os.replace(temporary, path)
    except OSError as err:
        names = {os.fspath(name) for name in (err.filename, err.filename2) if name is not None}
        if err.errno is None or not names & {str(temporary), os.fspath(temporary.absolute())}:
            raise
        raise type(err)(err.errno, err.strerror, str(path)) from None
    finally:
        temporary.unlink(missing_ok=True)
    return path


def save_png(fig, path: Path, dpi: int = 150) -> Path:
    """Write a matplotlib figure as PNG, atomically, and close it."""
    import matplotlib.pyplot as plt

    if _PARAMETER_SET.get():
        fig.text(0.003, 0.997, _PARAMETER_SET.get(), ha="left", va="top", fontsize=7, color="0.35")
    try:
        return write_atomically(path, lambda tmp: fig.savefig(tmp, format="png", dpi=dpi))
    finally:
        plt.close(fig)


def save_csv(path: Path, header: str, columns, data: np.ndarray | None = None) -> Path:
    """Write the plotted data as CSV (``header`` lines as # comments), atomically:
    ``columns`` names the columns of ``data``, or is a dict name -> values."""
    if data is None:
        data = np.column_stack([np.ravel(v) for v in columns.values()])
        columns = list(columns)
    if _PARAMETER_SET.get():
        header = f"{header}\n{_PARAMETER_SET.get()}"
    comments = "".join(f"# {line}\n" for line in header.splitlines())
    return write_atomically(path, lambda tmp: np.savetxt(
        tmp, data, delimiter=",", fmt="%.10g", header=comments + ",".join(columns), comments=""))
