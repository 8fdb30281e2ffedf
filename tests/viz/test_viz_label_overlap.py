"""No two labels of a figure overlap, and none leaves its axes, whatever the run length.

Measured with matplotlib's renderer: the boxes of the texts drawn in each axes (time
stamps, plan and CPA labels, the minima of the distance plot) and of the tick labels.
"""

from __future__ import annotations

import itertools
from pathlib import Path
from typing import Any

import numpy as np
import pytest
from matplotlib.axes import Axes
from matplotlib.axis import Axis
from matplotlib.figure import Figure
from matplotlib.text import Annotation, Text
from matplotlib.transforms import Bbox
from viz_records import LABELS, _own_path, _target, build_record

from vesselmpc.colav.domains import Domain
from vesselmpc.sim.recording import SimulationRecord
from vesselmpc.viz import timeseries
from vesselmpc.viz.trajectory import encounter_figure, trajectory_figure


def _crowded(duration: float) -> SimulationRecord:
    """Own ship north at 5 m/s past three targets in a tight group (head-on, crossing
    from starboard, overtaken), over ``duration`` seconds: many labels close together."""
    fine_t = np.linspace(0.0, duration, 1201)
    mid = 0.5 * duration
    own = _own_path(fine_t, 0.15 * 5.0 * mid, mid, 0.2 * duration)
    cpa_north = 5.0 * mid
    targets = [
        ("T1", _target(fine_t, cpa_north + 5.0 * mid, -60.0, np.pi, 5.0)),
        ("T2", _target(fine_t, cpa_north + 40.0, 4.0 * mid, -0.5 * np.pi, 4.0)),
        ("T3", _target(fine_t, cpa_north - 2.5 * mid + 80.0, 120.0, 0.0, 2.5)),
    ]
    k = len(np.arange(0, len(fine_t) - 1, 10))
    sit = np.zeros((k, 3), dtype=np.int64)
    sit[k // 4: 3 * k // 4] = [LABELS.index("head_on"), LABELS.index("crossing_give_way"),
                               LABELS.index("overtaking")]
    rad = Domain.circle(40.0)
    return build_record(f"crowded_{duration:g}s", own, fine_t, targets, "circle", rad, rad, sit,
                        safety_distance=20.0)


def _box(text: Text, renderer: Any) -> Bbox:
    return Text.get_window_extent(text, renderer)


def _drawn(ax: Axes, text: Text, renderer: Any) -> bool:
    """Whether matplotlib draws ``text`` (visible, not empty, anchor in view)."""
    if not text.get_visible() or not text.get_text():
        return False
    if isinstance(text, Annotation) and text.xycoords == "data":
        x, y = ax.transData.transform(text.xy)
        return bool(ax.get_window_extent(renderer).contains(x, y))
    return True


def overlaps(fig: Figure) -> list[str]:
    """Every pair of overlapping labels of ``fig``, and every label outside its axes."""
    fig.canvas.draw()
    renderer = fig.canvas.get_renderer()  # type: ignore[attr-defined]
    found = []
    for ax in fig.axes:
        if not ax.axison:
            continue
        for part in [ax, *ax.child_axes]:  # the lat/lon axes too
            found += _tick_overlaps(part.xaxis, renderer) + _tick_overlaps(part.yaxis, renderer)
        frame = ax.get_window_extent(renderer)
        texts = [t for t in ax.texts if _drawn(ax, t, renderer)]
        boxes = [_box(t, renderer) for t in texts]
        for i, (a, box) in enumerate(zip(texts, boxes, strict=True)):
            if not (frame.x0 <= box.x0 and box.x1 <= frame.x1 and frame.y0 <= box.y0
                    and box.y1 <= frame.y1):
                found.append(f"{a.get_text()!r} outside the axes")
            found += [f"{a.get_text()!r} on {b.get_text()!r}"
                      for b, other in zip(texts[i + 1:], boxes[i + 1:], strict=True)
                      if box.overlaps(other)]
    return found


def _tick_overlaps(axis: Axis, renderer: Any) -> list[str]:
    """Overlapping tick labels among those drawn (of the ticks in view)."""
    lo, hi = sorted(axis.get_view_interval())
    eps = 1e-9 * (hi - lo)
    shown = [label for tick in axis.get_major_ticks() if lo - eps <= tick.get_loc() <= hi + eps
             for label in (tick.label1, tick.label2) if label.get_visible() and label.get_text()]
    boxes = [_box(t, renderer) for t in shown]
    return [f"ticks {a.get_text()!r} on {b.get_text()!r}"
            for (a, p), (b, q) in itertools.combinations(zip(shown, boxes, strict=True), 2)
            if p.overlaps(q)]


@pytest.mark.parametrize("duration", [60.0, 900.0, 30000.0])
def test_plan_view_labels_do_not_overlap_at_any_run_length(duration: float) -> None:
    record = _crowded(duration)
    fig = trajectory_figure(record)
    assert overlaps(fig) == []
    ax = fig.axes[0]
    cpa = [t for t in ax.texts if str(t.get_gid()).startswith("cpa ")]
    assert len(cpa) == 3 and all(t.get_visible() for t in cpa)  # never hidden
    stamps = [t for t in ax.texts if str(t.get_gid()).startswith("time")]
    assert sum(t.get_visible() for t in stamps) >= len(stamps) // 2  # most still shown


@pytest.mark.parametrize("duration", [60.0, 900.0, 30000.0])
def test_encounter_and_distance_labels_do_not_overlap(duration: float,
                                                      saved: list[Figure]) -> None:
    record = _crowded(duration)
    fig = encounter_figure(record)
    assert fig is not None
    assert overlaps(fig) == []
    timeseries.plot_distances(record, Path("distances.png"))
    (dist,) = saved
    assert overlaps(dist) == []
    minima = [t for t in dist.axes[1].texts if t.get_text().startswith("min ")]
    assert len(minima) == 3 and all(t.get_visible() for t in minima)


def test_labels_of_the_shipped_style_records_do_not_overlap(
        head_on: SimulationRecord, crossing_ellipse: SimulationRecord,
        tracking: SimulationRecord) -> None:
    for record in (head_on, crossing_ellipse, tracking):
        assert overlaps(trajectory_figure(record)) == [], record.name
    for record in (head_on, crossing_ellipse):
        fig = encounter_figure(record)
        assert fig is not None and overlaps(fig) == [], record.name


@pytest.mark.parametrize("duration", [60.0, 2.0e6])
def test_time_axis_tick_labels_do_not_overlap(duration: float, saved: list[Figure]) -> None:
    record = _crowded(duration)  # the half-width panels of states.png have the least room
    for draw in (timeseries.plot_states, timeseries.plot_solve_time):
        draw(record, Path("figure.png"))
    assert len(saved) == 2
    for fig in saved:
        assert overlaps(fig) == [], fig.get_suptitle()
