"""Collision-avoidance benchmark: controller step time with 1 and with 10 targets.

Runs the head-on encounter (N = 40, Ts = 5 s) with circular and with elliptical
domains and one target, then the same own ship among ten targets from all sectors
(ten target slots in the generated solver), and reports the controller step
(median/p99/max, ms) and the growth from one to ten targets. Each is run twice: as
the source scenario (``collision.mode = "source"``, the NMPC alone) and in planned
mode (the COLREGs planner above the NMPC, the default of new scenarios), where the
planner's step (wall and CPU time) and the NMPC's solve are reported separately.
Every run is also checked for domain violations on the fine grid.
"""

from __future__ import annotations

import argparse
import copy
import math
from typing import Any

import numpy as np

from vesselmpc.evaluation.summary import run_summary
from vesselmpc.evaluation.tracking import timing_stats
from vesselmpc.json_output import dumps
from vesselmpc.paths import resolve_scenario
from vesselmpc.scenario.loader import load_raw, validate_scenario
from vesselmpc.sim.runner import run_scenario
from vesselmpc.solver_output import capture_solver_output


def crossing_targets(count: int, t_first: float, spacing: float) -> list[dict[str, Any]]:
    """``count`` scripted targets at 4 m/s crossing the head-on scenarios' reference.

    Target ``i`` would meet the own ship's reference point (45 deg, 5.58 m/s) at
    ``t_first + spacing * i`` s, arriving from 40 + 31 i degrees off own course (every
    sector), as scenario ``[[targets]]`` tables.
    """
    speed = 5.5814
    own_course = math.radians(45.0)
    v = 4.0
    targets = []
    for i in range(count):
        t_meet = t_first + spacing * i
        course = own_course + math.radians(40.0 + 31.0 * i)
        meet_n = speed * t_meet * math.cos(own_course)
        meet_e = speed * t_meet * math.sin(own_course)
        targets.append({"id": f"X{i + 1}", "north": meet_n - v * t_meet * math.cos(course),
                        "east": meet_e - v * t_meet * math.sin(course),
                        "course_deg": math.degrees(course), "speed": v})
    return targets


def ten_target_scenario(domain: str) -> dict[str, Any]:
    """The head-on scenario with nine more targets crossing from every sector."""
    base = f"headon_{domain}"
    raw = load_raw(resolve_scenario(base))
    raw["scenario"]["name"] = f"ten_targets_{domain}"
    raw["collision"]["max_targets"] = 10
    targets = raw["targets"][:1] + crossing_targets(9, t_first=500.0, spacing=120.0)
    raw["targets"] = targets
    return raw


def planned(raw: dict[str, Any]) -> dict[str, Any]:
    """The same scenario with the COLREGs planner above the NMPC."""
    out = copy.deepcopy(raw)
    out["scenario"]["name"] = f"{out['scenario']['name']}_planned"
    out["collision"]["mode"] = "planned"
    return out


def _figures(record: Any) -> dict[str, Any]:
    summary = run_summary(record)
    planner = record.planner or {}
    return {"controller_step_ms": timing_stats(record.step_time[1:]),
            "solve_time_ms": timing_stats(record.solve_time[1:]),
            "planner_ms": timing_stats(np.asarray(planner.get("compute_time", []))[1:]),
            "planner_cpu_ms": timing_stats(np.asarray(planner.get("cpu_time", []))[1:]),
            "targets": record.n_targets, "steps": int(record.t.size),
            "domain_violations": summary.get("domain_violations"),
            "collision": summary.get("collision"),
            "min_distance_m": summary.get("min_distance_m")}


def run_collision_benchmark(domains: tuple[str, ...] = ("circle", "ellipse"),
                            duration: float | None = None) -> dict[str, Any]:
    result: dict[str, Any] = {"runs": {}}
    for domain in domains:
        one = load_raw(resolve_scenario(f"headon_{domain}"))
        ten = ten_target_scenario(domain)
        cases = ((f"{domain}_1_target", one), (f"{domain}_10_targets", ten),
                 (f"{domain}_1_target_planned", planned(one)),
                 (f"{domain}_10_targets_planned", planned(ten)))
        for name, raw in cases:
            if duration is not None:
                raw["scenario"]["duration"] = duration
            result["runs"][name] = _figures(run_scenario(validate_scenario(raw)))
        a = result["runs"][f"{domain}_1_target"]["controller_step_ms"]["median"]
        b = result["runs"][f"{domain}_10_targets"]["controller_step_ms"]["median"]
        result[f"growth_{domain}_10_over_1"] = b / a
    return result


def format_result(result: dict[str, Any]) -> str:
    lines = ["collision-avoidance benchmark (acados, N = 40, Ts = 5 s); ms as "
             "median / p99 / max",
             f"{'run':30s} {'controller step':>24s} {'NMPC solve':>24s} "
             f"{'planner (wall)':>24s} {'planner (CPU)':>24s} {'violations':>10s} "
             f"{'min dist m':>10s}"]

    def cell(s: dict[str, float]) -> str:
        if not np.isfinite(s["median"]):
            return f"{'-':>24s}"
        return f"{s['median']:7.2f} /{s['p99']:7.2f} /{s['max']:7.2f}"

    for name, fig in result["runs"].items():
        lines.append(f"{name:30s} {cell(fig['controller_step_ms'])} "
                     f"{cell(fig['solve_time_ms'])} {cell(fig['planner_ms'])} "
                     f"{cell(fig['planner_cpu_ms'])} {fig['domain_violations']!s:>10s} "
                     f"{fig['min_distance_m']:10.1f}")
    for key, value in result.items():
        if key.startswith("growth_"):
            lines.append(f"{key}: {value:.2f}x (controller step median)")
    return "\n".join(lines)


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("--domain", action="append", choices=["circle", "ellipse"],
                        help="restrict to these domain types (repeatable)")
    parser.add_argument("--duration", type=float, default=None, help="simulated seconds per run")
    parser.add_argument("--json", action="store_true",
                        help="print the figures as one JSON document (the only output on "
                             "stdout)")


def main_from_args(args: argparse.Namespace) -> int:
    domains = tuple(args.domain) if args.domain else ("circle", "ellipse")
    with capture_solver_output() as solver:  # acados' messages: not on stdout
        result = run_collision_benchmark(domains, args.duration)
    result["solver_messages"] = solver.messages
    solver.relay()  # no results directory: to stderr
    print(dumps(result) if args.json else format_result(result))
    return 0
