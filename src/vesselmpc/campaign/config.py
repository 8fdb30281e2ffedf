"""The campaign specification file (TOML), validated with pydantic.

Sections: ``[campaign]`` (name, seed, runs, duration, backend), ``[generator]`` (the
encounter distributions, :class:`~vesselmpc.encounters.settings.GeneratorConfig`),
``[imazu]`` (optional: run the fixed Imazu cases instead of random draws,
:class:`~vesselmpc.encounters.imazu.ImazuConfig`), ``[fixed]`` (optional: named
encounters given by course, speed ratio and crossing offset,
:class:`~vesselmpc.encounters.fixed.FixedConfig`),
``[scenario]`` (``overrides`` applied to every generated scenario, in the
``key.path=value`` form of ``vesselmpc run --set``) and ``[scoring]``
(:class:`~vesselmpc.evaluation.scoring_config.ScoringConfig`). Unknown keys are errors
that name the field, e.g. ``generator.head_on.bering_deg: unknown key``.
"""

from __future__ import annotations

import dataclasses
import hashlib
import json
from collections.abc import Mapping
from pathlib import Path
from typing import Annotated, Any

from pydantic import Field, ValidationInfo, field_validator, model_validator

from vesselmpc.control.backends import DEFAULT_BACKEND, BackendName
from vesselmpc.encounters.fixed import FixedConfig, fixed_scenarios
from vesselmpc.encounters.generator import (
    GeneratedScenario,
    generate_scenario,
    generate_scenarios,
    route_length,
)
from vesselmpc.encounters.imazu import ImazuConfig, imazu_scenarios
from vesselmpc.encounters.settings import GeneratorConfig
from vesselmpc.encounters.waters import check_lanes
from vesselmpc.errors import ConfigError
from vesselmpc.evaluation.scoring_config import ScoringConfig
from vesselmpc.paths import campaign_dir
from vesselmpc.validation import Strict, read_toml, validate_model

MAX_RUNS = 100_000
"""Runs a campaign may have (all are generated up front)."""

MAX_DURATION = 86_400.0
"""Simulated time per run, s."""


_SIZE_LIMITS: dict[str, tuple[float, str]] = {
    "runs": (MAX_RUNS, "{value} runs is more than the limit of {limit} per campaign; split "
                       "the study into several campaigns (other seeds)"),
    "duration": (MAX_DURATION, "{value:g} s is more than the limit of {limit:g} s (one day) "
                               "per run"),
}


class CampaignInfo(Strict):
    """Identity and size of the campaign: ``duration`` is the simulated time per run, s."""

    name: Annotated[str, Field(pattern=r"^[A-Za-z0-9_.-]+$", min_length=1, max_length=80)]
    description: str = ""
    seed: Annotated[int, Field(ge=0)]
    runs: Annotated[int, Field(ge=1)]
    duration: Annotated[float, Field(gt=0.0, allow_inf_nan=False)]
    backend: BackendName = DEFAULT_BACKEND
    pad_targets: bool = False

    @field_validator("runs", "duration")
    @classmethod
    def _size_limit(cls, value: float, info: ValidationInfo) -> float:
        limit, problem = _SIZE_LIMITS[info.field_name or ""]
        if value > limit:
            raise ValueError(problem.format(value=value, limit=limit))
        return value


class ScenarioSettings(Strict):
    """``overrides``: ``key.path=value`` assignments applied to every generated scenario."""

    overrides: list[str] = []


Setting = bool | int | float | str


class Variant(Strict):
    """One setting of a sweep: every generated encounter also runs with ``settings``
    (``{"key.path" = value}``, applied after ``[scenario] overrides``)."""

    name: Annotated[str, Field(pattern=r"^[A-Za-z0-9_.-]+$", min_length=1, max_length=40)]
    settings: dict[str, Setting] = {}

    def overrides(self) -> list[str]:
        """The settings as ``key.path=value`` assignments (TOML literals)."""
        return [f"{key}={_literal(value)}" for key, value in self.settings.items()]


def _literal(value: Setting) -> str:
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, str):
        return json.dumps(value)
    return repr(value)


