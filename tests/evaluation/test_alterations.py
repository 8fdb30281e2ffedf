"""Alterations, holding until past and clear, and the heading at the CPA (issue 27),
on hand-built records: own ship on a route heading north, targets at constant velocity."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hand_built import T, U, head_on, own_states, record, straight

from vesselmpc.evaluation.seamanship import seamanship_metrics

HEAD_ON = {"T1": [(0.0, "safe"), (290.0, "head_on")]}


def test_a_held_alteration_is_one_alteration_held_to_the_cpa() -> None:
    # 30 deg to starboard from 300 s, held past the CPA (900 s), then back to the route
    x = own_states([(0, 0), (300, 0), (330, 30), (1000, 30), (1030, -30), (1500, -30)])
    out = seamanship_metrics(record(x, [head_on()], HEAD_ON))
    assert out["alterations"] == out["course_alterations"] == 1
    assert out["speed_alterations"] == 0
    t1 = out["targets"][0]
    assert t1["engaged"] is True and t1["starboard_alteration"] is True
    assert t1["held"] is True and t1["given_up_before_cpa_s"] is None
    assert t1["alterations"] == 1
    assert t1["cpa_heading_deviation_deg"] == pytest.approx(30.0, abs=0.5)
    assert t1["port_of_route_at_cpa"] is False
    assert out["not_held_targets"] == out["port_at_cpa_targets"] == 0
    # the turn back towards the route, 1.7 km to starboard of it, is a return
    kinds = [e["kind"] for e in out["alteration_episodes"]]
    assert kinds == ["alteration", "return"]
    assert out["alteration_episodes"][0]["start_s"] == pytest.approx(300.0, abs=2.0)
    assert out["alteration_episodes"][1]["start_s"] == pytest.approx(1000.0, abs=2.0)
    assert out["max_route_deviation_m"] > 1500.0
    assert out["on_route_at_end"] is False


def test_an_eased_alteration_is_not_held_and_says_when_it_was_given_up() -> None:
    # 30 deg, eased to 15 deg at 500 s, back on the route's course (on a parallel
    # track) by 680 s, minutes before the CPA (about 900 s)
    x = own_states([(0, 0), (300, 0), (330, 30), (500, 30), (520, 15), (650, 15), (680, 0),
                    (1500, 0)])
    out = seamanship_metrics(record(x, [head_on()], HEAD_ON))
    assert out["alterations"] == 1  # an easing is no new alteration
    t1 = out["targets"][0]
    assert t1["starboard_alteration"] is True and t1["held"] is False
    # the heading falls below 5 deg at 670 s
    assert t1["given_up_before_cpa_s"] == pytest.approx(out["last_cpa_s"] - 670.0, abs=1.0)
    assert out["not_held_targets"] == 1
    assert [e["kind"] for e in out["alteration_episodes"]] == ["alteration", "return"]
    assert out["alteration_episodes"][1]["start_s"] == pytest.approx(500.0, abs=2.0)


def test_a_turn_to_port_of_the_route_before_the_cpa_is_flagged() -> None:
    # 30 deg to starboard, then from 700 s 20 deg to port of the route's course (back
    # towards the route) while the head-on ship is still closing
    x = own_states([(0, 0), (300, 0), (330, 30), (700, 30), (740, -20), (1500, -20)])
    out = seamanship_metrics(record(x, [head_on()], HEAD_ON))
    t1 = out["targets"][0]
    assert t1["port_of_route_at_cpa"] is True
    assert t1["cpa_heading_deviation_deg"] == pytest.approx(-20.0, abs=0.5)
    assert t1["held"] is False
    assert out["alterations"] == 1  # the turn towards the route is a return
    assert out["port_at_cpa_targets"] == 1


def test_two_alterations_a_renewed_turn_and_a_step_in_one_excursion() -> None:
    # back on the route's course at 500 s, then 30 deg again from 650 s
    again = own_states([(0, 0), (300, 0), (330, 30), (500, 30), (530, 0), (650, 0),
                        (680, 30), (1500, 30)])
    out = seamanship_metrics(record(again, [head_on()], HEAD_ON))
    assert out["alterations"] == out["course_alterations"] == 2
    assert out["targets"][0]["alterations"] == 2
    assert out["targets"][0]["held"] is True  # the new alteration holds to the CPA
    # 15 deg held for 200 s, then 35 deg: a step of 20 deg in the same excursion
    step = own_states([(0, 0), (300, 0), (315, 15), (515, 15), (535, 35), (1500, 35)])
    assert seamanship_metrics(record(step, [head_on()], HEAD_ON))["alterations"] == 2
    # a slow drift of the same size is one alteration
    drift = own_states([(0, 0), (300, 0), (315, 15), (900, 35), (1500, 35)])
    assert seamanship_metrics(record(drift, [head_on()], HEAD_ON))["alterations"] == 1


def test_speed_with_course_is_one_manoeuvre_and_speed_alone_counts() -> None:
    course = [(0, 0), (300, 0), (330, 30), (1500, 30)]
    slow = np.where(T < 300.0, U, 3.0)
    both = seamanship_metrics(record(own_states(course, slow), [head_on()], HEAD_ON))
    assert both["course_alterations"] == both["speed_alterations"] == 1
    assert both["alterations"] == 1
    alone = seamanship_metrics(record(own_states([(0, 0), (1500, 0)], slow), [head_on()],
                                      HEAD_ON))
    assert alone["alterations"] == alone["speed_alterations"] == 1
    assert alone["course_alterations"] == 0
    assert alone["targets"][0]["starboard_alteration"] is False


def test_only_head_on_and_give_way_ships_near_the_track_are_engaged() -> None:
    x = own_states([(0, 0), (300, 0), (330, 30), (1500, 30)])
    give_way = straight(4500.0, 4500.0, -math.pi / 2, U)  # from starboard, meets at 900 s
    stand_on = straight(4500.0, -4500.0, math.pi / 2, U)  # from port
    far = straight(9000.0, 3000.0, math.pi, U)  # head-on course, 3 km abeam
    out = seamanship_metrics(record(x, [give_way, stand_on, far], {
        "T1": [(0.0, "safe"), (290.0, "crossing_give_way")]}))
    assert [t["engaged"] for t in out["targets"]] == [True, False, False]
    assert out["engaged_targets"] == 1
    assert out["targets"][1]["held"] is None
    assert out["targets"][1]["alterations"] == 0  # never labelled


def test_a_return_after_a_parallel_track_is_an_episode_of_its_own() -> None:
    # eased and back on the route's course on a parallel track 700 m off, then back
    # towards the route at 20 deg to port, then on the route's course again
    x = own_states([(0, 0), (300, 0), (330, 30), (500, 30), (520, 15), (650, 15), (680, 0),
                    (900, 0), (920, -20), (1100, -20), (1120, 0), (1500, 0)])
    out = seamanship_metrics(record(x, [head_on()], HEAD_ON))
    assert out["alterations"] == 1
    episodes = out["alteration_episodes"]
    assert [e["kind"] for e in episodes] == ["alteration", "return", "return"]
    assert episodes[1]["end_s"] < episodes[2]["start_s"] == pytest.approx(900.0, abs=2.0)
    assert episodes[2]["side"] == "port"
