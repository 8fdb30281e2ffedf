"""Targets through AIS in closed loop (``[target_link]``): the controller sees only
decoded, tracked AIS reports; at 0 s latency the outcome is that of direct targets."""

from __future__ import annotations

from typing import Any

import numpy as np
import pytest

from vesselmpc.ais.inflation import AgeInflation
from vesselmpc.ais.link import AisLink, HeardTarget, LinkConfig, link_ships, seen_targets
from vesselmpc.colav.domains import Domain
from vesselmpc.colav.track import TargetTrack
from vesselmpc.errors import ConfigError
from vesselmpc.evaluation.summary import run_summary
from vesselmpc.geodesy import LocalFrame
from vesselmpc.paths import resolve_scenario
from vesselmpc.scenario.loader import load_scenario
from vesselmpc.sim import build
from vesselmpc.sim.runner import run_scenario


def test_domain_grows_with_report_age_up_to_the_limit() -> None:
    grow = AgeInflation(speed=2.0, limit=50.0)
    assert grow.domain(Domain.circle(40.0), 0.0).radius == 40.0
    assert grow.domain(Domain.circle(40.0), 10.0).radius == pytest.approx(60.0)
    assert grow.domain(Domain.circle(40.0), 1000.0).radius == pytest.approx(90.0)
    ellipse = grow.domain(Domain.ellipse(96.0, 13.5), 5.0)
    assert ellipse.axes == pytest.approx((106.0, 23.5))
    assert AgeInflation().domain(Domain.circle(40.0), 100.0).radius == 40.0
    with pytest.raises(ConfigError, match="inflation_speed"):
        AgeInflation(speed=-1.0)


def test_seen_targets_keep_scenario_order_skip_unheard_and_inflate() -> None:
    scenario = load_scenario(resolve_scenario("multi_target"))
    targets = build.build_targets(scenario, "ipopt")
    heard = [HeardTarget(TargetTrack("T3", np.array([1.0, 2.0]), np.array([1.0, 0.0])), 12.0, 3),
             HeardTarget(TargetTrack("T1", np.array([5.0, 2.0]), np.array([0.0, 1.0])), 0.0, 1)]
    seen = seen_targets(heard, targets, AgeInflation(speed=1.0))
    assert [s.id for s in seen] == ["T1", "T3"]
    assert seen[0].domain == targets[0].domain
    t3 = targets[2].domain
    assert t3 is not None and t3.radius is not None
    assert seen[1].domain is not None and seen[1].domain.radius == pytest.approx(t3.radius + 12)


def test_latency_shows_as_track_age_and_late_first_track() -> None:
    scenario = load_scenario(resolve_scenario("crossing_circle"))
    targets = build.build_targets(scenario, "ipopt")
    link = AisLink(LocalFrame(58.76, 10.49), link_ships(targets), LinkConfig(latency=15.0))
    assert link.heard(10.0) == []  # nothing has arrived yet
    (first,) = link.heard(15.0)
    assert first.age == pytest.approx(15.0) and first.reports == 1
    (later,) = link.heard(100.0)
    truth = targets[0].track(100.0)
    # compensated by message time: the track is where the ship is, though 15+ s old
    assert later.age >= 15.0
    assert float(np.hypot(*(later.track.position - truth.position))) < 1.0


def test_link_section_is_validated_with_its_field() -> None:
    with pytest.raises(ConfigError, match=r"target_link\.dropout"):
        load_scenario(resolve_scenario("crossing_circle"), ["target_link.dropout=1.5"])
    with pytest.raises(ConfigError, match=r"target_link\.station_class"):
        load_scenario(resolve_scenario("crossing_circle"), ["target_link.station_class=C"])
    # never silently ignored: without collision avoidance or targets there is no link
    with pytest.raises(ConfigError, match="needs \\[\\[targets\\]\\] and an enabled"):
        load_scenario(resolve_scenario("crossing_circle"),
                      ["target_link.latency=5", "collision.enabled=false"])
    with pytest.raises(ConfigError, match="target_link"):
        load_scenario(resolve_scenario("tracking_straight"), ["target_link.latency=5"])
    off = load_scenario(resolve_scenario("tracking_straight"), ["target_link.enabled=false"])
    assert off.target_link is not None and not off.target_link.enabled


# as shipped (the source's single NMPC): the circles and the head-on / overtaking ellipses
AS_SHIPPED = ["headon_circle", "crossing_circle", "overtaking_circle", "headon_ellipse",
              "overtaking_ellipse"]

# Each comparison runs past the last closest approach (the shipped CPAs: head-on 800 s,
# crossing 1011 s, overtaking 339 s, multi_target's last 1958 s, own ship slowed for
# the encounter) and stops there, not at the shipped end (1800 s; multi_target's 2300
# s is its end): direct and via AIS, the same span.
DURATION_S = {"headon_circle": 1100.0, "crossing_circle": 1300.0, "overtaking_circle": 650.0,
              "headon_ellipse": 1100.0, "overtaking_ellipse": 650.0, "crossing_ellipse": 1300.0,
              "multi_target": 2300.0, "chart_narrow_channel": 600.0}
