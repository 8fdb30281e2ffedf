"""Checks of a validated scenario that need the library's objects, named as the user wrote.

The controller's input bounds and the observer gain are checked by the objects built
from them (:class:`~vesselmpc.models.parameters.InputLimits`,
:func:`~vesselmpc.observers.base.observer_gain`, the continuous observer's RK4
stability), whose errors name their own arguments (``limits.tau_u_min``, ``K_w``,
``max_step``). Here the same checks run at validation time and report the scenario's
field (``controller.limits.tau_u_min``, ``controller.observer.gain``) and the file.
"""

from __future__ import annotations

import inspect

import numpy as np

from vesselmpc.errors import ConfigError
from vesselmpc.models.speed import too_fast, top_speed
from vesselmpc.observers import ContinuousNDO
from vesselmpc.observers.base import observer_gain
from vesselmpc.observers.ndo import RK4_STABILITY_LIMIT
from vesselmpc.scenario import vessels
from vesselmpc.scenario.schema import Scenario

_OBSERVER_STEP = float(inspect.signature(ContinuousNDO).parameters["max_step"].default)
"""Longest RK4 step of the continuous observer as the simulation builds it, s."""


def _limits(scenario: Scenario, source: str) -> None:
    try:
        vessels.input_limits(scenario)
    except ConfigError as exc:
        if exc.field.startswith("vessels."):
            raise ConfigError(exc.field, f"{exc.problem} (in {source})") from None
        name = exc.field.removeprefix("limits.")
        given = scenario.controller.limits
        if name in ("tau_u_min", "tau_r_min"):
            upper = name.replace("_min", "_max")
            low, high = getattr(given, name), getattr(given, upper)
            own = vessels.own_vessel(scenario).limits
            low = getattr(own, name) if low is None else low
            high = getattr(own, upper) if high is None else high
            raise ConfigError(f"controller.limits.{name}", f"{low:g} must be below "
                              f"controller.limits.{upper} ({high:g}; the vessel's value when "
                              f"not set) (in {source})") from None
        raise ConfigError(f"controller.limits.{name}",
                          f"{exc.problem} (in {source})") from None


def _speeds(scenario: Scenario, source: str) -> None:
    """Speeds the ship cannot reach: the reference's and the own ship's start above the
    own vessel's top speed at the controller's largest surge force, an NMPC target's
    above its vessel's (a scripted target moves at any speed: its vessel is its size)."""
    own = vessels.own_vessel(scenario)
    tau_u_max = vessels.input_limits(scenario).tau_u_max
    limit = "" if scenario.controller.limits.tau_u_max is None else (
        f"at controller.limits.tau_u_max = {tau_u_max:g} N")
    top = top_speed(own, tau_u_max)
    ref = scenario.reference
    given = [("own_ship.initial.surge", scenario.own_ship.initial.surge)]
    if ref.type == "waypoints":
        given.insert(0, ("reference.speed", ref.speed))
    else:
        given.insert(0, ("reference.initial.surge", ref.initial.surge))
    for where, speed in given:
        problem = too_fast(speed, top, own.name, limit)
        if problem is not None:
            raise ConfigError(where, f"{problem} (in {source})")
    for i, target in enumerate(scenario.targets):
        if target.controller != "nmpc":
            continue
        spec = vessels.resolve_vessel(scenario, target.vessel)
        problem = too_fast(target.speed, top_speed(spec), spec.name)
        if problem is not None:
            raise ConfigError(f"targets.{i}.speed", f"{problem} (in {source})")


def _observer(scenario: Scenario, source: str) -> None:
    cfg = scenario.controller.observer
    if not cfg.enabled:
        return
    try:
        gain = observer_gain(cfg.gain)
    except ConfigError as exc:
        raise ConfigError("controller.observer.gain", f"{exc.problem} (in {source})") from None
    largest = float(np.linalg.eigvalsh(gain)[-1])
    if cfg.type == "continuous" and largest * _OBSERVER_STEP >= RK4_STABILITY_LIMIT:
        raise ConfigError("controller.observer.gain", f"a gain of {largest:g} 1/s makes the "
                          f"continuous observer's integration (RK4, steps of "
                          f"{_OBSERVER_STEP:g} s) unstable; use gains below "
                          f"{RK4_STABILITY_LIMIT / _OBSERVER_STEP:.4g} 1/s "
                          f"(in {source})")


def check_scenario_settings(scenario: Scenario, source: str) -> None:
    """:class:`ConfigError` for input bounds, speeds or an observer gain the run would
    refuse."""
    _limits(scenario, source)
    _speeds(scenario, source)
    _observer(scenario, source)
