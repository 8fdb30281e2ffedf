"""Chart benchmark: the closed-loop step time with a chart active, 0 to 100 polygons.

One scenario, run five times in the same process: own ship at 5 m/s northbound
(N = 30, Ts = 5 s, as the shipped chart scenarios) with a crossing give-way target,
first in open sea (no ``[chart]``: the OCP has no obstacle slots, the baseline),
then with a chart of 0, 10, 30 and 100 islands (random 10-gons of 20-80 m radius in
the 4 km x 4 km area the run crosses, none within 150 m of the route; 20 m safety
distance): the obstacle slots are filled every step and the planner scores its
behaviours against the chart. Per case: the controller step (stage parameters with
the slot fill, the solver calls) and the COLREGs planner's step, median / p99 / max
of the wall clock and of the thread's CPU time (a loaded machine's waits are in the
first, not the second), plus the run's grounding, hull-to-land clearance, domain
violations and failed steps. Ratios: every case over the open-sea baseline.
``--reach`` repeats the chart cases with other ``chart.reach_m`` values.

Then the real NOAA cell US4MD81M (:data:`CELL_SCENARIO`, the shipped crossing against
the 7 m contour, over the same duration) beside the same scenario in open sea (its
``[chart]`` removed), with the cell's load time: reading the cell through GDAL (its
updates applied; the reader's cache cleared before each of :data:`LOADS` reads) and
building the hazards in the scenario's corridor, median / p99 / max. ``--cell-only``
runs only those.
"""

from __future__ import annotations

import argparse
import contextlib
import time
from collections.abc import Callable, Iterator
from typing import Any

import numpy as np

from vesselmpc.charts import build_chart, s57
from vesselmpc.control.controller import NMPCController
from vesselmpc.evaluation.summary import run_summary
from vesselmpc.json_output import dumps
from vesselmpc.paths import resolve_chart, resolve_scenario
from vesselmpc.planning.planner import ScenarioPlanner
from vesselmpc.scenario.loader import load_raw, validate_scenario
from vesselmpc.sim.runner import run_scenario
from vesselmpc.solver_output import capture_solver_output

POLYGON_COUNTS = (0, 10, 30, 100)
AREA = 4000.0  # m, the square the islands are drawn in (centred on the route)
KEEP_OUT = 150.0  # m, no island centre plus radius closer to the route (east = 0)
CELL_SCENARIO = "enc_chesapeake_crossing"
"""The shipped scenario on the real cell that the suite times."""
LOADS = 5
"""Reads of the cell (and builds of its hazards) timed."""


def random_islands(count: int, seed: int = 15, area: float = AREA,
                   keep_out: float = KEEP_OUT) -> list[list[list[float]]]:
    """``count`` closed rings (``[north, east]`` m): 10-gons of 20-80 m radius with
    centres in the ``area`` square around the origin, none within ``keep_out`` m of
    the line east = 0."""
    rng = np.random.default_rng(seed)
    rings: list[list[list[float]]] = []
    angle = np.linspace(0.0, 2.0 * np.pi, 10, endpoint=False)
    while len(rings) < count:
        c = rng.uniform(-area / 2, area / 2, 2)
        r = rng.uniform(20.0, 80.0)
        radius = r * rng.uniform(0.7, 1.0, 10)
        if abs(c[1]) < keep_out + r:
            continue
        ring = np.column_stack([c[0] + radius * np.cos(angle), c[1] + radius * np.sin(angle)])
        points = [[round(float(n), 2), round(float(e), 2)] for n, e in ring]
        rings.append([*points, points[0]])
    return rings


def chart_bench_scenario(polygons: int | None, duration: float = 600.0,
                         reach_m: float = 500.0) -> dict[str, Any]:
    """The benchmark scenario (raw mapping); ``polygons`` None: open sea, no chart;
    ``reach_m``: the chart's ``reach_m`` (what the obstacle slots see)."""
    raw: dict[str, Any] = {
        "scenario": {"name": "open_sea" if polygons is None else f"chart_{polygons}",
                     "description": "chart benchmark (vesselmpc.benchmarks.charts)",
                     "duration": duration},
        "own_ship": {"vessel": "abdelaal2018", "domain": {"radius": 40.0},
                     "initial": {"north": -AREA / 2, "east": 0.0, "heading_deg": 0.0,
                                 "surge": 5.0}},
        "reference": {"type": "waypoints", "waypoints": [[-AREA / 2, 0.0], [AREA, 0.0]],
                      "speed": 5.0},
        "controller": {"horizon": {"steps": 30, "sample_time": 5.0, "substeps": 4}},
        "collision": {"domain": "circle", "safety_distance": 20.0},
        # meets the route at (0, 0) at t = 400 s, from starboard
        "targets": [{"id": "T1", "north": 0.0, "east": 2000.0, "course_deg": 270.0,
                     "speed": 5.0}],
    }
    if polygons is not None:
        raw["chart"] = {"draught_m": 5.0, "safety_distance_m": 20.0, "reach_m": reach_m,
                        "obstacles": [
            {"name": f"island {i}", "kind": "island", "points": ring}
            for i, ring in enumerate(random_islands(polygons))]}
    return raw


