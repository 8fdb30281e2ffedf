"""Fault injection into the NMPC (the campaign's: tests/campaign/test_fault_injection.py).

Whatever the backend does, a step returns a finite input within the bounds (or raises
MeasurementError for an unusable measurement), and every step not taken from its own
successful solve is counted.

Documented outcome (docs/user-guide.md, "When the solver fails"): a failed step applies
the previous plan one more sample on (``fallback``); once that plan is used up (N - 1
samples), the safe action (``last_resort``); with a rescue solver, a failed real-time
iteration is re-solved from the shifted plan (``rescued``, not a fallback).
"""

from __future__ import annotations

from dataclasses import replace
from typing import Any

import numpy as np
import pytest

from vesselmpc.control.backends import make_backend, rescue_options
from vesselmpc.control.controller import NMPCController
from vesselmpc.control.ocp import Horizon, OcpDescription
from vesselmpc.control.result import ControlStep, SolveResult
from vesselmpc.control.safety import SafeAction
from vesselmpc.errors import MeasurementError
from vesselmpc.guidance import VirtualVessel
from vesselmpc.models import VesselModel, get_vessel
from vesselmpc.numeric import FastFunction

pytestmark = [pytest.mark.acados]

SPEC = get_vessel("abdelaal2018")
N = 30
DESC = OcpDescription(vessel=SPEC, limits=SPEC.limits,
                      horizon=Horizon(steps=N, sample_time=5.0, substeps=4),
                      course_cost=False)
LOWER, UPPER = np.array(SPEC.limits.lower), np.array(SPEC.limits.upper)
X0 = np.array([0.0, 0.0, np.pi / 4, 5.0, 0.0, 0.0])


def reference() -> VirtualVessel:
    return VirtualVessel(SPEC, list(X0), [120e3, 0.0], duration=2000)


class Faulty:
    """Wraps a backend; during steps in ``bad_steps`` every call misbehaves as ``fault``."""

    name = "faulty"

    def __init__(self, inner: Any, fault: str, bad_steps: set[int]) -> None:
        self.inner = inner
        self.description = inner.description
        self.fault = fault
        self.bad_steps = bad_steps
        self.step = -1  # set by the test loop

    def _apply(self, result: SolveResult) -> Any:
        if self.step not in self.bad_steps:
            return result
        if self.fault == "raise":
            raise RuntimeError("HPIPM exploded")
        if self.fault == "nan":
            return replace(result, u0=np.full(2, np.nan), success=True)
        if self.fault == "shape":
            return replace(result, U=result.U[:-1], success=True)
        if self.fault == "not_a_result":
            return None
        if self.fault == "unsafe":  # converged, but the plan violates a hard row
            return replace(result, constraint_slack=5.0)
        return replace(result, success=False, status=4, message="QP solver failed",
                       qp_failures=result.qp_failures + 1)

    def solve(self, x0: Any, params: Any) -> Any:
        return self._apply(self.inner.solve(x0, params))

    def solve_again(self, x0: Any, params: Any) -> Any:
        return self._apply(self.inner.solve_again(x0, params))

    def warm_start(self, x0: Any, X: Any, U: Any) -> None:
        if self.step in self.bad_steps and self.fault == "raise":
            raise RuntimeError("warm start exploded")
        self.inner.warm_start(x0, X, U)

    def reset(self) -> None:
        self.inner.reset()


def run(ctl: NMPCController, steps: int, faulty: list[Faulty]) -> list[ControlStep]:
    plant = FastFunction(VesselModel(SPEC).fine_grid_integrator(0.1, 50))
    x = X0.copy()
    out = []
    for k in range(steps):
        for f in faulty:
            f.step = k
        step = ctl.step(5.0 * k, x)
        assert step.tau.shape == (2,)
        assert np.all(np.isfinite(step.tau)), (k, step.tau)
        assert np.all(step.tau >= LOWER) and np.all(step.tau <= UPPER), (k, step.tau)
        out.append(step)
        x = plant(x, np.tile(step.tau[:, None], (1, 50)), np.zeros((10, 50)))[:, -1]
    return out


FIRST_BAD = 3


