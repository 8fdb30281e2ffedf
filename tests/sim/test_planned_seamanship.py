"""Seamanship of the planned mode in closed loop (planner + NMPC + plant, acados).

Measured on the fine plant grid: the first alteration (heading away from the route
course by more than 5 degrees), its side, size and TCPA; the passing side; the pass
astern of a crossing give-way target; the return to the route after the last CPA.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import numpy as np
import pytest

from vesselmpc.campaign.config import load_campaign_spec
from vesselmpc.evaluation.summary import run_summary
from vesselmpc.paths import resolve_scenario
from vesselmpc.planning.route import Route
from vesselmpc.scenario.loader import load_scenario
from vesselmpc.sim.recording import SimulationRecord
from vesselmpc.sim.runner import run_scenario

pytestmark = [pytest.mark.slow, pytest.mark.acados]


@dataclass
class Alteration:
    t: float
    size_deg: float
    tcpa: float


def _deviation_deg(rec: SimulationRecord) -> np.ndarray:
    ref_course = np.interp(rec.fine_t, rec.t, rec.x_ref[:, 2])
    return np.degrees((rec.fine_x[:, 2] - ref_course + np.pi) % (2 * np.pi) - np.pi)


def _random_200_run(index: int, speed_factors: list[float] | None = None
                    ) -> tuple[SimulationRecord, dict[str, Any]]:
    """Run ``index`` of the shipped ``random_200`` in closed loop (with the planner's
    ``speed_factors`` when given), its record and summary; safe (no domain
    violation, no collision)."""
    run = load_campaign_spec("random_200").generate(index, 1)[0]
    assert run.scenario.scenario.name == f"random_200-{index:05d}"
    scenario = run.scenario
    if speed_factors is not None:
        planner = scenario.collision.planner.model_copy(update={"speed_factors": speed_factors})
        scenario = scenario.model_copy(update={
            "collision": scenario.collision.model_copy(update={"planner": planner})})
    rec = run_scenario(scenario)
    s = run_summary(rec)
    assert s["domain_violations"] == 0 and s["collision"] is False
    return rec, s


def _imazu_run(case: int, domain: str) -> tuple[SimulationRecord, dict[str, Any]]:
    """Imazu ``case`` with ``domain`` from the shipped ``imazu_22`` in closed loop, its
    record and summary; safe (no domain violation, no collision)."""
    run = next(g for g in load_campaign_spec("imazu_22").generate()
               if f"Imazu case {case}:" in g.scenario.scenario.description
               and g.domain == domain)
    rec = run_scenario(run.scenario)
    s = run_summary(rec)
    assert s["domain_violations"] == 0 and s["collision"] is False
    return rec, s


def first_alteration(rec: SimulationRecord, target: int = 0) -> Alteration | None:
    dev = _deviation_deg(rec)
    idx = np.flatnonzero(np.abs(dev) > 5.0)
    if idx.size == 0:
        return None
    i = int(idx[0])
    window = (rec.fine_t >= rec.fine_t[i]) & (rec.fine_t <= rec.fine_t[i] + 300.0)
    size = float(np.max(np.sign(dev[i]) * dev[window])) * float(np.sign(dev[i]))
    x, tg = rec.fine_x[i], rec.targets_fine[target, i]
    rel = tg[0:2] - x[0:2]
    rel_v = tg[2:4] - x[3] * np.array([math.cos(x[2]), math.sin(x[2])])
    return Alteration(float(rec.fine_t[i]), size, -float(rel @ rel_v) / float(rel_v @ rel_v))


def distances(rec: SimulationRecord) -> np.ndarray:
    tg = rec.targets_fine
    return np.hypot(tg[:, :, 0] - rec.fine_x[None, :, 0], tg[:, :, 1] - rec.fine_x[None, :, 1])


def back_on_route_after_last_cpa(rec: SimulationRecord, tolerance: float = 50.0) -> float | None:
    """Seconds from the last CPA until own ship stays within ``tolerance`` of the route."""
    route = Route(rec.x_ref[:, 0:2])
    off = np.abs(route.cross_track(rec.fine_x[:, 0:2])) > tolerance
    t_cpa = max(float(rec.fine_t[int(np.argmin(d))]) for d in distances(rec))
    late = np.flatnonzero((rec.fine_t >= t_cpa) & off)
    if late.size == 0:
        return 0.0
    if late[-1] == rec.fine_t.size - 1:
        return None
    return float(rec.fine_t[late[-1]] - t_cpa)


def planned(name: str, *overrides: str) -> SimulationRecord:
    return run_scenario(load_scenario(resolve_scenario(name),
                                      ["collision.mode=planned", *overrides]))


def test_give_way_crossing_alters_early_and_apparently_to_starboard_and_passes_astern() -> None:
    rec = planned("crossing_circle")
    s = run_summary(rec)
    assert s["domain_violations"] == 0 and s["collision"] is False
    alt = first_alteration(rec)
    assert alt is not None
    assert alt.size_deg >= 30.0 - 0.5  # starboard, readily apparent
    assert alt.tcpa >= 300.0  # early: well outside the NMPC's 200 s horizon
    # pass astern: when own ship crosses the target's track, the target has passed
    x, tg = rec.fine_x, rec.targets_fine[0]
    h = tg[:, 4]
    rel = x[:, 0:2] - tg[:, 0:2]
    side = np.cos(h) * rel[:, 1] - np.sin(h) * rel[:, 0]
    crossing = np.flatnonzero(np.diff(np.sign(side)) != 0)
    assert crossing.size >= 1
    along = np.cos(h) * rel[:, 0] + np.sin(h) * rel[:, 1]
    assert along[crossing[0]] < 0.0  # own ship astern of the target
    back = back_on_route_after_last_cpa(rec)
    assert back is not None and back <= 600.0


def test_head_on_passes_port_to_port_after_an_early_starboard_alteration() -> None:
    rec = planned("headon_ellipse")
    s = run_summary(rec)
    assert s["domain_violations"] == 0 and s["collision"] is False
    assert s["targets"][0]["passing_side"] == "port"
    alt = first_alteration(rec)
    assert alt is not None and alt.size_deg >= 20.0 - 0.5 and alt.tcpa >= 300.0
    back = back_on_route_after_last_cpa(rec)
    assert back is not None and back <= 600.0


def test_stand_on_keeps_course_and_speed_while_the_give_way_ship_has_room() -> None:
    rec, _ = _imazu_run(4, "circle")
    dev = _deviation_deg(rec)
    u = rec.fine_x[:, 3]
    # the target would meet own ship at 900 s: until 17(a)(ii) applies (the planner's
    # stand_on_action_tcpa = 240 s before the predicted pass), course and speed hold
    early = rec.fine_t <= 900.0 - 240.0 - 10.0
    assert np.max(np.abs(dev[early])) < 2.0
    assert np.max(np.abs(u[early] - 5.0)) < 0.2
    # when it acts, never to port for the vessel while it is on own port side (rule
    # 17(c)), until the target is past (the return to the route afterwards, or once
    # the target has crossed to the starboard bow, may turn to port: away from it)
    t_cpa = float(rec.fine_t[int(np.argmin(distances(rec)[0]))])
    rel = rec.targets_fine[0][:, 0:2] - rec.fine_x[:, 0:2]
    bearing = np.angle(np.exp(1j * (np.arctan2(rel[:, 1], rel[:, 0]) - rec.fine_x[:, 2])))
    on_port = (rec.fine_t <= t_cpa) & (bearing < 0.0)
    assert np.any(on_port)
    assert np.min(dev[on_port]) > -5.0
    # (the return to the route is asserted for the give-way cases above; in this case
    # with circles the stand-on ship runs alongside the target for long: docs/planning.md)


def test_the_nmpc_follows_a_stand_on_alteration_to_starboard_and_never_turns_to_port() -> None:
    """random_200 run 63 (ellipses): a stand-on ship acts for a vessel crossing from
    port (rule 17(a)(ii), 30 deg to starboard at 1074 m). The NMPC's iterate starts from
    the new plan (``controller.restart_on_plan``): before, one Gauss-Newton step per
    sample kept the old plan's side of the target's domain, the ship swung 75 deg to
    port astern of the target while it was still on the port side (rule 17(c)) and
    passed at 135 m."""
    rec, s = _random_200_run(63)
    target = s["targets"][0]
    assert target["label"] == "crossing_stand_on"
    assert target["first_alteration"]["side"] == "starboard"
    assert s["port_turns_17c"] == 0
    assert s["min_distance_m"] > 200.0
    back = back_on_route_after_last_cpa(rec)
    assert back is not None and back <= 600.0


def test_stand_on_labels_are_held_until_past_and_clear_without_flicker() -> None:
    """random_200 run 155 (ellipses): three vessels crossing from port, own ship the
    stand-on vessel to all. A label is not released while the path own ship will take
    (the nominal behaviour, with the other targets' rule-17(c) floors) passes the
    target inside the preferred distance: that is the test that engages it. Before,
    the release looked only at the route resumed without floors, T2 was released and
    engaged again six times, every new label took the altered heading as its floor
    and the turn back towards the route counted as a rule-17(c) port turn; the ship
    ended 2.4 km off its route and never back."""
    rec, s = _random_200_run(155)
    for target in s["targets"]:
        engaged = [lab for _, lab in target["labels"] if lab != "safe"]
        assert engaged == ["crossing_stand_on"], target["labels"]
    assert s["port_turns_17c"] == 0
    back = back_on_route_after_last_cpa(rec)
    assert back is not None and back <= 600.0


def test_a_stand_on_label_is_released_when_the_way_back_without_its_own_floor_is_clear() -> None:
    """Imazu case 17 with circles: overtaking, a give-way crossing from starboard and a
    vessel crossing from the port beam at own speed (stand-on). The release hysteresis
    looks at the path own ship takes once the label is gone (the other targets'
    floors, not this target's own): with its own floor the nominal path ran alongside
    her, the label held for good and the ship never came back to its route.

    Since the committed manoeuvre holds the alteration for the give-way crossing ship
    with the stand-on one engaged (issue 27, second round) the stand-on label is
    released at once; since its third round the alteration is made at 0.4 of the
    speed, own ship drops back behind the slower ship instead of overtaking her 1.2
    km off the route, and is back on the route at the end."""
    _rec, s = _imazu_run(17, "circle")
    assert s["port_turns_17c"] == 0
    stand_on = next(t for t in s["targets"] if t["label"] == "crossing_stand_on")
    labels = [lab for _, lab in stand_on["labels"]]
    assert labels[:3] == ["safe", "crossing_stand_on", "safe"]  # released, not held
    assert s["max_route_deviation_m"] < 1000.0
    assert s["on_route_at_end"]


def test_a_stand_on_ship_lets_a_ship_keeping_abreast_draw_ahead_and_returns() -> None:
    """random_200 run 181 (circles): after the 17(a)(ii) alteration to starboard a ship
    crossing from port at own speed keeps abreast on the port side, its rule-17(c)
    floor holding. Holding on costs the distance it still leads off the route at the
    horizon's end (``weights.off_route``), so the ship slows and lets her draw ahead
    instead. Before, it ran alongside her to the end of the run, 4.1 km off its
    route."""
    rec, s = _random_200_run(181)
    assert s["port_turns_17c"] == 0
    assert s["max_route_deviation_m"] < 1000.0
    back = back_on_route_after_last_cpa(rec)
    assert back is not None and back <= 600.0


def test_the_floor_lifts_for_a_ship_drawing_away_astern() -> None:
    """random_200 run 20 (ellipses): the ship crossing from port passes astern at 268 m
    after own ship's 17(a)(ii) alteration. Once she is in own stern sector with the
    range opening, on own course and on the way back, the rule-17(c) floor lifts at
    the preferred passing distance: the turn back to port starts with her still
    nearer than 500 m (before, at 500 m, 75 s later).

    With the default speed factors (0.4 among them, issue 27's third round) own
    ship's 17(a)(ii) alteration slows to 0.4 and the ship from port passes ahead at
    313 m instead: the floor's lifting is tested with the earlier factors."""
    rec, s = _random_200_run(20, speed_factors=[1.0, 0.5, 0.0])
    assert s["port_turns_17c"] == 0
    ft, own, tgt = rec.fine_t, rec.fine_x, rec.targets_fine[0]
    rel = tgt[:, 0:2] - own[:, 0:2]
    rng = np.hypot(rel[:, 0], rel[:, 1])
    i_cpa = int(np.argmin(rng))
    # the return: own heading to port of the route's course (north) after the CPA
    back = i_cpa + int(np.argmax(own[i_cpa:, 2] < -math.radians(5.0)))
    assert own[back, 2] < -math.radians(5.0)
    bearing = math.atan2(rel[back, 1], rel[back, 0]) - own[back, 2]
    assert abs(math.atan2(math.sin(bearing), math.cos(bearing))) > math.radians(112.5)
    assert rng[back] < 450.0 and rng[back] > rng[i_cpa]
    assert ft[back] - ft[i_cpa] < 200.0


def test_a_stand_on_label_does_not_flicker_in_dense_traffic() -> None:
    """seamanship_dense run 0 (nine ships): T9, crossing from port (stand-on), was
    engaged on the nominal path with the other ships' rule-17(c) floors and released
    on the route resumed without them, on and off every step for 400 s. A label
    passing wide is released only once held ``WIDE_RELEASE_AFTER_S``: each ship gets
    at most two labels, and one alteration serves the encounter."""
    run = load_campaign_spec("seamanship_dense").generate(0, 1)[0]
    rec = run_scenario(run.scenario)
    s = run_summary(rec)
    assert s["domain_violations"] == 0 and s["collision"] is False
    for target in s["targets"]:
        engaged = [lab for _, lab in target["labels"] if lab != "safe"]
        assert len(engaged) <= 2, (target["id"], target["labels"])
    assert s["alterations"] <= 2