@contextlib.contextmanager
def _timed(cls: type, name: str) -> Iterator[tuple[list[float], list[float]]]:
    """Wall and thread CPU time (s) of every call of ``cls.name`` inside the block."""
    wall: list[float] = []
    cpu: list[float] = []
    original: Callable[..., Any] = getattr(cls, name)

    def wrapper(*args: Any, **kwargs: Any) -> Any:
        t0, c0 = time.perf_counter(), time.thread_time()
        try:
            return original(*args, **kwargs)
        finally:
            wall.append(time.perf_counter() - t0)
            cpu.append(time.thread_time() - c0)

    setattr(cls, name, wrapper)
    try:
        yield wall, cpu
    finally:
        setattr(cls, name, original)


def _stats(seconds: list[float], skip: int = 1) -> dict[str, float]:
    ms = np.asarray(seconds[skip:], dtype=float) * 1e3  # skip the cold start
    if ms.size == 0:
        return {"median": float("nan"), "p99": float("nan"), "max": float("nan")}
    return {"median": float(np.median(ms)), "p99": float(np.percentile(ms, 99)),
            "max": float(ms.max())}


def _case(raw: dict[str, Any]) -> dict[str, Any]:
    scenario = validate_scenario(raw)
    with _timed(NMPCController, "step") as (wall, cpu), \
            _timed(ScenarioPlanner, "plan") as (pwall, pcpu):
        record = run_scenario(scenario)
    s = run_summary(record)
    return {"controller_step_ms": _stats(wall), "controller_step_cpu_ms": _stats(cpu),
            "planner_step_ms": _stats(pwall), "planner_step_cpu_ms": _stats(pcpu),
            "steps": len(wall), "grounding": s.get("grounding"),
            "min_obstacle_clearance_m": s.get("min_obstacle_clearance_m"),
            "domain_violations": s.get("domain_violations"),
            "min_distance_m": s.get("min_distance_m"),
            "solver_failures": s.get("solver_failures"),
            "boxed_in_steps": s.get("boxed_in_steps")}


def cell_load_times(name: str = CELL_SCENARIO, loads: int = LOADS) -> dict[str, Any]:
    """Reading the scenario's cell through GDAL, uncached, and building its hazards in
    the scenario's corridor, ``loads`` times each: median / p99 / max (ms)."""
    scenario = validate_scenario(load_raw(resolve_scenario(name)), source=name)
    cfg = scenario.chart
    if cfg is None:
        raise ValueError(f"{name} has no [chart] section")
    path = next(p for p in (resolve_chart(f) for f in cfg.files) if s57.is_cell(p))
    read: list[float] = []
    hazards: list[float] = []
    for _ in range(loads):
        s57.clear_cache()
        t0 = time.perf_counter()
        s57.read_cell(path)
        t1 = time.perf_counter()
        chart = build_chart(cfg, source=name)
        hazards.append(time.perf_counter() - t1)
        read.append(t1 - t0)
    return {"cell": path.name, "read_ms": _stats(read, skip=0),
            "hazards_ms": _stats(hazards, skip=0), "loads": loads,
            "polygons": len(chart.obstacles)}


def _cell_cases(duration: float) -> dict[str, Any]:
    raw = load_raw(resolve_scenario(CELL_SCENARIO))
    raw["scenario"]["duration"] = duration
    open_sea = {k: v for k, v in raw.items() if k != "chart"}
    return {f"{CELL_SCENARIO}, open sea": _case(open_sea),
            f"{CELL_SCENARIO}, US4MD81M": _case(raw)}


