"""The seamanship figures of the run summary (issue 10) on hand-built records."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hand_built import T, U, head_on, own_states, record, straight

from vesselmpc.evaluation.seamanship import seamanship_metrics


def test_first_alteration_from_heading_with_time_range_tcpa_size() -> None:
    # 30 deg to starboard at 400-430 s, back on the route course from 900 s
    x = own_states([(0, 0), (400, 0), (430, 30), (800, 30), (900, -20), (1000, 0), (1500, 0)])
    out = seamanship_metrics(record(x, [head_on()], {"T1": [(0.0, "safe"),
                                                            (390.0, "head_on")]}))
    fa = out["targets"][0]["first_alteration"]
    assert fa["side"] == "starboard"
    assert fa["t_s"] == pytest.approx(400.0, abs=1.0)  # where the turn began
    assert fa["size_deg"] == pytest.approx(30.0, abs=0.1)
    # at 400 s the ships are 2 x 5 m/s x 500 s apart; TCPA 500 s from the velocities then
    assert fa["range_m"] == pytest.approx(9000.0 - 10.0 * 400.0, rel=0.01)
    assert fa["tcpa_s"] == pytest.approx(500.0, abs=2.0)
    assert out["targets"][0]["port_turn_17c"] is False


def test_an_alteration_made_for_another_target_counts_from_its_start() -> None:
    x = own_states([(0, 0), (300, 0), (330, 30), (700, 30), (800, 0), (1500, 0)])
    labels = {"T1": [(0.0, "safe"), (290.0, "crossing_give_way")],
              "T2": [(0.0, "safe"), (500.0, "head_on")]}
    out = seamanship_metrics(record(x, [straight(4500.0, 4500.0, -math.pi / 2, U), head_on()],
                                    labels))
    first_t1 = out["targets"][0]["first_alteration"]
    first_t2 = out["targets"][1]["first_alteration"]
    assert first_t1["t_s"] == first_t2["t_s"] < 500.0
    assert first_t2["side"] == "starboard"


def test_port_turn_for_a_stand_on_target_on_the_port_side_is_flagged() -> None:
    # target crossing from port (heading east), own ship turns 20 deg to port
    tgt = straight(4500.0, -4500.0, math.pi / 2, U)
    port = own_states([(0, 0), (600, 0), (620, -20), (1500, -20)])
    starboard = own_states([(0, 0), (600, 0), (630, 30), (1500, 30)])
    labels = {"T1": [(0.0, "safe"), (400.0, "crossing_stand_on")]}
    assert seamanship_metrics(record(port, [tgt], labels))["port_turns_17c"] == 1
    assert seamanship_metrics(record(starboard, [tgt], labels))["port_turns_17c"] == 0
    # rule 17(c) is written for a crossing situation: the same port turn with the
    # target labelled overtaken (own ship stand-on under rule 13) is not flagged
    overtaken = {"T1": [(0.0, "safe"), (400.0, "overtaken")]}
    assert seamanship_metrics(record(port, [tgt], overtaken))["port_turns_17c"] == 0


def test_crossing_ahead_of_a_give_way_target_is_measured() -> None:
    # target from starboard heading west; own ship speeds through ahead of it
    tgt = straight(3000.0, 4500.0, -math.pi / 2, U)
    labels = {"T1": [(0.0, "safe"), (10.0, "crossing_give_way")]}
    steady = seamanship_metrics(record(own_states([(0, 0), (1500, 0)], 6.0), [tgt], labels))
    assert steady["crossings_ahead"] == 1
    assert steady["targets"][0]["crossed_ahead_m"] == pytest.approx(4500.0 - 5.0 * 500.0,
                                                                  rel=0.02)
    # passing astern: turn to starboard and cross the target's track behind it
    astern = seamanship_metrics(record(own_states([(0, 0), (10, 0), (50, 40), (1500, 40)],
                                                  U), [tgt], labels))
    assert astern["crossings_ahead"] == 0


def test_speed_and_rate_of_turn_excursions_and_last_resort() -> None:
    speed = np.where(T < 600.0, U, 0.5)  # below 1 m/s from 600 s
    x = own_states([(0, 0), (100, 0), (102, 10), (1500, 10)], speed)  # 5 deg/s for 2 s
    n = T[::10].size
    rec = record(x, [head_on()], {"T1": [(0.0, "safe")]})
    out = seamanship_metrics(rec)
    slow = int(np.sum(T[::10] >= 600.0))
    assert out["speed_excursion_steps"] == slow
    assert out["rate_of_turn_excursion_steps"] >= 1
    assert out["surge_range_m_s"][0] == pytest.approx(0.5)
    reported = np.asarray(T[::10] >= 600.0)
    rec2 = record(x, [head_on()], {"T1": [(0.0, "safe")]}, last_resort=reported)
    assert seamanship_metrics(rec2)["speed_excursion_steps"] == 0
    assert reported.size == n


def test_back_on_route_within_600_s_after_the_last_cpa() -> None:
    back = own_states([(0, 0), (100, 0), (130, 30), (400, 30), (450, -30), (700, -30),
                       (730, 0), (1500, 0)])
    out = seamanship_metrics(record(back, [head_on(300.0)], {"T1": [(0.0, "safe")]}))
    assert out["back_on_route"] is True
    assert 0.0 <= out["back_on_route_after_last_cpa_s"] <= 600.0
    away = own_states([(0, 0), (100, 0), (130, 30), (1500, 30)])
    out = seamanship_metrics(record(away, [head_on(300.0)], {"T1": [(0.0, "safe")]}))
    assert out["back_on_route"] is False
    assert out["back_on_route_after_last_cpa_s"] is None


def test_ellipse_clearance_is_the_minimum_over_the_whole_run() -> None:
    from vesselmpc.colav.domains import Domain, DomainPair
    from vesselmpc.evaluation.encounter import _ellipse_min_clearance

    pair = DomainPair(Domain.ellipse(96.0, 13.5), Domain.ellipse(96.0, 13.5), 10.0)
    t = np.arange(0.0, 400.0, 0.5)
    # own ship north, the target heading east and closing: the clearance of the two
    # ellipses is checked against its brute-force minimum over every sample
    own = np.stack([5.0 * t, np.zeros_like(t), np.zeros_like(t)], axis=-1)
    tgt = np.stack([1000.0 - 3.0 * t, 40.0 + 0.1 * t, np.full_like(t, math.pi / 2)], axis=-1)
    dist = np.hypot(tgt[:, 0] - own[:, 0], tgt[:, 1] - own[:, 1])
    brute = float(np.min(pair.clearance(own, tgt)))
    assert _ellipse_min_clearance(pair, own, tgt, dist) == pytest.approx(brute, abs=1e-6)
