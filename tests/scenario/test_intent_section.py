"""``[intent]`` and the targets' ``intent``/``planner`` keys: what is refused."""

from __future__ import annotations

from typing import Any

import pytest

from vesselmpc.errors import ConfigError
from vesselmpc.scenario.loader import validate_scenario


def _data(**target: Any) -> dict[str, Any]:
    return {"scenario": {"name": "s", "duration": 100.0},
            "reference": {"type": "waypoints", "waypoints": [[0, 0], [1000, 0]], "speed": 5},
            "own_ship": {"domain": {"radius": 50.0}},
            "collision": {"domain": "circle"}, "intent": {"exchange": True},
            "targets": [{"id": "T1", "north": 1000.0, "east": 0.0, "course_deg": 180.0,
                         "speed": 5.0, "controller": "nmpc", "avoid": True, **target}]}


def test_a_valid_intent_section_builds_its_settings() -> None:
    s = validate_scenario(_data(intent="liar", planner=True))
    assert s.intent is not None and s.intent.period == 30.0 and s.intent.exchange
    assert s.targets[0].intent == "liar" and s.targets[0].planner


@pytest.mark.parametrize(("change", "field"), [
    ({"intent": None, "target": {"intent": "liar"}}, "targets.0.intent"),
    ({"target": {"intent": "liar", "controller": "none", "avoid": False}},
     "targets.0.intent"),
    ({"collision": {"domain": "circle", "mode": "source"}}, "intent.exchange"),
    ({"target": {"planner": True, "avoid": False}}, "targets.0.planner: only"),
    ({"intent": {"waypoints": 16}}, "intent.waypoints"),
    ({"intent": {"periodd": 3}}, "intent.periodd"),
])
def test_what_cannot_work_is_an_error_naming_the_field(change: dict[str, Any],
                                                      field: str) -> None:
    data = _data(**change.pop("target", {}))
    data.update(change)
    if data.get("intent") is None:
        data.pop("intent")
    with pytest.raises(ConfigError) as err:
        validate_scenario(data)
    assert field in str(err.value)


def test_a_targets_own_check_names_its_field_path() -> None:
    with pytest.raises(ConfigError) as err:
        validate_scenario(_data(planner=True, avoid=False))
    assert err.value.field == "targets.0.planner"
    assert err.value.problem.startswith("only for a target with controller = 'nmpc'")


def test_no_broadcast_and_no_address_is_refused() -> None:
    data = _data()
    data["intent"] = {"exchange": True, "broadcast": False}
    with pytest.raises(ConfigError) as err:
        validate_scenario(data)
    assert err.value.field == "intent.broadcast"
    data["intent"]["addressed_to"] = [257900001]
    assert validate_scenario(data).intent.addressed_to == (257900001,)  # type: ignore[union-attr]
