"""Campaign variants (``[[variants]]``): every encounter under every setting, one
summary row per variant; the shipped AIS link study."""

from __future__ import annotations

import json
import tomllib
from pathlib import Path

import pytest

from campaign_specs import small_campaign
from vesselmpc.campaign import results
from vesselmpc.campaign.config import load_campaign_spec, validate_campaign_spec
from vesselmpc.campaign.runner import run_campaign
from vesselmpc.encounters.draws import TargetDraw
from vesselmpc.encounters.generator import GeneratedScenario
from vesselmpc.errors import ConfigError

SWEEP = small_campaign("sweep", seed=11, runs=2, extra="""
[[variants]]
name = "direct"
settings = { "target_link.enabled" = false }

[[variants]]
name = "late-off"
settings = { "target_link.latency" = 30.0, "target_link.compensate" = false }
""")


def test_each_encounter_runs_under_every_variant() -> None:
    spec = validate_campaign_spec(tomllib.loads(SWEEP))
    generated = spec.generate()
    assert [g.index for g in generated] == [0, 1, 2, 3]
    assert [g.encounter_index for g in generated] == [0, 1, 0, 1]
    assert [g.variant for g in generated] == ["direct", "direct", "late-off", "late-off"]
    assert len({g.run_id for g in generated}) == 4
    # the same encounter (same draws) under both variants, only the link differs
    assert generated[0].targets == generated[2].targets
    direct, late = generated[0].scenario, generated[2].scenario
    assert direct.target_link is not None and direct.target_link.enabled is False
    assert late.target_link is not None and late.target_link.latency == 30.0
    assert late.target_link.compensate is False
    assert direct.scenario.name == "sweep-00000-direct"
    assert generated[0].metadata()["variant"] == "direct"


def test_bad_variants_name_their_field() -> None:
    data = tomllib.loads(SWEEP)
    data["variants"][1]["name"] = "direct"
    with pytest.raises(ConfigError, match="unique"):
        validate_campaign_spec(data)
    data = tomllib.loads(SWEEP)
    data["variants"][1]["settings"]["target_link.dropout"] = 1.5
    with pytest.raises(ConfigError, match=r"target_link\.dropout"):
        validate_campaign_spec(data).generate()


def test_the_shipped_link_study_sweeps_latency_dropout_and_compensation() -> None:
    spec = load_campaign_spec("ais_link")
    settings = [v.settings for v in spec.variants]
    on = {(s["target_link.latency"], s["target_link.dropout"]) for s in settings
          if s.get("target_link.compensate") is True}
    assert on == {(lat, d) for lat in (0.0, 5.0, 15.0, 30.0) for d in (0.0, 0.3, 0.6)}
    assert any(s.get("target_link.compensate") is False for s in settings)
    assert {"target_link.enabled": False} in settings
    assert spec.campaign.runs * len(spec.variants) <= 400  # about 10 min on 2 cores


def test_the_shipped_equivalence_check_pairs_the_link_study_encounters() -> None:
    # direct targets against the link's defaults at 0 s latency (no inflation: a
    # compensation that widens the domains) on the same 20 encounters as ais_link
    spec, study = load_campaign_spec("ais_equivalence"), load_campaign_spec("ais_link")
    assert spec.generator == study.generator
    assert (spec.campaign.seed, spec.campaign.runs) == (study.campaign.seed, study.campaign.runs)
    assert [(v.name, v.settings) for v in spec.variants] == [
        ("direct", {"target_link.enabled": False}), ("ais", {"target_link.latency": 0.0})]
    # the same encounters, target by target
    def direct(runs: list[GeneratedScenario]) -> list[tuple[int | None, tuple[TargetDraw, ...]]]:
        return [(r.encounter_index, r.targets) for r in runs if r.variant == "direct"]

    assert direct(spec.generate()) == direct(study.generate())


@pytest.mark.slow
@pytest.mark.acados
def test_variant_rows_summary_and_plot(tmp_path: Path) -> None:
    spec = validate_campaign_spec(tomllib.loads(SWEEP))
    outcome = run_campaign(spec, tmp_path / "out", workers=0, plots=True)
    runs = results.read_runs(tmp_path / "out")
    assert sorted(runs["variant"]) == ["direct", "direct", "late-off", "late-off"]
    per = outcome.summary["per_variant"]
    assert set(per) == {"direct", "late-off"}
    assert per["late-off"]["settings"]["target_link.latency"] == 30.0
    assert per["direct"]["finished"] == 2
    stored = json.loads((tmp_path / "out" / "summary.json").read_text())
    assert stored["per_variant"]["direct"]["runs"] == 2
    assert (tmp_path / "out" / "plots" / "link_sweep.png").is_file()
    assert "| late-off |" in (tmp_path / "out" / "summary.md").read_text()
