"""Chart campaigns (``[generator.waters]``): encounters placed on a lane of the chart,
the geometry relative to own ship kept, every target's track in navigable water."""

from __future__ import annotations

import math

import numpy as np
import pytest
from shapely.geometry import LineString

from vesselmpc.campaign.config import load_campaign_spec
from vesselmpc.encounters.generator import generate_scenario
from vesselmpc.encounters.settings import GeneratorConfig
from vesselmpc.encounters.waters import waters_field

SPEC = load_campaign_spec("chart_100")


@pytest.fixture(scope="module")
def generated() -> list:
    return SPEC.generate(0, 30)


def test_runs_start_on_a_lane_with_the_chart(generated: list) -> None:
    lanes = {(lane.north, lane.east, lane.heading_deg) for lane in SPEC.generator.waters.lanes}
    used = set()
    for g in generated:
        init = g.scenario.own_ship.initial
        used.add((init.north, init.east, init.heading_deg))
        assert g.scenario.chart is not None and g.scenario.chart.files == ("fjord_approach",)
    assert used == lanes  # 30 runs draw both lanes


def test_targets_keep_clear_of_every_hazard(generated: list) -> None:
    waters = SPEC.generator.waters
    field = waters_field(waters)
    duration = SPEC.campaign.duration
    for g in generated:
        for t in g.scenario.targets:
            course = math.radians(t.course_deg)
            start = np.array([t.north, t.east])
            end = start + t.speed * duration * np.array([math.cos(course), math.sin(course)])
            track = LineString([start, end])
            for hazard in field.hazards:
                assert hazard.polygon.distance(track) >= waters.target_clearance_m - 1e-6


def test_placement_keeps_the_encounter_geometry(generated: list) -> None:
    # the same draw without a chart: own ship at the origin heading north
    open_sea = GeneratorConfig.model_validate(
        {**SPEC.generator.model_dump(), "waters": None})
    compared = 0
    for g in generated[:10]:
        init = g.scenario.own_ship.initial
        h = math.radians(init.heading_deg)
        seen = g.targets[0]
        raw = generate_scenario(open_sea, SPEC.campaign.seed, g.index,
                                SPEC.campaign.duration).targets[0]
        if raw.encounter != seen.encounter or raw.tcpa != seen.tcpa:
            continue  # the chart rejected that draw: another one was kept
        rel = np.array([seen.north - init.north, seen.east - init.east])
        back = np.array([math.cos(h) * rel[0] + math.sin(h) * rel[1],
                         -math.sin(h) * rel[0] + math.cos(h) * rel[1]])
        np.testing.assert_allclose(back, [raw.north, raw.east], atol=1e-6)
        turn = (seen.course_deg - raw.course_deg - init.heading_deg + 180.0) % 360.0 - 180.0
        assert turn == pytest.approx(0.0, abs=1e-6)
        assert seen.bearing_deg == raw.bearing_deg and seen.speed == raw.speed
        compared += 1
    assert compared >= 3


def test_the_same_seed_gives_the_same_runs(generated: list) -> None:
    again = SPEC.generate(0, 5)
    assert [g.run_id for g in again] == [g.run_id for g in generated[:5]]


def test_chart_figures_in_the_summary() -> None:
    import pandas as pd

    from vesselmpc.campaign.results import RUN_FIELDS
    from vesselmpc.campaign.summary import format_summary, summarize

    names = [n for n, _ in RUN_FIELDS]
    rows = []
    for i, (enc, grounded, clear, boxed) in enumerate(
            [("head_on", False, 120.0, 0), ("head_on", True, 0.0, 0),
             ("overtaken", False, 300.0, 4)]):
        row = dict.fromkeys(names)
        row.update(run_id=f"r{i}", status="ok", encounter=enc, avoidable=True,
                   collision=False, domain_violation=False, grounding=grounded,
                   min_obstacle_clearance_m=clear, obstacle_escape_steps=1,
                   last_resort_steps=boxed, boxed_in_steps=boxed, solver_messages=0,
                   fallbacks=0)
        rows.append(row)
    runs = pd.DataFrame(rows, columns=names)
    targets = pd.DataFrame(columns=["run_id", "encounter", "domain", "collision",
                                    "domain_violation", "min_distance_m",
                                    *[c for c in names if c.startswith("score_")]])
    summary = summarize(runs, targets)
    chart = summary["chart"]
    assert chart["groundings"] == 1 and chart["runs"] == 3
    assert chart["min_obstacle_clearance_min_m"] == 0.0
    assert chart["boxed_in_steps"] == 4 and chart["boxed_in_runs"] == 1
    assert chart["per_encounter"]["head_on"]["groundings"] == 1
    assert chart["per_encounter"]["overtaken"]["min_obstacle_clearance_median_m"] == 300.0
    text = format_summary(summary)
    assert "| all | 3 | 1 | 0 |" in text and "4 (1) |" in text
