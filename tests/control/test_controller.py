from dataclasses import replace

import numpy as np
import pytest

from vesselmpc.control.backends import make_backend
from vesselmpc.control.controller import NMPCController
from vesselmpc.control.ocp import Horizon, OcpDescription
from vesselmpc.control.result import SolveResult
from vesselmpc.control.schedule import SolveSchedule
from vesselmpc.errors import MeasurementError
from vesselmpc.guidance import VirtualVessel
from vesselmpc.models import VesselModel, get_vessel
from vesselmpc.numeric import FastFunction

pytestmark = [pytest.mark.acados]

SPEC = get_vessel("abdelaal2018")
DESC = OcpDescription(vessel=SPEC, limits=SPEC.limits, horizon=Horizon(),
                      course_cost=False)


def reference() -> VirtualVessel:
    return VirtualVessel(SPEC, [0.0, 0.0, np.pi / 4, 5.0, 0.0, 0.0], [120e3, 0.0], duration=600)


class FlakyBackend:
    """Wraps a backend and makes chosen solves fail (NaN solution or error status)."""

    name = "flaky"

    def __init__(self, inner, fail_at: set[int], nan: bool) -> None:
        self.inner = inner
        self.description = inner.description
        self.fail_at = fail_at
        self.nan = nan
        self.calls = 0
        self.resets = 0

    def solve(self, x0, params) -> SolveResult:
        return self._maybe_fail(self.inner.solve(x0, params))

    def solve_again(self, x0, params) -> SolveResult:
        return self._maybe_fail(self.inner.solve_again(x0, params))

    def _maybe_fail(self, result: SolveResult) -> SolveResult:
        self.calls += 1
        if self.calls in self.fail_at:
            if self.nan:
                return replace(result, u0=np.full(2, np.nan), success=True)
            return replace(result, success=False, status=4, message="QP solver failed")
        return result

    def reset(self) -> None:
        self.resets += 1
        self.inner.reset()


@pytest.mark.parametrize("nan", [True, False])
def test_failed_solution_never_reaches_the_actuators(nan: bool) -> None:
    flaky = FlakyBackend(make_backend("acados", DESC), fail_at={15}, nan=nan)
    ctl = NMPCController(DESC, flaky, reference(), schedule=SolveSchedule(warmup_iterations=10))
    plant = FastFunction(VesselModel(SPEC).fine_grid_integrator(0.1, 50))
    x = np.array([-100.0, -100.0, 0.0, 5.0, 0.0, 0.0])
    taus, fallbacks = [], []
    plans = []
    for k in range(12):
        step = ctl.step(5.0 * k, x)
        taus.append(step.tau)
        fallbacks.append(step.fallback)
        plans.append(step.solution.U.copy())
        assert np.all(np.isfinite(step.tau))
        lower, upper = np.array(SPEC.limits.lower), np.array(SPEC.limits.upper)
        assert np.all(step.tau >= lower) and np.all(step.tau <= upper)
        x = plant(x, np.tile(step.tau[:, None], (1, 50)), np.zeros((10, 50)))[:, -1]
    # calls 1..10 are the warm-up of step 0; call 15 is step 5
    assert fallbacks == [k == 5 for k in range(12)]
    assert ctl.failures == 1
    assert flaky.resets == 1
    np.testing.assert_allclose(taus[5], plans[4][1])  # the previous plan, shifted by one
    assert not any(fallbacks[6:])  # recovers at the next step


def test_nan_measurement_is_rejected_with_a_clear_error() -> None:
    ctl = NMPCController(DESC, make_backend("acados", DESC), reference())
    with pytest.raises(MeasurementError, match="NaN"):
        ctl.step(0.0, [0.0, np.nan, 0, 5, 0, 0])
    with pytest.raises(MeasurementError, match=r"expected shape \(6,\), got \(3,\)"):
        ctl.step(0.0, [0.0, 0.0, 0.0])


def test_input_bounds_are_active_in_the_initial_transient_and_respected() -> None:
    ctl = NMPCController(DESC, make_backend("acados", DESC), reference())
    plant = FastFunction(VesselModel(SPEC).fine_grid_integrator(0.1, 50))
    x = np.array([-100.0, -100.0, 0.0, 5.0, 0.0, 0.0])
    taus = []
    for k in range(20):
        step = ctl.step(5.0 * k, x)
        assert step.bound_violation <= 1e-6
        taus.append(step.tau)
        x = plant(x, np.tile(step.tau[:, None], (1, 50)), np.zeros((10, 50)))[:, -1]
    taus = np.array(taus)
    lim = SPEC.limits
    assert np.isclose(taus[:, 0].max(), lim.tau_u_max, rtol=1e-6)  # full ahead to catch up
    assert np.isclose(np.abs(taus[:, 1]).max(), lim.tau_r_max, rtol=1e-6)  # hard turn


