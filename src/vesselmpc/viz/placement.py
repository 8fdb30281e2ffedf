"""Placing the text labels of a figure so that no two overlap and none leaves its axes.

A label is an :class:`~matplotlib.text.Annotation` anchored at a point (a ship at a
time, a closest approach, the end of a plan). Its text is moved around the anchor:
candidate offsets lie on rings of growing radius (points), in eight directions, each
ring tried nearest first to the direction the label was drawn in. A candidate is taken
when the text box lies inside the axes and overlaps no label placed before it (nor any
other text of the axes); among free candidates the one covering fewest hulls (and other
``avoid`` artists) wins. Groups are placed in order, so the labels that matter most
(closest approaches) come first. A label of a *required* group with no free candidate
keeps its least crowded place; any other such label is hidden, so that on a crowded
plot (a long run, ships close together) fewer labels show but none overlap.

The figure is drawn once before placing, with the labels kept out of the layout, so
the boxes measured are the final ones. An axis whose tick labels overlap (large
coordinates on a narrow panel) first gets fewer ticks (:func:`fit_ticks`).
"""

from __future__ import annotations

import itertools
import math
from collections.abc import Sequence
from dataclasses import dataclass, field
from typing import Any

from matplotlib.artist import Artist
from matplotlib.axes import Axes
from matplotlib.axis import Axis, XAxis
from matplotlib.figure import Figure
from matplotlib.text import Annotation, Text
from matplotlib.ticker import MaxNLocator
from matplotlib.transforms import Bbox

DIRECTIONS = tuple((math.cos(math.radians(a)), math.sin(math.radians(a)))
                   for a in range(0, 360, 45))
"""Unit directions of the candidate offsets: east, north-east, ..., south-east."""
PAD = 2.0
"""Gap kept between two label boxes, pixels."""
TICK_ROUNDS = 5
"""At most this many times is an axis given fewer ticks."""


@dataclass(frozen=True)
class LabelGroup:
    """Labels placed together: ``radii`` (points) of the candidate rings; ``required``
    labels are never hidden."""

    labels: Sequence[Annotation]
    radii: Sequence[float]
    required: bool = False
    avoid: Sequence[Artist] = field(default_factory=tuple)


def candidates(initial: tuple[float, float], radii: Sequence[float]) -> list[tuple[float, float]]:
    """Offsets (points) around the anchor: the ``initial`` one first, then each ring of
    ``radii`` in eight directions, nearest in angle to ``initial`` first."""
    dx, dy = initial
    start = math.atan2(dy, dx) if (dx, dy) != (0.0, 0.0) else 0.0
    out = [(float(dx), float(dy))]
    for radius in radii:
        ring = sorted(DIRECTIONS, key=lambda d: _angle_gap(math.atan2(d[1], d[0]), start))
        out += [(radius * cx, radius * cy) for cx, cy in ring]
    return out


def _angle_gap(a: float, b: float) -> float:
    return abs(math.remainder(a - b, 2.0 * math.pi))


def _align(label: Annotation, offset: tuple[float, float]) -> None:
    """Put the text at ``offset`` (points) from its anchor, on the side it points to."""
    dx, dy = offset
    label.set_horizontalalignment("left" if dx > 0.5 else "right" if dx < -0.5 else "center")
    label.set_verticalalignment("bottom" if dy > 0.5 else "top" if dy < -0.5 else "center")
    label.set_position(offset)  # xyann: the text position in offset points


def text_box(text: Text, renderer: Any) -> Bbox:
    """The box of a text without an annotation's arrow, display units, padded."""
    return Text.get_window_extent(text, renderer).padded(PAD)


def _anchor_inside(label: Annotation, ax: Axes, frame: Bbox) -> bool:
    """Whether the data point a label belongs to is in view (else matplotlib would not
    draw the label, or draw it pointing outside the axes); True for other anchors."""
    if label.xycoords != "data":
        return True
    x, y = ax.transData.transform(label.xy)
    return bool(frame.contains(x, y))


