"""The record of a software-in-the-loop run, as ``vesselmpc run`` records one.

The controller's side of each step comes from the child's ``steps.jsonl``
(:mod:`vesselmpc.live.runtime`): time, measured state, reference, command, and
the solver's figures and plan (a fail-safe step has no solve: zeros, flagged
``last_resort``); the world's side from the simulator: the true state at the step's
time (the fine-grid sample there), the fine grid, the targets. The planner's labels
are its decisions' (the child's ``planner.json``). The NMPC's own COLREGs codes,
its side rows and the AIS track ages are not sent over the network: zeros (0: safe,
not active) and NaN ages. Built by :func:`vesselmpc.sim.runner.assemble_record`.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from vesselmpc.conventions import StateIndex
from vesselmpc.scenario.schema import Scenario
from vesselmpc.sim import build
from vesselmpc.sim.recording import SimulationRecord
from vesselmpc.sim.runner import StepLog, assemble_record
from vesselmpc.sim.world import Plant


def sil_record(scenario: Scenario, world: Plant, rows: list[dict[str, Any]],
               fine: dict[str, list[Any]], planner: dict[str, Any],
               backend: str, intent: dict[str, Any] | None = None) -> SimulationRecord:
    """The record of the steps ``rows`` (those within the run) over the fine grid;
    ``intent`` the intent exchange's (``vesselmpc.live.sil``)."""
    description = build.build_description(scenario)
    h = description.horizon
    fine_t = np.concatenate(fine["t"])
    fine_x = np.concatenate(fine["x"])
    duration = float(fine_t[-1])
    kept = [r for r in rows if r["t"] < duration - 1e-9 and r.get("x") is not None]
    envelope = scenario.controller.envelope
    limits = description.limits
    tau_r_bounds = (limits.tau_r_min, limits.tau_r_max)
    n_targets = len(world.targets)
    log = StepLog()
    previous = None
    for row in kept:
        t = float(row["t"])
        i = int(np.clip(np.searchsorted(fine_t, t - 1e-9), 0, fine_t.size - 1))
        x = fine_x[i]
        tau = np.array(row["tau"], dtype=float)
        x_ref = np.array(row["x_ref"], dtype=float)
        solved = "solver_status" in row
        log.t.append(t)
        log.x.append(x)
        log.x_ref.append(x_ref)
        log.tau.append(tau)
        log.b_hat.append(np.array(row.get("b_hat", [0.0, 0.0, 0.0]), dtype=float))
        log.solve_time.append(float(row.get("solve_time", 0.0)))
        log.step_time.append(float(row.get("step_time", 0.0)))
        log.status.append(int(row.get("solver_status", 0)))
        log.iterations.append(int(row.get("iterations", 0)))
        log.fallback.append(bool(row.get("fallback", not solved)))
        log.rescued.append(bool(row.get("rescued", False)))
        log.last_resort.append(bool(row.get("last_resort", not solved)))
        log.boxed_in.append(bool(row.get("boxed_in", False)))
        log.qp_failures.append(int(row.get("qp_failures", 0)))
        log.rescue_timeout.append(bool(row.get("rescue_timeout", False)))
        log.bound_violation.append(float(row.get("bound_violation", 0.0)))
        log.constraint_slack.append(float(row.get("constraint_slack", 0.0)))
        log.envelope_violation.append(envelope.violation(
            x, tau, previous, float(x_ref[StateIndex.U]), tau_r_bounds, h.sample_time))
        previous = tau
        log.predicted_x.append(np.array(row.get("predicted_x", np.zeros((h.steps + 1, 6))),
                                        dtype=float))
        log.predicted_u.append(np.array(row.get("predicted_u", np.zeros((h.steps, 2))),
                                        dtype=float))
        log.situation.append([0] * n_targets)
        log.side_active.append([False] * n_targets)
        log.track_age.append([float("nan")] * n_targets)
        log.track_reports.append([0] * n_targets)
    for key in ("t", "x", "tau", "w"):
        getattr(log, f"fine_{key}").append(np.concatenate(fine[key]))
    cfg = scenario.collision
    planned = cfg is not None and cfg.enabled and cfg.mode == "planned"
    labels = {tid: [(float(t), str(label)) for t, label in hist]
              for tid, hist in planner.get("labels", {}).items()}
    return assemble_record(scenario, backend, log, world, labels, planned=planned, ais=None,
                           planner={"decisions": planner.get("decisions", []),
                                    "labels": labels}, chart={}, intent=intent)
