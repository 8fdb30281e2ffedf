"""The intent exchange: a plan goes out as real AIS sentences, arrives as the route the
planner uses; liars and silent ships; the closed loop with two vesselmpc ships."""

from __future__ import annotations

import math

import numpy as np
import pytest

from vesselmpc.ais.link import AisLink, LinkConfig
from vesselmpc.geodesy import LocalFrame
from vesselmpc.planning.received_routes import IntentSettings, ReceivedRoutes
from vesselmpc.sim.intent import IntentExchange, plan_waypoints

FRAME = LocalFrame(58.76, 10.49)


def _plan(t: float, course: float = math.pi / 2, speed: float = 5.0,
          horizon: float = 600.0) -> tuple[np.ndarray, np.ndarray]:
    """A straight plan from (1000, -2000) + what it sailed by ``t``."""
    times = t + np.arange(0.0, horizon + 1e-9, 5.0)
    d = np.array([math.cos(course), math.sin(course)])
    pos = np.array([1000.0, -2000.0]) + speed * (times[:, None]) * d[None, :]
    return times, pos


def _exchange(honesty: str = "honest", link: AisLink | None = None,
              **settings: float) -> IntentExchange:
    routes = ReceivedRoutes(IntentSettings(**settings))  # type: ignore[arg-type]
    return IntentExchange(IntentSettings(**settings),  # type: ignore[arg-type]
                          FRAME, [("T1", 257900001, honesty)], routes, link)  # type: ignore[list-item]


def test_a_broadcast_plan_arrives_as_the_route_the_planner_uses() -> None:
    ex = _exchange()
    times, pos = _plan(37.0)
    assert ex.broadcast("T1", 37.0, times, pos)
    assert ex.receive(42.0) == 1
    route = ex.routes.routes["T1"]
    # the first waypoint at the whole UTC minute before the plan (sim time 0 is 12:54:00)
    assert route.t[0] == 0.0 and len(route.t) == 8
    assert route.t[-1] - route.t[0] == 60.0 * math.floor((637.0 - 0.0) / 60.0)
    expected = np.column_stack([np.interp(route.t, times, pos[:, 0]),
                                np.interp(route.t, times, pos[:, 1])])
    expected[0] = pos[0] - 37.0 * np.array([0.0, 5.0])  # extended back along the plan
    np.testing.assert_allclose(route.position, expected, atol=0.5)  # 1/10 000 min coding
    assert route.received == 37.0


def test_a_plan_goes_out_at_the_period_and_at_once_when_it_changes() -> None:
    ex = _exchange(period=30.0, change_distance=40.0, min_interval=10.0, change_horizon=120.0)
    assert ex.broadcast("T1", 0.0, *_plan(0.0))
    assert not ex.broadcast("T1", 5.0, *_plan(5.0))  # the same plan, before the period
    assert ex.broadcast("T1", 30.0, *_plan(30.0))  # the period is up
    times, pos = _plan(35.0)
    turned = pos.copy()
    turned[10:] += np.array([60.0, 0.0])  # 60 m off the last broadcast, later on
    assert not ex.broadcast("T1", 35.0, times, turned)  # within the minimum interval
    times, pos = _plan(40.0)
    assert not ex.broadcast("T1", 40.0, times, pos + 60.0)  # moved along, not changed
    turned = pos.copy()
    turned[10:] += np.array([60.0, 0.0])
    far = pos.copy()
    far[30:] += np.array([60.0, 0.0])  # 150 s ahead: beyond the change horizon
    assert not ex.broadcast("T1", 40.0, times, far)
    assert ex.broadcast("T1", 40.0, times, turned)  # its shape changed: at once


def test_a_new_decision_goes_out_at_once_past_the_minimum_interval() -> None:
    ex = _exchange(period=30.0, min_interval=10.0)
    assert ex.broadcast("T1", 0.0, *_plan(0.0), behaviour=(0.0, 1.0, False))
    assert not ex.broadcast("T1", 5.0, *_plan(5.0), behaviour=(0.5, 1.0, True))
    assert ex.broadcast("T1", 10.0, *_plan(10.0), behaviour=(0.5, 1.0, True))
    assert not ex.broadcast("T1", 20.0, *_plan(20.0), behaviour=(0.5, 1.0, True))


def test_the_addressed_form_is_read_by_its_addressee_only() -> None:
    settings = {"broadcast": False, "addressed_to": (257900000, 257900001, 257900002)}
    ex = _exchange(**settings)  # type: ignore[arg-type]
    assert ex.broadcast("T1", 0.0, *_plan(0.0))  # to 257900000 and ...02, not itself
    assert ex.record()["ships"]["T1"]["messages"] == 2
    assert ex.receive(5.0) == 1  # the own ship's (257900000)
    assert ex.not_addressed == 1  # the one to 257900002
    broadcast = _exchange()
    broadcast.broadcast("T1", 0.0, *_plan(0.0))
    broadcast.receive(5.0)
    addressed, sent = ex.routes.routes["T1"], broadcast.routes.routes["T1"]
    np.testing.assert_array_equal(addressed.t, sent.t)  # the same route either way
    np.testing.assert_array_equal(addressed.position, sent.position)


