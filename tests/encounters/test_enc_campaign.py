"""The campaign enc_100 in real water (the NOAA cell US4MD81M at draught 6 m): its lanes
follow the deep water, its targets come from every sector and keep to navigable water,
and a few of its runs in closed loop (slow) end with no collision, no domain violation
and no grounding."""

from __future__ import annotations

import math
from functools import cache

import numpy as np
import pytest
import shapely
from shapely.geometry import LineString

from vesselmpc.campaign.config import load_campaign_spec
from vesselmpc.charts.enc import to_ned
from vesselmpc.charts.s57 import read_cell
from vesselmpc.encounters.generator import route_length
from vesselmpc.encounters.waters import lane_route, waters_field
from vesselmpc.evaluation.summary import run_summary
from vesselmpc.paths import resolve_chart
from vesselmpc.sim.runner import run_scenario

SPEC = load_campaign_spec("enc_100")
pytestmark = pytest.mark.xdist_group("enc_campaign")


@cache
def generated() -> list:
    return SPEC.generate(0, 40)


@pytest.mark.slow  # generating 40 runs builds 40 corridors of the cell
def test_every_run_is_on_the_cell_at_draught_6_m() -> None:
    for g in generated():
        chart = g.scenario.chart
        assert chart is not None and chart.files == ("US4MD81M",)
        assert (chart.draught_m, chart.under_keel_clearance_m) == (6.0, 1.0)


def test_the_lanes_follow_the_deep_water() -> None:
    waters = SPEC.generator.waters
    cell = read_cell(resolve_chart("US4MD81M"))
    frame = waters.chart.origin
    assert frame is not None
    deep = shapely.union_all([
        f.geometry for f in cell.features if f.object_class == "DEPARE"
        and f.depth_m is not None and f.depth_m >= 7.0 and f.geometry.geom_type == "Polygon"])
    deep_ned = to_ned(deep, frame)
    field = waters_field(waters)
    length = route_length(SPEC.generator, SPEC.campaign.duration)
    headings = set()
    for lane in waters.lanes:
        route = LineString(lane_route(lane, length))
        assert deep_ned.covers(route)  # charted 7 m or deeper all along
        assert min(h.polygon.distance(route) for h in field.hazards) > 500.0
        headings.add(round(math.cos(math.radians(lane.heading_deg))))
    assert headings == {1, -1}  # up and down the channel


@pytest.mark.slow
def test_targets_come_from_every_sector_and_keep_to_navigable_water() -> None:
    waters = SPEC.generator.waters
    field = waters_field(waters)
    sectors = set()
    for g in generated():
        init = g.scenario.own_ship.initial
        for t in g.scenario.targets:
            bearing = math.degrees(math.atan2(t.east - init.east, t.north - init.north))
            relative = (bearing - init.heading_deg) % 360.0
            sectors.add(int(((relative + 45.0) % 360.0) // 90.0))  # ahead, stbd, astern, port
            course = math.radians(t.course_deg)
            start = np.array([t.north, t.east])
            end = start + t.speed * SPEC.campaign.duration * np.array(
                [math.cos(course), math.sin(course)])
            track = LineString([start, end])
            assert all(h.polygon.distance(track) >= waters.target_clearance_m - 1e-6
                       for h in field.hazards)
    assert sectors == {0, 1, 2, 3}


@pytest.mark.slow
@pytest.mark.acados
@pytest.mark.parametrize("encounter", ["crossing_give_way", "head_on", "overtaken"])
def test_a_run_of_each_kind_ends_clear(encounter: str) -> None:
    run = next(g for g in generated() if g.targets[0].encounter == encounter)
    s = run_summary(run_scenario(run.scenario))
    assert s["collision"] is False and s.get("domain_violations", 0) == 0
    assert s["grounding"] is False and s["grounded_samples"] == 0
