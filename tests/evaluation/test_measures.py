"""One definition per measure (issue 24), on hand-built records and tracks.

- crossing ahead: the summary's ``crossed_ahead_m`` and the scores' ``ahead`` penalty
  read one measure (the nearest crossing of the target's heading line ahead of it);
- first alteration: own heading against the heading the route asks for (leg bearing
  plus the crab a current forces), so neither a crab nor a turn of the route is an
  alteration, and ``first_course_change`` is the side of the earliest one;
- steady-state position error: cross-track from the route in planned mode, the
  timetable error kept under ``steady_state_timetable_error_m``;
- one situation label: the record's ``situation`` codes and the scores follow the
  run's label history.
"""

from __future__ import annotations

import math
from types import SimpleNamespace
from typing import Any

import numpy as np
import pytest
from hand_built import DT, T, U, straight

from vesselmpc.colav.colregs import Situation
from vesselmpc.evaluation.crossing import crossed_ahead_distance, crossed_ahead_within
from vesselmpc.evaluation.encounter import encounter_metrics
from vesselmpc.evaluation.scoring import PairGeometry, score_trajectories
from vesselmpc.evaluation.seamanship import seamanship_metrics
from vesselmpc.evaluation.tracking import tracking_metrics
from vesselmpc.planning.slots import SITUATION_CODES
from vesselmpc.sim.recording import TargetInfo, label_codes


def own_states(knots: list[tuple[float, float]], current: tuple[float, float] = (0.0, 0.0),
               start: tuple[float, float] = (0.0, 0.0), speed: Any = U) -> np.ndarray:
    """``(n, 6)`` own states: heading (deg) interpolated between ``(t, deg)`` knots,
    ``speed`` (m/s, scalar or per sample) through the water along the heading, carried
    by ``current`` (north, east m/s); ``u, v`` are the body velocities over ground, as
    the plant records them."""
    psi = np.radians(np.interp(T, [k[0] for k in knots], [k[1] for k in knots]))
    vn = speed * np.cos(psi) + current[0]
    ve = speed * np.sin(psi) + current[1]
    x = np.zeros((T.size, 6))
    x[:, 0] = start[0] + np.concatenate([[0.0], np.cumsum(0.5 * (vn[1:] + vn[:-1]) * DT)])
    x[:, 1] = start[1] + np.concatenate([[0.0], np.cumsum(0.5 * (ve[1:] + ve[:-1]) * DT)])
    x[:, 2] = psi
    x[:, 3] = np.cos(psi) * vn + np.sin(psi) * ve
    x[:, 4] = -np.sin(psi) * vn + np.cos(psi) * ve
    x[:, 5] = np.gradient(psi, T)
    return x


def record(x: np.ndarray, targets: list[np.ndarray], labels: dict[str, list[tuple[float, str]]],
           route: list[list[float]], current: tuple[float, float] = (0.0, 0.0),
           x_ref: np.ndarray | None = None, planned: bool = True) -> Any:
    """A hand-built planned-mode record (the reference follows the ship unless given)."""
    every = slice(None, None, 10)
    n = T[every].size
    w = np.zeros((T.size, 10))
    w[:, 3], w[:, 4] = current
    return SimpleNamespace(
        t=T[every], x=x[every], x_ref=(x if x_ref is None else x_ref)[every], fine_t=T,
        fine_x=x, fine_w=w, targets_fine=np.array(targets).reshape(len(targets), T.size, 5),
        targets=[TargetInfo(id=f"T{i + 1}", length=32.0, beam=9.0) for i in range(len(targets))],
        n_targets=len(targets), situation_history=labels, sample_time=DT * 10,
        own={"length": 32.0, "beam": 9.0}, domain_pair=lambda i: None,
        constraint_slack=np.zeros(n), last_resort=np.zeros(n, dtype=bool),
        fallback=np.zeros(n, dtype=bool), rescued=np.zeros(n, dtype=bool),
        boxed_in=np.zeros(n, dtype=bool), rescue_timeout=np.zeros(n, dtype=bool),
        qp_failures=np.zeros(n, dtype=np.int64), envelope_violation=np.zeros(n),
        bound_violation=np.zeros(n), solve_time=np.full(n, 1e-3), step_time=np.full(n, 1e-3),
        scenario={"controller": {"envelope": {"max_rate_of_turn_deg_s": 2.0}}},
        planner={"route": route, "route_speed": U} if planned else {})


NORTH = [[-1e5, 0.0], [1e5, 0.0]]


# -- crossing ahead --------------------------------------------------------------------
def _polyline(points: list[tuple[float, float]], n: int = 4000) -> np.ndarray:
    pts = np.array(points, dtype=float)
    s = np.linspace(0.0, len(points) - 1.0, n)
    return np.stack([np.interp(s, np.arange(len(points)), pts[:, j]) for j in (0, 1)], axis=1)


