"""Chart benchmark: cost of filling the NMPC's obstacle slots per control step.

``vesselmpc bench --suite slots [--json] [--steps 300] [--reach 500]``

A ship runs straight at 5 m/s through a 4 km x 4 km area holding 0, 10 or 100 islands
(random 10-gons of 20-80 m radius, none within 120 m of the track, buffered by a
20 m safety distance); each step the predicted path (N = 30, Ts = 5 s) moves on by
one sample and :func:`vesselmpc.charts.fill_slots` fills K = 4 slots per stage with
a reach of 500 m (``--reach``). A fourth case adds 10,000 islands OUTSIDE the area
to the 100 inside: the spatial index keeps the cost to what lies near the path. The
last case is the shipped chart ``fjord_approach`` (50 m safety distance) along a
route from the open sea through the 350 m narrows to the harbour, coasts near all
the way (the whole route, whatever ``--steps``). Baseline: the 0-island case,
measured in the same run. Figures on a shared machine are preliminary.
"""

from __future__ import annotations

import argparse
import json
import time

import numpy as np
from shapely.geometry import Point, Polygon

from vesselmpc.charts import (
    Chart,
    Obstacle,
    ObstacleField,
    ObstacleKind,
    fill_slots,
    read_geojson,
)
from vesselmpc.charts.halfplanes import load_kernel
from vesselmpc.paths import resolve_chart

N, TS, SPEED, SLOTS, SAFETY = 30, 5.0, 5.0, 4, 20.0
AREA = 4000.0  # m, square centred on the track
FJORD_ROUTE = np.array([[500.0, 500.0], [3000.0, 900.0], [3000.0, 2600.0], [4500.0, 3000.0],
                        [4500.0, 4400.0], [4380.0, 5000.0], [4500.0, 6000.0]])


def _along(route: np.ndarray, spacing: float) -> np.ndarray:
    """Points every ``spacing`` m along a polyline."""
    legs = np.diff(route, axis=0)
    s = np.concatenate([[0.0], np.cumsum(np.hypot(legs[:, 0], legs[:, 1]))])
    at = np.arange(0.0, s[-1], spacing)
    return np.column_stack([np.interp(at, s, route[:, 0]), np.interp(at, s, route[:, 1])])


def _islands(rng: np.random.Generator, count: int, lo: float, hi: float,
             keep_out: float, start: int = 0) -> list[Obstacle]:
    """``count`` islands with centres in ``[lo, hi]^2``, clear of the track east = 0."""
    out: list[Obstacle] = []
    while len(out) < count:
        c = rng.uniform(lo, hi, 2)
        r = rng.uniform(20.0, 80.0)
        if abs(c[1]) < keep_out + r:
            continue
        angle = np.linspace(0.0, 2 * np.pi, 10, endpoint=False)
        radius = r * rng.uniform(0.7, 1.0, 10)
        ring = np.column_stack([c[0] + radius * np.cos(angle), c[1] + radius * np.sin(angle)])
        out.append(Obstacle(f"island {start + len(out)}", ObstacleKind.ISLAND, Polygon(ring)))
    return out


def _far_islands(rng: np.random.Generator, count: int) -> list[Obstacle]:
    out: list[Obstacle] = []
    while len(out) < count:
        batch = _islands(rng, 1, -60000.0, 60000.0, 0.0, start=100000 + len(out))
        if batch[0].polygon.distance(Point(0.0, 0.0)) > AREA:
            out.extend(batch)
    return out


def _straight(step: int) -> np.ndarray:
    """The predicted path at ``step``; the run starts over when the horizon would leave
    the area, so every step has the area's density around it."""
    laps = int((AREA - N * SPEED * TS) // (SPEED * TS))
    north = -AREA / 2 + SPEED * TS * (step % laps + np.arange(N + 1))
    return np.column_stack([north, 3.0 * np.sin(north / 300.0)])


def _case(field: ObstacleField, steps: int, reach: float,
          track: np.ndarray | None = None) -> dict[str, float]:
    times, cpu = [], []
    active = []
    for step in range(steps):
        if track is None:
            path = _straight(step)
        else:
            k = min(step, len(track) - N - 1)
            path = track[k:k + N + 1]
        t0, c0 = time.perf_counter(), time.thread_time()
        slots = fill_slots(field, path, SLOTS, reach)
        times.append(time.perf_counter() - t0)
        cpu.append(time.thread_time() - c0)
        active.append(int(slots.active.sum()))
    ms = np.asarray(times[1:]) * 1e3  # the first call warms caches
    cpu_ms = np.asarray(cpu[1:]) * 1e3
    return {"median_ms": float(np.median(ms)), "p99_ms": float(np.percentile(ms, 99)),
            "max_ms": float(ms.max()), "cpu_median_ms": float(np.median(cpu_ms)),
            "cpu_p99_ms": float(np.percentile(cpu_ms, 99)), "cpu_max_ms": float(cpu_ms.max()),
            "mean_active_slots": float(np.mean(active)),
            "buffered_segments": len(field.seg_start)}


def main_from_args(args: argparse.Namespace) -> int:
    steps = getattr(args, "steps", None) or 300
    reach = float((getattr(args, "reach", None) or [500.0])[0])
    load_kernel()  # the compiled pass, as ChartSlots does when a controller is built
    rng = np.random.default_rng(15)
    near = _islands(rng, 100, -AREA / 2, AREA / 2, 120.0)
    cases = {
        "0 islands": [],
        "10 islands": near[:10],
        "100 islands": near,
        "100 islands + 10000 outside": near + _far_islands(rng, 10000),
    }
    results = {}
    for name, obstacles in cases.items():
        field = ObstacleField(Chart(tuple(obstacles)), 5.0, 0.0, SAFETY)
        results[name] = _case(field, steps, reach)
    fjord = ObstacleField(read_geojson(resolve_chart("fjord_approach")), 5.0, 1.0, 50.0)
    track = _along(FJORD_ROUTE, SPEED * TS)
    results["fjord_approach route"] = _case(fjord, len(track) - N, reach,
                                            track)
    base = results["0 islands"]["median_ms"]
    for r in results.values():
        r["median_ratio_to_0"] = r["median_ms"] / base
    setup = {"N": N, "Ts_s": TS, "slots": SLOTS, "reach_m": reach, "safety_m": SAFETY,
             "area_m": AREA, "steps": steps}
    if args.json:
        print(json.dumps({"benchmark": "charts_slot_fill", "setup": setup, "results": results}))
        return 0
    print(f"slot fill per step (N = {N}, K = {SLOTS}, reach {reach:g} m), {steps} steps; "
          "preliminary (shared machine)")
    print("wall clock, and the thread's CPU time (without the waits of a loaded machine)")
    print(f"{'case':<28} {'median':>8} {'p99':>8} {'max':>8} | {'cpu med':>8} {'cpu p99':>8} "
          f"{'cpu max':>8} | {'x base':>6} {'segments':>8} {'active':>6}")
    for name, r in results.items():
        print(f"{name:<28} {r['median_ms']:8.3f} {r['p99_ms']:8.3f} {r['max_ms']:8.3f} | "
              f"{r['cpu_median_ms']:8.3f} {r['cpu_p99_ms']:8.3f} {r['cpu_max_ms']:8.3f} | "
              f"{r['median_ratio_to_0']:6.1f} {r['buffered_segments']:8d} "
              f"{r['mean_active_slots']:6.1f}")
    print("times in ms; active: mean number of filled slots per step (of "
          f"{(N + 1) * SLOTS})")
    return 0
