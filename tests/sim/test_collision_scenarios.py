"""Acceptance of collision avoidance on the source's chapter 7 scenarios (acados)."""

import numpy as np
import pytest

from vesselmpc.evaluation.summary import run_summary
from vesselmpc.paths import resolve_scenario
from vesselmpc.scenario.loader import load_scenario
from vesselmpc.sim.recording import label_codes
from vesselmpc.sim.runner import run_scenario

pytestmark = [pytest.mark.slow, pytest.mark.acados]

SCENARIOS = ["headon_circle", "overtaking_circle", "crossing_circle", "headon_ellipse",
             "overtaking_ellipse", "crossing_ellipse"]


def summary(name: str, *overrides: str) -> dict:  # type: ignore[type-arg]
    return run_summary(run_scenario(load_scenario(resolve_scenario(name), list(overrides))))


@pytest.mark.parametrize("name", SCENARIOS)
@pytest.mark.parametrize("observer", ["true", "false"])
def test_domains_hold_on_the_fine_grid(name: str, observer: str) -> None:
    s = summary(name, f"controller.observer.enabled={observer}")
    assert s["domain_violations"] == 0
    assert s["collision"] is False
    assert s["min_clearance_m"] > 0.0
    (target,) = s["targets"]
    # head-on and crossing give way to starboard; overtaking passes the target's starboard
    # side: in every case the target passes on own PORT side
    assert target["passing_side"] == "port"
    assert s["first_course_change"] == "starboard"
    # back on the reference (position error < 1 m) within 600 s of the closest approach
    assert s["return_to_reference_after_cpa_s"] is not None
    assert s["return_to_reference_after_cpa_s"] < 600.0
    assert s["solver_failures"] == 0


def test_circle_head_on_clearance_without_waste() -> None:
    s = summary("headon_circle")
    assert 100.0 <= s["min_distance_m"] < 1.3 * 100.0  # source: 102 m for R = 100 m


def test_disturbed_encounter_keeps_the_domain() -> None:
    s = summary("crossing_circle", "environment.bias.type=constant",
                "environment.bias.value=[14e3, -10e3, 5e3]")
    assert s["domain_violations"] == 0 and s["collision"] is False


def test_multi_target_labels_and_safety() -> None:
    # the NMPC's own classifier (source mode)
    s = summary("multi_target", "collision.mode=source")
    assert s["domain_violations"] == 0 and s["collision"] is False
    labels = {t["id"]: {label for _, label in t["labels"]} - {"safe"} for t in s["targets"]}
    assert labels == {"T1": {"head_on"}, "T2": {"crossing_give_way"},
                      "T3": {"crossing_stand_on"}}


def test_multi_target_planned() -> None:
    # the planner (default mode) labels what it acts on; the head-on and the give-way
    # target pass on own port side (T3, the stand-on case, passes ahead clear of the
    # preferred distance and is never a risk)
    rec = run_scenario(load_scenario(resolve_scenario("multi_target")))
    s = run_summary(rec)
    assert s["domain_violations"] == 0 and s["collision"] is False
    labels = {t["id"]: {label for _, label in t["labels"]} - {"safe"} for t in s["targets"]}
    assert labels["T1"] == {"head_on"} and labels["T2"] == {"crossing_give_way"}
    # one label per target: the plotted codes are the summary's (planner's) labels, the
    # NMPC's internal classifier is recorded apart
    history = {t["id"]: [(t_s, label) for t_s, label in t["labels"]] for t in s["targets"]}
    assert np.array_equal(rec.situation, label_codes(history, [t.id for t in rec.targets],
                                                     rec.t))
    assert rec.nmpc_situation.shape == rec.situation.shape
    # T3 (crossing from port on the route) may be labelled give-way late: the one
    # alteration for T1 and T2, held until T2 (slow, crossing from starboard) is past,
    # takes own ship 1.7 km east of her route, and T3 then crosses from starboard
    assert labels["T3"] <= {"crossing_stand_on", "crossing_give_way"}
    assert s["first_course_change"] == "starboard"
    # one course alteration for both, held until each is past (issue 27)
    assert s["course_alterations"] == 1
    assert [t["held"] for t in s["targets"][:2]] == [True, True]
    assert [t["passing_side"] for t in s["targets"][:2]] == ["port", "port"]


def test_targets_with_their_own_nmpc() -> None:
    # the source's head-on setting: the target tracks with NMPC, without avoidance
    s = summary("headon_circle", "targets.0.controller=nmpc")
    assert s["domain_violations"] == 0 and s["collision"] is False
    assert s["targets"][0]["passing_side"] == "port"
    # a crossing where the stand-on target runs its own avoidance too
    s = summary("crossing_circle", "targets.0.controller=nmpc", "targets.0.avoid=true")
    assert s["domain_violations"] == 0 and s["collision"] is False
    assert s["targets"][0]["passing_side"] == "port"


def test_target_inside_the_domain_keeps_the_ocp_solvable() -> None:
    """A target that appears inside the domain: reported, and the ship opens the range."""
    import numpy as np

    from vesselmpc.sim.recording import SimulationRecord

    scenario = load_scenario(resolve_scenario("headon_circle"), [
        "scenario.duration=300", "targets.0.north=60.0", "targets.0.east=0.0",
        "targets.0.course_deg=45.0", "targets.0.speed=4.0"])
    record: SimulationRecord = run_scenario(scenario)
    s = run_summary(record)
    # no fallback plan; a step rescued by the converging solver is a solver failure
    # of the real-time iteration and counted as one (issue 10)
    assert s["fallback_steps"] == 0
    assert s["solver_failures"] == s["rescued_steps"] + s["fallback_steps"]
    assert record.constraint_slack[0] > 0.0  # the violation is reported ...
    assert s["infeasible_steps"] >= 1
    d = np.hypot(*(record.fine_x[:, :2] - record.targets_fine[0][:, :2]).T)
    assert d[-1] > 100.0  # ... and the ship gets out of the domain
    assert record.constraint_slack[-1] <= 1e-4