def test_crossed_ahead_is_the_nearest_crossing_ahead_interpolated_between_samples() -> None:
    # a target at rest at the origin, heading north; own ship crosses its heading line
    # first 100 m astern, then 300 m ahead: the old summary took the first crossing
    # only (None), the old score any crossing (True): one measure now, 300 m
    own = _polyline([(-100.0, 50.0), (-100.0, -50.0), (300.0, -50.0), (300.0, 50.0)])
    target = np.zeros_like(own)
    heading = np.zeros(own.shape[0])
    assert crossed_ahead_distance(own, target, heading) == pytest.approx(300.0, abs=1e-6)
    assert crossed_ahead_within(own, target, heading, 0, 500.0)
    assert not crossed_ahead_within(own, target, heading, 0, 250.0)
    # from a sample after the ahead crossing on: none ahead
    assert crossed_ahead_distance(own, target, heading, start=3500) is None
    astern = _polyline([(-100.0, 50.0), (-100.0, -50.0)])
    assert crossed_ahead_distance(astern, np.zeros_like(astern),
                                  np.zeros(astern.shape[0])) is None


def test_the_summary_and_the_score_read_one_crossed_ahead_measure() -> None:
    # a give-way target from starboard, heading west; own ship holds north and crosses
    # the target's heading line (north 2000 m) at 400 s, the target then 600 m east
    x = own_states([(0, 0), (1500, 0)])
    target = straight(2000.0, 2600.0, -math.pi / 2, U)
    rec = record(x, [target], {"T1": [(0.0, "crossing_give_way")]}, NORTH)
    assert seamanship_metrics(rec)["targets"][0]["crossed_ahead_m"] == pytest.approx(
        600.0, abs=1.0)
    score = score_trajectories(T, x, target[None], [PairGeometry()],
                               labels=["crossing_give_way"])[0]
    assert score.entered and score.situation == "crossing_give_way"
    assert score.penalties["ahead"] == 1.0  # within the 1000 m of rule 15's penalty


# -- first alteration --------------------------------------------------------------------
def test_the_crab_a_steady_current_forces_is_not_an_alteration() -> None:
    # route due north, 1 m/s of current setting east: own ship holds the route with the
    # crab asin(1 / speed) to port; from 400 s it slows from 5 to 2.5 m/s, and the crab
    # grows from 11.5 to 23.6 deg while it stays on the route. The old measure (heading
    # against the heading at the label) counted that as a 12 deg alteration to port.
    speed = np.interp(T, [0.0, 400.0, 460.0, 1500.0], [U, U, 2.5, 2.5])
    crab = -np.degrees(np.arcsin(1.0 / speed))
    knots = list(zip(T.tolist(), crab.tolist(), strict=True))
    x = own_states(knots, current=(0.0, 1.0), speed=speed)
    target = straight(2 * U * 1000.0, 0.0, math.pi, U)
    rec = record(x, [target], {"T1": [(0.0, "head_on")]}, NORTH, current=(0.0, 1.0))
    assert seamanship_metrics(rec)["targets"][0]["first_alteration"] is None
    # a real alteration in the same current: 30 deg to starboard of the crabbed heading
    turned = crab + np.interp(T, [0.0, 900.0, 915.0, 1500.0], [0.0, 0.0, 30.0, 30.0])
    x = own_states(list(zip(T.tolist(), turned.tolist(), strict=True)), current=(0.0, 1.0),
                   speed=speed)
    rec = record(x, [target], {"T1": [(0.0, "head_on")]}, NORTH, current=(0.0, 1.0))
    fa = seamanship_metrics(rec)["targets"][0]["first_alteration"]
    assert fa["side"] == "starboard"
    assert fa["t_s"] == pytest.approx(900.0, abs=1.0)
    assert fa["size_deg"] == pytest.approx(30.0, abs=3.0)


def test_a_yaw_of_a_few_seconds_past_the_threshold_is_not_the_first_alteration() -> None:
    # the source's crossing_ellipse with the observer: own heading yaws 5.2 deg to port
    # for 4 s, then alters 48 deg to starboard and swings back past the route to port.
    # The old measure called the yaw the first alteration, "port, 43 deg", beside a
    # starboard first_course_change.
    x = own_states([(0, 0), (960, 0), (962, -5.5), (966, -5.5), (968, 0), (990, 48),
                    (1030, 48), (1060, -40), (1090, 0), (1500, 0)])
    rec = record(x, [straight(2 * U * 1000.0, 3000.0, -math.pi / 2, U)],
                 {"T1": [(0.0, "safe"), (415.0, "crossing_give_way")]}, NORTH)
    enc = encounter_metrics(rec)
    fa = enc["targets"][0]["first_alteration"]
    assert fa["side"] == "starboard" and enc["first_course_change"] == "starboard"
    assert fa["size_deg"] == pytest.approx(48.0, abs=0.5)
    assert fa["t_s"] == pytest.approx(966.0, abs=1.0)  # where the heading began to turn


