"""What a solver returns (:class:`SolveResult`, one per solve) and what a controller
step produced (:class:`ControlStep`)."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from vesselmpc.conventions import FloatArray


@dataclass
class SolveResult:
    """Outcome of one OCP solve.

    Attributes:
        u0: first input to apply, SI (N, N·m).
        X: predicted states, shape (N+1, 6).
        U: predicted inputs, SI, shape (N, 2).
        success: the solution is finite and the solver reported no failure.
        status: the backend's own status code (0: ok).
        message: human-readable status.
        iterations: SQP / interior-point iterations of this solve.
        solve_time: time spent in the solver call, s.
        cost: optimal cost (backend's scaling: Ts-weighted stage sum plus terminal cost).
        constraint_slack: largest slack of a hard constraint row (domain, minimum
            speed) in the predicted trajectory: 0 when the plan keeps every domain; a
            positive value means the plan violates one (e.g. a target is already
            inside the domain) and is reported every step.
        qp_failures: QP subproblems of this solve that the QP solver did not solve
            (acados: ``QP solver returned error status``); the backend may have
            recovered (a retry from the last good plan), so a successful result can
            carry failures too.
    """

    u0: FloatArray
    X: FloatArray
    U: FloatArray
    success: bool
    status: int
    message: str
    iterations: int
    solve_time: float
    cost: float = float("nan")
    constraint_slack: float = 0.0
    qp_failures: int = 0

    @property
    def finite(self) -> bool:
        return bool(np.all(np.isfinite(self.u0)) and np.all(np.isfinite(self.X))
                    and np.all(np.isfinite(self.U)))


@dataclass
class ControlStep:
    """What one controller step produced.

    Attributes:
        t: time of the step, s.
        tau: input to apply, N and N·m (always within the bounds).
        solution: the solver's result of this step.
        b_hat: disturbance estimate used in the prediction, earth frame.
        fallback: True when ``tau`` comes from the previous plan, not this solve.
        rescued: True when the rescue solver produced this step's plan.
        last_resort: True when ``tau`` is the safe action (fallback plan used up, or
            boxed in).
        boxed_in: True when ``tau`` is the safe action because no safe plan exists
            (:attr:`SafeAction.boxed_in_steps` plans in a row violated a hard row).
        step_time: wall time of the whole step (observer, parameters, solve), s.
        bound_violation: largest violation of the input bounds by the raw solution,
            relative to the bound magnitude.
        qp_failures: QP subproblems the QP solver failed in this step, over every
            solver call (real-time iteration, its retries, extra iterations, rescue).
        rescue_timeout: the rescue spent its budget (``rescue_max_iterations``, or
            a live step deadline) with the domains still violated (the best plan it
            found was used when better than the real-time iteration's).
        over_budget: the step's wall time exceeded ``step_budget_ms`` (counted, in
            simulation never acted on).
    """

    t: float
    tau: FloatArray
    solution: SolveResult
    b_hat: FloatArray
    fallback: bool
    step_time: float
    bound_violation: float
    rescued: bool = False
    last_resort: bool = False
    boxed_in: bool = False
    qp_failures: int = 0
    rescue_timeout: bool = False
    over_budget: bool = False
