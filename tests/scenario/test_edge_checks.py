"""Input checks at the edge: speeds the ship cannot make, numbers given with a unit,
angles in the wrong unit, misspelled keys and ``--set`` errors, each one line that
names the field as the user wrote it."""

from pathlib import Path

import pytest

from vesselmpc.campaign.config import load_campaign_spec
from vesselmpc.errors import ConfigError
from vesselmpc.paths import campaign_dir, scenario_dir
from vesselmpc.scenario.loader import load_scenario, validate_scenario

WAYPOINTS = """
[scenario]
name = "t"
duration = 100.0

[reference]
type = "waypoints"
waypoints = [[0.0, 0.0], [2000.0, 0.0]]
speed = 5.0
"""

TOP_SPEED = "the top speed of abdelaal2018 (11.2 m/s); speeds are in m/s"


def write(tmp_path: Path, text: str) -> Path:
    path = tmp_path / "s.toml"
    path.write_text(text)
    return path


def problem(data: dict[str, object]) -> str:
    with pytest.raises(ConfigError) as err:
        validate_scenario(data, source="f.toml")
    return str(err.value)


def base(**sections: object) -> dict[str, object]:
    data: dict[str, object] = {
        "scenario": {"name": "t", "duration": 100.0},
        "reference": {"type": "waypoints", "waypoints": [[0, 0], [2000, 0]], "speed": 5.0}}
    data.update(sections)
    return data


def test_knots_given_as_metres_per_second_are_refused(tmp_path: Path) -> None:
    path = write(tmp_path, WAYPOINTS.replace("speed = 5.0", "speed = 12"))
    with pytest.raises(ConfigError) as err:
        load_scenario(path)
    assert str(err.value) == (f"reference.speed: 12 m/s is above {TOP_SPEED} (12 kn would be "
                              f"6.17 m/s) (in {path})")
    # 11 m/s is within reach: accepted
    assert load_scenario(path, ["reference.speed=11"]).reference.speed == 11.0


@pytest.mark.parametrize("sections, field", [
    ({"own_ship": {"initial": {"surge": 12.0}}}, "own_ship.initial.surge"),
    ({"reference": {"type": "virtual_vessel", "initial": {"surge": 12.0}}},
     "reference.initial.surge"),
    ({"targets": [{"id": "a", "controller": "nmpc", "north": 1000.0, "east": 0.0,
                   "course_deg": 180.0, "speed": 12.0}]}, "targets.0.speed"),
])
def test_every_speed_the_ship_must_make_is_checked(sections: dict[str, object],
                                                   field: str) -> None:
    assert problem(base(**sections)).startswith(f"{field}: 12 m/s is above {TOP_SPEED}")


def test_the_top_speed_is_the_controllers_largest_surge_force() -> None:
    data = base(controller={"limits": {"tau_u_max": 100e3}})
    assert problem(data) == (
        "reference.speed: 5 m/s is above the top speed of abdelaal2018 (4.65 m/s at "
        "controller.limits.tau_u_max = 100000 N); speeds are in m/s (5 kn would be 2.57 m/s) "
        "(in f.toml)")


def test_a_scripted_target_moves_at_any_speed() -> None:
    target = {"id": "fast", "north": 3000.0, "east": 0.0, "course_deg": 180.0, "speed": 15.0}
    assert validate_scenario(base(targets=[target])).targets[0].speed == 15.0


def test_a_speed_with_a_unit_says_the_unit_is_m_s(tmp_path: Path) -> None:
    path = write(tmp_path, WAYPOINTS.replace("speed = 5.0", 'speed = "8 kn"'))
    with pytest.raises(ConfigError) as err:
        load_scenario(path)
    assert str(err.value) == ("reference.speed: '8 kn' is not a number: give the number "
                              f"alone, in m/s (8 kn is 4.12 m/s) (in {path})")


def test_an_angle_key_without_deg_points_to_the_deg_field() -> None:
    text = problem(base(own_ship={"initial": {"heading": 270}}))
    assert text == ("own_ship.initial.heading: unknown key (not part of the scenario schema; "
                    "did you mean heading_deg = 270? angles are in degrees here) (in f.toml)")


