"""The demo suite: the source's scenarios, run, plotted, animated and reported.

``vesselmpc demo --out out`` (and ``make demo``) runs the four tracking scenarios of
chapter 6 with and without the observer and the six collision-avoidance scenarios of
chapter 7 plus the multi-target one, writes each run's record, summary, figures and
animation into ``out/<run>/`` and one ``out/report.html`` over all of them.
"""

from __future__ import annotations

import sys
import time
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from vesselmpc.json_output import dumps
from vesselmpc.paths import resolve_scenario
from vesselmpc.solver_output import LOG_NAME, append_log, capture_solver_output

TRACKING = ["tracking_straight", "tracking_circle", "tracking_straight_disturbed",
            "tracking_circle_disturbed"]
COLLISION = ["headon_circle", "overtaking_circle", "crossing_circle", "headon_ellipse",
             "overtaking_ellipse", "crossing_ellipse", "multi_target"]


@dataclass(frozen=True)
class DemoRun:
    """One run of the suite: a scenario and its overrides."""

    name: str
    scenario: str
    overrides: tuple[str, ...] = ()


def suite() -> list[DemoRun]:
    runs = []
    for name in TRACKING:
        runs.append(DemoRun(f"{name}_ndo", name, ("controller.observer.enabled=true",)))
        runs.append(DemoRun(f"{name}_nmpc", name, ("controller.observer.enabled=false",)))
    runs += [DemoRun(name, name) for name in COLLISION]
    return runs


def _row(run: DemoRun, summary: dict[str, Any], seconds: float) -> str:
    published = summary.get("published", {})
    def num(value: Any, fmt: str = "{:.3g}") -> str:
        return "-" if value is None else fmt.format(value)
    cols = [f"{run.name:36s}",
            f"{num(summary.get('integral_tracking_error')):>10s}",
            f"{num(summary.get('steady_state_position_error_m'), '{:.3f}'):>8s}",
            f"{num(summary.get('min_distance_m'), '{:.1f}'):>7s}",
            f"{num(published.get('min_distance_m'), '{:.0f}'):>5s}",
            f"{num(summary.get('domain_violations'), '{}'):>5s}",
            f"{summary['controller_step_ms']['median']:7.2f}",
            f"{summary['controller_step_ms']['p99']:7.2f}",
            f"{summary['solver_failures']:5d}",
            f"{seconds:6.1f}"]
    return " ".join(cols)


HEADER = (f"{'run':36s} {'IAE':>10s} {'ss err m':>8s} {'min d m':>7s} {'src':>5s} "
          f"{'viol':>5s} {'med ms':>7s} {'p99 ms':>7s} {'fail':>5s} {'wall s':>6s}")


def run_demo(out: str | Path, runs: list[DemoRun] | None = None, animate: bool = True,
             log: Callable[[str], None] = print) -> Path:
    """Run the suite into ``out``; returns the report's path.

    The solvers' messages of each run go to ``out/<run>/solver.log`` (counted in its
    summary as ``solver_messages``) and, under a line naming the run, to
    ``out/solver.log``.
    """
    from vesselmpc.evaluation.summary import run_summary
    from vesselmpc.scenario.loader import load_scenario
    from vesselmpc.sim.runner import run_scenario
    from vesselmpc.viz import animate as make_animation
    from vesselmpc.viz import plot_record, write_report

    out_dir = Path(out)
    out_dir.mkdir(parents=True, exist_ok=True)
    (out_dir / LOG_NAME).write_text("")
    selected = suite() if runs is None else runs
    log(f"vesselmpc demo: {len(selected)} runs into {out_dir}/")
    log(HEADER)
    dirs = []
    start_all = time.perf_counter()
    for i, run in enumerate(selected, 1):
        start = time.perf_counter()
        scenario = load_scenario(resolve_scenario(run.scenario), list(run.overrides))
        def progress(step: int, total: int, _i: int = i, _name: str = run.name) -> None:
            if sys.stderr.isatty():
                print(f"\r[{_i}/{len(selected)}] {_name}: step {step}/{total}", end="",
                      file=sys.stderr, flush=True)

        with capture_solver_output() as solver:  # keeps the table readable
            record = run_scenario(scenario, progress=progress)
        if sys.stderr.isatty():
            print("\r" + " " * 70 + "\r", end="", file=sys.stderr, flush=True)
        summary = run_summary(record)
        summary["solver_messages"] = solver.messages
        record.summary = summary
        run_dir = out_dir / run.name
        record.save(run_dir)
        (run_dir / LOG_NAME).write_text(solver.text)
        append_log(out_dir / LOG_NAME, solver.text, header=run.name)
        (run_dir / "summary.json").write_text(dumps(summary, indent=1))
        plot_record(record, run_dir)
        if animate:
            make_animation(record, run_dir / "animation.gif")
        dirs.append(run_dir)
        log(_row(run, summary, time.perf_counter() - start))
    report = write_report(dirs, out_dir / "report.html", title="vesselmpc: the source's scenarios")
    log(f"report: {report}  ({time.perf_counter() - start_all:.0f} s in all; solver "
        f"messages in {out_dir / LOG_NAME})")
    return report
