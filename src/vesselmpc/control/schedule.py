"""The solver calls and the work budgets of one controller step (:class:`SolveSchedule`).

Every budget that decides how much work a step gets in simulation is counted in solver
calls or SQP iterations, never in wall time, so that the same scenario gives the same
trajectory on a quiet or a loaded machine (docs/determinism.md). The one wall-clock
setting, ``step_budget_ms``, cuts work only where the controller is told that its clock
is real (``NMPCController(wall_clock_deadlines=True)``: the live runtime); a simulation
counts the steps that overran it and never uses it to cut work.
"""

from __future__ import annotations

from typing import Annotated, Any

from pydantic import Field, model_validator

from vesselmpc.validation import Strict

REMOVED_KEYS = {
    "rescue_budget_ms": (
        "rescue_budget_ms was removed: the rescue's work is budgeted in SQP iterations, "
        "not wall time (results must not depend on the machine's load); set "
        "rescue_max_iterations (default 30, what the 250 ms default gave on a quiet "
        "machine) and rescue_chunk_iterations; a wall-clock limit of a live step is "
        "step_budget_ms (docs/determinism.md)"),
}
"""Keys of the ``[controller]`` section that no longer exist, with what replaces them."""


class SolveSchedule(Strict):
    """Solver calls per controller step; also the scenario's ``[controller]`` keys.

    Attributes:
        warmup_iterations: solver calls at the first step (the real-time iteration
            needs a few to converge from a cold start).
        restart_iterations: solver calls of a step that restarts from the planner's
            new manoeuvre (``restart_on_plan``), at most.
        restart_gap: m; the restart stops before ``restart_iterations`` once its plan
            keeps the domains and lies within this of its own dynamics (the largest
            multiple-shooting gap in position), 0: always every call. 0.5 (the
            default): most restarts need one or two calls (ten, always, set the step
            time's tail in dense traffic); a sharp new manoeuvre still gets the calls
            it needs, where a fixed one to three calls let ``random_200`` runs 63 and
            126 or ``multi_target`` through AIS come out differently
            (docs/planning.md).
        iterations_per_step: solver calls per step after the first (1: the pure
            real-time iteration; more converge further in strongly nonlinear
            situations such as close-quarters encounters, at a proportional cost).
        max_iterations_per_step: extra solver calls are made, up to this many in all,
            while the plan still violates a hard constraint: the real-time iteration
            gets a few more SQP steps exactly when an encounter is tight, and none
            otherwise; or while the plan is far from its own dynamics (see
            ``max_shooting_gap``).
        max_shooting_gap: m; extra solver calls (up to ``max_iterations_per_step``)
            while some stage of the plan is further than this from where the model
            takes the previous stage under the plan's input (the multiple-shooting
            gap, in position). One Gauss-Newton step per sample is exact only near
            the previous plan: after a jump of the reference (the planner's new
            decision) the iterate had gaps of 20-75 m and its first input drove the
            ship out of its envelope (8.4 m/s against 6.5 m/s, random_200 run 34).
            0: off (the default, the source's pure real-time iteration; 5 m fixed
            random_200 runs 34, 63, 76 and 88 but made run 27 worse,
            docs/campaigns.md). Not the default yet: in the hard turn of
            tests/control/test_envelope.py (no rescue solver) the gaps stay at 50-90 m
            through the extra iterations and one step's QP then fails.
        restart_on_plan: a new decision of the COLREGs planner (planned mode:
            :meth:`NMPCController.restart_from_reference`) restarts the iterate from
            the planned manoeuvre, with up to ``restart_iterations`` solver calls. One
            Gauss-Newton step per sample is exact only near the previous plan; the
            hard domain rows, linearised about the old plan, kept its side of a
            target: in random_200 run 63 the plan altered 30 deg to starboard for a
            stand-on target crossing from port, the iterate went on passing astern of
            it and the ship turned 75 deg to port (rule 17(c)). False: the pure
            real-time iteration (no effect without a planner).
        rescue_max_iterations: the rescue's budget: SQP iterations in one step, at
            most (every call counts at least one). The rescue runs in chunks (the
            rescue backend's own iteration limit, or ``rescue_chunk_iterations``)
            until it converges, its QP fails or this budget is spent; a rescue that
            spends it with a domain still violated is counted (``rescue_timeouts``,
            "rescue budget spent"). The default, 30, is what the former wall-time
            budget (250 ms) gave on a quiet machine: in the shipped scenarios and
            campaigns every rescue was one call of 30 iterations or fewer.
        rescue_chunk_iterations: SQP iterations per rescue call (0: one call of the
            rescue solver's own limit, 30: the source scenarios' setting). Smaller
            chunks let a live ``step_budget_ms`` stop the rescue between calls, but
            chunks of 5 changed the passing side of a crossing where both ships run
            the NMPC (tests/sim/test_collision_scenarios.py), so they are not the
            default.
        step_budget_ms: wall time of the whole step, ms (None: no limit, the
            default). A live-runtime deadline: it cuts work only in a controller
            built with ``wall_clock_deadlines=True`` (a real clock), where, from the
            second step on, once it is spent the step makes no more extra real-time
            iterations and the rescue stops after its current chunk (or does not
            start); the best plan at hand is used and the step is counted as a
            rescue timeout when a domain is still violated. In simulation it never
            cuts work (the trajectory would depend on the machine's load); the steps
            whose wall time exceeded it are counted (``budget_overruns``,
            :attr:`ControlStep.over_budget`).
    """

    warmup_iterations: Annotated[int, Field(ge=1, le=100)] = 10
    restart_iterations: Annotated[int, Field(ge=1, le=100)] = 10
    restart_gap: Annotated[float, Field(ge=0.0, allow_inf_nan=False)] = 0.5
    iterations_per_step: Annotated[int, Field(ge=1, le=50)] = 1
    max_iterations_per_step: Annotated[int, Field(ge=1, le=50)] = 4
    step_budget_ms: Annotated[float, Field(gt=0.0, le=10_000.0)] | None = None
    rescue_max_iterations: Annotated[int, Field(ge=1, le=500)] = 30
    rescue_chunk_iterations: Annotated[int, Field(ge=0, le=30)] = 0
    max_shooting_gap: Annotated[float, Field(ge=0.0, allow_inf_nan=False)] = 0.0
    restart_on_plan: bool = True

    @model_validator(mode="before")
    @classmethod
    def _no_removed_keys(cls, data: Any) -> Any:
        """A removed key is an error that names its replacement, not an unknown key."""
        if isinstance(data, dict):
            for key, message in REMOVED_KEYS.items():
                if key in data:
                    raise ValueError(message)
        return data
