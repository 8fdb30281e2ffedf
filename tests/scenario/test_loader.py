import math
from pathlib import Path

import pytest

from vesselmpc.errors import ConfigError
from vesselmpc.models.parameters import DiagonalParameters, FullParameters
from vesselmpc.paths import scenario_dir
from vesselmpc.scenario.loader import apply_override, load_scenario, parse_value, validate_scenario
from vesselmpc.sim.build import build_description, resolve_vessel

BASE = """
[scenario]
name = "t"
duration = 100.0

[reference]
type = "virtual_vessel"
"""


# A scenario whose own ship is a user-defined vessel "mine".
USER_VESSEL = BASE + """
[own_ship]
vessel = "mine"

[vessels.mine]
length = 20.0
beam = 6.0
diagonal = { m11 = 5e4, m22 = 1e5, m33 = 1e7, d11 = 1e4, d22 = 5e4, d33 = 1e6 }
limits = { tau_u_min = -1e4, tau_u_max = 1e5, tau_r_min = -1e5, tau_r_max = 1e5 }
"""


def write(tmp_path: Path, text: str) -> Path:
    path = tmp_path / "s.toml"
    path.write_text(text)
    return path


def test_every_shipped_scenario_validates() -> None:
    files = sorted(scenario_dir().glob("*.toml"))
    assert len(files) >= 11
    for path in files:
        scenario = load_scenario(path)
        assert scenario.scenario.name == path.stem
        build_description(scenario)


def test_misspelled_key_names_the_field(tmp_path: Path) -> None:
    path = write(tmp_path, BASE + "[own_ship]\ninitial = { north = 1.0, heading_dgs = 3.0 }\n")
    with pytest.raises(ConfigError, match=r"own_ship\.initial\.heading_dgs: unknown key"):
        load_scenario(path)
    path = write(tmp_path, BASE + "[controler]\n")
    with pytest.raises(ConfigError, match=r"^controler: unknown key"):
        load_scenario(path)


def test_negative_mass_names_the_field(tmp_path: Path) -> None:
    text = USER_VESSEL.replace("m11 = 5e4", "m11 = -5.0")
    with pytest.raises(ConfigError, match=r"vessels\.mine\.diagonal\.m11: Input should be "
                                          r"greater than 0"):
        load_scenario(write(tmp_path, text))


def test_vessel_sections_are_the_runtime_parameter_sets(tmp_path: Path) -> None:
    scenario = load_scenario(write(tmp_path, USER_VESSEL))
    assert isinstance(scenario.vessels["mine"].diagonal, DiagonalParameters)
    assert resolve_vessel(scenario, "mine").dynamics is scenario.vessels["mine"].diagonal
    full = USER_VESSEL.replace(
        "diagonal = { m11 = 5e4, m22 = 1e5, m33 = 1e7, d11 = 1e4, d22 = 5e4, d33 = 1e6 }",
        "full = { m = 4e4, I_z = 8e6, X_udot = -1e4, Y_vdot = -6e4, N_rdot = -2e6, "
        "X_u = -1e4, Y_v = -5e4, N_r = -1e6 }")
    dynamics = resolve_vessel(load_scenario(write(tmp_path, full)), "mine").dynamics
    assert isinstance(dynamics, FullParameters)
    assert (dynamics.x_g, dynamics.Y_rdot, dynamics.N_v) == (0.0, 0.0, 0.0)  # runtime defaults


def test_vessel_section_errors_name_the_field(tmp_path: Path) -> None:
    with pytest.raises(ConfigError, match=r"vessels\.mine\.diagonal\.m12: unknown key"):
        load_scenario(write(tmp_path, USER_VESSEL.replace("m11 = 5e4", "m11 = 5e4, m12 = 1.0")))
    with pytest.raises(ConfigError, match=r"vessels\.mine: .*\[plant\.actuator\]"):
        load_scenario(write(tmp_path, USER_VESSEL.replace(
            "tau_r_max = 1e5 }", "tau_r_max = 1e5, time_constant_u = 2.0 }")))
    with pytest.raises(ConfigError,
                       match=r"vessels\.mine\.limits\.tau_u_min: must be below tau_u_max"):
        load_scenario(write(tmp_path, USER_VESSEL.replace("tau_u_min = -1e4", "tau_u_min = 2e5")))
    full = USER_VESSEL.replace(
        "diagonal = { m11 = 5e4, m22 = 1e5, m33 = 1e7, d11 = 1e4, d22 = 5e4, d33 = 1e6 }",
        "full = { m = 4e4, I_z = 8e6, X_udot = 5e4, Y_vdot = -6e4, N_rdot = -2e6, "
        "X_u = -1e4, Y_v = -5e4, N_r = -1e6 }")
    with pytest.raises(ConfigError, match=r"vessels\.mine\.full\.m - X_udot: must be a positive"):
        load_scenario(write(tmp_path, full))


