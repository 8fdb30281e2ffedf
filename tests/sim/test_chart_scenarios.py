"""The shipped chart scenarios in closed loop (acados): no grounding on the 0.1 s grid,
no domain violation, no failed solve; the island blocks the starboard alteration."""

from functools import cache
from pathlib import Path
from typing import Any

import numpy as np
import pytest

from vesselmpc.conventions import StateIndex
from vesselmpc.evaluation.summary import run_summary
from vesselmpc.paths import resolve_scenario
from vesselmpc.scenario.loader import load_scenario
from vesselmpc.sim.runner import run_scenario

# one worker runs the module, so each shipped scenario runs once for all its tests
pytestmark = [pytest.mark.slow, pytest.mark.acados, pytest.mark.xdist_group("chart_scenarios")]


@cache
def run(name: str) -> tuple[dict[str, Any], dict[str, Any]]:
    """The summary and the planner's log of shipped scenario ``name`` (run once; read
    only)."""
    record = run_scenario(load_scenario(resolve_scenario(name)))
    return run_summary(record), record.planner


@pytest.mark.parametrize("name", ["chart_harbour_approach", "chart_narrow_channel",
                                  "chart_island_crossing"])
def test_no_grounding_no_violation(name: str) -> None:
    s, _ = run(name)
    assert s["grounding"] is False
    assert s["grounded_samples"] == 0
    # the hull stays clear of the charted hazards (the NMPC keeps the buffered zone)
    assert s["min_obstacle_clearance_m"] > 0.0
    assert s.get("domain_violations", 0) == 0
    assert s["solver_failures"] == 0
    assert s["last_resort_steps"] == 0


def test_island_blocks_the_starboard_alteration() -> None:
    s, planner = run("chart_island_crossing")
    decisions = planner["decisions"]
    manoeuvres = [d for d in decisions if d["manoeuvring"]]
    assert manoeuvres, "the give-way ship must act"
    # the first action is a substantial speed reduction on the route's course
    assert manoeuvres[0]["course_offset_deg"] == 0.0
    assert manoeuvres[0]["speed_factor"] <= 0.5
    # never to starboard (onto the island), never to port (rules 15, 17(c)): the
    # give-way ship lets the target pass ahead by slowing down
    assert all(d["course_offset_deg"] == 0.0 for d in manoeuvres)
    assert s["first_course_change"] is None
    assert s["grounding"] is False
    assert s["domain_violations"] == 0


def test_narrow_channel_meets_port_to_port_on_the_starboard_side() -> None:
    # rule 9 and 14: the eastbound own ship keeps to the south (starboard) side of
    # the fairway through the narrows and the westbound ship passes port to port;
    # it does not cross to the other side (a port turn is a decision only when every
    # other behaviour is predicted to collide or run aground: the first step here,
    # where the waypoint target's straight prediction runs at the route)
    s, planner = run("chart_narrow_channel")
    (target,) = s["targets"]
    assert target["passing_side"] == "port"
    assert target["min_distance_m"] > 150.0
    port = [d for d in planner["decisions"] if d["t_s"] > 0.0 and d["course_offset_deg"] < 0.0]
    assert port == []
    # nor does it hold the stop of that first step once the port turn is ruled out: a
    # behaviour at full speed keeps clear from the next step (the speed reduction held
    # near land is held only while it is admissible)
    stops = [d["t_s"] for d in planner["decisions"] if d["speed_factor"] < 1.0]
    assert stops == [0.0]
    assert s["grounding"] is False and s["domain_violations"] == 0


def test_boxed_in_reports_and_stops_along_the_heading() -> None:
    # a 240 m channel and a faster ship coming down its centre line that does not
    # give way: no plan keeps both the shores and the domain (tests/sim/data)
    path = Path(__file__).parent / "data" / "chart_boxed_in.toml"
    record = run_scenario(load_scenario(path))
    s = run_summary(record)
    assert s["boxed_in"] is True
    assert s["boxed_in_steps"] == int(record.boxed_in.sum()) >= 10
    # every boxed-in step applied the safe action, and is counted as such
    assert np.all(record.last_resort[record.boxed_in])
    assert s["last_resort_steps"] >= s["boxed_in_steps"]
    # the violation it could not avoid is reported, not silent
    assert s["domain_violations"] > 0
    assert s["grounding"] is False
    # the longest run of boxed-in steps: the ship stops, on about the heading it had
    runs = np.flatnonzero(np.diff(np.concatenate([[0], record.boxed_in.astype(int), [0]])))
    starts, ends = runs[::2], runs[1::2]
    i = int(np.argmax(ends - starts))
    first, last = int(starts[i]), int(ends[i]) - 1
    assert last - first >= 10
    # the safe action takes the way off: stopped, or stopping, through the longest
    # run; it steers for the heading it began with, which a ship caught in a turn
    # overshoots (by up to 31 deg here: the turn's momentum with little way on; the
    # exact hold is tested with the controller alone, tests/control/
    # test_controller_faults.py)
    surge = record.x[first:last + 1, StateIndex.U]
    assert surge[-1] <= surge[0] + 0.05 and surge[-1] < 0.5
    heading = record.x[first:last + 1, StateIndex.PSI]
    drift = np.degrees(np.abs(np.angle(np.exp(1j * (heading - heading[0])))))
    assert drift.max() < 45.0
