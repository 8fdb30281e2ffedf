from pathlib import Path
from typing import Literal

import pytest
from pydantic import BaseModel, ConfigDict, Field, field_validator

from vesselmpc.errors import ConfigError
from vesselmpc.validation import read_toml, validate_model


class Leg(BaseModel):
    model_config = ConfigDict(extra="forbid")
    speed: float

    @field_validator("speed")
    @classmethod
    def _positive(cls, value: float) -> float:
        if value <= 0:
            raise ConfigError("leg.speed", f"must be > 0 m/s, got {value:g}")
        return value


class Route(BaseModel):
    model_config = ConfigDict(extra="forbid")
    name: str
    legs: list[Leg]


def test_every_error_is_reported_with_its_field() -> None:
    with pytest.raises(ConfigError) as err:
        validate_model(Route, {"legs": [{"speed": 1.0, "sped": 2.0}]}, source="r.toml",
                       root="<route>", schema="route")
    assert err.value.field == "name"
    assert err.value.problem == ("required field is missing; also legs.0.sped: unknown key "
                                 "(not part of the route schema; did you mean speed?) "
                                 "(in r.toml)")


def test_a_config_error_raised_inside_a_validator_keeps_its_field() -> None:
    with pytest.raises(ConfigError) as err:
        validate_model(Route, {"name": "a", "legs": [{"speed": -1.0}]}, source="r.toml",
                       root="<route>", schema="route")
    assert err.value.field == "leg.speed"
    assert err.value.problem == "must be > 0 m/s, got -1 (in r.toml)"


def test_valid_data_gives_the_model_and_bad_toml_names_the_file(tmp_path: Path) -> None:
    route = validate_model(Route, {"name": "a", "legs": [{"speed": 2.0}]}, source="-",
                           root="<route>", schema="route")
    assert route.legs[0].speed == 2.0
    bad = tmp_path / "bad.toml"
    bad.write_text("name = ")
    with pytest.raises(ConfigError, match=r"bad\.toml: not valid TOML"):
        read_toml(bad)


class Stop(BaseModel):
    model_config = ConfigDict(extra="forbid")
    kind: Literal["stop"]
    wait_time: float = 0.0


class Trip(BaseModel):
    model_config = ConfigDict(extra="forbid")
    plan: dict[str, Route] = {}
    end: Stop | Route | None = None
    course_deg: float = 0.0
    top_speed: float = Field(default=1.0, alias="max_speed")


@pytest.mark.parametrize("data, expected", [
    ({"plan": {"a": {"name": "a", "legs": [{"sped": 1}]}}},
     "plan.a.legs.0.sped: unknown key (not part of the trip schema; did you mean speed?)"),
    ({"end": {"kind": "stop", "wait_tme": 1}},
     "end.Stop.wait_tme: unknown key (not part of the trip schema; did you mean wait_time?)"),
    ({"course": 90}, "course: unknown key (not part of the trip schema; did you mean "
     "course_deg = 90? angles are in degrees here)"),
    ({"max_sped": 2}, "max_sped: unknown key (not part of the trip schema; did you mean "
     "max_speed?)"),
    ({"course_deg": "90 deg"}, "course_deg: '90 deg' is not a number: give the number alone, "
     "in deg"),
    ({"max_speed": "3 knots"}, "max_speed: '3 knots' is not a number: give the number alone, "
     "in m/s (3 kn is 1.54 m/s)"),
])
def test_unknown_keys_and_numbers_as_text_get_hints(data: dict[str, object],
                                                    expected: str) -> None:
    """Close names (aliases too) of the section the key is in, through dicts, lists and
    unions; a number given with its unit names the unit the field takes."""
    with pytest.raises(ConfigError) as err:
        validate_model(Trip, data, source="t.toml", root="<trip>", schema="trip")
    assert expected in str(err.value), str(err.value)
