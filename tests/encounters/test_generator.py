"""Encounter generator: reproducibility, geometry by construction, the avoidable flag."""

from __future__ import annotations

import json
import math
import tomllib
from pathlib import Path
from typing import Any

import numpy as np
import pytest

from vesselmpc.campaign.config import load_campaign_spec, validate_campaign_spec
from vesselmpc.colav.colregs import classify_geometry
from vesselmpc.colav.cpa import closest_approach
from vesselmpc.colav.track import TargetTrack
from vesselmpc.conventions import wrap_angle
from vesselmpc.encounters.avoidability import check_avoidable, contact_distance, late_escape
from vesselmpc.encounters.generator import generate_scenario, generate_scenarios, write_scenarios
from vesselmpc.encounters.settings import (
    ENCOUNTER_TYPES,
    AvoidabilityConfig,
    DomainSizes,
    GeneratorConfig,
)
from vesselmpc.errors import ConfigError
from vesselmpc.evaluation.seamanship import BACK_ON_ROUTE_S
from vesselmpc.models.library import get_vessel
from vesselmpc.paths import campaign_dir
from vesselmpc.planning.settings import PlannerSettings
from vesselmpc.scenario import toml_writer
from vesselmpc.scenario.loader import load_scenario

CFG = GeneratorConfig(min_targets=1, max_targets=3, domains=["circle", "ellipse"])
DURATION = CFG.tcpa[1] + CFG.post_cpa  # s: the shortest run the default draws fit in
SPEC = get_vessel("abdelaal2018")


def test_same_seed_same_scenarios_and_runs_are_independent_of_the_count() -> None:
    a = generate_scenarios(CFG, seed=7, runs=12, duration=DURATION, name="t")
    b = generate_scenarios(CFG, seed=7, runs=12, duration=DURATION, name="t")
    assert [g.run_id for g in a] == [g.run_id for g in b]
    assert [g.data for g in a] == [g.data for g in b]
    assert [g.scenario for g in a] == [g.scenario for g in b]
    first = generate_scenarios(CFG, seed=7, runs=4, duration=DURATION, name="t")
    assert [g.data for g in first] == [g.data for g in a[:4]]
    later = generate_scenario(CFG, seed=7, index=9, duration=DURATION, name="t")
    assert later.data == a[9].data
    other = generate_scenarios(CFG, seed=8, runs=12, duration=DURATION, name="t")
    assert [g.run_id for g in other] != [g.run_id for g in a]


def test_draws_have_the_drawn_cpa_and_the_intended_situation() -> None:
    gens = generate_scenarios(CFG, seed=3, runs=40, duration=DURATION)
    seen = set()
    for g in gens:
        sc = g.scenario
        assert sc.reference.type == "waypoints"
        assert sc.own_ship.initial.surge == CFG.own_speed
        assert sc.collision is not None and sc.collision.domain == g.domain
        assert CFG.min_targets <= len(sc.targets) <= CFG.max_targets
        for draw, tgt in zip(g.targets, sc.targets, strict=True):
            seen.add(draw.encounter)
            assert tgt.north is not None and tgt.east is not None and tgt.course_deg is not None
            course = math.radians(tgt.course_deg)
            v_t = [tgt.speed * math.cos(course), tgt.speed * math.sin(course)]
            cpa = closest_approach([0.0, 0.0], [CFG.own_speed, 0.0], [tgt.north, tgt.east], v_t)
            assert float(cpa.tcpa) == pytest.approx(draw.tcpa, abs=0.05)
            assert float(cpa.dcpa) == pytest.approx(draw.dcpa, abs=0.05)
            assert CFG.tcpa[0] <= draw.tcpa <= CFG.tcpa[1]
            assert float(np.hypot(cpa.range, 0.0)) >= 0.0
            bearing = math.atan2(tgt.east, tgt.north)
            alpha = wrap_angle(bearing + math.pi - course)
            assert classify_geometry(bearing, alpha, wrap_angle(course)).value == draw.encounter
            sector = CFG.sector(draw.encounter)
            assert sector.speed_ratio[0] <= draw.speed_ratio <= sector.speed_ratio[1]
            contact = contact_distance(g.domain, CFG.domain, 0.0, course, 0.0)
            assert contact > 0.0
            assert draw.dcpa_fraction <= CFG.dcpa_fraction[1]
    assert seen == set(ENCOUNTER_TYPES)


