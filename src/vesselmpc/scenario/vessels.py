"""The vessels a scenario names: its own ``[vessels.NAME]`` or a shipped one, and the
controller's input bounds."""

from __future__ import annotations

from dataclasses import replace

from vesselmpc.errors import ConfigError
from vesselmpc.models import InputLimits, VesselSpec, get_vessel
from vesselmpc.scenario import schema


def resolve_vessel(scenario: schema.Scenario, name: str) -> VesselSpec:
    """A vessel defined in the scenario (``[vessels.NAME]``) or a shipped one."""
    cfg = scenario.vessels.get(name)
    if cfg is None:
        return get_vessel(name)
    try:
        return cfg.build(name)
    except ConfigError as exc:
        raise ConfigError(f"vessels.{name}.{exc.field}", exc.problem) from None


def own_vessel(scenario: schema.Scenario) -> VesselSpec:
    return resolve_vessel(scenario, scenario.own_ship.vessel)


def input_limits(scenario: schema.Scenario) -> InputLimits:
    """The controller's bounds: the vessel's defaults with the scenario's overrides."""
    base = own_vessel(scenario).limits
    cfg = scenario.controller.limits
    values = {name: getattr(cfg, name) for name in ("tau_u_min", "tau_u_max", "tau_r_min",
                                                   "tau_r_max")}
    return replace(base, **{k: v for k, v in values.items() if v is not None})
