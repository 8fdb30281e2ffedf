"""The NMPC controller: one :meth:`NMPCController.step` per sample.

A step is: observer update (NMPC-NDO, section 6.3) -> the targets of this step to
the planner (collision avoidance) -> reference over the horizon -> stage parameters
(reference, ``b_hat``, target predictions) -> solve -> checks -> the first input.
A failed or non-finite solution never reaches the actuators: the controller falls
back to the previous plan shifted by one sample, counts it, and lets the solver start
again at the next step.
An exception inside a backend or a solver output of the wrong shape is such a failure
too. Once the previous plan is used up, the defined last-resort action
(:class:`~vesselmpc.control.safety.SafeAction`: hold the course at reduced speed, or
stop) is applied and reported.

Whatever the backend does, :meth:`NMPCController.step` returns a finite input within
the bounds, or raises :class:`~vesselmpc.errors.MeasurementError` for a measurement it
will not use (wrong shape, NaN, implausible speed or jump, time not increasing).

The step's work is set by :class:`~vesselmpc.control.schedule.SolveSchedule` in solver
calls and SQP iterations; the rescue is :class:`~vesselmpc.control.rescue.Rescue`. No
wall-clock reading decides how much work a simulated step gets (docs/determinism.md):
``step_budget_ms`` cuts work only with ``wall_clock_deadlines=True`` (a live runtime).
"""

from __future__ import annotations

import contextlib
import math
import time
from collections.abc import Callable, Sequence
from typing import Protocol

import casadi as ca
import numpy as np
from numpy.typing import ArrayLike

from vesselmpc.colav.track import TargetTrack
from vesselmpc.control.backends import SolverBackend
from vesselmpc.control.backends.base import result_shape_problem, shifted
from vesselmpc.control.measurement import check_measurement, checked_targets
from vesselmpc.control.ocp import OcpDescription
from vesselmpc.control.problem import SymbolicOcp
from vesselmpc.control.rescue import Rescue, never
from vesselmpc.control.result import ControlStep, SolveResult
from vesselmpc.control.safety import MeasurementLimits, SafeAction
from vesselmpc.control.schedule import SolveSchedule
from vesselmpc.conventions import N_STATES, FloatArray, StateIndex
from vesselmpc.errors import ConfigError
from vesselmpc.guidance.base import Reference
from vesselmpc.models.vessel import VesselModel
from vesselmpc.observers.actuator_estimate import DeliveredForce
from vesselmpc.observers.base import DisturbanceObserver

# plain ints for the hot path (indexing numpy with an IntEnum is slower)
_X, _Y, _PSI, _U, _V, _R = (int(i) for i in StateIndex)
_TWO_PI = 2.0 * math.pi


class TargetPlanner(Protocol):
    """Fills the target slots of the stage parameters (collision avoidance does:
    :class:`vesselmpc.planning.slots.CollisionAvoidance`)."""

    def update(self, t: float, x: FloatArray, targets: Sequence[TargetTrack]) -> object:
        """Take the targets reported at ``t`` (s), own measured state ``x``."""
        ...

    def fill(self, t: float, x: FloatArray, stage_times: FloatArray,
             params: FloatArray) -> None:
        """Write into ``params`` (N+1, n_p) for a solve at ``t`` from state ``x``."""
        ...