def test_mix_weights_select_encounter_types() -> None:
    only = CFG.model_copy(update={"mix": CFG.mix.model_copy(update={
        "head_on": 0.0, "overtaking": 0.0, "overtaken": 0.0, "crossing_stand_on": 0.0})})
    gens = generate_scenarios(only, seed=1, runs=10, duration=DURATION)
    assert {t.encounter for g in gens for t in g.targets} == {"crossing_give_way"}


def test_circle_dcpa_is_a_fraction_of_the_separation() -> None:
    cfg = GeneratorConfig(dcpa_fraction=(0.5, 0.5))
    g = generate_scenario(cfg, seed=0, index=0, duration=DURATION)
    assert g.targets[0].dcpa == pytest.approx(0.5 * DomainSizes().circle_separation)
    assert DomainSizes().circle_separation == 100.0  # Table 7.1: 40 + 40 + 20 m


def test_ellipse_contact_distance() -> None:
    sizes = DomainSizes()
    # side by side on parallel headings: the minor axes touch
    assert contact_distance("ellipse", sizes, 0.0, 0.0, math.pi / 2) == pytest.approx(
        2 * sizes.semi_minor, rel=1e-6)
    # bow to bow: the major axes touch
    assert contact_distance("ellipse", sizes, 0.0, math.pi, 0.0) == pytest.approx(
        2 * sizes.semi_major, rel=1e-6)


def _cv(north: float, east: float, v_north: float, v_east: float) -> TargetTrack:
    """A constant-velocity target at (north, east) m with velocity (v_north, v_east) m/s."""
    return TargetTrack("t", np.array([north, east]), np.array([v_north, v_east]))


def test_avoidable_flag_rules() -> None:
    av, sizes = AvoidabilityConfig(), DomainSizes()
    ahead = [_cv(3000.0, 0.0, -5.0, 0.0)]  # head-on, 300 s to CPA
    ok = check_avoidable(ahead, 5.0, 900.0, "circle", sizes, SPEC, av)
    assert ok.avoidable and ok.spawn_ok and "starboard" in ok.escape
    spawned = check_avoidable([_cv(250.0, 0.0, -5.0, 0.0)], 5.0, 900.0, "circle", sizes,
                              SPEC, av)
    assert not spawned.avoidable and not spawned.spawn_ok
    # a fast target from astern, 40 s to CPA: no escape within the ship's yaw rate
    rammed = check_avoidable([_cv(-400.0, 0.0, 15.0, 0.0)], 5.0, 900.0, "circle", sizes,
                             SPEC, av)
    assert rammed.spawn_ok and not rammed.avoidable
    clear = check_avoidable([_cv(3000.0, 500.0, -5.0, 0.0)], 5.0, 900.0, "circle", sizes,
                            SPEC, av)
    assert clear.avoidable and clear.escape == "keep course"


def test_generated_flags_and_require_avoidable() -> None:
    tight = CFG.model_copy(update={
        "tcpa": (40.0, 60.0), "post_cpa": 60.0,
        "avoidability": AvoidabilityConfig(spawn_margin=300.0)})
    gens = generate_scenarios(tight, seed=2, runs=30, duration=300.0)
    flags = [g.avoidable for g in gens]
    assert any(flags) and not all(flags)
    for g in gens:
        assert f"avoidable by construction: {'yes' if g.avoidable else 'no'}" \
            in g.scenario.scenario.description
        assert g.metadata()["avoidable"] == g.avoidable
    strict = tight.model_copy(update={"require_avoidable": True})
    assert all(g.avoidable for g in generate_scenarios(strict, seed=2, runs=10,
                                                         duration=300.0))