class CountingBackend:
    """Wraps a backend and counts the solver calls of each controller step."""

    name = "counting"

    def __init__(self, inner) -> None:
        self.inner = inner
        self.description = inner.description
        self.symbolic = inner.symbolic
        self.calls = 0

    def solve(self, x0, params) -> SolveResult:
        self.calls += 1
        return self.inner.solve(x0, params)

    def solve_again(self, x0, params) -> SolveResult:
        self.calls += 1
        return self.inner.solve_again(x0, params)

    def warm_start(self, x0, X, U) -> None:
        self.inner.warm_start(x0, X, U)

    def reset(self) -> None:
        self.inner.reset()


def _position_gap(solution: SolveResult) -> float:
    """Largest distance (m) between a plan's stage and its predecessor integrated under
    the plan's input (no disturbance: the controller here has no observer)."""
    h = DESC.horizon
    step = VesselModel(SPEC).rk4_step(h.sample_time, h.substeps)
    ahead = np.array([np.asarray(step(solution.X[k], solution.U[k], np.zeros(10))).ravel()
                      for k in range(h.steps)])
    return float(np.max(np.hypot(*(ahead[:, :2] - solution.X[1:, :2]).T)))


def _warm_up(ctl: NMPCController) -> np.ndarray:
    """Four 5 s steps of ``ctl`` on the plant from the reference's start; the state."""
    x = np.array([0.0, 0.0, np.pi / 4, 5.0, 0.0, 0.0])
    plant = FastFunction(VesselModel(SPEC).fine_grid_integrator(0.1, 50))
    for k in range(4):
        step = ctl.step(5.0 * k, x)
        x = plant(x, np.tile(step.tau[:, None], (1, 50)), np.zeros((10, 50)))[:, -1]
    return x


@pytest.mark.parametrize("gap", [0.0, 5.0])
def test_extra_iterations_while_the_plan_is_far_from_its_dynamics(gap: float) -> None:
    """A jump of the reference (a new plan of the planner): one real-time iteration
    leaves shooting gaps of tens of metres; with ``max_shooting_gap`` the controller
    iterates on (up to ``max_iterations_per_step``) until the plan is near its dynamics."""
    counting = CountingBackend(make_backend("acados", DESC))
    schedule = SolveSchedule(warmup_iterations=10, max_shooting_gap=gap)
    ctl = NMPCController(DESC, counting, reference(), schedule=schedule)
    x = _warm_up(ctl)
    # the reference turns 90 deg to port and moves 300 m to the side
    ctl.reference = VirtualVessel(SPEC, [x[0] + 200.0, x[1] - 200.0, -np.pi / 4, 5.0, 0.0, 0.0],
                                  [120e3, 0.0], duration=600)
    counting.calls = 0
    step = ctl.step(20.0, x)
    assert step.solution.success
    if gap == 0.0:
        assert counting.calls == 1
        assert _position_gap(step.solution) > 5.0  # what the extra iterations are for
    else:
        assert counting.calls > 1
        assert (_position_gap(step.solution) <= gap
                or counting.calls == schedule.max_iterations_per_step)


@pytest.mark.parametrize(("restart", "iterations", "gap"),
                         [(True, 1, 0.0), (True, 10, 0.0), (True, 10, 0.5), (False, 1, 0.5)])
def test_a_new_plan_restarts_the_iterate_from_the_reference(restart: bool, iterations: int,
                                                            gap: float) -> None:
    """The planner's new decision (``restart_from_reference``): the next step starts its
    iterate from the new reference and makes up to ``restart_iterations`` solver calls,
    stopping once the plan is within ``restart_gap`` of its own dynamics, so its plan
    follows the new reference, not the old plan; ``restart_on_plan = False`` keeps the
    one real-time iteration from the old plan."""
    counting = CountingBackend(make_backend("acados", DESC))
    schedule = SolveSchedule(warmup_iterations=10, restart_iterations=iterations,
                             restart_gap=gap, restart_on_plan=restart)
    ctl = NMPCController(DESC, counting, reference(), schedule=schedule)
    x = _warm_up(ctl)
    # a new plan: from where the ship is, 90 deg to port (the planner's reference
    # starts at the ship's position)
    ctl.reference = VirtualVessel(SPEC, [x[0], x[1], -np.pi / 4, 5.0, 0.0, 0.0],
                                  [120e3, 0.0], duration=600)
    ctl.restart_from_reference()
    counting.calls = 0
    step = ctl.step(20.0, x)
    assert step.solution.success
    if not restart:
        assert counting.calls == 1
    elif gap == 0.0:
        assert counting.calls == iterations
    else:  # a 90 deg turn: one call leaves a 29 m gap, so the restart goes on
        assert 1 < counting.calls <= iterations
    # measured: 0.0 m after ten calls, 29 m after one (linearised about the reference,
    # not yet on its dynamics), 61 m from the old plan
    left = _position_gap(step.solution)
    assert left < max(gap, 1.0) if iterations == 10 else left > 5.0
    # with the restart the plan ends on the new heading (-45 deg; measured -45 after one
    # call and after ten), without it 33 deg short of it (-12)
    error = abs(float(np.angle(np.exp(1j * (step.solution.X[-1, 2] + np.pi / 4)))))
    assert (error < np.radians(5.0)) == restart
    # the restart is for one step only
    counting.calls = 0
    ctl.step(25.0, x)
    assert counting.calls <= schedule.max_iterations_per_step