def test_a_liar_broadcasts_a_starboard_turn_and_a_silent_ship_nothing() -> None:
    liar = _exchange("liar", liar_turn_deg=30.0)
    liar.broadcast("T1", 0.0, *_plan(0.0))
    liar.receive(5.0)
    route = liar.routes.routes["T1"]
    leg = route.position[2] - route.position[1]
    course = math.degrees(math.atan2(leg[1], leg[0]))
    assert course == pytest.approx(90.0 + 30.0, abs=0.5)  # said: east, turned 30 to starboard
    silent = _exchange("silent")
    assert not silent.broadcast("T1", 0.0, *_plan(0.0))
    assert silent.receive(5.0) == 0


def test_over_an_ais_link_the_route_arrives_with_its_latency() -> None:
    link = AisLink(FRAME, [], LinkConfig(latency=4.0))
    ex = _exchange(link=link)
    ex.broadcast("T1", 10.0, *_plan(10.0))
    link.heard(12.0)
    assert ex.receive(12.0) == 0  # still under way
    link.heard(14.0)
    assert ex.receive(14.0) == 1
    assert ex.routes.routes["T1"].received == pytest.approx(14.0)


def test_waypoints_are_equal_time_steps_of_the_plan() -> None:
    times = np.array([10.0, 20.0, 30.0])
    pos = np.array([[0.0, 0.0], [10.0, 0.0], [10.0, 10.0]])
    t, p = plan_waypoints(times, pos, 0.0, 30.0, 4)
    np.testing.assert_allclose(t, [0.0, 10.0, 20.0, 30.0])
    np.testing.assert_allclose(p, [[-10.0, 0.0], [0.0, 0.0], [10.0, 0.0], [10.0, 10.0]])


@pytest.mark.slow
@pytest.mark.acados
def test_the_liar_is_flagged_and_both_ships_pass_clear() -> None:
    from vesselmpc.evaluation.summary import run_summary
    from vesselmpc.paths import resolve_scenario
    from vesselmpc.scenario.loader import load_scenario
    from vesselmpc.sim.runner import run_scenario

    scenario = load_scenario(resolve_scenario("intent_crossing_liar"),
                             ["scenario.duration=900"])
    summary = run_summary(run_scenario(scenario))
    (target,) = summary["targets"]
    assert not summary["collision"] and summary["domain_violations"] == 0
    mismatch = target["intent_mismatch"]
    assert mismatch is not None and mismatch["detected_s"] < 120.0
    assert mismatch["cross_track_m"] > 100.0
    # after the flag, the stand-on own ship acts for the target that keeps its course
    assert target["first_alteration"] is not None
    assert target["first_alteration"]["side"] == "starboard"


@pytest.mark.slow
@pytest.mark.acados
def test_two_vesselmpc_ships_agree_the_give_way_acts_and_the_stand_on_holds() -> None:
    from vesselmpc.evaluation.summary import run_summary
    from vesselmpc.paths import resolve_scenario
    from vesselmpc.scenario.loader import load_scenario
    from vesselmpc.sim.runner import run_scenario

    scenario = load_scenario(resolve_scenario("intent_crossing"), ["scenario.duration=900"])
    record = run_scenario(scenario)
    summary = run_summary(record)
    (target,) = summary["targets"]
    assert not summary["collision"] and summary["domain_violations"] == 0
    assert target["intent_mismatch"] is None
    assert summary["intent"]["targets"]["T1"]["plans_on_route"] > 0
    assert target["first_alteration"] is None  # the stand-on own ship keeps her course
    heading = np.degrees(record.x[:, 2])
    assert np.max(np.abs((heading + 180.0) % 360.0 - 180.0)) < 5.0
    assert np.min(record.x[:, 3]) > 0.9 * 5.0  # ... and her speed
    course = np.degrees(np.arctan2(record.targets_fine[0, :, 3], record.targets_fine[0, :, 2]))
    assert np.max(course) > 90.0 + 20.0  # the give-way target turned to starboard


@pytest.mark.slow
@pytest.mark.acados
def test_the_addressed_form_gives_the_same_agreement_as_the_broadcast() -> None:
    from vesselmpc.evaluation.summary import run_summary
    from vesselmpc.paths import resolve_scenario
    from vesselmpc.scenario.loader import load_scenario
    from vesselmpc.sim.runner import run_scenario

    path = resolve_scenario("intent_crossing")
    base = ["scenario.duration=900"]
    broadcast = run_summary(run_scenario(load_scenario(path, base)))
    addressed = run_summary(run_scenario(load_scenario(path, [
        *base, "intent.broadcast=false", "intent.addressed_to=[257900000, 257900001]"])))
    ships = addressed["intent"]["ships"]
    assert ships["own ship"]["messages"] > 0 and ships["T1"]["messages"] > 0
    assert addressed["intent"]["not_addressed"] == 0  # each to the other ship only
    assert addressed["intent"]["targets"] == broadcast["intent"]["targets"]
    for key in ("min_distance_m", "collision", "domain_violations", "alterations"):
        assert addressed[key] == broadcast[key], key
    assert addressed["targets"][0]["first_alteration"] is None  # the stand-on holds
