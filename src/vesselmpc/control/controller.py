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
"""

from __future__ import annotations

import contextlib
import math
import time
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from typing import Annotated, Protocol

import casadi as ca
import numpy as np
from numpy.typing import ArrayLike, NDArray
from pydantic import Field

from vesselmpc.colav.track import TargetTrack
from vesselmpc.control.backends import SolverBackend
from vesselmpc.control.backends.base import result_shape_problem, shifted
from vesselmpc.control.ocp import OcpDescription
from vesselmpc.control.problem import SymbolicOcp
from vesselmpc.control.result import SolveResult
from vesselmpc.control.safety import MeasurementLimits, SafeAction
from vesselmpc.conventions import N_STATES, StateIndex
from vesselmpc.errors import ConfigError, MeasurementError
from vesselmpc.guidance.base import Reference
from vesselmpc.models.vessel import VesselModel
from vesselmpc.observers.actuator_estimate import DeliveredForce
from vesselmpc.observers.base import DisturbanceObserver
from vesselmpc.validation import Strict

FloatArray = NDArray[np.float64]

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
        rescue_budget_ms: wall time the rescue solver may take in one step, ms: it
            runs in chunks (the rescue backend's own iteration limit) and stops after
            the chunk that crosses the budget, or earlier once its plan keeps the
            domains; the best plan found is used and the step is counted
            (``rescue_timeouts``) when the budget ran out first.
        restart_on_plan: a new decision of the COLREGs planner (planned mode:
            :meth:`NMPCController.restart_from_reference`) restarts the iterate from
            the planned manoeuvre, with up to ``restart_iterations`` solver calls. One
            Gauss-Newton step per sample is exact only near the previous plan; the
            hard domain rows, linearised about the old plan, kept its side of a
            target: in random_200 run 63 the plan altered 30 deg to starboard for a
            stand-on target crossing from port, the iterate went on passing astern of
            it and the ship turned 75 deg to port (rule 17(c)). False: the pure
            real-time iteration (no effect without a planner).
        step_budget_ms: wall time of the whole step, ms (None: no limit, the
            default, so that simulations repeat exactly whatever the machine's load).
            From the second step on (the first one's warm-up is the start-up, not
            the loop), once it is spent the step makes no more extra real-time
            iterations and the rescue stops after its current chunk (or does not
            start); the best plan at hand is used and the step is counted as a
            rescue timeout when a domain is still violated. The worst step is then
            the budget plus one solver call or one rescue chunk: set
            ``rescue_chunk_iterations`` (1 for the tightest bound) for a real-time
            loop (docs/benchmarks.md).
        rescue_max_iterations: the rescue's SQP iterations in one step, at most.
        rescue_chunk_iterations: SQP iterations per rescue call (0: one call of the
            rescue solver's own limit, 30, so that the budget cannot stop it: the
            source scenarios' setting). Chunks of 5 bound the rescue by the budget,
            but changed the passing side of a crossing where both ships run the NMPC
            (tests/sim/test_collision_scenarios.py), so they are not the default yet.
    """

    warmup_iterations: Annotated[int, Field(ge=1, le=100)] = 10
    restart_iterations: Annotated[int, Field(ge=1, le=100)] = 10
    restart_gap: Annotated[float, Field(ge=0.0, allow_inf_nan=False)] = 0.5
    iterations_per_step: Annotated[int, Field(ge=1, le=50)] = 1
    max_iterations_per_step: Annotated[int, Field(ge=1, le=50)] = 4
    rescue_budget_ms: Annotated[float, Field(gt=0.0, le=10_000.0)] = 250.0
    step_budget_ms: Annotated[float, Field(gt=0.0, le=10_000.0)] | None = None
    rescue_max_iterations: Annotated[int, Field(ge=1, le=500)] = 30
    rescue_chunk_iterations: Annotated[int, Field(ge=0, le=30)] = 0
    max_shooting_gap: Annotated[float, Field(ge=0.0, allow_inf_nan=False)] = 0.0
    restart_on_plan: bool = True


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
        rescue_timeout: the rescue's time budget ran out with the domains still
            violated (the best plan it found was used when better than the real-time
            iteration's).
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
            violates a hard constraint or fails (see :meth:`_rescue`).
        safe_action: the last-resort action once the fallback plan is used up.
        measurement_limits: plausibility bounds of the measured state.

    Counters: ``failures`` (steps whose input did not come from this step's solve),
    ``last_resort_steps`` (steps with the safe action: failures with the fallback plan
    used up, and boxed-in steps), ``boxed_in_steps`` (steps with the safe action
    because no safe plan exists, see :attr:`SafeAction.boxed_in_steps`), ``rescues``,
    ``rescue_timeouts`` (rescues stopped by the time budget with the domains still
    violated), ``qp_failures`` (failed QP subproblems in all solver calls).
    """

    def __init__(self, description: OcpDescription, backend: SolverBackend,
                 reference: Reference, observer: DisturbanceObserver | None = None,
                 schedule: SolveSchedule | None = None, slack_tolerance: float = 1e-4,
                 planner: TargetPlanner | None = None,
                 rescue: SolverBackend | None = None,
                 safe_action: SafeAction | None = None,
                 measurement_limits: MeasurementLimits | None = None) -> None:
        self.description = description.validate()
        self.backend = backend
        self.reference = reference
        self.observer = observer
        self.schedule = schedule or SolveSchedule()
        self.slack_tolerance = slack_tolerance
        self.rescue = rescue
        self.rescues = 0
        self.rescue_timeouts = 0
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
        self.backend.reset()
        self._clear_run()
        self._safe.end()
        if self.delivered is not None:
            self.delivered = DeliveredForce(self.delivered.dynamics, self.description.limits)

    def _check_measurement(self, t: float, x: ArrayLike) -> FloatArray:
        """The measured state as a (6,) array, or MeasurementError saying what is wrong."""
        n = N_STATES  # what a ship measures (a lagged prediction adds the force)
        try:
            arr = np.array(x, dtype=float)
        except (TypeError, ValueError) as exc:
            raise MeasurementError(f"x: not a numeric array of shape ({n},): {exc}") from None
        if arr.shape != (n,):
            raise MeasurementError(f"x: expected shape ({n},), got {arr.shape}")
        if not np.isfinite(arr).all():
            raise MeasurementError(f"x: measurement contains NaN or Inf: {arr.tolist()}")
        if not math.isfinite(t):
            raise MeasurementError(f"t: must be finite, got {t!r}")
        lim = self.measurement_limits
        u, v, r = float(arr[_U]), float(arr[_V]), float(arr[_R])
        if abs(u) > lim.max_speed or abs(v) > lim.max_speed:
            name, value = ("u", u) if abs(u) > lim.max_speed else ("v", v)
            raise MeasurementError(f"x[{name}]: {value:.6g} m/s is beyond the plausible "
                                   f"speed {lim.max_speed:g} m/s")
        if abs(r) > lim.max_yaw_rate:
            raise MeasurementError(f"x[r]: {r:.6g} rad/s is beyond the plausible rate of turn "
                                   f"{lim.max_yaw_rate:g} rad/s")
        if self._last_measurement is not None:
            t_last, x_last = self._last_measurement
            if not t > t_last:
                raise MeasurementError(f"t: {t!r} s does not follow the previous step's "
                                       f"{t_last!r} s (time must increase)")
            jump = math.hypot(float(arr[_X]) - x_last[0], float(arr[_Y]) - x_last[1])
            allowed = lim.max_speed * (t - t_last) + lim.max_jump
            if jump > allowed:
                raise MeasurementError(
                    f"x: position moved {jump:.1f} m in {t - t_last:g} s (more than "
                    f"{allowed:.1f} m: max_speed * dt + max_jump)")
        return arr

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
        budget = self.schedule.step_budget_ms
        # the first step's warm-up (before the loop runs) is not held to the budget
        deadline = math.inf if budget is None or not self._started else start + budget * 1e-3
        qp_before, timeouts = self.qp_failures, self.rescue_timeouts
        targets = _checked_targets(targets)
        state = self._check_measurement(float(t), x)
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
            if time.perf_counter() >= deadline:  # the rescue below counts what is left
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
        if self.rescue is not None and self._needs_rescue(solution):
            solution, rescued = self._rescue(state, params, solution, self.rescue, deadline)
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
        return ControlStep(t=t, tau=tau, solution=solution, b_hat=b_hat, fallback=fallback,
                           step_time=time.perf_counter() - start, bound_violation=violation,
                           rescued=rescued, last_resort=last_resort, boxed_in=boxed_in,
                           qp_failures=self.qp_failures - qp_before,
                           rescue_timeout=self.rescue_timeouts > timeouts)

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

    def _rescue(self, state: FloatArray, params: FloatArray, solution: SolveResult,
                rescue: SolverBackend, deadline: float = math.inf) -> tuple[SolveResult, bool]:
        """Converge the step with the rescue solver, from the best plan at hand.

        Used when the real-time iteration ends with a plan that violates a domain or
        fails: close encounters are where one Gauss-Newton step per sample is least
        reliable. The rescue starts from the real-time iteration's plan, or from the
        last good plan shifted to this sample when that failed (starting from the
        shifted plan even when it had kept every domain let the domains overlap in a
        crossing where the target runs its own NMPC, so that the target was not where
        the plan had predicted it: tests/sim/test_collision_scenarios.py). It runs in
        chunks of its own iteration limit until it converges or its QP fails,
        ``rescue_max_iterations`` are spent or the chunk that crosses
        ``rescue_budget_ms`` ends (the worst case is the budget plus one chunk). The
        best of its plans (smallest domain violation; of those keeping the domains,
        the latest) is taken when it is
        finite and keeps the domains better than the real-time iteration's; the main
        solver then continues from it. ``deadline`` (``time.perf_counter`` s): the
        step's budget; spent already, the rescue does not start (a timeout).
        """
        if time.perf_counter() >= deadline:
            self.rescue_timeouts += 1
            solution.message = f"{solution.message}; step budget spent before the rescue"
            return solution, False
        previous = self._shifted_plan()
        if solution.success and solution.finite:
            X, U = solution.X, solution.U
        elif previous is not None:
            X, U = previous
        else:
            return solution, False
        try:
            rescue.warm_start(state, X, U)
        except Exception as exc:  # a broken rescue leaves the step to the fallback
            solution.message = f"{solution.message}; rescue warm start raised {exc}"
            return solution, False
        candidate = self._budgeted(rescue, state, params, deadline)
        usable = candidate.finite and self._bound_violation(candidate.u0) <= 1e-6
        better = (not solution.success or not solution.finite
                  or candidate.constraint_slack < solution.constraint_slack)
        if not (usable and better):
            return solution, False
        candidate.success = True
        candidate.message = f"rescued ({candidate.message})"
        candidate.solve_time += solution.solve_time
        try:
            self.backend.warm_start(state, candidate.X, candidate.U)
        except Exception:  # the main solver then starts cold at the next step
            self._reset_backend()
        self.rescues += 1
        return candidate, True

    def _shifted_plan(self) -> tuple[FloatArray, FloatArray] | None:
        """The last good plan moved on to this sample (full length), or None."""
        if self._plan is None:
            return None
        X, U = self._plan
        for _ in range(self._plan_age + 1):  # however old the plan is
            X, U = shifted(X, U)
        return X, U

    def _budgeted(self, rescue: SolverBackend, state: FloatArray,
                  params: FloatArray, deadline: float = math.inf) -> SolveResult:
        """The rescue's best plan within the time and iteration budget (and the
        step's ``deadline``, ``time.perf_counter`` s)."""
        schedule = self.schedule
        start = time.perf_counter()
        budget = min(schedule.rescue_budget_ms * 1e-3, deadline - start)
        best = chunk = self._call(rescue.solve_again, state, params)
        iterations, spent = max(1, chunk.iterations), chunk.solve_time
        while True:
            if chunk.success or not chunk.finite or chunk.qp_failures > 0:
                # converged, or broken (its QP failed even after the backend's retry):
                # more iterations from here will not help. A plan that keeps the
                # domains but has not converged goes on while the budget lasts (the
                # chunked rescue then ends where the unchunked one would)
                break
            if iterations >= schedule.rescue_max_iterations:
                break
            if time.perf_counter() - start >= budget:
                if best.constraint_slack > self.slack_tolerance:
                    self.rescue_timeouts += 1
                    best.message = f"{best.message}; rescue budget spent"
                break
            chunk = self._call(rescue.solve_again, state, params)
            iterations += max(1, chunk.iterations)
            spent += chunk.solve_time
            safe = chunk.constraint_slack <= self.slack_tolerance
            if chunk.finite and (not best.finite or safe
                                 or chunk.constraint_slack < best.constraint_slack):
                best = chunk  # the smallest violation; of safe plans, the latest
        best.iterations = iterations
        best.solve_time = spent
        return best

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


def _checked_targets(targets: object) -> list[TargetTrack]:
    """``targets`` as a list of :class:`TargetTrack`; :class:`MeasurementError` otherwise
    (e.g. bare ``[north, east, v_north, v_east, heading]`` rows)."""
    if type(targets) is tuple and not targets:  # the tracking step: no targets
        return []
    if isinstance(targets, TargetTrack) or not isinstance(targets, Sequence | np.ndarray):
        raise MeasurementError(f"targets: expected a sequence of TargetTrack, got "
                               f"{type(targets).__name__}")
    for i, target in enumerate(targets):
        if not isinstance(target, TargetTrack):
            raise MeasurementError(
                f"targets[{i}]: expected a TargetTrack (id, position, velocity, heading, "
                f"domain), got {type(target).__name__}; build one with "
                "TargetTrack.from_course_speed or TargetTrack.from_vessel_state")
    return list(targets)