class NMPCController:
    """Trajectory-tracking NMPC with optional observer feed-forward.

    Args:
        description: the OCP (validated here).
        backend: a solver for ``description``.
        reference: the trajectory to follow.
        observer: the disturbance observer (``None``: plain NMPC, ``b_hat = 0``).
        schedule: solver calls per step (:class:`SolveSchedule`).
        slack_tolerance: a plan whose largest hard-constraint slack exceeds this
            violates a domain (extra iterations, rescue).
        planner: fills the target slots from the targets handed to :meth:`step`
            (collision avoidance; needs an OCP with collision settings).
        rescue: a converging solver for the same OCP (e.g. acados SQP with line
            search), called when the real-time iteration ends with a plan that
            violates a hard constraint or fails (:class:`~vesselmpc.control.rescue.Rescue`).
        safe_action: the last-resort action once the fallback plan is used up.
        measurement_limits: plausibility bounds of the measured state.
        wall_clock_deadlines: act on ``schedule.step_budget_ms`` (the live runtime,
            whose clock is real); False (simulation, the default): the steps over it
            are only counted, so that no result depends on the machine's load.

    Counters: ``failures`` (steps whose input did not come from this step's solve),
    ``last_resort_steps`` (steps with the safe action: failures with the fallback plan
    used up, and boxed-in steps), ``boxed_in_steps`` (steps with the safe action
    because no safe plan exists, see :attr:`SafeAction.boxed_in_steps`), ``rescues``,
    ``rescue_timeouts`` (rescues that spent their iteration budget, or met a live step
    deadline, with the domains still violated), ``budget_overruns`` (steps whose wall
    time exceeded ``step_budget_ms``), ``qp_failures`` (failed QP subproblems in all
    solver calls).
    """

    def __init__(self, description: OcpDescription, backend: SolverBackend,
                 reference: Reference, observer: DisturbanceObserver | None = None,
                 schedule: SolveSchedule | None = None, slack_tolerance: float = 1e-4,
                 planner: TargetPlanner | None = None,
                 rescue: SolverBackend | None = None,
                 safe_action: SafeAction | None = None,
                 measurement_limits: MeasurementLimits | None = None,
                 wall_clock_deadlines: bool = False) -> None:
        self.description = description.validate()
        self.backend = backend
        self.reference = reference
        self.observer = observer
        self.schedule = schedule or SolveSchedule()
        self.slack_tolerance = slack_tolerance
        self.rescue = rescue
        self._rescuer = None if rescue is None else Rescue(rescue, self.schedule,
                                                           slack_tolerance)
        self.wall_clock_deadlines = wall_clock_deadlines
        self.budget_overruns = 0
        self.qp_failures = 0
        if planner is not None and description.collision is None:
            raise ConfigError("planner", "the OCP has no collision constraints to fill")
        self.planner = planner
        self.layout = description.layout
        self._dynamics: ca.Function | None = None  # the OCP's step, mapped over the horizon
        h = description.horizon
        self._offsets = np.arange(h.steps + 1) * h.sample_time
        self._scale = description.scaling.vector
        self._lower = np.array(description.limits.lower)
        self._upper = np.array(description.limits.upper)
        # (lower, upper, magnitude) as floats for the bound check of every step
        self._bounds = (self._lower.tolist(), self._upper.tolist(),
                        np.maximum(np.abs(self._lower), np.abs(self._upper)).tolist())
        self._params = np.zeros((h.steps + 1, self.layout.size))
        self.safe_action = safe_action or SafeAction()
        self._safe = self.safe_action.law(VesselModel(description.vessel))
        self.measurement_limits = measurement_limits or MeasurementLimits()
        self._clear_run()
        # with a lagged prediction the solver's state ends with the delivered force,
        # estimated from the commands by the declared actuator model
        self.delivered: DeliveredForce | None = None
        if description.lagged and description.actuator is not None:
            self.delivered = DeliveredForce(description.actuator, description.limits)

    @property
    def rescues(self) -> int:
        """Steps whose plan the rescue solver made."""
        return 0 if self._rescuer is None else self._rescuer.rescues

    @property
    def rescue_timeouts(self) -> int:
        """Rescues that spent their budget with a domain still violated."""
        return 0 if self._rescuer is None else self._rescuer.timeouts

    @property
    def sample_time(self) -> float:
        return self.description.horizon.sample_time

    def _clear_run(self) -> None:
        """The state of one run: the last good plan, full length (X (N+1, 6), U (N, 2)
        SI), how many samples have passed since it was computed, and the run's counts."""
        self._plan: tuple[FloatArray, FloatArray] | None = None
        self._plan_age = 0
        self._last_tau: FloatArray | None = None
        self._started = False
        self._restart = False  # the next step starts from the reference (a new plan)
        self.failures = 0
        self.last_resort_steps = 0
        self.boxed_in_steps = 0
        self._unsafe_run = 0  # consecutive steps whose plan violated a hard row
        self._last_psi_pred: float | None = None
        self._last_measurement: tuple[float, tuple[float, float]] | None = None

    def reset(self) -> None:
        """Start a new run: both solvers cold, no plan (the cumulative counts stay)."""
        self.backend.reset()
        if self.rescue is not None:  # its last good plan is the previous run's
            self.rescue.reset()
        self._clear_run()
        self._safe.end()
        if self.delivered is not None:
            self.delivered = DeliveredForce(self.delivered.dynamics, self.description.limits)

    def stage_parameters(self, t: float, x: FloatArray, b_hat: FloatArray) -> FloatArray:
        """The ``(N+1, n_p)`` stage parameters of a solve at time ``t``."""
        lay = self.layout
        times: FloatArray = np.asarray(t + self._offsets, dtype=float)
        ref = self.reference.states(times)
        params = self._params
        params[:, lay.X_REF] = ref
        if self.description.course_cost:  # the course angle chi = psi + beta in place of psi
            params[:, lay.X_REF.start + _PSI] = ref[:, _PSI] + np.arctan2(ref[:, _V],
                                                                          ref[:, _U])
        params[:, lay.U_REF] = self.reference.inputs(times) / self._scale
        params[:, lay.B_HAT] = b_hat
        if lay.input_rates:  # the input-rate rows of stage 0 start from the applied input
            previous = self._last_tau if self._last_tau is not None else np.clip(
                self.reference.inputs(times[:1])[0], self._lower, self._upper)
            params[:, lay.U_PREV] = previous / self._scale
        if self.planner is not None:
            self.planner.fill(t, x, times, params)
        return params

    def step(self, t: float, x: ArrayLike, targets: Sequence[TargetTrack] = ()) -> ControlStep:
        """One NMPC step at time ``t`` (s) from the measured state ``x``.

        ``targets``: the vessels reported at ``t`` (AIS, radar), each with its
        domain; handed to the planner. Targets without a planner are an error.
        """
        start = time.perf_counter()
        budget_ms = self.schedule.step_budget_ms
        # the first step's warm-up (before the loop runs) is not held to the budget; in
        # simulation the budget is only counted (no work depends on the wall clock)
        budget = math.inf if budget_ms is None or not self._started else budget_ms * 1e-3
        deadline = start + budget if self.wall_clock_deadlines else math.inf
        out_of_time = never if deadline == math.inf else (
            lambda: time.perf_counter() >= deadline)
        qp_before, timeouts = self.qp_failures, self.rescue_timeouts
        targets = checked_targets(targets)
        state = check_measurement(float(t), x, self.measurement_limits,
                                  self._last_measurement)
        self._last_measurement = (float(t), (float(state[_X]), float(state[_Y])))
        if self.planner is not None:
            self.planner.update(t, state.copy(), targets)
        elif len(targets) > 0:
            raise ConfigError("targets", "this controller has no collision avoidance "
                              "(planner) to hand them to")
        if self._last_psi_pred is not None:  # keep the heading continuous for warm starts
            # Python's round (half to even, as np.round) on floats: np.round on a numpy
            # scalar cost about 5 % of a tracking step
            turns = round((self._last_psi_pred - float(state[_PSI])) / _TWO_PI)
            state[_PSI] += _TWO_PI * turns
        b_hat = self._observe(t, state)
        params = self.stage_parameters(t, state, b_hat)
        state = self._with_delivered_force(t, state)
        plan = self.schedule
        restart = self._restart and plan.restart_on_plan and self._started
        self._restart = False
        solution = None
        if restart:
            solution = self._from_reference(t, state, params)
        if solution is None:
            restart = False
            solution = self._call(self.backend.solve, state, params)
        calls = 1
        planned = (plan.warmup_iterations if not self._started
                   else plan.restart_iterations if restart else plan.iterations_per_step)
        while solution.success and calls < max(planned, plan.max_iterations_per_step):
            # beyond the planned calls, iterate only while the plan violates a domain
            # or is far from its own dynamics (a poor linearisation)
            if (calls >= planned and solution.constraint_slack <= self.slack_tolerance
                    and not self._gapped(solution, params)):
                break
            if (restart and plan.restart_gap > 0.0 and solution.finite
                    and solution.constraint_slack <= self.slack_tolerance
                    and self._shooting_gap(solution, params) <= plan.restart_gap):
                break  # the restarted plan is on its own dynamics: converged enough
            if out_of_time():  # live only; the rescue below counts what is left
                break
            again = self._call(self.backend.solve_again, state, params)
            if not again.success:
                solution = again
                break
            again.iterations += solution.iterations
            again.solve_time += solution.solve_time
            solution = again
            calls += 1
        self._started = True
        rescued = False
        if self._rescuer is not None and self._needs_rescue(solution):
            solution, rescued = self._rescuer.attempt(
                state, params, solution, self._shifted_plan(), self._call,
                lambda c: c.finite and self._bound_violation(c.u0) <= 1e-6, out_of_time)
            if rescued:  # the main solver continues from the rescued plan
                try:
                    self.backend.warm_start(state, solution.X, solution.U)
                except Exception:  # the main solver then starts cold at the next step
                    self._reset_backend()
        violation = self._bound_violation(solution.u0)
        good = solution.success and solution.finite and violation <= 1e-6
        last_resort = boxed_in = False
        if good:
            unsafe = solution.constraint_slack > self.slack_tolerance
            self._unsafe_run = self._unsafe_run + 1 if unsafe else 0
            limit = self.safe_action.boxed_in_steps
            self._last_psi_pred = float(solution.X[1, _PSI])
            fallback = False
            if limit > 0 and self._unsafe_run >= limit:
                # boxed in: no plan keeps the hard rows; the defined safe action, and
                # no violating plan kept as the fallback of a later failed solve
                boxed_in = last_resort = True
                tau = self._safe.input(state[:N_STATES], self._lower, self._upper)
                self._plan = None
                self.boxed_in_steps += 1
                self.last_resort_steps += 1
            else:
                tau = np.minimum(np.maximum(solution.u0, self._lower), self._upper)
                self._plan = (solution.X.copy(),
                              np.minimum(np.maximum(solution.U, self._lower), self._upper))
                self._plan_age = 0
                self._safe.end()
        else:
            self.failures += 1
            tau, last_resort = self._fallback_input(state[:N_STATES])
            self.last_resort_steps += int(last_resort)
            self._reset_backend()
            fallback = True
        self._last_tau = tau
        step_time = time.perf_counter() - start
        over = step_time > budget
        self.budget_overruns += int(over)
        return ControlStep(t=t, tau=tau, solution=solution, b_hat=b_hat, fallback=fallback,
                           step_time=step_time, bound_violation=violation,
                           rescued=rescued, last_resort=last_resort, boxed_in=boxed_in,
                           qp_failures=self.qp_failures - qp_before,
                           rescue_timeout=self.rescue_timeouts > timeouts, over_budget=over)

    def restart_from_reference(self) -> None:
        """The reference has changed to a new manoeuvre (the COLREGs planner's new
        decision): the next step starts its iterate from it
        (``schedule.restart_on_plan``)."""
        self._restart = True

    def _from_reference(self, t: float, state: FloatArray,
                        params: FloatArray) -> SolveResult | None:
        """One solver call from the reference over the horizon as the iterate (the
        states at the stage times, the heading continuous with ``state``, the
        reference inputs within the bounds); None when the solver's state is not the
        ship's (a lagged model) or the warm start fails."""
        if state.size != N_STATES:
            return None
        times = t + self._offsets
        X = np.array(self.reference.states(times), dtype=float)
        X[:, _PSI] += _TWO_PI * round((float(state[_PSI]) - float(X[0, _PSI])) / _TWO_PI)
        U = np.clip(self.reference.inputs(times[:-1]), self._lower, self._upper)
        try:
            self.backend.warm_start(state, X, U)
        except Exception:  # the step then starts from the previous plan as usual
            return None
        return self._call(self.backend.solve_again, state, params)

    def _gapped(self, solution: SolveResult, params: FloatArray) -> bool:
        """True when the plan's largest multiple-shooting gap in position exceeds
        ``schedule.max_shooting_gap`` (m; never with the gap check off)."""
        limit = self.schedule.max_shooting_gap
        if limit <= 0.0 or not solution.finite:
            return False
        return self._shooting_gap(solution, params) > limit

    def _shooting_gap(self, solution: SolveResult, params: FloatArray) -> float:
        """The plan's largest multiple-shooting gap in position, m: how far some stage
        lies from where the model takes the previous stage under the plan's input
        (0 for a plan of another state size: a lagged model's)."""
        if self._dynamics is None:
            symbolic = getattr(self.backend, "symbolic", None)
            if not isinstance(symbolic, SymbolicOcp):
                symbolic = SymbolicOcp(self.description)
            self._dynamics = symbolic.function("dynamics").map(
                self.description.horizon.steps)
        d = self.description
        X = np.asarray(solution.X, dtype=float)
        U = np.asarray(solution.U, dtype=float) / self._scale
        if X.shape[1] != d.n_states:
            return 0.0
        if d.input_rates:  # each stage's solver state carries its predecessor's input
            previous = np.vstack([params[:1, self.layout.U_PREV], U[:-1]])
            X_solver = np.hstack([X[:-1], previous])
        else:
            X_solver = X[:-1]
        ahead = np.asarray(self._dynamics(X_solver.T, U.T, params[:-1].T), dtype=float)
        gap = np.hypot(ahead[_X] - X[1:, _X], ahead[_Y] - X[1:, _Y])
        return float(np.max(gap))

    def _failed(self, message: str) -> SolveResult:
        """A failed result of the problem's shapes (NaN plan), for logging."""
        h, nu = self.description.horizon, self.description.n_inputs
        nan = float("nan")
        return SolveResult(u0=np.full(nu, nan),
                           X=np.full((h.steps + 1, self.description.n_states), nan),
                           U=np.full((h.steps, nu), nan), success=False, status=-1,
                           message=message, iterations=0, solve_time=0.0,
                           constraint_slack=float("inf"))

    def _call(self, method: Callable[[FloatArray, FloatArray], SolveResult],
              state: FloatArray, params: FloatArray) -> SolveResult:
        """A backend call whose exceptions and malformed outputs become failed results."""
        try:
            result = method(state, params)
        except Exception as exc:  # any backend fault becomes a counted fallback
            return self._failed(f"backend raised {type(exc).__name__}: {exc}")
        if not isinstance(result, SolveResult):
            return self._failed(f"backend returned {type(result).__name__}, not SolveResult")
        self.qp_failures += result.qp_failures
        h = self.description.horizon
        problem = result_shape_problem(result, h.steps, self.description.n_states,
                                       self.description.n_inputs)
        if problem is not None:
            return self._failed(problem)
        return result

    def _reset_backend(self) -> None:
        # a broken reset changes nothing for this step: the fallback input stands
        with contextlib.suppress(Exception):
            self.backend.reset()

    def _needs_rescue(self, solution: SolveResult) -> bool:
        return (not solution.success or not solution.finite
                or solution.constraint_slack > self.slack_tolerance)

    def _shifted_plan(self) -> tuple[FloatArray, FloatArray] | None:
        """The last good plan moved on to this sample (full length), or None."""
        if self._plan is None:
            return None
        X, U = self._plan
        for _ in range(self._plan_age + 1):  # however old the plan is
            X, U = shifted(X, U)
        return X, U

    @property
    def last_stage_params(self) -> FloatArray:
        """The stage parameters of the last step (a copy), shape (N+1, n_p)."""
        return self._params.copy()

    def _observe(self, t: float, x: FloatArray) -> FloatArray:
        if self.observer is None:
            return np.zeros(3)
        if self._last_tau is None:
            self.observer.reset(t, x)
            return self.observer.b_hat
        last = self.observer.time
        if last is not None and t <= last:  # already fed up to t (fine-grid measurements)
            return self.observer.b_hat
        return self.observer.update(t, x, self._last_tau)

    def _with_delivered_force(self, t: float, state: FloatArray) -> FloatArray:
        """The solver's initial state: the measured one, plus the estimated delivered
        force when the prediction models the actuator lag."""
        if self.delivered is None:
            return state
        if self.delivered.time is None or self._last_tau is None:
            self.delivered.reset(t)
        elif t > self.delivered.time:
            self.delivered.advance(t, self._last_tau)
        return np.concatenate([state, self.delivered.value])

    def _bound_violation(self, u0: FloatArray) -> float:
        worst = 0.0  # a few inputs: plain floats are faster than numpy calls here
        for value, low, high, magnitude in zip(u0.tolist(), self._bounds[0],
                                               self._bounds[1], self._bounds[2],
                                               strict=True):
            if not math.isfinite(value):
                return float("inf")
            worst = max(worst, (value - high) / magnitude, (low - value) / magnitude)
        return worst

    def _fallback_input(self, state: FloatArray) -> tuple[FloatArray, bool]:
        """The previous plan one more sample on, or (used up) the safe action.

        Returns the input and whether it is the last-resort safe action.
        """
        if self._plan is not None and self._plan_age + 1 < self.description.horizon.steps:
            self._plan_age += 1
            return self._plan[1][self._plan_age].copy(), False
        return self._safe.input(state, self._lower, self._upper), True
