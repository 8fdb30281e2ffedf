"""One campaign run as a picklable job, and the worker function that executes it.

:func:`execute_run` runs in a worker process (a process pool or a Dask worker): it
validates the scenario, simulates it with a per-process cached backend
(:mod:`vesselmpc.campaign.backend_cache`), scores the record and returns flat rows
for the results tables. Any exception becomes a ``failed`` row with its error text
and traceback, so no run is silently dropped. The solvers' C code prints to file
descriptor 1 (e.g. acados' QP status messages); during a run it is captured
(:mod:`vesselmpc.solver_output`) so that ``--json`` output stays clean, counted in
the ``solver_messages`` column and appended to ``RunJob.solver_log`` (the campaign's
``solver.log``; dropped when None, e.g. on a remote Dask worker). Failed solves are
counted in the ``fallbacks`` column.
"""

from __future__ import annotations

import contextlib
import math
import os
import socket
import time
import traceback
import warnings
from dataclasses import dataclass, field
from typing import Any

from vesselmpc.control.backends import DEFAULT_BACKEND
from vesselmpc.encounters.generator import GeneratedScenario
from vesselmpc.solver_output import SolverOutput, append_log, capture_solver_output


@dataclass(frozen=True)
class RunJob:
    """Everything a worker needs for one run (plain data, picklable).

    ``scenario`` is the scenario mapping (the worker validates it again), ``meta`` the
    generator's draws and labels (:meth:`GeneratedScenario.metadata
    <vesselmpc.encounters.generator.GeneratedScenario.metadata>`), ``scoring`` the
    ``[scoring]`` settings of the COLREGs scoring.
    """

    run_id: str
    index: int
    campaign: str
    scenario: dict[str, Any]
    meta: dict[str, Any]
    scoring: dict[str, float]
    backend: str = DEFAULT_BACKEND
    solver_log: str | None = None
    """File the run's solver messages are appended to (None: counted, then dropped)."""


@dataclass
class RunOutcome:
    """The rows a run produced: one for the run table, one per target."""

    run: dict[str, Any]
    targets: list[dict[str, Any]] = field(default_factory=list)

    @property
    def ok(self) -> bool:
        return bool(self.run.get("status") == "ok")


def make_job(g: GeneratedScenario, campaign: str, scoring: dict[str, float],
             backend: str, solver_log: str | None = None) -> RunJob:
    """The job of a generated scenario."""
    return RunJob(run_id=g.run_id, index=g.index, campaign=campaign, scenario=g.data,
                  meta=g.metadata(), scoring=dict(scoring), backend=backend,
                  solver_log=solver_log)


def _base_row(job: RunJob) -> dict[str, Any]:
    meta = job.meta
    return {"run_id": job.run_id, "index": job.index, "campaign": job.campaign,
            "name": job.scenario.get("scenario", {}).get("name", job.run_id),
            "encounter": meta.get("encounter"), "encounters": meta.get("encounters"),
            "n_targets": len(meta.get("targets", [])), "domain": meta.get("domain"),
            "avoidable": meta.get("avoidable"), "spawn_ok": meta.get("spawn_ok"),
            "escape": meta.get("escape"), "backend": job.backend,
            "variant": meta.get("variant") or None,
            "encounter_index": meta.get("encounter_index", job.index),
            "duration_s": job.scenario.get("scenario", {}).get("duration"),
            "worker": f"{socket.gethostname()}:{os.getpid()}"}


def _draw_row(job: RunJob, draw: dict[str, Any]) -> dict[str, Any]:
    return {"run_id": job.run_id, "index": job.index, "target_id": draw["id"],
            "encounter": draw["encounter"], "domain": job.meta.get("domain"),
            "avoidable": job.meta.get("avoidable"), "bearing_deg": draw["bearing_deg"],
            "speed_ratio": draw["speed_ratio"], "tcpa_drawn_s": draw["tcpa"],
            "dcpa_drawn_m": draw["dcpa"], "dcpa_fraction": draw["dcpa_fraction"],
            "side": draw["side"], "initial_range_m": draw["initial_range"],
            "initial_aspect_deg": draw["initial_aspect_deg"], "course_deg": draw["course_deg"],
            "speed": draw["speed"]}


def failed_outcome(job: RunJob, error: BaseException | str, trace: str = "",
                   wall_time: float = math.nan) -> RunOutcome:
    """The rows of a run that did not finish."""
    row = _base_row(job)
    text = error if isinstance(error, str) else f"{type(error).__name__}: {error}"
    row.update(status="failed", error=text, traceback=trace, wall_time_s=wall_time)
    return RunOutcome(run=row, targets=[_draw_row(job, d) for d in job.meta.get("targets", [])])


def _keep_messages(job: RunJob, solver: SolverOutput) -> None:
    if job.solver_log is not None and solver.text.strip():
        # the log is a convenience: a run does not fail over it
        with contextlib.suppress(OSError):
            append_log(job.solver_log, solver.text, header=f"run {job.run_id}")


def execute_run(job: RunJob) -> RunOutcome:
    """Simulate and score one run (worker side); never raises for a failed run."""
    start = time.perf_counter()
    solver = SolverOutput()
    try:
        from vesselmpc.campaign.backend_cache import cached_backend_name, run_session
        from vesselmpc.encounters.waters import chart_columns
        from vesselmpc.evaluation.scoring import score_record
        from vesselmpc.evaluation.scoring_config import ScoringConfig
        from vesselmpc.evaluation.seamanship_columns import seamanship_columns
        from vesselmpc.scenario.loader import validate_scenario
        from vesselmpc.sim.runner import run_scenario

        warnings.filterwarnings("ignore", module=r"acados.*")
        scenario = validate_scenario(job.scenario, source=f"run {job.run_id}")
        try:
            with capture_solver_output() as solver, run_session():
                record = run_scenario(scenario, backend=cached_backend_name(job.backend))
        finally:
            _keep_messages(job, solver)
        score = score_record(record, ScoringConfig.from_mapping(job.scoring))
        extra_run, extra_targets = seamanship_columns(record)
        extra_run.update(chart_columns(record))
    except Exception as exc:
        outcome = failed_outcome(job, exc, traceback.format_exc(), time.perf_counter() - start)
        outcome.run["solver_messages"] = solver.messages
        return outcome
    row = _base_row(job)
    row.update(score.metrics)
    row.update(extra_run)
    row.update(status="ok", error=None, traceback=None, steps=len(record.t),
               wall_time_s=time.perf_counter() - start, solver_messages=solver.messages)
    draws = {d["id"]: d for d in job.meta.get("targets", [])}
    targets = []
    for enc in score.targets:
        draw = draws.get(enc.target_id)
        base = _draw_row(job, draw) if draw is not None else {
            "run_id": job.run_id, "index": job.index, "target_id": enc.target_id,
            "domain": job.meta.get("domain"), "avoidable": job.meta.get("avoidable")}
        base.update(enc.row())
        base.update(extra_targets.get(enc.target_id, {}))
        targets.append(base)
    return RunOutcome(run=row, targets=targets)
