"""The fast slot fill writes exactly the obstacle rows of the version before it.

:func:`vesselmpc.charts.fill_slots` (a box-gap prefilter of the pairs, one component
array, a grouped per-stage minimum) against ``halfplanes_reference.fill_slots`` (the
implementation of main at f8c5c78, kept verbatim) on a sample of paths: through an
archipelago, along the shipped chart's fjord route, random paths on random charts of
non-convex islands (many crossing a coast or starting inside a buffered hazard),
a path deeper inside a hazard than the reach, and short horizons. Equal means
bit-identical normals, offsets, flags, distances and parts.
"""

from __future__ import annotations

import halfplanes_reference
import numpy as np
import pytest
import shapely
from shapely.geometry import Polygon

from vesselmpc.charts import (
    Chart,
    Obstacle,
    ObstacleField,
    ObstacleKind,
    fill_slots,
    read_geojson,
)
from vesselmpc.charts.field import SEG_COLUMNS
from vesselmpc.charts.halfplanes import ObstacleSlots
from vesselmpc.paths import resolve_chart


def _same(a: ObstacleSlots, b: ObstacleSlots) -> None:
    for name in ("normal", "offset", "active", "distance", "part"):
        x, y = getattr(a, name), getattr(b, name)
        assert x.shape == y.shape and x.dtype == y.dtype, name
        assert np.array_equal(x, y), name


def _islands(rng: np.random.Generator, count: int, half: float, keep_out: float,
             points: int = 10) -> ObstacleField:
    obstacles = []
    angle = np.linspace(0.0, 2 * np.pi, points, endpoint=False)
    while len(obstacles) < count:
        c = rng.uniform(-half, half, 2)
        r = rng.uniform(20.0, 80.0)
        if abs(c[1]) < keep_out + r:
            continue
        radius = r * rng.uniform(0.4, 1.0, points)  # often non-convex
        ring = np.column_stack([c[0] + radius * np.cos(angle), c[1] + radius * np.sin(angle)])
        polygon = shapely.make_valid(Polygon(ring))
        if isinstance(polygon, Polygon) and polygon.area > 10:
            obstacles.append(Obstacle(f"island {len(obstacles)}", ObstacleKind.ISLAND,
                                      polygon))
    return ObstacleField(Chart(tuple(obstacles)), 5.0, 0.0, 20.0)


def _compare(field: ObstacleField, paths: list[np.ndarray], slots: int,
             reach: float) -> int:
    """Assert equality on every path; returns the active slots compared."""
    active = 0
    for path in paths:
        fast = fill_slots(field, path, slots, reach)
        _same(fast, halfplanes_reference.fill_slots(field, path, slots, reach))
        active += int(fast.active.sum())
    return active


def test_the_segment_table_holds_the_segments() -> None:
    field = _islands(np.random.default_rng(1), 5, 500.0, 0.0)
    t = field.seg_table
    assert t.shape == (SEG_COLUMNS, len(field.seg_start))
    assert np.array_equal(t[0:2].T, field.seg_start) and np.array_equal(t[2:4].T, field.seg_end)
    assert np.array_equal(t[6].astype(int), field.seg_part)
    assert np.array_equal(t[7:9].T, np.minimum(field.seg_start, field.seg_end))


def test_same_slots_through_an_archipelago() -> None:
    # the benchmark's case: 100 islands in 4 km x 4 km, a path every sample
    field = _islands(np.random.default_rng(15), 100, 2000.0, 120.0)
    paths = []
    for step in range(0, 120, 3):
        north = -2000.0 + 25.0 * (step + np.arange(31))
        paths.append(np.column_stack([north, 3.0 * np.sin(north / 300.0)]))
    assert _compare(field, paths, 4, 500.0) > 1000
    assert _compare(field, paths[:10], 4, 250.0) > 100
    assert _compare(field, paths[:10], 12, 500.0) > 500


def test_same_slots_on_random_paths_through_random_islands() -> None:
    rng = np.random.default_rng(7)
    field = _islands(rng, 40, 800.0, 0.0)  # islands on the paths too
    paths = []
    for _ in range(150):
        start = rng.uniform(-800.0, 800.0, 2)
        course = rng.uniform(0.0, 2 * np.pi)
        wiggle = np.cumsum(rng.normal(0.0, 0.15, 31))
        step = rng.uniform(5.0, 60.0)
        heading = course + wiggle
        paths.append(start + np.cumsum(np.column_stack([np.cos(heading), np.sin(heading)])
                                       * step, axis=0))
    inside = sum(int((field.part_containing(p) >= 0).any()) for p in paths)
    assert inside > 20  # the escape planes and the collapsed seeds are compared too
    assert _compare(field, paths, 4, 500.0) > 1000
    assert _compare(field, paths[:50], 6, 120.0) > 100


def test_same_slots_on_the_shipped_chart() -> None:
    field = ObstacleField(read_geojson(resolve_chart("fjord_approach")), 5.0, 1.0, 50.0)
    route = np.array([[500.0, 500.0], [3000.0, 900.0], [3000.0, 2600.0], [4500.0, 3000.0],
                      [4500.0, 4400.0], [4380.0, 5000.0], [4500.0, 6000.0]])
    legs = np.diff(route, axis=0)
    s = np.concatenate([[0.0], np.cumsum(np.hypot(legs[:, 0], legs[:, 1]))])
    at = np.arange(0.0, s[-1], 25.0)
    track = np.column_stack([np.interp(at, s, route[:, 0]), np.interp(at, s, route[:, 1])])
    paths = [track[k:k + 31] for k in range(0, len(track) - 31, 4)]
    # deeper inside Sorland than the reach: the escape plane from the part's boundary
    paths.append(np.array([[2000.0, 5500.0], [2010.0, 5500.0], [2020.0, 5500.0]]))
    paths.append(np.array([[4380.0, 5000.0]]))  # one stage
    assert _compare(field, paths, 4, 500.0) > 500


@pytest.mark.parametrize("slots", [0, 1])
def test_same_slots_with_few_or_no_slots(slots: int) -> None:
    field = _islands(np.random.default_rng(3), 10, 500.0, 0.0)
    paths = [np.column_stack([np.linspace(-500.0, 500.0, 11), np.full(11, e)])
             for e in np.linspace(-500.0, 500.0, 9)]
    _compare(field, paths, slots, 300.0)