def test_user_vessel_is_used(tmp_path: Path) -> None:
    text = USER_VESSEL
    scenario = load_scenario(write(tmp_path, text))
    spec = resolve_vessel(scenario, "mine")
    assert spec.geometry.length == 20.0 and spec.diagonal().m11 == 5e4
    assert build_description(scenario).limits.tau_u_max == 1e5
    with pytest.raises(ConfigError, match="unknown vessel 'theirs'"):
        load_scenario(write(tmp_path, text.replace('vessel = "mine"', 'vessel = "theirs"')))


def test_bad_values_name_the_field(tmp_path: Path) -> None:
    with pytest.raises(ConfigError, match=r"controller\.horizon\.steps"):
        load_scenario(write(tmp_path, BASE + "[controller]\nhorizon = { steps = 0 }\n"))
    with pytest.raises(ConfigError, match=r"reference\.speed"):
        load_scenario(write(tmp_path, BASE.replace(
            'type = "virtual_vessel"', 'type = "waypoints"\nwaypoints = [[0, 0], [1, 1]]\n'
            'speed = -2.0')))
    with pytest.raises(ConfigError, match=r"targets: ids must be unique"):
        load_scenario(write(tmp_path, BASE + "[[targets]]\nid='a'\nnorth=1\neast=1\n"
                            "course_deg=0\n[[targets]]\nid='a'\nnorth=2\neast=2\ncourse_deg=0\n"))


def test_collision_bounds_are_the_runtime_bounds(tmp_path: Path) -> None:
    """The schema's limits are the OCP's and the classifier's (one definition each)."""
    from vesselmpc.colav.colregs import SECTOR_LIMIT
    from vesselmpc.control.ocp import CHECK_POINTS, TARGET_SLOTS

    too_many = f"[collision]\nenabled = false\nmax_targets = {TARGET_SLOTS[1] + 1}\n"
    with pytest.raises(ConfigError, match=r"collision\.max_targets: Input should be less"):
        load_scenario(write(tmp_path, BASE + too_many))
    ok = (f"[collision]\nenabled = false\nmax_targets = {TARGET_SLOTS[1]}\n"
          f"check_points = {CHECK_POINTS[1]}\n")
    assert load_scenario(write(tmp_path, BASE + ok)).collision.max_targets == TARGET_SLOTS[1]
    wide = (f"[collision]\nenabled = false\n[collision.colregs]\n"
            f"head_on_sector_deg = {math.degrees(SECTOR_LIMIT)}\n")
    with pytest.raises(ConfigError, match=r"collision\.colregs\.head_on_sector_deg: Input "
                                          r"should be less than 90"):
        load_scenario(write(tmp_path, BASE + wide))
    zero = "[collision]\nenabled = false\n[collision.colregs]\nreciprocal_tolerance_deg = 0.0\n"
    assert load_scenario(write(tmp_path, BASE + zero)).collision.colregs.build() \
        .reciprocal_tolerance == 0.0  # the runtime accepts 0, so the schema does


def test_overrides(tmp_path: Path) -> None:
    path = write(tmp_path, BASE + "[[targets]]\nid='a'\nnorth=1\neast=1\ncourse_deg=0\n")
    scenario = load_scenario(path, ["controller.observer.enabled=false", "targets.0.speed=4.5",
                                    "environment.bias.type=constant",
                                    "environment.bias.value=[1.0, 2.0, 3.0]"])
    assert scenario.controller.observer.enabled is False
    assert scenario.targets[0].speed == 4.5
    assert scenario.environment.bias is not None
    with pytest.raises(ConfigError, match=r"^--set controller\.observer\.enabeld=false: "
                       r"unknown key controller\.observer\.enabeld .*did you mean enabled\?"):
        load_scenario(path, ["controller.observer.enabeld=false"])
    with pytest.raises(ConfigError, match=r"^--set targets\.3\.speed=1: targets\.3: index 3 "
                       r"out of range"):
        load_scenario(path, ["targets.3.speed=1"])
    with pytest.raises(ConfigError, match=r"expected key\.path=value"):
        apply_override({}, "controller.observer.enabled")
    assert parse_value("[1, 2]") == [1, 2] and parse_value("abc") == "abc"
    assert parse_value("true") is True and parse_value("2e3") == 2000.0


def test_validate_mapping_directly() -> None:
    scenario = validate_scenario({"scenario": {"name": "x", "duration": 10},
                                  "reference": {"type": "waypoints",
                                                "waypoints": [[0, 0], [100, 0]], "speed": 3}})
    assert scenario.reference.type == "waypoints"