@pytest.mark.parametrize("fault", ["fail", "raise", "nan", "shape", "not_a_result"])
@pytest.mark.parametrize("n_bad", [1, 2, 5, 50])
def test_consecutive_faults_without_rescue(fault: str, n_bad: int) -> None:
    bad = set(range(FIRST_BAD, FIRST_BAD + n_bad))
    backend = Faulty(make_backend("acados", DESC), fault, bad)
    ctl = NMPCController(DESC, backend, reference())
    steps = run(ctl, FIRST_BAD + n_bad + 3, [backend])
    fallback = [s.fallback for s in steps]
    assert fallback == [k in bad for k in range(len(steps))]
    assert ctl.failures == n_bad
    # the previous plan lasts N - 1 samples, then the safe action
    expected_last_resort = max(0, n_bad - (N - 1))
    assert sum(s.last_resort for s in steps) == expected_last_resort == ctl.last_resort_steps
    last_plan = steps[FIRST_BAD - 1].solution.U
    for j in range(1, min(n_bad, N - 1) + 1):  # the plan, one sample on per failure
        np.testing.assert_allclose(steps[FIRST_BAD - 1 + j].tau, last_plan[j])
    assert not any(fallback[FIRST_BAD + n_bad:])  # the solver is trusted again at once
    if fault == "raise":
        assert "backend raised RuntimeError: HPIPM exploded" in steps[FIRST_BAD].solution.message
    if fault == "shape":
        assert steps[FIRST_BAD].solution.message == (
            f"solver output U: expected shape ({N}, 2), got ({N - 1}, 2)")


@pytest.mark.parametrize("n_bad", [1, 2, 5, 50])
def test_consecutive_failures_with_the_rescue_solver(n_bad: int) -> None:
    bad = set(range(FIRST_BAD, FIRST_BAD + n_bad))
    backend = Faulty(make_backend("acados", DESC), "fail", bad)
    options = rescue_options("acados")
    assert options is not None
    rescue = make_backend("acados", DESC, **options)
    ctl = NMPCController(DESC, backend, reference(), rescue=rescue)
    steps = run(ctl, FIRST_BAD + n_bad + 3, [backend])
    # each failed real-time iteration is re-solved by the converging SQP from the plan
    assert [s.rescued for s in steps] == [k in bad for k in range(len(steps))]
    assert ctl.failures == 0 and ctl.rescues == n_bad
    assert not any(s.fallback for s in steps)


@pytest.mark.parametrize("n_bad", [2, 50])
def test_faulty_rescue_solver_falls_back_like_no_rescue(n_bad: int) -> None:
    bad = set(range(FIRST_BAD, FIRST_BAD + n_bad))
    backend = Faulty(make_backend("acados", DESC), "fail", bad)
    rescue = Faulty(make_backend("acados", DESC, **(rescue_options("acados") or {})),
                    "raise", bad)
    ctl = NMPCController(DESC, backend, reference(), rescue=rescue)
    steps = run(ctl, FIRST_BAD + n_bad + 2, [backend, rescue])
    assert sum(s.fallback for s in steps) == n_bad
    assert ctl.failures == n_bad and ctl.rescues == 0
    assert ctl.last_resort_steps == max(0, n_bad - (N - 1))


@pytest.mark.parametrize("mode", ["hold_course", "stop"])
def test_safe_action_holds_heading_and_sheds_speed(mode: str) -> None:
    backend = Faulty(make_backend("acados", DESC), "fail", set(range(2, 200)))
    ctl = NMPCController(DESC, backend, reference(), safe_action=SafeAction(mode=mode))
    plant = FastFunction(VesselModel(SPEC).fine_grid_integrator(0.1, 50))
    x = X0.copy()
    heading0 = speed0 = None
    for k in range(2 + (N - 1) + 60):  # 300 s of safe action
        backend.step = k
        step = ctl.step(5.0 * k, x)
        if step.last_resort and heading0 is None:
            heading0, speed0 = x[2], x[3]
        x = plant(x, np.tile(step.tau[:, None], (1, 50)), np.zeros((10, 50)))[:, -1]
    assert heading0 is not None and speed0 is not None
    assert ctl.last_resort_steps == 60
    assert abs(np.angle(np.exp(1j * (x[2] - heading0)))) < np.radians(3)
    target = 0.0 if mode == "stop" else 0.5 * speed0
    assert abs(x[3] - target) < 0.1 * speed0, (x[3], target)


