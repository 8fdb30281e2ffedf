"""Scenario campaigns at scale: generated encounters, imports, scoring, parallel runs.

- :mod:`~vesselmpc.encounters.generator`: parametric, seeded encounters as validated
  scenarios (or TOML files), each flagged "avoidable by construction";
- :mod:`~vesselmpc.encounters.traffic_situation`: DNV trafficgen / maritime-schema
  ``TrafficSituation`` JSON files into scenarios;
- :mod:`~vesselmpc.evaluation.scoring`: safety and COLREGs scores of a run (Woerner et
  al. 2018; Minne 2017), thresholds in :class:`ScoringConfig`;
- :mod:`~vesselmpc.campaign.runner`: the campaign runner (process pool or Dask,
  Parquet results, resume, summary), behind ``vesselmpc campaign``.

Heavy dependencies (pyarrow, pandas, dask, tqdm, matplotlib) are imported only where
they are used.
"""

from vesselmpc.campaign.config import CampaignSpec, load_campaign_spec, validate_campaign_spec
from vesselmpc.encounters.draws import TargetDraw
from vesselmpc.encounters.generator import (
    GeneratedScenario,
    generate_scenario,
    generate_scenarios,
    write_scenarios,
)
from vesselmpc.encounters.settings import ENCOUNTER_TYPES, GeneratorConfig
from vesselmpc.encounters.traffic_situation import (
    ImportOptions,
    load_traffic_situation,
    read_traffic_situation,
    traffic_situation_to_data,
)
from vesselmpc.evaluation.scoring import (
    EncounterScore,
    PairGeometry,
    RunScore,
    score_encounter,
    score_record,
    score_trajectories,
)
from vesselmpc.evaluation.scoring_config import ScoringConfig
from vesselmpc.evaluation.tracks import Track

__all__ = [
    "ENCOUNTER_TYPES",
    "CampaignSpec",
    "EncounterScore",
    "GeneratedScenario",
    "GeneratorConfig",
    "ImportOptions",
    "PairGeometry",
    "RunScore",
    "ScoringConfig",
    "TargetDraw",
    "Track",
    "generate_scenario",
    "generate_scenarios",
    "load_campaign_spec",
    "load_traffic_situation",
    "read_traffic_situation",
    "score_encounter",
    "score_record",
    "score_trajectories",
    "traffic_situation_to_data",
    "validate_campaign_spec",
    "write_scenarios",
]
