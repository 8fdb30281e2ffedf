"""Figures of merit computed from a :class:`~vesselmpc.sim.recording.SimulationRecord`."""

from __future__ import annotations

from typing import Any

import numpy as np

from vesselmpc.conventions import BoolArray, FloatArray, StateIndex, wrap_angle
from vesselmpc.evaluation.route import planned, route_distance
from vesselmpc.sim.recording import SimulationRecord

ENVELOPE_TOLERANCE = 0.02
"""Relative excess over an envelope bound that counts as a violation in the summary."""


def timing_stats(seconds: FloatArray) -> dict[str, float]:
    """``{median, p99, max}`` in milliseconds."""
    ms = np.asarray(seconds, dtype=float) * 1e3
    ms = ms[np.isfinite(ms)]
    if ms.size == 0:
        return {"median": float("nan"), "p99": float("nan"), "max": float("nan")}
    return {"median": float(np.median(ms)), "p99": float(np.percentile(ms, 99)),
            "max": float(np.max(ms))}


def _boxed_in(record: SimulationRecord) -> dict[str, Any]:
    """``boxed_in`` (bool: the fail-safe acted), ``boxed_in_steps`` and the time of the
    first such step (s, None when never)."""
    boxed = np.asarray(record.boxed_in, dtype=bool)
    first = np.flatnonzero(boxed)
    return {"boxed_in": bool(first.size), "boxed_in_steps": int(first.size),
            "boxed_in_first_t_s": float(record.t[first[0]]) if first.size else None}


def _failed_steps(record: SimulationRecord) -> BoolArray:
    fallback = np.asarray(record.fallback, dtype=bool)
    rescued = np.asarray(record.rescued, dtype=bool)
    if rescued.shape != fallback.shape:
        return fallback
    return fallback | rescued


def tracking_errors(record: SimulationRecord) -> FloatArray:
    """``x - x_ref`` per control step with the heading difference wrapped, shape (K, 6)."""
    err = record.x - record.x_ref
    err[:, 2] = wrap_angle(err[:, 2])
    return err


def position_errors(record: SimulationRecord) -> FloatArray:
    err = tracking_errors(record)
    return np.hypot(err[:, 0], err[:, 1])


def tracking_metrics(record: SimulationRecord) -> dict[str, Any]:
    """The tracking figures of the run summary.

    ``integral_tracking_error`` is the source's index ``∫ ||x - x_ref|| dt`` evaluated as
    ``sum_k ||e_k|| Ts`` over the control steps (heading difference wrapped).
    ``steady_state_timetable_error_m`` is the mean position error against the
    reference timetable over the last 20 % of the run. ``steady_state_position_error_m``
    is that same figure in the source's tracking mode; in planned mode, where the ship
    leaves the reference timetable for good once it has given way, it is the mean
    cross-track distance from the planner's route there
    (:func:`vesselmpc.evaluation.route.route_distance`).
    ``steady_state_sideslip_deg`` is the mean sideslip angle there. Timing
    statistics leave out the first step (cold start with warm-up iterations, given as
    ``first_step_ms``).
    """
    err = tracking_errors(record)
    pos = np.hypot(err[:, 0], err[:, 1])
    k = len(record.t)
    tail = slice(int(np.floor(0.8 * k)), k)
    x_tail = record.x[tail]
    sideslip = np.degrees(np.arctan2(x_tail[:, 4], x_tail[:, 3]))
    chi = x_tail[:, 2] + np.arctan2(x_tail[:, 4], x_tail[:, 3])
    ref_tail = record.x_ref[tail]
    chi_ref = ref_tail[:, 2] + np.arctan2(ref_tail[:, 4], ref_tail[:, 3])
    course_err = np.degrees(np.abs(wrap_angle(chi - chi_ref)))
    heading_err = np.degrees(np.abs(wrap_angle(x_tail[:, 2] - ref_tail[:, 2])))
    timetable = float(np.mean(pos[tail]))
    steady = (float(np.mean(route_distance(record, x_tail[:, StateIndex.X:StateIndex.Y + 1])))
              if planned(record) else timetable)
    return {
        "steps": k,
        "integral_tracking_error": float(np.sum(np.linalg.norm(err, axis=1)) * record.sample_time),
        "final_position_error_m": float(pos[-1]),
        "steady_state_position_error_m": steady,
        "steady_state_timetable_error_m": timetable,
        "max_position_error_m": float(np.max(pos)),
        "steady_state_sideslip_deg": float(np.mean(sideslip)),
        "steady_state_course_error_deg": float(np.mean(course_err)),
        "steady_state_heading_error_deg": float(np.mean(heading_err)),
        "max_input_bound_violation": float(np.max(record.bound_violation, initial=0.0)),
        # every step whose own solve failed or violated a hard row: rescued by the
        # converging solver, or replaced by the fallback plan / safe action
        "solver_failures": int(np.sum(_failed_steps(record))),
        # every applied step that did not come from this step's own successful solve
        "fallback_steps": int(np.sum(record.fallback)),
        "last_resort_steps": int(np.sum(record.last_resort)),
        "rescued_steps": int(np.sum(record.rescued)),
        # QP subproblems the QP solver failed (the backend retried them from the last
        # good plan; a step whose retry failed too is among the fallback steps), and
        # the steps that had at least one
        "qp_failures": int(np.sum(record.qp_failures)),
        "qp_failure_steps": int(np.count_nonzero(record.qp_failures)),
        # rescued steps whose time budget ran out with the domains still violated
        "rescue_timeouts": int(np.sum(record.rescue_timeout)),
        # the fail-safe: steps with the safe action because no safe plan existed
        **_boxed_in(record),
        # steps whose measured state or applied input left the manoeuvring envelope by
        # more than 2 % of a bound (soft rows, plant-model mismatch), and the worst one
        "envelope_violation_steps": int(np.sum(record.envelope_violation > ENVELOPE_TOLERANCE)),
        "max_envelope_violation": float(np.max(record.envelope_violation, initial=0.0)),
        # the first step runs the warm-up iterations from a cold start: reported apart
        "solve_time_ms": timing_stats(record.solve_time[1:]),
        "controller_step_ms": timing_stats(record.step_time[1:]),
        "first_step_ms": float(record.step_time[0] * 1e3),
    }
