"""Acceptance of the tracking NMPC on the source's section 6.3 scenarios (acados)."""

import numpy as np
import pytest

from vesselmpc.evaluation.summary import run_summary
from vesselmpc.paths import resolve_scenario
from vesselmpc.scenario.loader import load_scenario
from vesselmpc.sim.recording import SimulationRecord
from vesselmpc.sim.runner import run_scenario

pytestmark = [pytest.mark.slow, pytest.mark.acados]


@pytest.mark.parametrize("name", ["tracking_straight_disturbed", "tracking_circle_disturbed"])
def test_observer_removes_the_steady_offset(name: str, tmp_path) -> None:  # type: ignore[no-untyped-def]
    path = resolve_scenario(name)
    ndo = run_scenario(load_scenario(path))
    plain = run_scenario(load_scenario(path, ["controller.observer.enabled=false"]))
    a, b = run_summary(ndo), run_summary(plain)
    assert ndo.t[-1] >= 1000.0
    assert a["steady_state_position_error_m"] < 0.05  # the source: < 0.4 m; R1: 0.63 m
    assert b["steady_state_position_error_m"] >= 10 * max(a["steady_state_position_error_m"],
                                                          1e-3)
    assert a["integral_tracking_error"] < b["integral_tracking_error"]
    # transverse disturbance: the heading settles at a sideslip while the course tracks
    assert abs(a["steady_state_sideslip_deg"]) > 0.3
    assert a["steady_state_course_error_deg"] < 0.05
    assert a["steady_state_heading_error_deg"] > 0.3
    for s in (a, b):
        assert s["solver_failures"] == 0
        assert s["max_input_bound_violation"] <= 1e-6
    # the observer's estimate converges to the true bias
    np.testing.assert_allclose(ndo.b_hat[-1], ndo.b_true[-1], rtol=1e-3, atol=1.0)
    ndo.save(tmp_path / "r")
    again = SimulationRecord.load(tmp_path / "r")
    np.testing.assert_array_equal(again.fine_x, ndo.fine_x)
    assert again.limits == ndo.limits