def arrange_labels(fig: Figure, plans: Sequence[tuple[Axes, Sequence[LabelGroup]]]) -> None:
    """Place the label groups of each axes of ``fig`` (module docstring)."""
    movable = [label for _, groups in plans for g in groups for label in g.labels]
    if not movable:
        return
    for label in movable:
        label.set_in_layout(False)
    canvas: Any = fig.canvas
    canvas.draw()
    for _ in range(TICK_ROUNDS):
        if not fit_ticks(fig, canvas.get_renderer()):
            break
        canvas.draw()
    renderer = canvas.get_renderer()
    for ax, groups in plans:
        _arrange_axes(ax, groups, renderer)


def _arrange_axes(ax: Axes, groups: Sequence[LabelGroup], renderer: Any) -> None:
    frame = ax.get_window_extent(renderer)
    mine = {id(label) for g in groups for label in g.labels}
    taken = [text_box(t, renderer) for t in ax.texts
             if id(t) not in mine and t.get_visible() and t.get_text()]
    for group in groups:
        avoid = [a.get_window_extent(renderer) for a in group.avoid]
        for label in group.labels:
            if not label.get_visible() or not _anchor_inside(label, ax, frame):
                label.set_visible(False)
                continue
            best: tuple[tuple[int, int], Bbox, tuple[float, float]] | None = None
            for offset in candidates(_offset(label), group.radii):
                _align(label, offset)
                box = text_box(label, renderer)
                outside = not (box.x0 >= frame.x0 and box.x1 <= frame.x1
                               and box.y0 >= frame.y0 and box.y1 <= frame.y1)
                cost = (sum(box.overlaps(o) for o in taken) + 1000 * outside,
                        sum(box.overlaps(o) for o in avoid))
                if best is None or cost < best[0]:
                    best = (cost, box, offset)
                if cost == (0, 0):
                    break
            if best is None or (best[0][0] > 0 and not group.required):
                label.set_visible(False)
                continue
            _align(label, best[2])
            taken.append(best[1])


def _offset(label: Annotation) -> tuple[float, float]:
    """The offset (points) the label was drawn with."""
    dx, dy = label.get_position()
    return float(dx), float(dy)


def drawn_tick_labels(axis: Axis) -> list[Text]:
    """The tick labels matplotlib draws on ``axis``: of the ticks in view, visible and
    not empty (the axis keeps labels of ticks outside the view, which are not drawn)."""
    lo, hi = sorted(float(v) for v in axis.get_view_interval())
    eps = 1e-9 * max(hi - lo, 1e-300)
    return [label for tick in axis.get_major_ticks() if lo - eps <= tick.get_loc() <= hi + eps
            for label in (tick.label1, tick.label2) if label.get_visible() and label.get_text()]


def _crowded_axis(axis: Axis, renderer: Any) -> int | None:
    """The number of tick labels drawn on ``axis`` if two of them overlap, else None."""
    shown = drawn_tick_labels(axis)
    boxes = [t.get_window_extent(renderer).padded(PAD) for t in shown]
    boxes.sort(key=lambda b: float(b.x0 if isinstance(axis, XAxis) else b.y0))
    if any(a.overlaps(b) for a, b in itertools.pairwise(boxes)):
        return len(shown)
    return None


def fit_ticks(fig: Figure, renderer: Any) -> bool:
    """Give each axis of ``fig`` (secondary axes too) whose tick labels overlap fewer
    ticks; True when any axis changed (the figure must be drawn again)."""
    changed = False
    for ax in fig.axes:
        for part in [ax, *ax.child_axes]:
            if not part.axison:
                continue
            for axis in (part.xaxis, part.yaxis):
                count = _crowded_axis(axis, renderer)
                if count is not None and count > 2:
                    axis.set_major_locator(MaxNLocator(nbins=count - 2,
                                                       steps=[1, 2, 2.5, 5, 10]))
                    changed = True
    return changed