def _route_turn_then_head_on() -> Any:
    # the route turns 40 deg to port at 3000 m north (600 s); a crossing target is
    # labelled at 300 s, before the turn, and kept; a head-on target is labelled at
    # 800 s, when own ship turns 20 deg to starboard of the new leg (-40 -> -20 deg)
    leg = math.radians(-40.0)
    route = [[-1e5, 0.0], [3000.0, 0.0],
             [3000.0 + 1e5 * math.cos(leg), 1e5 * math.sin(leg)]]
    x = own_states([(0, 0), (600, 0), (601, -40), (800, -40), (810, -20), (1500, -20)])
    k = int(np.searchsorted(T, 800.0))
    ahead = x[k, :2] + 2 * U * 500.0 * np.array([math.cos(leg), math.sin(leg)])
    head_on = straight(0.0, 0.0, leg + math.pi, U)
    head_on[:, 0] += ahead[0] - head_on[k, 0]
    head_on[:, 1] += ahead[1] - head_on[k, 1]
    crossing = straight(6000.0, 6000.0, -math.pi / 2, 2.0)
    labels = {"T1": [(0.0, "safe"), (300.0, "crossing_stand_on")],
              "T2": [(0.0, "safe"), (800.0, "head_on")]}
    return record(x, [crossing, head_on], labels, route)


def test_an_alteration_is_measured_from_the_route_course_so_a_route_turn_is_none() -> None:
    # the old measure, against the heading at the first label (0 deg), said the
    # head-on target's first alteration was the route's 40 deg turn to port
    out = seamanship_metrics(_route_turn_then_head_on())
    fa = out["targets"][1]["first_alteration"]
    assert fa["side"] == "starboard"
    assert fa["t_s"] == pytest.approx(800.0, abs=1.0)
    assert fa["size_deg"] == pytest.approx(20.0, abs=0.5)


def test_first_course_change_is_the_side_of_the_earliest_first_alteration() -> None:
    enc = encounter_metrics(_route_turn_then_head_on())
    sides = {t["first_alteration"]["side"] for t in enc["targets"] if t["first_alteration"]}
    assert sides == {"starboard"}
    assert enc["first_course_change"] == "starboard"  # the old one, off the reference: None


# -- steady-state position error ------------------------------------------------------
def test_planned_mode_steady_state_error_is_cross_track_from_the_route() -> None:
    # back on the route (due north) but 600 m behind the abandoned timetable
    x = own_states([(0, 0), (1500, 0)], start=(0.0, 3.0))
    x_ref = x.copy()
    x_ref[:, 0] += 600.0
    planned_run = tracking_metrics(record(x, [], {}, NORTH, x_ref=x_ref))
    assert planned_run["steady_state_position_error_m"] == pytest.approx(3.0, abs=1e-6)
    assert planned_run["steady_state_timetable_error_m"] == pytest.approx(
        math.hypot(600.0, 0.0), abs=1e-6)
    # the source's tracking mode keeps the timetable error under both names
    tracking_run = tracking_metrics(record(x, [], {}, NORTH, x_ref=x_ref, planned=False))
    assert tracking_run["steady_state_position_error_m"] == pytest.approx(600.0, abs=1e-6)
    assert tracking_run["steady_state_timetable_error_m"] == pytest.approx(600.0, abs=1e-6)


# -- one situation label ----------------------------------------------------------------
def test_label_codes_hold_each_label_from_its_change_on() -> None:
    hist = {"A": [(0.0, "safe"), (10.0, "head_on"), (30.0, "safe")],
            "B": [(20.0, "crossing_give_way")]}
    codes = label_codes(hist, ["A", "B", "C"], np.array([0.0, 5.0, 10.0, 20.0, 35.0]))
    head_on, give_way = SITUATION_CODES[Situation.HEAD_ON], SITUATION_CODES[
        Situation.CROSSING_GIVE_WAY]
    assert codes[:, 0].tolist() == [0, 0, head_on, head_on, 0]
    assert codes[:, 1].tolist() == [0, 0, 0, give_way, give_way]
    assert codes[:, 2].tolist() == [0] * 5


def test_the_score_takes_the_run_label_and_classifies_only_without_one() -> None:
    # a head-on geometry by the angles; the run labelled it crossing give-way
    x = own_states([(0, 0), (1500, 0)])
    target = straight(2 * U * 300.0, 30.0, math.pi, U)
    by_angles = score_trajectories(T, x, target[None], [PairGeometry()])[0]
    labelled = score_trajectories(T, x, target[None], [PairGeometry()],
                                  labels=["crossing_give_way"])[0]
    assert by_angles.situation == "head_on"
    assert labelled.situation == "crossing_give_way"
    assert math.isnan(labelled.scores["rule14"]) and not math.isnan(labelled.scores["rule15"])
