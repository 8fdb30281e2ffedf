"""Common look of every figure: Agg canvas, constrained layout, colours, units.

Figures are built as :class:`matplotlib.figure.Figure` objects on an explicit Agg
canvas (no pyplot, no global backend switch), sized for about 1000 px width.
"""

from __future__ import annotations

import functools
from collections.abc import Callable, Mapping
from pathlib import Path
from types import MappingProxyType
from typing import Any, ParamSpec, TypeVar

import matplotlib as mpl
import numpy as np
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.figure import Figure
from numpy.typing import NDArray

from vesselmpc.conventions import FloatArray

P = ParamSpec("P")
R = TypeVar("R")

DPI = 100
"""Dots per inch of the PNGs: a 10 in wide figure is 1000 px."""
WIDTH = 10.0
"""Default figure width, in."""

OWN = "C0"
REFERENCE = "0.15"
PREDICTION = "C4"
BOUND = "C3"
TARGETS = ("C1", "C2", "C5", "C6", "C7", "C8", "C9")
TRACK_Z = 4.0
"""Drawing order of the ship tracks in plan views."""
REFERENCE_LINE: Mapping[str, Any] = MappingProxyType(
    {"color": REFERENCE, "ls": (0, (5.0, 3.0)), "lw": 1.1, "zorder": TRACK_Z + 0.6})
"""The reference path in plan views: dashed, drawn above the tracks (a target may sail
along it, own ship follows it), so that the tracks show through the gaps."""

RC: dict[str, float | bool] = {
    "font.size": 10.0,
    "axes.titlesize": 11.0,
    "axes.labelsize": 10.0,
    "legend.fontsize": 9.0,
    "axes.grid": True,
    "grid.alpha": 0.3,
    "lines.linewidth": 1.4,
}


def target_colour(index: int) -> str:
    """Colour of the target with this index."""
    return TARGETS[index % len(TARGETS)]


def styled(func: Callable[P, R]) -> Callable[P, R]:
    """Run ``func`` with the figure style of :data:`RC` in force."""

    @functools.wraps(func)
    def wrapper(*args: P.args, **kwargs: P.kwargs) -> R:
        with mpl.rc_context():
            params: Any = mpl.rcParams  # typed with literal keys only
            params.update(RC)
            return func(*args, **kwargs)

    return wrapper


def new_figure(height: float, width: float = WIDTH) -> Figure:
    """A figure (size in inches) with constrained layout on an Agg canvas."""
    fig = Figure(figsize=(width, height), dpi=DPI, layout="constrained")
    FigureCanvasAgg(fig)
    return fig


def save(fig: Figure, path: Path) -> Path:
    """Write ``fig`` as PNG to ``path`` (parent created); returns ``path``."""
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path, dpi=DPI)
    return path


ANGLE_WINDOWS = (-180.0, 0.0, -90.0, 90.0)
"""Lower edges (deg) of the 360 deg ranges an angle plot may use, preferred first:
±180 deg, 0-360 deg, -90-270 deg, 90-450 deg."""


def wrap_degrees(angle: FloatArray, low: float = -180.0) -> FloatArray:
    """Angle (rad) as degrees in ``[low, low + 360)`` (NaN stays NaN)."""
    return np.asarray(low + np.mod(np.degrees(np.asarray(angle, dtype=float)) - low, 360.0))


def _wraps(deg: FloatArray) -> NDArray[np.intp]:
    """Indices ``k`` where the line jumps by more than half a turn from ``k`` to ``k + 1``."""
    with np.errstate(invalid="ignore"):
        return np.flatnonzero(np.abs(np.diff(deg)) > 180.0)


def angle_window(*angles: FloatArray) -> float:
    """The lower edge (deg) of :data:`ANGLE_WINDOWS` at which the lines of ``angles``
    (rad) wrap least often (the first such): ±180 deg unless the ship heads about
    south, or turns through 180 deg, where another window keeps the line whole."""
    counts = [sum(_wraps(wrap_degrees(a, low)).size for a in angles) for low in ANGLE_WINDOWS]
    return ANGLE_WINDOWS[int(np.argmin(counts))]


def break_at_wraps(t: FloatArray, angle: FloatArray,
                   low: float = -180.0) -> tuple[FloatArray, FloatArray]:
    """Angle (rad) as degrees in ``[low, low + 360)``, with NaN at the wraps, and
    matching ``t``.

    The NaN breaks the line where the angle jumps by a full turn, so a plot does not
    draw a vertical stroke across the axes.
    """
    deg = wrap_degrees(angle, low)
    jumps = _wraps(deg)
    if not jumps.size:
        return np.asarray(t, dtype=float), deg
    return (np.insert(np.asarray(t, dtype=float), jumps + 1, np.nan),
            np.insert(deg, jumps + 1, np.nan))
