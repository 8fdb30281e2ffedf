"""The rescue of a step: a converging solver run when the real-time iteration leaves a
plan that violates a hard constraint or fails (:class:`Rescue`).

Close encounters are where one Gauss-Newton step per sample is least reliable. The
rescue's work is budgeted in SQP iterations (``SolveSchedule.rescue_max_iterations``),
never in wall time, so that a simulated step gets the same work on a quiet or a loaded
machine; a live deadline (``out_of_time``) can stop it between calls only where the
controller's clock is real (docs/determinism.md).
"""

from __future__ import annotations

from collections.abc import Callable

from vesselmpc.control.backends import SolverBackend
from vesselmpc.control.result import SolveResult
from vesselmpc.control.schedule import SolveSchedule
from vesselmpc.conventions import FloatArray

Call = Callable[[Callable[[FloatArray, FloatArray], SolveResult], FloatArray, FloatArray],
                SolveResult]
"""The controller's guarded backend call: exceptions and malformed outputs become
failed results, failed QPs are counted."""


def never() -> bool:
    """No deadline (simulation): the rescue is bounded by its iteration budget only."""
    return False


class Rescue:
    """The rescue solver of one controller and its counts.

    Args:
        backend: a converging solver for the controller's OCP (e.g. acados SQP with
            line search).
        schedule: the budgets (``rescue_max_iterations``).
        slack_tolerance: a plan whose largest hard-constraint slack exceeds this
            violates a domain.

    Counters: ``rescues`` (steps whose plan the rescue made), ``timeouts`` (rescues
    that spent their budget, or met the live deadline, with a domain still violated).
    """

    def __init__(self, backend: SolverBackend, schedule: SolveSchedule,
                 slack_tolerance: float) -> None:
        self.backend = backend
        self.schedule = schedule
        self.slack_tolerance = slack_tolerance
        self.rescues = 0
        self.timeouts = 0

    def attempt(self, state: FloatArray, params: FloatArray, solution: SolveResult,
                previous: tuple[FloatArray, FloatArray] | None, call: Call,
                usable: Callable[[SolveResult], bool],
                out_of_time: Callable[[], bool] = never) -> tuple[SolveResult, bool]:
        """Converge the step from the best plan at hand; returns the plan and whether
        the rescue made it.

        The rescue starts from the real-time iteration's plan, or from ``previous``
        (the last good plan shifted to this sample) when that failed (starting from
        the shifted plan even when it had kept every domain let the domains overlap in
        a crossing where the target runs its own NMPC, so that the target was not
        where the plan had predicted it: tests/sim/test_collision_scenarios.py). It
        runs in chunks of its own iteration limit until it converges or its QP fails,
        or ``rescue_max_iterations`` are spent. The best of its plans (smallest domain
        violation; of those keeping the domains, the latest) is taken when it is
        ``usable`` (finite, within the input bounds) and keeps the domains better than
        the real-time iteration's. ``out_of_time``: the live step deadline (never in
        simulation); already passed, the rescue does not start (a timeout).
        """
        if out_of_time():
            self.timeouts += 1
            solution.message = f"{solution.message}; step budget spent before the rescue"
            return solution, False
        if solution.success and solution.finite:
            X, U = solution.X, solution.U
        elif previous is not None:
            X, U = previous
        else:
            return solution, False
        try:
            self.backend.warm_start(state, X, U)
        except Exception as exc:  # a broken rescue leaves the step to the fallback
            solution.message = f"{solution.message}; rescue warm start raised {exc}"
            return solution, False
        candidate = self._budgeted(state, params, call, out_of_time)
        better = (not solution.success or not solution.finite
                  or candidate.constraint_slack < solution.constraint_slack)
        if not (usable(candidate) and better):
            return solution, False
        candidate.success = True
        candidate.message = f"rescued ({candidate.message})"
        candidate.solve_time += solution.solve_time
        self.rescues += 1
        return candidate, True

    def _budgeted(self, state: FloatArray, params: FloatArray, call: Call,
                  out_of_time: Callable[[], bool]) -> SolveResult:
        """The rescue's best plan within its iteration budget (and the live deadline)."""
        limit = self.schedule.rescue_max_iterations
        best = chunk = call(self.backend.solve_again, state, params)
        iterations, spent = max(1, chunk.iterations), chunk.solve_time
        budget_spent = False
        while True:
            if chunk.success or not chunk.finite or chunk.qp_failures > 0:
                # converged, or broken (its QP failed even after the backend's retry):
                # more iterations from here will not help. A plan that keeps the
                # domains but has not converged goes on while the budget lasts (the
                # chunked rescue then ends where the unchunked one would)
                break
            if iterations >= limit or out_of_time():
                budget_spent = True
                break
            chunk = call(self.backend.solve_again, state, params)
            iterations += max(1, chunk.iterations)
            spent += chunk.solve_time
            safe = chunk.constraint_slack <= self.slack_tolerance
            if chunk.finite and (not best.finite or safe
                                 or chunk.constraint_slack < best.constraint_slack):
                best = chunk  # the smallest violation; of safe plans, the latest
        if budget_spent and best.constraint_slack > self.slack_tolerance:
            self.timeouts += 1
            best.message = f"{best.message}; rescue budget spent"
        best.iterations = iterations
        best.solve_time = spent
        return best