class CampaignSpec(Strict):
    """A whole campaign file. With ``[[variants]]`` each of the ``runs`` encounters is
    run once per variant (``runs x variants`` runs; the summary has a row per
    variant)."""

    campaign: CampaignInfo
    generator: GeneratorConfig = GeneratorConfig()
    scenario: ScenarioSettings = ScenarioSettings()
    scoring: ScoringConfig = ScoringConfig()
    imazu: ImazuConfig | None = None
    fixed: FixedConfig | None = None
    variants: list[Variant] = []

    @model_validator(mode="after")
    def _timing(self) -> CampaignSpec:
        if self.fixed is not None:
            if self.imazu is not None:
                raise ConfigError("fixed", "not with [imazu] (give one set of fixed cases)")
            if self.variants:
                raise ConfigError("variants", "not with [fixed] (list each setting as a case)")
            self._check_cases("fixed", self.fixed, "the fixed cases make")
        if self.imazu is not None:
            self._check_cases("imazu", self.imazu, "the Imazu suite has")
        latest = self.generator.tcpa[1] + self.generator.post_cpa
        fixed_cases = self.imazu is not None or self.fixed is not None  # their own tcpa
        if not fixed_cases and latest > self.campaign.duration:
            raise ConfigError("generator.tcpa", f"the latest TCPA plus post_cpa ({latest:g} s) "
                              f"exceeds campaign.duration ({self.campaign.duration:g} s)")
        if self.variants and self.imazu is not None:
            raise ConfigError("variants", "not with [imazu] (the Imazu suite is one fixed "
                              "set of runs)")
        names = [v.name for v in self.variants]
        if len(set(names)) != len(names):
            raise ConfigError("variants", f"names must be unique, got {names}")
        if len(self.variants) * self.campaign.runs > MAX_RUNS:
            raise ConfigError("variants", f"{self.campaign.runs} runs x {len(names)} variants "
                              f"is more than the limit of {MAX_RUNS} per campaign")
        for i, text in enumerate(self.scenario.overrides):
            if "=" not in text:
                raise ConfigError(f"scenario.overrides.{i}", f"expected key.path=value, got "
                                  f"{text!r}")
        if self.generator.waters is not None:  # every lane's route keeps off the land
            check_lanes(self.generator.waters,
                        route_length(self.generator, self.campaign.duration))
        return self

    def _check_cases(self, section: str, cases: FixedConfig | ImazuConfig, what: str) -> None:
        """The run count and the timing of a set of fixed cases (``[fixed]``, ``[imazu]``)."""
        expected = cases.runs(self.generator)
        if self.campaign.runs != expected:
            raise ConfigError("campaign.runs", f"{what} {expected} runs ({len(cases.cases)} "
                              f"cases x {len(self.generator.domains)} domains), got "
                              f"{self.campaign.runs}")
        latest = cases.tcpa + cases.post_cpa
        if latest > self.campaign.duration:
            raise ConfigError(f"{section}.tcpa", f"tcpa plus post_cpa ({latest:g} s) exceeds "
                              f"campaign.duration ({self.campaign.duration:g} s)")

    def digest(self) -> str:
        """Hash of the whole specification (16 hex digits)."""
        data = self.model_dump(mode="json")
        if data.get("fixed") is None:  # campaigns without [fixed] keep their digests
            data.pop("fixed", None)
        payload = json.dumps(data, sort_keys=True)
        return hashlib.sha256(payload.encode()).hexdigest()[:16]

    def generate(self, start: int = 0, runs: int | None = None) -> list[GeneratedScenario]:
        """The campaign's scenarios ``start .. start + runs - 1`` (all by default); with
        variants, each of those encounters under every variant (run ``index`` =
        ``variant * runs + encounter``)."""
        count = self.campaign.runs - start if runs is None else runs
        if self.fixed is not None:
            cases = fixed_scenarios(self.fixed, self.generator, self.campaign.duration,
                                    self.campaign.name, self.scenario.overrides,
                                    self.campaign.pad_targets)
            return cases[start:start + count]
        if self.imazu is not None:
            cases = imazu_scenarios(self.imazu, self.generator, self.campaign.duration,
                                    self.campaign.name, self.scenario.overrides,
                                    self.campaign.pad_targets)
            return cases[start:start + count]
        name = self.campaign.name
        if not self.variants:
            return generate_scenarios(self.generator, self.campaign.seed, count,
                                      self.campaign.duration, name,
                                      self.scenario.overrides, self.campaign.pad_targets,
                                      start)
        out = []
        for k, variant in enumerate(self.variants):
            for i in range(start, start + count):
                overrides = [*self.scenario.overrides, *variant.overrides(),
                             f"scenario.name={name}-{i:05d}-{variant.name}"]
                g = generate_scenario(self.generator, self.campaign.seed, i,
                                      self.campaign.duration, name, overrides,
                                      self.campaign.pad_targets)
                index = k * self.campaign.runs + i
                out.append(dataclasses.replace(
                    g, index=index, run_id=f"{index:05d}-{g.run_id.split('-', 1)[1]}",
                    variant=variant.name, encounter_index=i))
        return out


def validate_campaign_spec(data: Mapping[str, Any], source: str = "<campaign>") -> CampaignSpec:
    """Validate a raw mapping; :class:`ConfigError` names every bad field."""
    return validate_model(CampaignSpec, dict(data), source=source, root="<campaign>",
                          schema="campaign")


def resolve_campaign(name_or_path: str | Path) -> Path:
    """A campaign file: an existing path, or the name of a shipped one in ``campaigns/``."""
    path = Path(name_or_path)
    if path.is_file():
        return path
    text = str(name_or_path)
    if path.is_dir():
        raise ConfigError(text, "is a directory, not a campaign file (give a .toml file or "
                          "the name of a shipped campaign)")
    shipped = campaign_dir() / (text if text.endswith(".toml") else f"{text}.toml")
    if shipped.is_file():
        return shipped
    raise FileNotFoundError(f"no campaign file {text!r} (not a path, and not in "
                            f"{campaign_dir()})")


def load_campaign_spec(path: str | Path) -> CampaignSpec:
    """Read and validate a campaign file (a path or a shipped campaign's name)."""
    file = resolve_campaign(path)
    return validate_campaign_spec(read_toml(file), source=str(file))