PAST_CPA_S = 200.0  # the run goes on at least this long after every target's CPA


def _summary(name: str, *overrides: str) -> dict:  # type: ignore[type-arg]
    return run_summary(run_scenario(load_scenario(resolve_scenario(name), list(overrides))))


def _short(name: str) -> str:
    return f"scenario.duration={DURATION_S[name]}"


def _assert_past_every_cpa(name: str, summary: dict[str, Any]) -> None:
    for target in summary["targets"]:
        assert target["t_cpa_s"] <= DURATION_S[name] - PAST_CPA_S, (name, target["t_cpa_s"])


@pytest.mark.slow
@pytest.mark.acados
@pytest.mark.parametrize("name", AS_SHIPPED)
def test_zero_latency_ais_gives_the_direct_outcome(name: str) -> None:
    direct = _summary(name, _short(name))
    _assert_past_every_cpa(name, direct)
    record = run_scenario(load_scenario(resolve_scenario(name),
                                        [_short(name), "target_link.enabled=true"]))
    via_ais = run_summary(record)
    assert via_ais["collision"] is False and via_ais["domain_violations"] == 0
    for a, b in zip(direct["targets"], via_ais["targets"], strict=True):
        assert a["passing_side"] == b["passing_side"]
        assert abs(a["min_distance_m"] - b["min_distance_m"]) < 2.0
    ais = via_ais["ais"]
    assert ais["decoded"] > 0 and ais["tracks"] == len(direct["targets"])
    assert ais["bad_checksum"] == ais["malformed"] == ais["non_ais"] == ais["dropped"] == 0
    # what the controller saw: reports every 10 s (class A, < 14 kn) at 0 s latency
    assert np.all(record.track_age[1:] <= 10.0 + 1e-9)
    assert np.all(np.diff(record.track_reports[:, 0]) >= 0)
    assert record.track_reports[-1, 0] >= 0.9 * record.t[-1] / 10.0


@pytest.mark.slow
@pytest.mark.acados
@pytest.mark.parametrize(("name", "overrides"), [
    ("crossing_ellipse", ["collision.mode=planned"]), ("multi_target", []),
    ("chart_narrow_channel", [])])
def test_zero_latency_ais_gives_the_direct_outcome_in_planned_mode(
        name: str, overrides: list[str]) -> None:
    # The two encounters where the source's single NMPC does not repeat itself: its
    # ellipse crossing is chaotic (the yaw moment chatters between its bounds near the
    # CPA; moving the direct target's start by 1 cm moves the minimum distance by 3 m,
    # docs/ais.md), so no coded link can match it to 2 m. The planned mode (the
    # default, multi_target's own) decides on the tracks and repeats the outcome; in
    # the narrows too, where a one-step plan for the shore once parted the runs by
    # metres (the planner's land hysteresis, docs/ais.md).
    direct = _summary(name, *overrides, _short(name))
    _assert_past_every_cpa(name, direct)
    via_ais = _summary(name, *overrides, _short(name), "target_link.enabled=true")
    for summary in (direct, via_ais):
        assert summary["collision"] is False and summary["domain_violations"] == 0
    for a, b in zip(direct["targets"], via_ais["targets"], strict=True):
        assert a["passing_side"] == b["passing_side"]
        assert [lab for _, lab in a["labels"]] == [lab for _, lab in b["labels"]]
        # multi_target's T3 (crossing from port, own ship stand-on) is released when
        # her pass on the route resumed is twice the margin wide (400 m), and she
        # passes at 431-449 m: the AIS rounding moves the release by one planner
        # step (1185 or 1190 s), and the return with it; the same decisions, one
        # step apart, 5 % of the distance
        tolerance = max(2.0, 0.05 * a["min_distance_m"]) if name == "multi_target" else 2.0
        assert abs(a["min_distance_m"] - b["min_distance_m"]) < tolerance
        for (t_a, _), (t_b, _) in zip(a["labels"], b["labels"], strict=True):
            assert abs(t_a - t_b) <= 5.0 + 1e-9  # one planner step at most


@pytest.mark.slow
@pytest.mark.acados
def test_planned_mode_through_a_late_link() -> None:
    # the COLREGs planner gets the heard tracks; for the first 15 s nothing has arrived
    record = run_scenario(load_scenario(resolve_scenario("crossing_circle"), [
        "collision.mode=planned", "target_link.latency=15"]))
    summary = run_summary(record)
    assert summary["collision"] is False and summary["domain_violations"] == 0
    assert np.isnan(record.track_age[0, 0]) and record.track_reports[0, 0] == 0
    assert np.nanmin(record.track_age) >= 15.0
    assert summary["ais"]["max_track_age_s"] <= 15.0 + 10.0 + 1e-9
