"""What one step of the own ship's controller hands back (:class:`StepResult`).

Public through :mod:`vesselmpc` (docs/api.md): the command to apply, the plan it
comes from, how it was obtained (:class:`StepStatus`) and the controller's counts.
"""

from __future__ import annotations

from dataclasses import dataclass
from enum import StrEnum

import numpy as np
from numpy.typing import ArrayLike

from vesselmpc.control.result import ControlStep
from vesselmpc.conventions import FloatArray
from vesselmpc.planning.decision import Decision


class StepStatus(StrEnum):
    """How a step's command was obtained, worst first when several apply."""

    OK = "ok"
    """This step's solve, converged or real-time iterated, within every check."""
    RESCUED = "rescued"
    """This step's plan came from the rescue solver (the real-time iteration left a
    violated domain or failed)."""
    FALLBACK = "fallback"
    """The solve failed: the previous plan, one sample on."""
    LAST_RESORT = "last_resort"
    """The safe action: the fallback plan was used up."""
    BOXED_IN = "boxed_in"
    """The safe action: several plans in a row could not keep a hard constraint."""


@dataclass(frozen=True)
class Counts:
    """The controller's counts since it was built (every step, honest).

    Attributes:
        steps: steps taken.
        failures: steps whose command did not come from their own solve.
        last_resort_steps: steps with the safe action (fallback used up, or boxed in).
        boxed_in_steps: steps with the safe action because no safe plan existed.
        rescues: steps whose plan the rescue solver made.
        rescue_timeouts: rescues that spent their budget with a domain still violated.
        qp_failures: QP subproblems the QP solver failed (recovered or not).
        budget_overruns: steps whose wall time exceeded ``controller.step_budget_ms``.
        solver_messages: lines the solvers printed (kept, never on stdout).
    """

    steps: int
    failures: int
    last_resort_steps: int
    boxed_in_steps: int
    rescues: int
    rescue_timeouts: int
    qp_failures: int
    budget_overruns: int
    solver_messages: int


@dataclass(frozen=True)
class Plan:
    """The plan behind a step's command.

    Attributes:
        t: ``(N+1,)`` absolute times of the NMPC's stages, s.
        states: ``(N+1, 6)`` the NMPC's predicted states ``[x, y, psi, u, v, r]``
            (NED, m, rad, m/s, rad/s); under a fallback, the previous plan.
        inputs: ``(N, 2)`` its predicted inputs ``[tau_u, tau_r]``, N and N·m.
        decision: the COLREGs planner's decision of this step (planned mode), else None.
        route: ``(M, 2)`` the planner's nominal route waypoints ``[north, east]``, m
            (planned mode), else None.
    """

    t: FloatArray
    states: FloatArray
    inputs: FloatArray
    decision: Decision | None = None
    route: FloatArray | None = None


@dataclass(frozen=True)
class StepResult:
    """One controller step.

    Attributes:
        t: time of the step, s.
        command: ``[tau_u, tau_r]`` to apply, N and N·m, always within the bounds.
        status: how ``command`` was obtained (:class:`StepStatus`).
        message: one line: the solver's status, and what was applied instead on failure.
        plan: the NMPC's predicted trajectory and the planner's decision.
        disturbance: ``(3,)`` the observer's bias estimate in use, earth frame (N, N,
            N·m); zeros without an observer.
        solve_time: solver time of the step, s.
        step_time: wall time of the whole step, s.
        iterations: solver iterations of the step.
        qp_failures: QP subproblems failed in this step.
        constraint_slack: largest slack of a hard constraint in the plan (0: every
            domain kept; positive: a domain the plan cannot keep), m.
        solver_output: what the solvers printed during the step (never on stdout).
        counts: the controller's counts after this step.
    """

    t: float
    command: FloatArray
    status: StepStatus
    message: str
    plan: Plan
    disturbance: FloatArray
    solve_time: float
    step_time: float
    iterations: int
    qp_failures: int
    constraint_slack: float
    solver_output: str
    counts: Counts


def frozen_array(values: ArrayLike) -> FloatArray:
    """A read-only float copy of ``values``."""
    out = np.array(values, dtype=float)
    out.setflags(write=False)
    return out


def status_of(control: ControlStep) -> StepStatus:
    """How a controller step's command was obtained (the worst that applies)."""
    return (StepStatus.BOXED_IN if control.boxed_in
            else StepStatus.LAST_RESORT if control.last_resort
            else StepStatus.FALLBACK if control.fallback
            else StepStatus.RESCUED if control.rescued else StepStatus.OK)
