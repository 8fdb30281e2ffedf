"""A target that turns unannounced towards own ship, in closed loop (planned mode,
robust tightening, the robustness campaign's plant mismatch and noise; acados).

Run 183 of ``robust_200``: T1 overtakes from astern at 10.4 m/s and turns 38 deg to
starboard at about 1.6 deg/s onto the track own ship took for it. With the NMPC's slots
at constant velocity (the planner alone predicting the turn) own ship crossed ahead of
the turned target at 8 m/s and T1 entered its domain (97.5 m against R = 100 m); with
the slots predicting the planner's detected turn it keeps the domain within the speed
envelope.
"""

from __future__ import annotations

import pytest

from vesselmpc.campaign.config import load_campaign_spec
from vesselmpc.evaluation.summary import run_summary
from vesselmpc.sim.runner import run_scenario

pytestmark = [pytest.mark.slow, pytest.mark.acados]


def test_an_overtaker_turning_onto_own_track_is_kept_out_of_the_domain() -> None:
    (run,) = load_campaign_spec("robust_200").generate(start=183, runs=1)
    scenario = run.scenario
    assert scenario.collision is not None and scenario.collision.robust.enabled
    assert scenario.collision.mode == "planned"
    assert scenario.collision.planner.target_motion.in_slots
    turn = scenario.targets[0].manoeuvres[0]
    assert turn.course_change_deg > 30.0  # the unannounced starboard turn
    s = run_summary(run_scenario(scenario))
    assert s["collision"] is False and s["domain_violations"] == 0
    assert s["min_clearance_m"] > 0.0
    # no dash ahead of the overtaker: surge within 1.3 x the route speed (5 m/s)
    assert s["surge_range_m_s"][1] < 1.3 * 5.0
