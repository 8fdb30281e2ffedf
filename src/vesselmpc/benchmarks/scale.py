"""Scaling benchmark: controller step time over the number of targets (1 to 30).

The head-on encounter (N = 40, Ts = 5 s) with 1, 5, 10, 20 and 30 targets, the
extra ones crossing the own ship's route from every sector at staggered times, with
circular and with elliptical domains. The generated solver has
``min(targets, collision.max_slots)`` target slots, so beyond ``max_slots`` the step
cost is bounded by design (:mod:`vesselmpc.planning.selection`).

Per run: median/p99/max of the whole controller step, of the solver calls, of the
slot work (target selection + stage-parameter fill, :class:`CollisionAvoidance`) and,
in planned mode, of the COLREGs planner; the rescued, fallback and last-resort step
counts and the rescues stopped by their budget; the failed QP subproblems
(``qp_failures``, counted by the backend in every solver call, and the steps that had
one; the ``QP solver returned error status`` lines acados printed are counted too, as
a cross-check); domain violations and collisions. The tracking step (scenario 1,
acados) is measured in the same process as the baseline every step median is divided
by. The growth of the median per target is a least-squares line through the medians
of each domain type. ``acceptance`` checks the figures against issue 13's bounds.
"""

from __future__ import annotations

import argparse
import contextlib
import os
import sys
import time
from collections.abc import Callable, Iterator
from pathlib import Path
from typing import Any

import numpy as np

from vesselmpc.benchmarks.collision import crossing_targets
from vesselmpc.benchmarks.tracking import run_tracking_benchmark
from vesselmpc.control.controller import NMPCController
from vesselmpc.evaluation.summary import run_summary
from vesselmpc.evaluation.tracking import timing_stats
from vesselmpc.json_output import dumps
from vesselmpc.paths import resolve_scenario
from vesselmpc.planning.slots import CollisionAvoidance
from vesselmpc.scenario.loader import load_raw, validate_scenario
from vesselmpc.sim.runner import run_scenario
from vesselmpc.solver_output import capture_solver_output

TARGET_COUNTS = (1, 5, 10, 20, 30)
QP_FAILURE = "QP solver returned error status"
STEP_BOUNDS_MS = {10: (10.0, 50.0), 30: (30.0, 100.0)}
"""Issue 13's bounds on the controller step, ``targets: (p99, max)`` in ms."""


RESCUE_CHUNK = 1
"""Rescue SQP iterations per call in the suite (``controller.rescue_chunk_iterations``):
chunks let the budgets stop the rescue (the scenarios' default, 0, does not)."""

STEP_BUDGET_MS = 20.0
"""The suite's ``controller.step_budget_ms``: the real-time setting, a wall-clock
deadline as in the live runtime (the suite runs with ``wall_clock_deadlines``; a
simulation only counts the steps over it and repeats to the bit whatever the load)."""


def scale_scenario(domain: str, n_targets: int, mode: str = "planned",
                   rescue_chunk: int = RESCUE_CHUNK,
                   step_budget: float | None = STEP_BUDGET_MS) -> dict[str, Any]:
    """The head-on scenario with ``n_targets - 1`` more targets crossing the route.

    Target ``i`` would meet the own ship's reference point at ``t_meet``, spread
    evenly over 400..1700 s (at most 120 s apart), arriving from directions 40 + 31 i
    degrees off own course (every sector), at 4 m/s.
    """
    raw = load_raw(resolve_scenario(f"headon_{domain}"))
    raw["scenario"]["name"] = f"scale_{n_targets}_{domain}"
    raw["collision"]["mode"] = mode
    raw.setdefault("controller", {})["rescue_chunk_iterations"] = rescue_chunk
    if step_budget is not None:
        raw["controller"]["step_budget_ms"] = step_budget
    extra = n_targets - 1
    spacing = min(120.0, 1300.0 / max(1, extra - 1)) if extra > 1 else 0.0
    targets = raw["targets"][:1] + crossing_targets(extra, t_first=400.0, spacing=spacing)
    raw["targets"] = targets
    return raw


