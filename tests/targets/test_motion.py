"""Scripted targets report what AIS/radar would: a TargetTrack with their domain."""

from __future__ import annotations

import math

import numpy as np
import pytest

from vesselmpc.colav.domains import Domain
from vesselmpc.models import get_vessel
from vesselmpc.targets.motion import KinematicsColumn, Manoeuvre, TargetShip, target_from_course


def test_constant_velocity_target_reports_its_track_and_domain() -> None:
    ship = target_from_course("T1", get_vessel("abdelaal2018"), 1000.0, 0.0, math.pi, 4.0,
                              domain=Domain.circle(40.0))
    rows = ship.kinematics([0.0, 10.0])
    np.testing.assert_allclose(rows[:, KinematicsColumn.NORTH], [1000.0, 960.0])
    np.testing.assert_allclose(rows[:, KinematicsColumn.V_NORTH], -4.0)
    track = ship.track(10.0)
    np.testing.assert_allclose(track.position, [960.0, 0.0], atol=1e-9)
    assert track.heading == pytest.approx(math.pi)
    assert track.domain == Domain.circle(40.0)
    assert (track.length, track.beam) == (32.0, 9.0)


def test_a_turning_target_follows_the_arc_then_a_straight_line() -> None:
    rate = math.radians(1.0)
    ship = TargetShip("T", 32.0, 9.0, None, (0.0, 0.0), (5.0, 0.0),
                      manoeuvres=(Manoeuvre(100.0, math.radians(90.0), 1.0, rate),))
    radius = 5.0 / rate  # a quarter circle of V / r, starting at t = 100 s
    rows = ship.kinematics([50.0, 100.0, 190.0, 290.0])
    col = KinematicsColumn
    np.testing.assert_allclose(rows[0, [col.NORTH, col.EAST]], [250.0, 0.0], atol=1e-9)
    np.testing.assert_allclose(rows[2, [col.NORTH, col.EAST]], [500.0 + radius, radius],
                               atol=1e-3)
    np.testing.assert_allclose(rows[3, [col.NORTH, col.EAST]], [500.0 + radius, radius + 500.0],
                               atol=1e-3)
    np.testing.assert_allclose(rows[2:, col.HEADING], math.pi / 2)
    np.testing.assert_allclose(rows[2:, [col.V_NORTH, col.V_EAST]], [[0.0, 5.0]] * 2, atol=1e-9)


def test_speed_change_and_turn_are_continuous_and_integrate_the_velocity() -> None:
    ship = TargetShip("T", 32.0, 9.0, None, (100.0, -50.0), (0.0, 6.0),
                      manoeuvres=(Manoeuvre(40.0, math.radians(-30.0), 0.5,
                                            math.radians(0.5), 30.0),
                                  Manoeuvre(150.0, math.radians(20.0), 1.5,
                                            math.radians(2.0), 20.0)))
    t = np.arange(0.0, 400.0, 0.1)
    rows = ship.kinematics(t)
    col = KinematicsColumn
    pos = rows[:, [col.NORTH, col.EAST]]
    vel = rows[:, [col.V_NORTH, col.V_EAST]]
    # position is the integral of the velocity (no jumps at the manoeuvres)
    steps = np.diff(pos, axis=0)
    np.testing.assert_allclose(steps, 0.05 * (vel[1:] + vel[:-1]), atol=2e-3)
    speed = np.hypot(*vel.T)
    assert speed[0] == pytest.approx(6.0) and speed[-1] == pytest.approx(6.0 * 0.5 * 1.5)
    assert math.degrees(rows[-1, col.HEADING]) == pytest.approx(90.0 - 30.0 + 20.0)
    # the reported track is the same motion
    np.testing.assert_allclose(ship.track(123.4).position, ship.kinematics(123.4)[0, :2])


def test_manoeuvres_only_for_constant_velocity_targets() -> None:
    from vesselmpc.errors import ConfigError
    from vesselmpc.guidance.waypoints import WaypointReference
    path = WaypointReference([[0.0, 0.0], [1000.0, 0.0]], 5.0, get_vessel("abdelaal2018"))
    with pytest.raises(ConfigError, match=r"target\.manoeuvres"):
        TargetShip("T", 32.0, 9.0, None, path=path, manoeuvres=(Manoeuvre(10.0),))


def test_a_course_change_in_degrees_is_refused() -> None:
    from vesselmpc.errors import ConfigError

    with pytest.raises(ConfigError, match=r"^manoeuvre\.course_change: 90 rad is outside ±2π"):
        Manoeuvre(60.0, course_change=90.0)