def test_written_toml_files_load_back(tmp_path: Path) -> None:
    gens = generate_scenarios(CFG, seed=5, runs=3, duration=DURATION, name="w",
                              overrides=["controller.observer.enabled=false"])
    files = write_scenarios(gens, tmp_path)
    assert [f.name for f in files] == ["w-00000.toml", "w-00001.toml", "w-00002.toml"]
    for g, f in zip(gens, files, strict=True):
        assert load_scenario(f) == g.scenario
        assert not g.scenario.controller.observer.enabled
        text = f.read_text()
        assert f"avoidable_by_construction = {str(g.avoidable).lower()}" in text
    manifest = json.loads((tmp_path / "manifest.json").read_text())
    assert [m["run_id"] for m in manifest] == [g.run_id for g in gens]


def test_toml_writer_round_trip() -> None:
    data = {"a": 1, "b": 2.5, "c": "x \"quoted\"", "d": True, "e": [[1.0, 2.0], [3.0, 4.0]],
            "t": {"u": {"v": "w"}, "n": -1e-3}, "arr": [{"id": "T1", "x": {"y": 1}},
                                                        {"id": "T2"}], "skip": None}
    back = tomllib.loads(toml_writer.dumps(data, header=["hello"]))
    expected = {k: v for k, v in data.items() if k != "skip"}
    assert back == expected
    with pytest.raises(ConfigError):
        toml_writer.dumps({"bad": float("nan")})


def test_shipped_campaigns_are_valid() -> None:
    big = load_campaign_spec(campaign_dir() / "random_200.toml")
    assert big.campaign.runs == 200
    assert big.generator.min_targets == 1 and big.generator.max_targets == 3
    assert set(big.generator.domains) == {"circle", "ellipse"}
    # issue 10's acceptance is judged on these runs: every target is drawn before the
    # planner would engage it (early action possible, rule 8), and each run lasts the
    # 600 s after its latest drawn CPA that the return to the route is judged over
    assert big.generator.tcpa[0] > PlannerSettings().action_tcpa
    assert big.generator.post_cpa >= BACK_ON_ROUTE_S
    assert big.generator.tcpa[1] + big.generator.post_cpa <= big.campaign.duration
    for g in big.generate(runs=20):
        assert min(t.tcpa for t in g.targets) >= big.generator.tcpa[0]
    smoke = load_campaign_spec("smoke_6")
    assert smoke.campaign.runs == 6
    assert len(smoke.generate()) == 6


def test_campaign_spec_errors_name_the_field() -> None:
    base: dict[str, Any] = {"campaign": {"name": "x", "seed": 1, "runs": 2, "duration": 1620.0}}
    cases: list[tuple[dict[str, Any], str]] = [
        ({**base, "generator": {"head_on": {"bering_deg": [0, 1]}}}, "generator.head_on"),
        ({**base, "scoring": {"range_prefered": 1.0}}, "scoring.range_prefered"),
        ({**base, "campaign": {**base["campaign"], "sed": 3}}, "campaign.sed"),
        ({**base, "generator": {"tcpa": [100.0, 800.0]}}, "generator.tcpa"),
        ({**base, "scoring": {"range_near_miss": 500.0}}, "scoring.range_minimum"),
        ({"campaign": {"name": "x", "runs": 2, "duration": 9.0}}, "campaign.seed"),
    ]
    for data, field in cases:
        with pytest.raises(ConfigError) as err:
            validate_campaign_spec(data)
        assert err.value.field.startswith(field), (field, err.value)
    with pytest.raises(ConfigError) as bad_override:
        spec = validate_campaign_spec({**base, "scenario": {"overrides": ["own_ship.colour=1"]}})
        spec.generate()
    assert bad_override.value.field == "own_ship.colour"


