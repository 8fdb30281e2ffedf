"""Targets predicted along their broadcast routes, the trust envelope and the liar check."""

from __future__ import annotations

import math

import numpy as np
import pytest

from vesselmpc.planning.received_routes import (
    IntentSettings,
    ReceivedRoute,
    ReceivedRoutes,
    route_deviation,
)
from vesselmpc.planning.target_motion import TargetMotion

# a target going east at 5 m/s from (0, 0) that says it turns north-east at t = 60 s
TURN = ReceivedRoute(t=np.array([0.0, 60.0, 360.0]),
                     position=np.array([[0.0, 0.0], [0.0, 300.0],
                                        [1500 / math.sqrt(2), 300 + 1500 / math.sqrt(2)]]),
                     received=0.0)


def _row(north: float, east: float) -> np.ndarray:
    return np.array([[north, east, 0.0, 5.0, math.pi / 2]])


def _scen(rows: np.ndarray, t_rel: np.ndarray):
    motion = TargetMotion(rows.shape[0])
    motion.observe(0.0, rows)
    return motion.scenarios(rows, t_rel)


def test_a_routed_target_is_predicted_along_its_route_through_its_reported_position() -> None:
    routes = ReceivedRoutes(IntentSettings())
    routes.receive("T1", TURN)
    rows = _row(3.0, 0.0)  # 3 m north of where the route has it
    t_rel = np.array([0.0, 60.0, 210.0])
    scen = routes.predict(0.0, ["T1"], rows, t_rel, _scen(rows, t_rel))
    expected = TURN.at(t_rel) + np.array([3.0, 0.0])
    np.testing.assert_allclose(scen.position[0], expected, atol=1e-9)
    assert routes.used_steps == {"T1": 1}


def test_beyond_the_trust_horizon_the_target_goes_on_at_the_routes_velocity() -> None:
    routes = ReceivedRoutes(IntentSettings(trust_horizon=100.0))
    routes.receive("T1", TURN)
    rows = _row(0.0, 0.0)
    t_rel = np.array([0.0, 100.0, 200.0])
    scen = routes.predict(0.0, ["T1"], rows, t_rel, _scen(rows, t_rel))
    at_100 = TURN.at(np.array([100.0]))[0]
    v = TURN.velocity(99.0)
    np.testing.assert_allclose(scen.position[0, 2], at_100 + 100.0 * v, atol=1e-9)


def test_a_target_without_a_route_keeps_its_motion_prediction() -> None:
    routes = ReceivedRoutes(IntentSettings())
    rows = np.vstack([_row(0.0, 0.0), _row(500.0, 0.0)])
    t_rel = np.array([0.0, 50.0])
    routes.receive("T1", TURN)
    before = _scen(rows, t_rel)
    scen = routes.predict(0.0, ["T1", "T2"], rows, t_rel, before)
    np.testing.assert_array_equal(scen.position[1], before.position[1])


def test_deviation_is_cross_track_and_lead_along_the_route() -> None:
    cross, lead = route_deviation(TURN, 30.0, np.array([-40.0, 200.0]))
    assert cross == pytest.approx(40.0)
    assert lead == pytest.approx(40.0 - 30.0)  # at 200 m along: 40 s into the route


def test_a_target_that_keeps_its_course_against_its_broadcast_turn_is_flagged() -> None:
    s = IntentSettings(cross_track_tolerance=100.0, time_tolerance=30.0)
    routes = ReceivedRoutes(s)
    routes.receive("T1", TURN)
    flagged_at = None
    for t in np.arange(0.0, 300.0, 5.0):  # it sails on east at 5 m/s
        routes.check(float(t), ["T1"], _row(0.0, 5.0 * t))
        if "T1" in routes.mismatches:
            flagged_at = float(t)
            break
    assert flagged_at is not None
    # off the turn by more than 100 m only some tens of seconds after it began
    assert 60.0 < flagged_at < 150.0
    assert routes.mismatches["T1"].cross_track > 100.0
    assert "T1" not in routes.routes
    routes.receive("T1", TURN)  # what it broadcasts from now on is not used
    assert "T1" not in routes.routes


def test_a_target_late_on_its_route_is_flagged_by_the_time_tolerance() -> None:
    routes = ReceivedRoutes(IntentSettings(time_tolerance=20.0))
    routes.receive("T1", TURN)
    routes.check(10.0, ["T1"], _row(0.0, 50.0))  # on its route
    routes.check(50.0, ["T1"], _row(0.0, 100.0))  # on the line, 30 s behind
    assert routes.mismatches["T1"].time_error == pytest.approx(-30.0)


def test_an_honest_target_on_its_route_is_not_flagged_and_a_stale_route_is_dropped() -> None:
    routes = ReceivedRoutes(IntentSettings(max_age=100.0))
    routes.receive("T1", TURN)
    for t in np.arange(0.0, 100.0, 10.0):
        p = TURN.at(np.array([t]))[0]
        routes.check(float(t), ["T1"], _row(float(p[0]), float(p[1])))
    assert routes.mismatches == {} and "T1" in routes.routes
    routes.check(101.0, ["T1"], _row(*TURN.at(np.array([101.0]))[0]))
    assert "T1" not in routes.routes and routes.mismatches == {}


def test_a_route_far_from_its_target_waits_and_does_not_flag_it() -> None:
    routes = ReceivedRoutes(IntentSettings())
    routes.receive("T1", TURN)
    far = _row(1e6, 1e6)  # a target not heard yet is parked far away
    t_rel = np.array([0.0, 50.0])
    before = _scen(far, t_rel)
    scen = routes.predict(0.0, ["T1"], far, t_rel, before)
    np.testing.assert_array_equal(scen.position, before.position)
    assert routes.mismatches == {} and "T1" in routes.routes