def run_chart_benchmark(counts: tuple[int, ...] = POLYGON_COUNTS,
                        duration: float = 600.0,
                        reaches: tuple[float, ...] = (500.0,),
                        synthetic: bool = True) -> dict[str, Any]:
    """Open sea, then every polygon count at every reach (m) (``synthetic``), then the
    real cell beside the same scenario in open sea; ratios over the open-sea baseline
    of each (the synthetic one, the real scenario's)."""
    runs: dict[str, Any] = {}
    if synthetic:
        runs["open sea"] = _case(chart_bench_scenario(None, duration))
        for reach in reaches:
            for n in counts:
                name = f"{n} polygons" + ("" if reaches == (500.0,) else f", {reach:g} m")
                runs[name] = _case(chart_bench_scenario(n, duration, reach))
    cell = _cell_cases(duration)
    for name, base_name in [(n, "open sea") for n in runs] + [
            (n, f"{CELL_SCENARIO}, open sea") for n in cell]:
        fig = {**runs, **cell}[name]
        base = {**runs, **cell}[base_name]
        for key in ("controller_step_ms", "controller_step_cpu_ms"):
            for stat in ("median", "p99"):
                fig.setdefault("ratio", {})[f"{key}_{stat}"] = (
                    fig[key][stat] / base[key][stat])
    runs.update(cell)
    return {"runs": runs, "load": cell_load_times(),
            "setup": {"N": 30, "Ts_s": 5.0, "slots": 4, "reach_m": list(reaches),
                      "area_m": AREA, "duration_s": duration, "cell_scenario": CELL_SCENARIO}}


def format_result(result: dict[str, Any]) -> str:
    reach = ", ".join(f"{r:g}" for r in result["setup"]["reach_m"])
    lines = [f"chart benchmark (acados, N = 30, Ts = 5 s, K = 4 slots, reach {reach} m); ms "
             "per step, wall | thread CPU; x open: p99 over the open-sea p99",
             f"{'case':42s} {'median':>8s} {'p99':>8s} {'max':>8s} | {'cpu med':>8s} "
             f"{'cpu p99':>8s} {'cpu max':>8s} | {'x open':>6s} {'cpu x':>6s} | "
             f"{'plan cpu med':>12s} {'p99':>7s} | {'grounding':>9s} {'clear m':>8s} "
             f"{'viol':>4s} {'fail':>4s}"]
    for name, f in result["runs"].items():
        w, c, p = f["controller_step_ms"], f["controller_step_cpu_ms"], f["planner_step_cpu_ms"]
        r = f["ratio"]
        clear = f["min_obstacle_clearance_m"]
        lines.append(
            f"{name:42s} {w['median']:8.2f} {w['p99']:8.2f} {w['max']:8.2f} | "
            f"{c['median']:8.2f} {c['p99']:8.2f} {c['max']:8.2f} | "
            f"{r['controller_step_ms_p99']:6.2f} {r['controller_step_cpu_ms_p99']:6.2f} | "
            f"{p['median']:12.2f} {p['p99']:7.2f} | {f['grounding']!s:>9s} "
            f"{'-' if clear is None else f'{clear:.0f}':>8s} {f['domain_violations']!s:>4s} "
            f"{f['solver_failures']!s:>4s}")
    load = result["load"]
    lines.append(f"{load['cell']} load, ms over {load['loads']} loads (median / p99 / max): "
                 + "; ".join(f"{label} {load[key]['median']:.0f} / {load[key]['p99']:.0f} / "
                             f"{load[key]['max']:.0f}"
                             for label, key in (("read through GDAL", "read_ms"),
                                                ("hazards in the corridor", "hazards_ms")))
                 + f" ({load['polygons']} polygons)")
    return "\n".join(lines)


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("--polygons", type=int, action="append",
                        help="charts suite: polygon counts to run (repeatable; default "
                             f"{', '.join(map(str, POLYGON_COUNTS))})")
    parser.add_argument("--reach", type=float, action="append",
                        help="charts suite: the chart's reach_m, m (repeatable; default 500)")
    parser.add_argument("--cell-only", action="store_true",
                        help="charts suite: only the real cell US4MD81M beside open sea")


def main_from_args(args: argparse.Namespace) -> int:
    counts = tuple(args.polygons) if getattr(args, "polygons", None) else POLYGON_COUNTS
    duration = args.duration if getattr(args, "duration", None) else 600.0
    reaches = tuple(args.reach) if getattr(args, "reach", None) else (500.0,)
    with capture_solver_output() as solver:  # acados' messages: not on stdout
        result = run_chart_benchmark(counts, duration, reaches,
                                     synthetic=not getattr(args, "cell_only", False))
    result["solver_messages"] = solver.messages
    solver.relay()
    print(dumps(result) if args.json else format_result(result))
    return 0
