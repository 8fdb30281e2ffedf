"""The Imazu suite: 22 cases, all ships meet at one point at one time."""

import math

import numpy as np
import pytest

from vesselmpc.campaign.config import load_campaign_spec
from vesselmpc.encounters.imazu import IMAZU_CASES, case_targets
from vesselmpc.errors import ConfigError


def test_case_counts() -> None:
    assert sorted(IMAZU_CASES) == list(range(1, 23))
    sizes = [len(IMAZU_CASES[c]) for c in range(1, 23)]
    assert sizes[:4] == [1] * 4 and sizes[4:11] == [2] * 7 and sizes[11:] == [3] * 11


@pytest.mark.parametrize("case", range(1, 23))
def test_every_target_meets_own_ship_at_the_same_point_and_time(case: int) -> None:
    own_speed, tcpa = 5.0, 900.0
    meet = np.array([own_speed * tcpa, 0.0])
    for t in case_targets(case, own_speed, tcpa):
        c = math.radians(t.course_deg)
        at = np.array([t.north, t.east]) + t.speed * tcpa * np.array([math.cos(c), math.sin(c)])
        assert np.allclose(at, meet, atol=1e-6)
        # and not before: the relative motion has its CPA (distance 0) exactly at tcpa
        rel_p = np.array([t.north, t.east])
        rel_v = t.speed * np.array([math.cos(c), math.sin(c)]) - np.array([own_speed, 0.0])
        assert math.isclose(-float(rel_p @ rel_v) / float(rel_v @ rel_v), tcpa, rel_tol=1e-9)


def test_the_classic_single_encounters() -> None:
    kinds = [case_targets(c, 5.0, 900.0)[0].encounter for c in (1, 2, 3, 4)]
    assert kinds == ["head_on", "crossing_give_way", "overtaking", "crossing_stand_on"]


def test_campaign_file_has_44_runs_with_both_domains() -> None:
    spec = load_campaign_spec("imazu_22")
    generated = spec.generate()
    assert len(generated) == 44
    assert [g.domain for g in generated[:2]] == ["circle", "ellipse"]
    assert all(g.scenario.collision is not None
               and g.scenario.collision.mode == "planned" for g in generated)
    assert len({g.run_id for g in generated}) == 44
    assert "Imazu case 13" in generated[24].scenario.scenario.description


def test_run_count_must_match_the_cases() -> None:
    from vesselmpc.campaign.config import validate_campaign_spec

    with pytest.raises(ConfigError, match=r"campaign\.runs"):
        validate_campaign_spec({"campaign": {"name": "x", "seed": 0, "runs": 3,
                                             "duration": 1600.0},
                                "imazu": {"cases": [1, 2]}})
