"""ControlledTarget: a target ship driven by its own NMPC.

The unit tests drive it with a kinematic stand-in for the plant and a scripted
controller (what ControlledTarget itself does: act on the state at t, sail the input,
log the fine-grid track, interpolate it); one test builds the real thing from a
scenario (acados NMPC on the simulated plant).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from types import SimpleNamespace
from typing import Any

import numpy as np
import pytest

from vesselmpc.colav.domains import Domain
from vesselmpc.colav.track import TargetTrack
from vesselmpc.conventions import FloatArray, wrap_angle
from vesselmpc.sim.controlled_target import ControlledTarget, state_row
from vesselmpc.sim.plant import Segment


class KinematicShip:
    """Stand-in for :class:`~vesselmpc.sim.plant.Simulator`: constant surge ``u``,
    sway ``v`` and yaw rate ``r`` from the state, heading wrapped to (-pi, pi] like a
    measured heading, fine grid ``dt``; records the commands it is given."""

    def __init__(self, x0: list[float], dt: float = 0.5) -> None:
        self.state = np.array(x0, dtype=float)
        self.t = 0.0
        self.dt = dt
        self.commands: list[tuple[FloatArray, float]] = []

    def advance(self, command: Any, duration: float) -> Segment:
        self.commands.append((np.asarray(command, dtype=float), duration))
        n = round(duration / self.dt)
        times = self.t + self.dt * np.arange(n + 1)
        rows = [self.state.copy()]
        for _ in range(n):
            x = rows[-1].copy()
            psi, u, v, r = x[2], x[3], x[4], x[5]
            x[0] += self.dt * (u * math.cos(psi) - v * math.sin(psi))
            x[1] += self.dt * (u * math.sin(psi) + v * math.cos(psi))
            x[2] = float(wrap_angle(psi + self.dt * r))
            rows.append(x)
        xs = np.array(rows)
        self.state, self.t = xs[-1].copy(), float(times[-1])
        tau = np.tile(np.asarray(command, dtype=float), (n + 1, 1))
        return Segment(t=times, x=xs, tau=tau, w=np.zeros((n + 1, 10)))


@dataclass
class StepResult:
    tau: FloatArray


@dataclass
class ScriptedController:
    """Stand-in for the NMPC: records what it was given, answers a fixed input;
    ``planner`` not None stands for a target that avoids the own ship."""

    tau: FloatArray = field(default_factory=lambda: np.array([1.0e5, 2.0e4]))
    planner: object | None = None
    seen: list[tuple[float, FloatArray, tuple[TargetTrack, ...]]] = field(default_factory=list)

    description: Any = field(default_factory=lambda: SimpleNamespace(
        horizon=SimpleNamespace(sample_time=5.0)))

    def step(self, t: float, x: FloatArray, targets: Any = ()) -> StepResult:
        self.seen.append((t, x.copy(), tuple(targets)))
        return StepResult(self.tau.copy())


def own_ship(north: float = 1000.0) -> TargetTrack:
    return TargetTrack("own ship", [north, 0.0], [-5.0, 0.0], math.pi,
                       domain=Domain.circle(40.0))


def target(ship: KinematicShip, controller: ScriptedController) -> ControlledTarget:
    # stand-ins for the NMPC and the simulator (duck-typed)
    return ControlledTarget("T1", 32.0, 9.0, Domain.circle(40.0), controller, ship)


def test_state_row_is_position_ned_velocity_and_heading() -> None:
    # heading east, 5 m/s surge, 1 m/s sway to starboard (south): v_north -1, v_east 5
    row = state_row(np.array([10.0, 20.0, math.pi / 2, 5.0, 1.0, 0.01]))
    np.testing.assert_allclose(row, [10.0, 20.0, -1.0, 5.0, math.pi / 2], atol=1e-12)


def test_before_any_step_the_track_is_the_initial_state() -> None:
    ship = KinematicShip([100.0, -50.0, 0.3, 4.0, 0.0, 0.0])
    tgt = target(ship, ScriptedController())
    rows = tgt.kinematics([0.0, 10.0])
    np.testing.assert_allclose(rows, np.tile(state_row(ship.state), (2, 1)))


def test_controller_acts_on_the_state_at_t_and_its_input_is_sailed() -> None:
    ship = KinematicShip([0.0, 0.0, 0.0, 5.0, 0.0, 0.0])
    ctl = ScriptedController()
    tgt = target(ship, ctl)
    starts = []
    for k in range(3):
        starts.append(ship.state.copy())
        tgt.step(5.0 * k, own_ship(), 5.0)
    assert [t for t, _, _ in ctl.seen] == [0.0, 5.0, 10.0]
    assert all(seen == () for _, _, seen in ctl.seen)  # no planner: the own ship is not handed on
    for (_, x, _), start in zip(ctl.seen, starts, strict=True):
        np.testing.assert_array_equal(x, start)
    assert len(ship.commands) == 3
    for command, duration in ship.commands:
        np.testing.assert_array_equal(command, ctl.tau)
        assert duration == 5.0


def test_the_fine_track_is_logged_and_interpolated() -> None:
    ship = KinematicShip([0.0, 0.0, math.pi / 4, 5.0, 0.0, 0.0], dt=0.5)
    tgt = target(ship, ScriptedController())
    for k in range(2):
        tgt.step(5.0 * k, own_ship(), 5.0)
    grid = np.arange(0.0, 10.0 + 1e-9, 0.5)
    rows = tgt.kinematics(grid)
    speed = 5.0 / math.sqrt(2.0)
    np.testing.assert_allclose(rows[:, 0], speed * grid, atol=1e-9)  # north
    np.testing.assert_allclose(rows[:, 1], speed * grid, atol=1e-9)  # east
    np.testing.assert_allclose(rows[:, 2:4], speed, atol=1e-12)  # NED velocity
    np.testing.assert_allclose(tgt.kinematics(10.0)[0], state_row(ship.state), atol=1e-12)
    mid = tgt.kinematics(2.25)[0]  # between two fine samples: linear
    np.testing.assert_allclose(mid[:2], speed * 2.25, atol=1e-9)


def test_heading_is_interpolated_across_the_wrap() -> None:
    # heading just below +180 deg, turning to starboard: it wraps to -180 deg; halfway
    # between the samples either side the heading is still about 180 deg (not 0)
    ship = KinematicShip([0.0, 0.0, math.pi - 0.05, 5.0, 0.0, 0.02], dt=0.5)
    tgt = target(ship, ScriptedController())
    tgt.step(0.0, own_ship(), 5.0)
    times = np.arange(0.0, 5.0, 0.125)
    heading = tgt.kinematics(times)[:, 4]
    expected = math.pi - 0.05 + 0.02 * times
    np.testing.assert_allclose(wrap_angle(heading - expected), 0.0, atol=1e-9)


def test_avoidance_sees_the_own_ship_in_the_same_step() -> None:
    ship = KinematicShip([0.0, 0.0, 0.0, 5.0, 0.0, 0.0])
    ctl = ScriptedController(planner=object())
    tgt = target(ship, ctl)
    first, second = own_ship(1000.0), own_ship(975.0)
    tgt.step(0.0, first, 5.0)
    tgt.step(5.0, second, 5.0)
    assert [t for t, _, _ in ctl.seen] == [0.0, 5.0]
    assert [seen for _, _, seen in ctl.seen] == [(first,), (second,)]
    assert tgt.track(5.0).domain == Domain.circle(40.0)


@pytest.mark.acados
def test_built_target_tracks_its_course_with_its_own_nmpc() -> None:
    from vesselmpc.paths import resolve_scenario
    from vesselmpc.scenario.loader import load_scenario
    from vesselmpc.sim.build import build_targets

    scenario = load_scenario(resolve_scenario("crossing_circle"),
                             ["targets.0.controller=nmpc", "targets.0.avoid=false"])
    cfg = scenario.targets[0]
    (tgt,) = build_targets(scenario, "acados")
    assert isinstance(tgt, ControlledTarget) and tgt.controller.planner is None
    assert tgt.id == cfg.id
    ts = scenario.controller.horizon.sample_time
    far_away = TargetTrack("own ship", [-1e5, -1e5], [0.0, 0.0], 0.0)
    for k in range(12):
        tgt.step(k * ts, far_away, ts)
    assert cfg.course_deg is not None and cfg.north is not None and cfg.east is not None
    course = math.radians(cfg.course_deg)
    end = tgt.kinematics(12 * ts)[0]
    # on its course line, at its speed, heading along it
    along = (end[0] - cfg.north) * math.cos(course) + (end[1] - cfg.east) * math.sin(course)
    across = -(end[0] - cfg.north) * math.sin(course) + (end[1] - cfg.east) * math.cos(course)
    assert abs(across) < 2.0
    assert along == pytest.approx(cfg.speed * 12 * ts, rel=0.02)
    assert abs(float(wrap_angle(end[4] - course))) < math.radians(1.0)
    assert math.hypot(end[2], end[3]) == pytest.approx(cfg.speed, rel=0.02)


def test_stepped_finer_than_its_sample_time_it_acts_once_a_sample_and_holds_its_input(
        ) -> None:
    ship = KinematicShip([0.0, 0.0, 0.0, 5.0, 0.0, 0.0], dt=0.5)
    ctl = ScriptedController()
    tgt = target(ship, ctl)
    for k in range(20):  # the plant's fine grid, as vesselmpc sil advances the world
        tgt.step(0.5 * k, own_ship(), 0.5)
    assert [t for t, _, _ in ctl.seen] == [0.0, 5.0]  # on its own 5 s grid
    assert len(ship.commands) == 20
    assert all(np.array_equal(c, ctl.tau) for c, _ in ship.commands)