@contextlib.contextmanager
def slot_timer() -> Iterator[list[float]]:
    """Times every :class:`CollisionAvoidance` update + fill of one step (s per step)."""
    times: list[float] = []
    original_update, original_fill = CollisionAvoidance.update, CollisionAvoidance.fill
    pending = [0.0]

    def timed(method: Callable[..., Any], closes: bool) -> Callable[..., Any]:
        def wrapper(*args: Any, **kwargs: Any) -> Any:
            start = time.perf_counter()
            try:
                return method(*args, **kwargs)
            finally:
                pending[0] += time.perf_counter() - start
                if closes:
                    times.append(pending[0])
                    pending[0] = 0.0
        return wrapper

    CollisionAvoidance.update = timed(original_update, False)  # type: ignore[method-assign]
    CollisionAvoidance.fill = timed(original_fill, True)  # type: ignore[method-assign]
    try:
        yield times
    finally:
        CollisionAvoidance.update = original_update  # type: ignore[method-assign]
        CollisionAvoidance.fill = original_fill  # type: ignore[method-assign]


@contextlib.contextmanager
def step_cpu_timer() -> Iterator[list[float]]:
    """The CPU time (process, s) of every :meth:`NMPCController.step`: on a shared
    machine the wall times include waiting for a core, the CPU times do not."""
    times: list[float] = []
    original = NMPCController.step

    def wrapper(*args: Any, **kwargs: Any) -> Any:
        start = time.process_time()
        try:
            return original(*args, **kwargs)
        finally:
            times.append(time.process_time() - start)

    NMPCController.step = wrapper  # type: ignore[method-assign]
    try:
        yield times
    finally:
        NMPCController.step = original  # type: ignore[method-assign]


def _run(raw: dict[str, Any]) -> dict[str, Any]:
    scenario = validate_scenario(raw)
    cpu = time.process_time()
    with (capture_solver_output() as solver, slot_timer() as slot_times,
          step_cpu_timer() as cpu_times):
        record = run_scenario(scenario, wall_clock_deadlines=True)
    cpu = time.process_time() - cpu
    summary = run_summary(record)
    planner_times = np.asarray(record.planner.get("compute_time", []), dtype=float)
    steps = record.step_time[1:]  # the first step includes the cold-start iterations
    with_planner = steps + _per_step(record.t[1:], record.planner)
    collision = summary.get("collision")
    return {
        "targets": int(record.n_targets),
        "slots": int(scenario.collision.build(len(scenario.targets)).max_targets)
        if scenario.collision is not None else 0,
        "steps": int(record.t.size),
        "controller_step_ms": timing_stats(steps),
        "solve_time_ms": timing_stats(record.solve_time[1:]),
        "slot_fill_ms": timing_stats(np.asarray(slot_times[1:], dtype=float)),
        "planner_ms": timing_stats(planner_times[1:]) if planner_times.size > 1 else None,
        "step_with_planner_ms": timing_stats(with_planner),
        "controller_step_cpu_ms": timing_stats(np.asarray(cpu_times[1:], dtype=float)),
        "run_cpu_s": float(cpu),
        "rescued_steps": int(np.sum(record.rescued)),
        "rescue_timeouts": summary["rescue_timeouts"],
        "fallback_steps": int(np.sum(record.fallback)),
        "last_resort_steps": int(np.sum(record.last_resort)),
        "qp_failures": summary["qp_failures"],
        "qp_failure_steps": summary["qp_failure_steps"],
        "qp_failure_messages": solver.text.count(QP_FAILURE),
        "solver_messages": solver.messages,
        "domain_violations": summary.get("domain_violations"),
        "collision": bool(collision) if collision is not None else False,
        "min_distance_m": summary.get("min_distance_m"),
    }


def _per_step(times: np.ndarray, planner: dict[str, Any]) -> np.ndarray:
    """The planner's wall time (s) in the sample of each controller step at ``times``
    (0 where it did not run, and in source mode)."""
    out = np.zeros(times.size)
    index = {round(float(t), 6): k for k, t in enumerate(times)}
    for t, spent in zip(planner.get("t", []), planner.get("compute_time", []), strict=True):
        k = index.get(round(float(t), 6))
        if k is not None:
            out[k] += float(spent)
    return out


def growth_per_target(counts: list[int], medians: list[float]) -> dict[str, float]:
    """Least-squares line ``median = a + b n``: ``{ms_per_target: b, intercept_ms: a,
    r2}`` (r2 near 1: linear growth)."""
    n = np.asarray(counts, dtype=float)
    m = np.asarray(medians, dtype=float)
    if n.size < 2:
        return {"ms_per_target": float("nan"), "intercept_ms": float("nan"), "r2": float("nan")}
    b, a = np.polyfit(n, m, 1)
    resid = m - (a + b * n)
    total = float(np.sum((m - m.mean()) ** 2))
    r2 = 1.0 - float(np.sum(resid**2)) / total if total > 0 else 1.0
    return {"ms_per_target": float(b), "intercept_ms": float(a), "r2": r2}