@pytest.mark.parametrize("limit", [0, 3])
def test_boxed_in_stops_along_the_heading_and_recovers(limit: int) -> None:
    # 60 steps whose plans all violate a hard row (no safe plan exists), then good ones
    bad = set(range(2, 62))
    backend = Faulty(make_backend("acados", DESC), "unsafe", bad)
    ctl = NMPCController(DESC, backend, reference(),
                         safe_action=SafeAction(mode="stop", boxed_in_steps=limit))
    plant = FastFunction(VesselModel(SPEC).fine_grid_integrator(0.1, 50))
    x = X0.copy()
    steps, states = [], []
    for k in range(66):
        backend.step = k
        states.append(x.copy())
        step = ctl.step(5.0 * k, x)
        steps.append(step)
        x = plant(x, np.tile(step.tau[:, None], (1, 50)), np.zeros((10, 50)))[:, -1]
    boxed = [s.boxed_in for s in steps]
    assert not any(s.fallback for s in steps)  # the solves themselves are fine
    if limit == 0:  # off: the violating plans are applied (and reported as slack)
        assert not any(boxed) and ctl.boxed_in_steps == 0
        return
    # from the third violating plan on: the safe action, counted, never a silent plan
    expected = [k in bad and k - 2 >= limit - 1 for k in range(len(steps))]
    assert boxed == expected
    assert ctl.boxed_in_steps == sum(expected) == ctl.last_resort_steps
    assert all(s.last_resort for s, b in zip(steps, boxed, strict=True) if b)
    first = boxed.index(True)
    heading0, speed0 = states[first][2], states[first][3]
    stopped = states[61]  # 58 boxed-in steps (290 s) later
    assert abs(np.angle(np.exp(1j * (stopped[2] - heading0)))) < np.radians(3)
    assert stopped[3] < 0.1 * speed0
    assert not any(boxed[62:])  # a safe plan again: the NMPC is trusted at once


def test_controller_recovers_from_a_broken_backend_every_other_step() -> None:
    backend = Faulty(make_backend("acados", DESC), "raise", set(range(3, 40, 2)))
    ctl = NMPCController(DESC, backend, reference())
    steps = run(ctl, 40, [backend])
    assert ctl.failures == len(range(3, 40, 2))
    assert sum(s.fallback for s in steps) == ctl.failures


class TestMeasurementPlausibility:
    def ctl(self) -> NMPCController:
        return NMPCController(DESC, make_backend("acados", DESC), reference())

    @pytest.mark.parametrize("x", [np.zeros((2, 3)), np.zeros((6, 1)), np.zeros(7), "abc"])
    def test_shape_must_be_exactly_six(self, x: Any) -> None:
        with pytest.raises(MeasurementError, match=r"x: "):
            self.ctl().step(0.0, x)

    def test_implausible_speed_and_rate(self) -> None:
        ctl = self.ctl()
        with pytest.raises(MeasurementError, match=r"x\[u\]: 1e\+06 m/s is beyond"):
            ctl.step(0.0, [0, 0, 0, 1e6, 0, 0])
        with pytest.raises(MeasurementError, match=r"x\[r\]: 3 rad/s"):
            ctl.step(0.0, [0, 0, 0, 5, 0, 3.0])

    def test_time_must_increase(self) -> None:
        ctl = self.ctl()
        ctl.step(5.0, X0)
        for t in (5.0, 4.0):
            with pytest.raises(MeasurementError, match="time must increase"):
                ctl.step(t, X0)

    def test_position_jump(self) -> None:
        ctl = self.ctl()
        ctl.step(0.0, X0)
        with pytest.raises(MeasurementError, match=r"moved 1000\.0 m in 5 s"):
            ctl.step(5.0, X0 + np.array([1000.0, 0, 0, 0, 0, 0]))
        ctl.step(5.0, X0 + np.array([25.0, 0, 0, 0, 0, 0]))  # a plausible 5 m/s is fine


@pytest.mark.slow
@pytest.mark.parametrize("rescue", ["true", "false"])
def test_two_failed_solves_with_collision_avoidance(rescue: str) -> None:
    """Was ``IndexError: index 39 is out of bounds for axis 0 with size 39`` (with the base
    class: ``DimensionError: U: expected shape (40, 2), got (39, 2)``): the rescue
    warm-started from the plan the previous fallback had shortened. Main solver and
    rescue fail in steps 30 and 31 of ``headon_circle``."""
    from vesselmpc.control.backends import register_backend
    from vesselmpc.evaluation.summary import run_summary
    from vesselmpc.paths import resolve_scenario
    from vesselmpc.scenario.loader import load_scenario
    from vesselmpc.sim.runner import run_scenario

    bad = {30, 31}
    made: list[Faulty] = []

    def factory(description: OcpDescription, **options: Any) -> Any:
        inner = make_backend("acados", description, **options)
        wrapper = Faulty(inner, "nan" if options else "fail", bad)  # options: the rescue
        made.append(wrapper)
        return wrapper

    register_backend("faulty_main", factory, rescue_options=rescue_options("acados"))
    scenario = load_scenario(resolve_scenario("headon_circle"), [
        "scenario.duration=250", f"controller.rescue={rescue}"])
    original = Faulty.solve
    calls = {"main": -1}

    def solve(self: Faulty, x0: Any, params: Any) -> Any:
        if self is made[-1]:  # the main solver is made last: one solve() per step
            calls["main"] += 1
            for wrapper in made:
                wrapper.step = calls["main"]
        return original(self, x0, params)

    mp = pytest.MonkeyPatch()
    mp.setattr(Faulty, "solve", solve)
    try:
        record = run_scenario(scenario, backend="faulty_main")
    finally:
        mp.undo()
    s = run_summary(record)
    assert len(made) == (2 if rescue == "true" else 1)
    assert np.all(np.isfinite(record.tau))
    assert record.fallback[[30, 31]].all() and s["fallback_steps"] == 2
    assert s["rescued_steps"] == 0 and s["last_resort_steps"] == 0
    assert s["domain_violations"] == 0


