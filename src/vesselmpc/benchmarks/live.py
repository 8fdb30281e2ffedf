"""Live benchmark: fix-to-command latency of ``vesselmpc live`` with 1, 10 and 30 targets.

Each configuration is the scaling suite's head-on scenario with that many targets
(:func:`vesselmpc.benchmarks.scale.scale_scenario`, planned mode) run in the loop
(:func:`vesselmpc.live.sil.run_sil`: the world in this process, ``vesselmpc live``
and its planner process as children, localhost UDP) at ``--time-factor`` times real
time for ``--duration`` simulated seconds. Reported per configuration: the latency
from a position fix's arrival to the command leaving the socket and, measured in
the same run, the NMPC step alone (``step_ms``), median/p99/max in ms, with the ratio
of the latency's median to the step's; the deadline misses; the first step (the
solver's cold start) apart. With 10 targets the suite runs once more with the
planner inline (``live.planner = "inline"``: each step waits for it, as ``vesselmpc
run``), to show what taking it off the step's path saves. ``acceptance``: latency
p99 <= 50 ms with 10 targets, the planner off the step's path (issue 25).
"""

from __future__ import annotations

import argparse
import os
import sys
import tempfile
from pathlib import Path
from typing import Any

from vesselmpc.benchmarks.scale import scale_scenario
from vesselmpc.json_output import dumps
from vesselmpc.live.sil import run_sil
from vesselmpc.scenario.toml_writer import dumps as toml_dumps

TARGET_COUNTS = (1, 10, 30)
LATENCY_P99_MS = 50.0
"""Issue 25's bound on the latency's p99 with 10 targets, ms."""
DURATION = 600.0
TIME_FACTOR = 10.0


def run_live_benchmark(counts: tuple[int, ...] = TARGET_COUNTS, domain: str = "circle",
                       duration: float = DURATION,
                       time_factor: float = TIME_FACTOR) -> dict[str, Any]:
    """The figures of every configuration and the acceptance check."""
    out: dict[str, Any] = {"time_factor": time_factor, "duration_s": duration,
                           "domain": domain, "load_average": list(os.getloadavg()),
                           "runs": {}}
    with tempfile.TemporaryDirectory(prefix="vesselmpc-bench-live-") as scratch:
        runs = [(n, "process") for n in counts]
        if 10 in counts:  # the planner on the step's path, for comparison
            runs.append((10, "inline"))
        for n, planner in runs:
            path = Path(scratch) / f"live_{n}.toml"
            path.write_text(toml_dumps(scale_scenario(domain, n)))
            name = f"{n}_targets" + ("" if planner == "process" else "_planner_inline")
            live = run_sil(path, [f"scenario.duration={duration}",
                                  f'live.planner="{planner}"'], time_factor,
                           Path(scratch) / f"run_{name}").live
            latency, step = live["latency_ms"], live["step_ms"]
            out["runs"][name] = {
                "latency_ms": latency, "step_ms": step,
                "latency_to_step_median": (latency["median"] / step["median"]
                                           if latency["median"] and step["median"] else None),
                "steps": live["steps"], "deadline_misses": live["deadline_misses"],
                "first_step": live["first_step"],
                "planner": live.get("planner", {})}
    ten = out["runs"].get("10_targets")
    out["acceptance"] = None if ten is None else {
        "latency_p99_10_targets_ms": ten["latency_ms"]["p99"],
        "bound_ms": LATENCY_P99_MS,
        "met": ten["latency_ms"]["p99"] is not None
        and ten["latency_ms"]["p99"] <= LATENCY_P99_MS}
    return out


def format_result(result: dict[str, Any]) -> str:
    lines = [f"live latency, fix to command (ms), time factor {result['time_factor']:g}, "
             f"{result['duration_s']:g} s per run, {result['domain']} domains, load average "
             + ", ".join(f"{v:.1f}" for v in result["load_average"])]
    for name, r in result["runs"].items():
        lat, step = r["latency_ms"], r["step_ms"]
        lines.append(f"  {name:26s} latency median {lat['median']:6.2f}  p99 {lat['p99']:6.2f}  "
                     f"max {lat['max']:6.2f} | step alone median {step['median']:6.2f}  p99 "
                     f"{step['p99']:6.2f}  max {step['max']:6.2f} | "
                     f"x{r['latency_to_step_median']:.2f} | {r['deadline_misses']} deadline "
                     f"misses in {r['steps']} steps")
    acc = result["acceptance"]
    if acc is not None:
        lines.append(f"acceptance: p99 {acc['latency_p99_10_targets_ms']:.2f} ms with 10 "
                     f"targets (bound {acc['bound_ms']:g} ms): "
                     + ("met" if acc["met"] else "NOT met"))
    return "\n".join(lines)


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("--time-factor", type=float, default=TIME_FACTOR,
                        help="live suite: sim seconds per wall second")


def main_from_args(args: argparse.Namespace) -> int:
    counts = tuple(args.targets) if args.targets else TARGET_COUNTS
    bad = [n for n in counts if not 1 <= n <= 64]
    if bad:
        print(f"error: --targets: must be in 1..64, got {bad}", file=sys.stderr)
        return 2
    if not 0.0 < args.time_factor <= 100.0:
        print(f"error: --time-factor: must be in (0, 100], got {args.time_factor}",
              file=sys.stderr)
        return 2
    domain = args.domain[0] if args.domain else "circle"
    result = run_live_benchmark(counts, domain, args.duration or DURATION, args.time_factor)
    print(dumps(result) if args.json else format_result(result))
    return 0