def run_scale_benchmark(domains: tuple[str, ...] = ("circle", "ellipse"),
                        counts: tuple[int, ...] = TARGET_COUNTS,
                        duration: float | None = None, mode: str = "planned",
                        tracking_steps: int = 100,
                        rescue_chunk: int = RESCUE_CHUNK,
                        step_budget: float | None = STEP_BUDGET_MS) -> dict[str, Any]:
    """Every (domain, target count) run and the tracking baseline; returns the figures."""
    cpu = time.process_time()
    with step_cpu_timer() as tracking_cpu:
        tracking = run_tracking_benchmark(steps=tracking_steps, backends=("acados",))
    base = tracking["backends"]["acados"]["controller_step_ms"]
    result: dict[str, Any] = {
        "mode": mode, "rescue_chunk_iterations": rescue_chunk, "step_budget_ms": step_budget,
        "tracking_baseline_ms": base,
        "tracking_baseline_cpu_ms": timing_stats(np.asarray(tracking_cpu[1:], dtype=float)),
        "runs": {}, "growth": {}}
    for domain in domains:
        medians = []
        for n in counts:
            raw = scale_scenario(domain, n, mode, rescue_chunk, step_budget)
            if duration is not None:
                raw["scenario"]["duration"] = duration
            fig = _run(raw)
            fig["domain"] = domain
            fig["step_median_over_tracking"] = fig["controller_step_ms"]["median"] / base[
                "median"]
            result["runs"][f"{domain}_{n}"] = fig
            medians.append(fig["controller_step_ms"]["median"])
        result["growth"][domain] = growth_per_target(list(counts), medians)
    result["acceptance"] = acceptance(result)
    result["cpu_time_s"] = float(time.process_time() - cpu)
    result["load_average"] = list(os.getloadavg()) if hasattr(os, "getloadavg") else None
    return result


def acceptance(result: dict[str, Any]) -> dict[str, Any]:
    """Issue 13's acceptance per run (step p99/max within :data:`STEP_BOUNDS_MS` for 10
    and 30 targets, wall and CPU; no domain violation, collision or fallback step)
    and ``passed`` over all of them. Every QP failure is counted (``qp_failures``).

    The step is the controller's (:meth:`NMPCController.step`: target slots and
    solver), the loop that runs at the control rate. ``with_planner`` holds the same
    bounds against the step plus the COLREGs planner of the same sample, the cost
    when both run in one thread; it is reported, not part of ``passed``."""
    checks: dict[str, Any] = {}
    with_planner: dict[str, Any] = {}
    for name, fig in result["runs"].items():
        bounds = STEP_BOUNDS_MS.get(fig["targets"])
        row: dict[str, Any] = {"domain_violations": fig["domain_violations"] == 0,
                               "collision": not fig["collision"],
                               "fallback_steps": fig["fallback_steps"] == 0}
        if bounds is not None:
            for clock, key in (("wall", "controller_step_ms"),
                               ("cpu", "controller_step_cpu_ms")):
                row[f"p99_{clock}"] = fig[key]["p99"] <= bounds[0]
                row[f"max_{clock}"] = fig[key]["max"] <= bounds[1]
            both = fig["step_with_planner_ms"]
            with_planner[name] = {"p99": both["p99"] <= bounds[0],
                                  "max": both["max"] <= bounds[1]}
        row["passed"] = all(row.values())
        checks[name] = row
    return {"bounds_ms": {str(k): v for k, v in STEP_BOUNDS_MS.items()}, "runs": checks,
            "passed": all(c["passed"] for c in checks.values()),
            "with_planner": with_planner}


