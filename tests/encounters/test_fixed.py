"""Fixed encounters (``[fixed]``): targets cross own track where the case says."""

from __future__ import annotations

import math

import numpy as np
import pytest

from vesselmpc.campaign.config import load_campaign_spec, validate_campaign_spec
from vesselmpc.encounters.fixed import crossing_targets
from vesselmpc.errors import ConfigError


@pytest.mark.parametrize("ahead", [-300.0, 0.0, 150.0, 500.0])
def test_the_target_crosses_own_track_ahead_of_own_ship_at_tcpa(ahead: float) -> None:
    own_speed, tcpa = 5.0, 900.0
    (t,) = crossing_targets([(-90.0, 1.0, ahead)], own_speed, tcpa)
    c = math.radians(t.course_deg)
    at = np.array([t.north, t.east]) + t.speed * tcpa * np.array([math.cos(c), math.sin(c)])
    assert np.allclose(at, [own_speed * tcpa + ahead, 0.0], atol=1e-6)
    assert t.encounter == "crossing_give_way"
    # at right angles and equal speeds the CPA is the crossing offset over sqrt(2)
    assert t.dcpa == pytest.approx(abs(ahead) / math.sqrt(2.0), abs=1e-6)
    assert t.side == (1 if ahead >= 0.0 else -1)


def test_the_crossing_sweep_has_both_domains_and_its_offsets() -> None:
    generated = load_campaign_spec("seamanship_crossing").generate()
    assert len(generated) == 16
    assert [g.domain for g in generated[:2]] == ["circle", "ellipse"]
    dcpa = [g.targets[0].dcpa for g in generated[::2]]
    assert dcpa == pytest.approx([d / math.sqrt(2.0) for d in range(150, 501, 50)])
    # the fraction of the domain contact distance: R = 100 m for circles
    assert generated[0].targets[0].dcpa_fraction == pytest.approx(150.0 / math.sqrt(2) / 100)
    assert len({g.run_id for g in generated}) == 16


def test_fixed_cases_are_checked() -> None:
    base = {"campaign": {"name": "x", "seed": 0, "runs": 2, "duration": 1600.0},
            "fixed": {"cases": [{"name": "a", "targets": [{"course_deg": -90.0}]}]}}
    with pytest.raises(ConfigError, match=r"campaign\.runs"):
        validate_campaign_spec(base)
    with pytest.raises(ConfigError, match=r"fixed\.tcpa"):
        validate_campaign_spec({**base, "campaign": {**base["campaign"], "runs": 1,
                                                     "duration": 1000.0}})
    with pytest.raises(ConfigError, match="unique"):
        validate_campaign_spec({**base, "fixed": {"cases": [
            {"name": "a", "targets": [{"course_deg": -90.0}]},
            {"name": "a", "targets": [{"course_deg": 180.0}]}]}})
    with pytest.raises(ConfigError, match="fixed"):
        validate_campaign_spec({**base, "campaign": {**base["campaign"], "runs": 1},
                                "imazu": {"cases": [1]}})
