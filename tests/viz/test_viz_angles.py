"""The angle panels of states.png: course over ground only where the ship makes way,
no vertical stroke and as few gaps as possible where an angle passes ±180 deg."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
from matplotlib.axes import Axes
from matplotlib.figure import Figure
from viz_records import build_record

from vesselmpc.sim.recording import SimulationRecord
from vesselmpc.viz import geometry as geo
from vesselmpc.viz import style, timeseries


def _states(fine_t: np.ndarray, psi: np.ndarray, u: np.ndarray, v: np.ndarray) -> np.ndarray:
    """Own-ship states (n, 6) that integrate the given heading and body velocities."""
    c, s = np.cos(psi), np.sin(psi)
    dt = np.gradient(fine_t)
    north = np.cumsum((c * u - s * v) * dt)
    east = np.cumsum((s * u + c * v) * dt)
    return np.column_stack([north, east, psi, u, v, np.gradient(psi, fine_t)])


def _stopping_record() -> SimulationRecord:
    """Heading 40 deg; surge falls from 5 m/s through 0 to -0.3 m/s and back around
    t = 300 s, with a sway of 0.05 m/s: atan2(v, u) swings through 90 deg and beyond."""
    fine_t = np.arange(0.0, 600.0 + 1e-9, 0.5)
    u = 5.0 - 5.3 * np.exp(-(((fine_t - 300.0) / 40.0) ** 2))
    v = np.full_like(fine_t, 0.05)
    psi = np.full_like(fine_t, np.radians(40.0))
    return build_record("stopping", _states(fine_t, psi, u, v), fine_t, [], None, None, None)


def _southbound_record() -> SimulationRecord:
    """Heading south, weaving 10 deg either side of 180 deg (crossing ±180 each time)."""
    fine_t = np.arange(0.0, 600.0 + 1e-9, 0.5)
    psi = np.pi + np.radians(10.0) * np.sin(2.0 * np.pi * fine_t / 150.0)
    u, v = np.full_like(fine_t, 5.0), np.full_like(fine_t, 0.1)
    return build_record("southbound", _states(fine_t, psi, u, v), fine_t, [], None, None, None)


def _panel(fig: Figure, word: str) -> Axes:
    return next(ax for ax in fig.axes if ax.get_ylabel().startswith(word))


def test_course_over_ground_is_blank_where_the_ship_barely_moves() -> None:
    x = np.array([[0.0, 0.0, 0.7, 5.0, 0.1, 0.0],     # making way: a course
                  [0.0, 0.0, 0.7, 0.01, 0.2, 0.0],    # 0.2 m/s: no course
                  [0.0, 0.0, 0.7, -0.3, 0.35, 0.0]])  # 0.46 m/s astern: no course
    chi = geo.course(x)
    assert chi[0] == pytest.approx(0.7 + np.arctan2(0.1, 5.0))
    assert np.isnan(chi[1:]).all()
    assert geo.COURSE_MIN_SPEED == 0.5
    assert np.isfinite(geo.course(x, min_speed=0.1)).all()


def test_course_panel_has_no_spike_when_surge_passes_zero(saved: list[Figure]) -> None:
    record = _stopping_record()
    timeseries.plot_states(record, Path("states.png"))
    (fig,) = saved
    own = _panel(fig, "course").get_lines()[0]
    t, chi = np.asarray(own.get_xdata(), float), np.asarray(own.get_ydata(), float)
    speed = np.hypot(record.fine_x[:, 3], record.fine_x[:, 4])
    slow = np.interp(t, record.fine_t, speed) < 0.5
    assert slow.any() and np.isnan(chi[slow]).all()  # blank while stopped
    drawn = chi[np.isfinite(chi)]
    assert drawn.size > 0.9 * len(record.fine_t)
    # where it is drawn, the course is the heading plus the small drift angle
    assert np.all(np.abs(drawn - 40.0) < 6.0), drawn.min()
    assert "0.5 m/s" in _panel(fig, "course").get_title()


def test_angles_near_south_are_drawn_whole(saved: list[Figure]) -> None:
    timeseries.plot_states(_southbound_record(), Path("states.png"))
    (fig,) = saved
    for word in ("heading", "course"):
        ax = _panel(fig, word)
        for line in ax.get_lines():
            y = np.asarray(line.get_ydata(), float)
            assert np.isfinite(y).all(), word  # no gap: the window avoids the wrap
            assert np.all(np.abs(np.diff(y)) < 10.0), word  # and no vertical stroke
            lo, hi = ax.get_ylim()
            assert lo < y.min() and y.max() < hi
        assert ax.get_ylim() == _panel(fig, "heading").get_ylim()  # one window for both


def test_a_full_turn_breaks_the_line_instead_of_a_vertical_stroke() -> None:
    t = np.linspace(0.0, 100.0, 401)
    angle = np.linspace(0.0, 2.5 * np.pi, t.size)  # one and a quarter turns
    low = style.angle_window(angle)
    tt, deg = style.break_at_wraps(t, angle, low)
    assert np.isnan(deg).sum() >= 1
    finite = np.isfinite(deg)
    assert np.all((deg[finite] >= low) & (deg[finite] < low + 360.0))
    steps = np.abs(np.diff(deg))
    assert np.all(steps[np.isfinite(steps)] < 5.0)
    assert np.isnan(tt).sum() == np.isnan(deg).sum()