def format_result(result: dict[str, Any]) -> str:
    base, base_cpu = result["tracking_baseline_ms"], result["tracking_baseline_cpu_ms"]
    load = result.get("load_average")
    budget = result.get("step_budget_ms")
    lines = [f"scaling benchmark (acados, N = 40, Ts = 5 s, collision mode {result['mode']}, "
             f"step budget {'none' if budget is None else f'{budget:g} ms'}, rescue chunks "
             f"of {result['rescue_chunk_iterations']}); "
             f"tracking step baseline median {base['median']:.3f} ms wall, "
             f"{base_cpu['median']:.3f} ms CPU"
             + ("" if load is None else f"; load average {load[0]:.1f}"),
             f"{'run':12s} {'slots':>5s} {'median':>8s} {'p99':>8s} {'max':>8s} {'cpu med':>7s}"
             f" {'cpu p99':>7s} {'cpu max':>7s} {'solve p99':>9s} {'slots p99':>9s}"
             f" {'+plan p99':>9s} {'x track':>7s} {'resc':>5s} {'tmout':>5s}"
             f" {'fallb':>5s} {'qpfail':>6s}"
             f" {'viol':>5s} {'coll':>5s} {'min d m':>8s} {'accept':>6s}"]
    checks = result.get("acceptance", {}).get("runs", {})
    for name, fig in result["runs"].items():
        s, solve, fill = fig["controller_step_ms"], fig["solve_time_ms"], fig["slot_fill_ms"]
        cpu = fig["controller_step_cpu_ms"]
        ok = checks.get(name, {}).get("passed")
        lines.append(
            f"{name:12s} {fig['slots']:5d} {s['median']:8.2f} {s['p99']:8.2f} {s['max']:8.2f} "
            f"{cpu['median']:7.2f} {cpu['p99']:7.2f} {cpu['max']:7.2f} "
            f"{solve['p99']:9.2f} {fill['p99']:9.3f} {fig['step_with_planner_ms']['p99']:9.2f} "
            f"{fig['step_median_over_tracking']:7.1f} "
            f"{fig['rescued_steps']:5d} {fig['rescue_timeouts']:5d} {fig['fallback_steps']:5d} "
            f"{fig['qp_failures']:6d} {fig['domain_violations']!s:>5s} {fig['collision']!s:>5s} "
            f"{fig['min_distance_m']:8.1f} {'-' if ok is None else 'yes' if ok else 'NO':>6s}")
    for domain, g in result["growth"].items():
        lines.append(f"growth {domain}: {g['ms_per_target']:.3f} ms per target "
                     f"(intercept {g['intercept_ms']:.2f} ms, r2 {g['r2']:.3f})")
    if "acceptance" in result:
        failed = {name: [k for k, v in c.items() if k != "passed" and not v]
                  for name, c in checks.items() if not c["passed"]}
        lines.append("issue 13 acceptance (p99/max of the step for 10 and 30 targets, wall "
                     "and CPU; no violation, collision or fallback): "
                     + ("passed" if result["acceptance"]["passed"] else f"NOT met: {failed}"))
        both = result["acceptance"].get("with_planner", {})
        over = [name for name, c in both.items() if not all(c.values())]
        lines.append("the same bounds on the step plus the planner of its sample (+plan): "
                     + ("met" if not over else f"exceeded in {over}"))
    lines.append(f"CPU time {result['cpu_time_s']:.1f} s (wall figures include waiting for a "
                 "core on a shared machine)")
    return "\n".join(lines)


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("--targets", type=int, action="append",
                        help="scale suite: restrict to these target counts (repeatable)")
    parser.add_argument("--mode", choices=["source", "planned"], default="planned",
                        help="scale suite: collision mode of the runs")
    parser.add_argument("--rescue-chunk", type=int, default=RESCUE_CHUNK,
                        help="scale suite: rescue SQP iterations per call (0: unchunked)")
    parser.add_argument("--step-budget", type=float, default=STEP_BUDGET_MS,
                        help="scale suite: controller.step_budget_ms, ms (0: none)")
    parser.add_argument("--plot", type=Path, default=None,
                        help="scale suite: also draw the figure to this PNG")


def main_from_args(args: argparse.Namespace,
                   plot: Callable[[dict[str, Any], Path], Path] | None = None) -> int:
    """Run the suite; ``plot`` draws the figure to ``--plot`` (the viz layer's)."""
    domains = tuple(args.domain) if args.domain else ("circle", "ellipse")
    counts = tuple(args.targets) if args.targets else TARGET_COUNTS
    if not 0 <= args.rescue_chunk <= 30:
        print(f"error: --rescue-chunk: must be in 0..30, got {args.rescue_chunk}",
              file=sys.stderr)
        return 2
    if not 0.0 <= args.step_budget <= 10_000.0:
        print(f"error: --step-budget: must be in 0..10000 ms, got {args.step_budget}",
              file=sys.stderr)
        return 2
    bad = [n for n in counts if not 1 <= n <= 64]
    if bad:
        print(f"error: --targets: must be in 1..64, got {bad}", file=sys.stderr)
        return 2
    with capture_solver_output() as solver:  # acados' messages: not on stdout
        result = run_scale_benchmark(domains, counts, args.duration, args.mode,
                                     rescue_chunk=args.rescue_chunk,
                                     step_budget=args.step_budget or None)
    result["solver_messages"] = solver.messages
    solver.relay()
    if args.plot is not None and plot is not None:
        plot(result, args.plot)
    print(dumps(result) if args.json else format_result(result))
    return 0