class SlowUnsafe(Faulty):
    """A rescue whose every chunk takes ``delay`` s and ends with the domains still
    violated (slack 1.0, 0.9, ... m): only the budget stops it."""

    def __init__(self, inner: Any, delay: float) -> None:
        super().__init__(inner, "none", set())
        self.delay = delay
        self.calls = 0

    def solve_again(self, x0: Any, params: Any) -> Any:
        import time

        if self.delay > 0.0:
            time.sleep(self.delay)
        result = self.inner.solve_again(x0, params)
        self.calls += 1
        return replace(result, success=False, status=2, message="maximum iterations",
                       constraint_slack=max(0.1, 1.1 - 0.1 * self.calls))


def one_iteration_rescue(delay: float = 0.0) -> SlowUnsafe:
    """A :class:`SlowUnsafe` rescue of one SQP iteration per call."""
    options = {**(rescue_options("acados") or {}), "chunk_iterations": 1}
    return SlowUnsafe(make_backend("acados", DESC, **options), delay=delay)


def test_rescue_stops_at_its_iteration_budget_with_the_best_plan_counted() -> None:
    """The rescue's budget is SQP iterations: one-iteration chunks against a budget of
    three make exactly three calls; the best plan (the last: the slack falls with every
    chunk) is used and the rescue, still violating a domain, is counted."""
    from vesselmpc.control.schedule import SolveSchedule

    backend = Faulty(make_backend("acados", DESC), "fail", {FIRST_BAD})
    rescue = one_iteration_rescue()
    schedule = SolveSchedule(rescue_max_iterations=3)
    ctl = NMPCController(DESC, backend, reference(), rescue=rescue, schedule=schedule)
    steps = run(ctl, FIRST_BAD + 1, [backend, rescue])
    step = steps[FIRST_BAD]
    assert rescue.calls == 3
    assert ctl.rescue_timeouts == 1 and step.rescued and step.rescue_timeout
    assert "rescue budget spent" in step.solution.message
    assert step.solution.constraint_slack == pytest.approx(1.1 - 0.1 * 3)


def test_a_slow_rescue_gets_its_whole_budget() -> None:
    """However long its calls take (a loaded machine), a simulated rescue makes every
    iteration of its budget: 0.1 s chunks run on past the former 250 ms wall budget,
    and the step's plan is the same as with instant chunks."""
    from vesselmpc.control.schedule import SolveSchedule

    plans = []
    for delay in (0.0, 0.1):
        backend = Faulty(make_backend("acados", DESC), "fail", {FIRST_BAD})
        rescue = one_iteration_rescue(delay)
        ctl = NMPCController(DESC, backend, reference(), rescue=rescue,
                             schedule=SolveSchedule(rescue_max_iterations=4))
        step = run(ctl, FIRST_BAD + 1, [backend, rescue])[FIRST_BAD]
        assert rescue.calls == 4 and step.rescued
        plans.append(step.solution.U)
    np.testing.assert_array_equal(plans[0], plans[1])


def test_the_removed_rescue_budget_ms_names_its_replacement() -> None:
    from pydantic import ValidationError

    from vesselmpc.control.schedule import SolveSchedule

    with pytest.raises(ValidationError, match="rescue_max_iterations"):
        SolveSchedule.model_validate({"rescue_budget_ms": 250.0})


