"""The scale benchmark's scenarios and growth fit (no closed loop: those are benchmarks)."""

from __future__ import annotations

import math

import pytest

from vesselmpc.benchmarks.scale import growth_per_target, scale_scenario
from vesselmpc.scenario.loader import validate_scenario


@pytest.mark.parametrize("domain", ["circle", "ellipse"])
@pytest.mark.parametrize(("mode", "slots"), [("source", 10), ("planned", 5)])
def test_thirty_targets_share_the_modes_slots(domain: str, mode: str, slots: int) -> None:
    sc = validate_scenario(scale_scenario(domain, 30, mode))
    assert len(sc.targets) == 30 and len({t.id for t in sc.targets}) == 30
    assert sc.collision is not None and sc.collision.max_slots is None
    assert sc.collision.build(30).max_targets == sc.collision.slot_cap == slots
    assert sc.collision.build(3).max_targets == 3  # fewer targets: one slot each


def test_max_slots_set_in_the_file_wins_over_the_modes_default() -> None:
    raw = scale_scenario("circle", 30, "planned")
    raw["collision"]["max_slots"] = 12
    sc = validate_scenario(raw)
    assert sc.collision is not None and sc.collision.build(30).max_targets == 12


def test_targets_meet_the_route_inside_the_run() -> None:
    sc = validate_scenario(scale_scenario("circle", 20))
    own_course = math.radians(45.0)
    for target in sc.targets[1:]:
        assert target.north is not None and target.east is not None
        assert target.course_deg is not None
        # where the target crosses own route line: ahead of own ship, before the end
        c = math.radians(target.course_deg)
        # solve p + s * d_target = r * d_own for r (distance along own route)
        dn, de = math.cos(c), math.sin(c)
        on, oe = math.cos(own_course), math.sin(own_course)
        det = on * (-de) - oe * (-dn)
        r = (target.north * (-de) - target.east * (-dn)) / det
        assert 0.0 < r < 5.5814 * sc.scenario.duration


def test_growth_fit_of_linear_medians() -> None:
    g = growth_per_target([1, 5, 10, 20, 30], [1.0 + 0.5 * n for n in (1, 5, 10, 20, 30)])
    assert g["ms_per_target"] == pytest.approx(0.5)
    assert g["intercept_ms"] == pytest.approx(1.0)
    assert g["r2"] == pytest.approx(1.0)
    bent = growth_per_target([1, 5, 10, 20, 30], [float(n) ** 2 for n in (1, 5, 10, 20, 30)])
    assert bent["r2"] < 0.99


def _run_figures(targets: int, p99: float, peak: float, violations: int = 0,
                 collision: bool = False, planner_ms: float = 0.0) -> dict:  # type: ignore[type-arg]
    timing = {"median": 1.0, "p99": p99, "max": peak}
    both = {"median": 1.0 + planner_ms, "p99": p99 + planner_ms, "max": peak + planner_ms}
    return {"targets": targets, "controller_step_ms": timing,
            "controller_step_cpu_ms": timing, "step_with_planner_ms": both,
            "domain_violations": violations, "collision": collision, "fallback_steps": 0}


def test_acceptance_applies_issue_13_bounds() -> None:
    from vesselmpc.benchmarks.scale import acceptance

    runs = {"circle_10": _run_figures(10, 9.0, 45.0), "ellipse_30": _run_figures(30, 29.0, 99.0),
            "circle_5": _run_figures(5, 80.0, 200.0)}  # no step bound below 10 targets
    assert acceptance({"runs": runs})["passed"]
    slow = acceptance({"runs": {**runs, "ellipse_10": _run_figures(10, 11.0, 45.0)}})
    assert not slow["passed"] and not slow["runs"]["ellipse_10"]["p99_wall"]
    assert slow["runs"]["ellipse_10"]["max_wall"]
    unsafe = acceptance({"runs": {"circle_30": _run_figures(30, 5.0, 20.0, violations=3)}})
    assert not unsafe["passed"] and not unsafe["runs"]["circle_30"]["domain_violations"]
    # the step plus the planner of its sample is held to the same bounds, and reported
    planned = acceptance({"runs": {"circle_10": _run_figures(10, 9.0, 45.0, planner_ms=4.0)}})
    assert planned["passed"]
    assert planned["with_planner"]["circle_10"] == {"p99": False, "max": True}