@pytest.mark.parametrize("sections, expected", [
    ({"controller": {"horizn": {"N": 20}}}, "controller.horizn: unknown key (not part of the "
     "scenario schema; did you mean horizon?)"),
    ({"controller": {"limits": {"tau_u_mx": 1e5}}}, "controller.limits.tau_u_mx: unknown key "
     "(not part of the scenario schema; did you mean tau_u_max or tau_u_min?)"),
    ({"reference": {"type": "waypoints", "waypoints": [[0, 0], [9, 9]], "speed": 3,
                    "strat_time": 5}},
     "reference.strat_time: unknown key (not part of the scenario schema; did you mean "
     "start_time?)"),
    ({"targets": [{"id": "a", "north": 1, "east": 1, "course_deg": 0, "sped": 3}]},
     "targets.0.sped: unknown key (not part of the scenario schema; did you mean speed?)"),
    ({"collision": {"planner": {"target_motion": {"windw": 30}}}},
     "collision.planner.target_motion.windw: unknown key (not part of the scenario schema; "
     "did you mean window?)"),
    ({"controler": {}}, "controler: unknown key (not part of the scenario schema; did you "
     "mean controller?)"),
    ({"controller": {"zzz": 1}}, "controller.zzz: unknown key (not part of the scenario "
     "schema)"),
])
def test_unknown_keys_get_did_you_mean(sections: dict[str, object], expected: str) -> None:
    assert problem(base(**sections)) == f"{expected} (in f.toml)"


@pytest.mark.parametrize("assignment, expected", [
    ("controller.horizn=20", "--set controller.horizn=20: unknown key controller.horizn (not "
     "part of the scenario schema; did you mean horizon?)"),
    ("reference.speed=12", f"--set reference.speed=12: 12 m/s is above {TOP_SPEED} (12 kn "
     "would be 6.17 m/s)"),
    ('reference.speed="8 kn"', "--set reference.speed=\"8 kn\": '8 kn' is not a number: give "
     "the number alone, in m/s (8 kn is 4.12 m/s)"),
    ("own_ship.initial={heading=270}", "--set own_ship.initial={heading=270}: "
     "own_ship.initial.heading: unknown key (not part of the scenario schema; did you mean "
     "heading_deg = 270? angles are in degrees here)"),
    ("targets.2.speed=1", "--set targets.2.speed=1: targets.2: index 2 out of range (list "
     "has 1 items)"),
])
def test_a_set_error_names_the_option(tmp_path: Path, assignment: str, expected: str) -> None:
    path = write(tmp_path, WAYPOINTS + "[[targets]]\nid = 'a'\nnorth = 3000.0\neast = 0.0\n"
                 "course_deg = 180.0\nspeed = 4.0\n")
    with pytest.raises(ConfigError) as err:
        load_scenario(path, [assignment])
    assert str(err.value) == expected


def test_a_file_error_beside_a_set_one_still_names_the_file(tmp_path: Path) -> None:
    path = write(tmp_path, WAYPOINTS + "[own_ship]\nvesel = 'abdelaal2018'\n")
    with pytest.raises(ConfigError) as err:
        load_scenario(path, ["controller.horizn=20"])
    assert str(err.value) == (
        "--set controller.horizn=20: unknown key controller.horizn (not part of the scenario "
        "schema; did you mean horizon?); also own_ship.vesel: unknown key (not part of the "
        f"scenario schema; did you mean vessel?) (in {path})")
    with pytest.raises(ConfigError) as err:
        load_scenario(path)
    assert err.value.field == "own_ship.vesel"


def test_every_shipped_scenario_and_campaign_passes_the_checks() -> None:
    for path in sorted(scenario_dir().glob("*.toml")):
        load_scenario(path)
    campaigns = sorted(campaign_dir().glob("*.toml"))
    assert len(campaigns) >= 8
    for path in campaigns:
        spec = load_campaign_spec(path)
        assert len(spec.generate()) >= spec.campaign.runs  # every run validates


def test_a_generator_own_speed_above_the_top_speed_is_refused() -> None:
    from vesselmpc.campaign.config import validate_campaign_spec
    from vesselmpc.validation import read_toml

    data = read_toml(campaign_dir() / "smoke_6.toml")
    data.setdefault("generator", {})["own_speed"] = 12.0
    with pytest.raises(ConfigError) as err:
        validate_campaign_spec(data, "c.toml")
    assert str(err.value) == (f"generator.own_speed: 12 m/s is above {TOP_SPEED} (12 kn would "
                              "be 6.17 m/s) (in c.toml)")


def test_a_check_across_sections_names_its_field_and_the_option(tmp_path: Path) -> None:
    path = write(tmp_path, WAYPOINTS + "[own_ship]\nvessel = 'abdelaal2018_ful'\n")
    with pytest.raises(ConfigError) as err:
        load_scenario(path)
    assert str(err.value).startswith("own_ship.vessel: unknown vessel 'abdelaal2018_ful' "
                                     "(did you mean abdelaal2018_full?); choose one of")
    with pytest.raises(ConfigError) as err:
        load_scenario(write(tmp_path, WAYPOINTS), ["own_ship.vessel=abdelaal2018_ful"])
    assert err.value.field == "--set own_ship.vessel=abdelaal2018_ful"
    assert err.value.problem.startswith("unknown vessel 'abdelaal2018_ful' (did you mean")