def test_rescue_backend_makes_at_most_a_chunk_of_iterations_per_call() -> None:
    options = {**(rescue_options("acados") or {}), "chunk_iterations": 5}
    rescue = make_backend("acados", DESC, **options)
    far = X0.copy()
    far[2] += 1.5  # heading 86 degrees off: the SQP needs many iterations
    params = NMPCController(DESC, make_backend("acados", DESC), reference()).stage_parameters(
        0.0, X0, np.zeros(3))
    rescue.warm_start(far, *rescue.initial_guess(far, shift=False))
    first = rescue.solve_again(far, params)
    assert first.iterations <= options["chunk_iterations"]
    second = rescue.solve_again(far, params)  # continues from the first call's iterate
    assert second.iterations <= options["chunk_iterations"]


@pytest.mark.parametrize("targets", [
    [np.array([1000.0, 0.0, -5.0, 0.0, np.pi])],   # a bare 5-vector row
    [[1000.0, 0.0, -5.0, 0.0, np.pi]],             # a Python list row
    "T1",
])
def test_targets_that_are_not_tracks_are_a_measurement_error(targets: Any) -> None:
    ctl = NMPCController(DESC, make_backend("acados", DESC), reference())
    with pytest.raises(MeasurementError, match="TargetTrack"):
        ctl.step(0.0, X0, targets)


def test_every_failed_qp_is_counted_in_its_step() -> None:
    """Each failed QP of a step is counted (ControlStep.qp_failures, the controller's
    total), whether or not the step recovered: here the real-time iteration fails and
    the rescue (which does not fail) makes the plan."""
    backend = Faulty(make_backend("acados", DESC), "fail", {FIRST_BAD, FIRST_BAD + 2})
    rescue = make_backend("acados", DESC, **(rescue_options("acados") or {}))
    ctl = NMPCController(DESC, backend, reference(), rescue=rescue)
    steps = run(ctl, FIRST_BAD + 4, [backend])
    counts = [s.qp_failures for s in steps]
    assert counts[FIRST_BAD] >= 1 and counts[FIRST_BAD + 2] >= 1
    assert sum(counts) == counts[FIRST_BAD] + counts[FIRST_BAD + 2] == ctl.qp_failures
    assert steps[FIRST_BAD].rescued and not steps[FIRST_BAD].fallback


class SlowFaulty(Faulty):
    """:class:`Faulty` whose every call also takes ``delay`` s, counted."""

    def __init__(self, inner: Any, fault: str, bad_steps: set[int], delay: float) -> None:
        super().__init__(inner, fault, bad_steps)
        self.delay = delay
        self.calls = 0

    def _apply(self, result: SolveResult) -> Any:
        import time

        if self.step in self.bad_steps:
            time.sleep(self.delay)
            self.calls += 1
        return super()._apply(result)


def test_step_budget_cuts_work_only_with_a_real_clock() -> None:
    """``step_budget_ms`` is a live deadline. With a real clock
    (``wall_clock_deadlines=True``) a step whose plan keeps violating a domain stops
    iterating once the budget is spent and skips the rescue: the best plan at hand is
    used and the step counted (a rescue timeout). In simulation (the default) the same
    step makes every extra iteration and runs the rescue, and is counted as over the
    budget."""
    from vesselmpc.control.schedule import SolveSchedule

    counts = {}
    for live in (False, True):
        backend = SlowFaulty(make_backend("acados", DESC), "unsafe", {FIRST_BAD}, delay=0.005)
        rescue = SlowUnsafe(make_backend("acados", DESC, **(rescue_options("acados") or {})),
                            delay=0.005)
        schedule = SolveSchedule(step_budget_ms=12.0, max_iterations_per_step=10,
                                 rescue_max_iterations=20)
        ctl = NMPCController(DESC, backend, reference(), rescue=rescue, schedule=schedule,
                             wall_clock_deadlines=live)
        step = run(ctl, FIRST_BAD + 1, [backend, rescue])[FIRST_BAD]
        counts[live] = (backend.calls, rescue.calls, ctl, step)
    calls, rescue_calls, ctl, step = counts[False]
    assert calls == 10 and rescue_calls >= 1 and step.rescued
    # ten 5 ms calls cannot fit in 12 ms: counted, not acted on
    assert step.over_budget and ctl.budget_overruns >= 1
    calls, rescue_calls, ctl, step = counts[True]
    # 5 ms calls against 12 ms: fewer than the ten calls, then no rescue at all
    assert 1 <= calls < 10 and rescue_calls == 0
    assert ctl.rescue_timeouts == 1 and step.rescue_timeout and not step.rescued
    assert "step budget spent" in step.solution.message
    assert step.solution.constraint_slack == 5.0  # the plan at hand, flagged
    assert not step.fallback and np.all(np.isfinite(step.tau))
