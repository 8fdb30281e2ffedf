"""Tracking-controller benchmark: acados RTI against IPOPT on the same closed loop.

Scenario 1 of the source (straight line, N = 30, Ts = 5 s), both backends in one
process, each on the identical closed loop. Reports the whole controller step
(observer, parameters, solve, checks) and the solver call, median/p99/max in ms, and
the ratio of the IPOPT to the acados medians.
"""

from __future__ import annotations

import argparse
import platform
from typing import Any

from vesselmpc.control.backends import DEFAULT_BACKEND, REFERENCE_BACKEND, builtin_backends
from vesselmpc.evaluation.tracking import timing_stats, tracking_metrics
from vesselmpc.json_output import dumps
from vesselmpc.paths import resolve_scenario
from vesselmpc.scenario.loader import load_scenario
from vesselmpc.sim.runner import run_scenario
from vesselmpc.solver_output import capture_solver_output


def run_tracking_benchmark(scenario: str = "tracking_straight", steps: int | None = None,
                           backends: tuple[str, ...] | None = None,
                           overrides: tuple[str, ...] = ()) -> dict[str, Any]:
    """Run the closed loop once per backend (default: every shipped one); returns the figures."""
    backends = tuple(builtin_backends()) if backends is None else backends
    sets = list(overrides)
    if steps is not None:
        sets.append(f"scenario.duration={steps * 5.0}")
    sc = load_scenario(resolve_scenario(scenario), sets)
    result: dict[str, Any] = {"scenario": sc.scenario.name,
                              "horizon_steps": sc.controller.horizon.steps,
                              "sample_time": sc.controller.horizon.sample_time,
                              "machine": platform.processor() or platform.machine(),
                              "backends": {}}
    for name in backends:
        record = run_scenario(sc, backend=name)
        # the first step includes the warm-up iterations from a cold start
        result["backends"][name] = {
            "controller_step_ms": timing_stats(record.step_time[1:]),
            "solve_time_ms": timing_stats(record.solve_time[1:]),
            "first_step_ms": float(record.step_time[0] * 1e3),
            "steps": int(record.t.size),
            "integral_tracking_error": tracking_metrics(record)["integral_tracking_error"],
        }
    fast, ref = DEFAULT_BACKEND, REFERENCE_BACKEND
    if fast != ref and fast in result["backends"] and ref in result["backends"]:
        a = result["backends"][fast]["controller_step_ms"]["median"]
        b = result["backends"][ref]["controller_step_ms"]["median"]
        result[f"ratio_{ref}_over_{fast}"] = b / a
        ia = result["backends"][fast]["integral_tracking_error"]
        ib = result["backends"][ref]["integral_tracking_error"]
        result["integral_tracking_error_rel_diff"] = abs(ia - ib) / ib
    return result


def format_result(result: dict[str, Any]) -> str:
    lines = [f"tracking benchmark: {result['scenario']} (N = {result['horizon_steps']}, "
             f"Ts = {result['sample_time']} s) on {result['machine']}",
             f"{'backend':8s} {'what':20s} {'median ms':>10s} {'p99 ms':>10s} {'max ms':>10s}"]
    for name, figures in result["backends"].items():
        for what in ("controller_step_ms", "solve_time_ms"):
            s = figures[what]
            lines.append(f"{name:8s} {what:20s} {s['median']:10.3f} {s['p99']:10.3f} "
                         f"{s['max']:10.3f}")
    fast, ref = DEFAULT_BACKEND, REFERENCE_BACKEND
    key = f"ratio_{ref}_over_{fast}"
    if key in result:
        lines.append(f"ratio {ref}/{fast} (controller step medians): {result[key]:.1f}")
        lines.append(f"closed-loop integral tracking error, relative difference: "
                     f"{result['integral_tracking_error_rel_diff']:.2e}")
    return "\n".join(lines)


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("--scenario", default="tracking_straight")
    parser.add_argument("--steps", type=int, default=None, help="closed-loop steps per backend")
    parser.add_argument("--backend", action="append", choices=builtin_backends(),
                        help="restrict to these backends (repeatable)")
    parser.add_argument("--json", action="store_true",
                        help="print the figures as one JSON document (the only output on "
                             "stdout)")


def main_from_args(args: argparse.Namespace) -> int:
    backends = tuple(args.backend) if args.backend else None
    with capture_solver_output() as solver:  # acados' messages: not on stdout
        result = run_tracking_benchmark(args.scenario, args.steps, backends)
    result["solver_messages"] = solver.messages
    solver.relay()  # no results directory: to stderr
    print(dumps(result) if args.json else format_result(result))
    return 0
