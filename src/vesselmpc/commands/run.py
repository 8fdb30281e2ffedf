"""``vesselmpc run SCENARIO``: one closed-loop simulation."""

from __future__ import annotations

import argparse
import sys
from pathlib import Path
from typing import Any

from vesselmpc.commands._interrupt import exit_on_interrupt
from vesselmpc.commands._output import add_json_flag, keep_solver_messages
from vesselmpc.commands._results import input_error, output_error, report_summary, write_results
from vesselmpc.control.backends import builtin_backends
from vesselmpc.errors import ConfigError, VesselMPCError
from vesselmpc.json_output import finite
from vesselmpc.outputs import StagedDirectory
from vesselmpc.paths import resolve_scenario
from vesselmpc.solver_output import SolverOutput, capture_solver_output


def _run(args: argparse.Namespace) -> int:
    with exit_on_interrupt():
        return _simulate(args)


def _simulate(args: argparse.Namespace) -> int:
    from vesselmpc.encounters.traffic_situation import (
        is_traffic_situation_file,
        load_traffic_situation,
    )
    from vesselmpc.evaluation.summary import run_summary
    from vesselmpc.scenario.loader import load_scenario
    from vesselmpc.sim.runner import run_scenario

    solver = SolverOutput()
    staged: StagedDirectory | None = None
    path: Path | None = None
    try:
        path = resolve_scenario(args.scenario)
        if is_traffic_situation_file(path):
            scenario = load_traffic_situation(path, overrides=args.set or [])
        else:
            scenario = load_scenario(path, args.set or [])
        if args.out:  # checked before simulating: a bad --out must not cost the run
            staged = StagedDirectory(args.out)
        progress = None
        if not args.json and sys.stderr.isatty():
            def progress(step: int, total: int) -> None:
                print(f"\r{scenario.scenario.name}: step {step}/{total}", end="",
                      file=sys.stderr, flush=True)
        with capture_solver_output() as solver:  # acados prints to fd 1
            record = run_scenario(scenario, backend=args.backend, progress=progress)
        if progress is not None:
            print(file=sys.stderr)
        summary = finite(run_summary(record))
        summary["solver_messages"] = solver.messages
        record.summary = summary
        if staged is not None:
            write_results(record, summary, solver, staged, plots=not args.no_plots)
        else:
            keep_solver_messages(solver, None)
    except (VesselMPCError, FileNotFoundError) as exc:
        text = str(exc)
        if isinstance(exc, ConfigError) and path is not None and "(in " not in text \
                and not exc.field.startswith("--") and exc.field != str(path):
            text += f" (in {path})"
        return input_error(text, staged, solver)
    except OSError as exc:
        return output_error(exc, staged, args.out)
    return report_summary(summary, args, format_summary)


def format_summary(summary: dict[str, Any]) -> str:
    lines = [f"scenario {summary['scenario']} ({summary['backend']}, {summary['steps']} steps)"]
    for key, value in summary.items():
        if key in ("scenario", "backend", "steps", "targets", "published"):
            continue
        if isinstance(value, dict):
            inner = ", ".join(f"{k} {_number(v)}" for k, v in value.items())
            lines.append(f"  {key:32s} {inner}")
        elif isinstance(value, float):
            lines.append(f"  {key:32s} {value:.6g}")
        else:
            lines.append(f"  {key:32s} {value}")
    for target in summary.get("targets", []):
        lines.append(f"  target {target['id']}: " + ", ".join(
            f"{k} {v}" for k, v in target.items() if k != "id"))
    return "\n".join(lines)


def _number(value: Any) -> str:
    """A figure of a summary table: ints whole, floats to 3 digits, None as '-'."""
    if value is None:
        return "-"
    if isinstance(value, (bool, int)):
        return str(value)
    if isinstance(value, float):
        return f"{value:.3g}"
    return str(value)


def register(subparsers: argparse._SubParsersAction[argparse.ArgumentParser]) -> None:
    parser = subparsers.add_parser("run", help="simulate one scenario in closed loop")
    parser.add_argument("scenario", help="scenario file (TOML), a TrafficSituation file "
                        "(JSON, trafficgen / maritime-schema), or the name of a shipped "
                        "scenario")
    parser.add_argument("--backend", choices=builtin_backends(), default=None,
                        help="solver backend (default: the scenario's controller.backend)")
    parser.add_argument("--set", action="append", metavar="KEY=VALUE",
                        help="override a scenario field, e.g. controller.observer.enabled=false")
    parser.add_argument("--out", metavar="DIR", help="write record, summary and plots here")
    add_json_flag(parser, "the summary (solver messages: OUT/solver.log, else stderr)")
    parser.add_argument("--no-plots", action="store_true", help="do not draw plots into --out")
    parser.set_defaults(func=_run)