def test_robustness_section_adds_manoeuvres_mismatch_and_seeded_sensors() -> None:
    from vesselmpc.encounters.settings import RobustnessConfig
    from vesselmpc.scenario import vessels
    from vesselmpc.sensors.suite import Sensors, TargetErrors
    robust = RobustnessConfig(sensors=Sensors(gnss_std=2.0, targets=TargetErrors(
        course_std_deg=3.0)))
    cfg = CFG.model_copy(update={"robustness": robust})
    plain = generate_scenarios(CFG, seed=11, runs=20, duration=DURATION, name="t")
    hard = generate_scenarios(cfg, seed=11, runs=20, duration=DURATION, name="t")
    kinds = set()
    for p, h in zip(plain, hard, strict=True):
        # the same encounters: the manoeuvres come from a stream of their own
        assert [(t.north, t.east, t.course_deg) for t in p.targets] == \
            [(t.north, t.east, t.course_deg) for t in h.targets]
        assert h.scenario.plant.vessel == "mismatched"
        assert vessels.resolve_vessel(h.scenario, "mismatched").dynamics != \
            vessels.resolve_vessel(h.scenario, "abdelaal2018").dynamics
        assert h.scenario.sensors.seed == 11 * 100_000 + h.index
        assert h.scenario.sensors.targets.seed == h.scenario.sensors.seed
        assert h.scenario.sensors.gnss_std == 2.0
        for draw, target in zip(h.targets, h.scenario.targets, strict=True):
            (m,) = target.manoeuvres
            assert 0.2 * draw.tcpa - 0.1 <= m.t_s <= 0.9 * draw.tcpa + 0.1
            turn = abs(m.course_change_deg)
            assert turn == 0.0 or 10.0 <= turn <= 45.0
            assert m.speed_factor == 1.0 or 0.6 <= m.speed_factor <= 1.5
            assert turn > 0.0 or m.speed_factor != 1.0
            kinds.add((turn > 0.0, m.speed_factor != 1.0))
    assert kinds == {(True, False), (False, True), (True, True)}


def test_shipped_robustness_campaigns_differ_only_in_the_tightening() -> None:
    on = load_campaign_spec("robust_200")
    off = load_campaign_spec("robust_200_nominal")
    assert on.campaign.runs == off.campaign.runs == 200
    a, b = on.generate(0, 3), off.generate(0, 3)  # the first three runs of each
    for x, y in zip(a, b, strict=True):
        assert x.scenario.collision is not None and y.scenario.collision is not None
        assert x.scenario.collision.robust.enabled and not y.scenario.collision.robust.enabled
        # the default mode, what a user gets: the COLREGs planner above the NMPC
        assert x.scenario.collision.mode == y.scenario.collision.mode == "planned"
        assert x.scenario.targets == y.scenario.targets
        assert x.scenario.sensors == y.scenario.sensors
        assert x.scenario.plant == y.scenario.plant


def test_late_escape_tells_an_avoidable_entry_from_a_forced_one() -> None:
    sizes = DomainSizes()
    pair = sizes.pair("circle")
    cfg = AvoidabilityConfig()
    t = np.arange(0.0, 300.0, 1.0)
    own = np.array([0.0, 0.0, 0.0, 5.0, 0.0, 0.0])  # heading north at 5 m/s
    # a target that turned onto own ship's track, head-on, 1500 m ahead: avoidable
    ahead = np.stack([1500.0 - 5.0 * t, np.zeros_like(t), np.full_like(t, math.pi)], axis=-1)
    ok = late_escape(t, own, [ahead], pair, SPEC, cfg)
    assert ok.avoidable and ok.clearance >= cfg.clearance_margin and ok.escape
    # the same 150 m ahead at 15 m/s: no lawful action can keep the domain
    rammed = np.stack([150.0 - 15.0 * t, np.zeros_like(t), np.full_like(t, math.pi)], axis=-1)
    forced = late_escape(t, own, [rammed], pair, SPEC, cfg)
    assert not forced.avoidable and forced.clearance < 0.0
    # rotated frame: own ship heading east, the target ahead on its (eastward) track
    east = np.array([0.0, 0.0, math.pi / 2, 5.0, 0.0, 0.0])
    ahead_e = np.stack([np.zeros_like(t), 1500.0 - 5.0 * t, np.full_like(t, -math.pi / 2)],
                       axis=-1)
    rot = late_escape(t, east, [ahead_e], pair, SPEC, cfg)
    assert rot.avoidable and math.isclose(rot.clearance, ok.clearance, abs_tol=1e-6)
    # ellipses: the same avoidable geometry keeps a positive inflation margin
    ell = late_escape(t, own, [ahead], sizes.pair("ellipse"), SPEC, cfg)
    assert ell.avoidable and ell.clearance >= cfg.clearance_margin
