"""Refuse runs that cannot finish sensibly before simulating: too short, too many samples.

A run stores every plant sample (``plant.dt`` apart) and, per controller step
(``controller.horizon.sample_time`` apart), the predicted plan of
``controller.horizon.steps + 1`` rows. A run that would store more than
:func:`max_samples` samples (default :data:`DEFAULT_MAX_SAMPLES`, set
``VESSELMPC_MAX_SAMPLES`` to change it) is refused with the numbers, instead of
running for hours or exhausting memory; a duration shorter than one controller step
is refused instead of being stretched silently to one step.
"""

from __future__ import annotations

import math
import os

from vesselmpc.errors import ConfigError
from vesselmpc.scenario.schema import Scenario

DEFAULT_MAX_SAMPLES = 5_000_000
"""Stored samples (plant samples + predicted plan rows) a run may need by default."""

ENV_MAX_SAMPLES = "VESSELMPC_MAX_SAMPLES"


def max_samples() -> int:
    """The configured limit: ``$VESSELMPC_MAX_SAMPLES`` or :data:`DEFAULT_MAX_SAMPLES`."""
    text = os.environ.get(ENV_MAX_SAMPLES, "").strip()
    if not text:
        return DEFAULT_MAX_SAMPLES
    try:
        value = int(float(text))
    except ValueError:
        raise ConfigError(ENV_MAX_SAMPLES, f"expected a positive integer, got {text!r}") from None
    if value <= 0:
        raise ConfigError(ENV_MAX_SAMPLES, f"expected a positive integer, got {text!r}")
    return value


def required_samples(scenario: Scenario) -> tuple[int, int]:
    """``(controller steps, stored samples)`` the run needs."""
    duration = scenario.scenario.duration
    ts = scenario.controller.horizon.sample_time
    steps = max(1, math.floor(duration / ts + 1e-9))
    plant_dt = min(scenario.plant.dt, ts)
    plant_samples = math.ceil(steps * ts / plant_dt) + 1
    return steps, plant_samples + steps * (scenario.controller.horizon.steps + 1)


def check_run_size(scenario: Scenario, source: str) -> None:
    """:class:`ConfigError` naming the field when the run is too short or too large."""
    duration = scenario.scenario.duration
    ts = scenario.controller.horizon.sample_time
    if duration < ts * (1.0 - 1e-9):
        raise ConfigError("scenario.duration", f"{duration:g} s is shorter than one controller "
                          f"step (controller.horizon.sample_time = {ts:g} s), so nothing "
                          "would be simulated; lengthen scenario.duration or shorten "
                          f"controller.horizon.sample_time (in {source})")
    steps, samples = required_samples(scenario)
    limit = max_samples()
    if samples > limit:
        field = ("controller.horizon.sample_time" if ts < scenario.plant.dt
                 else "scenario.duration")
        raise ConfigError(field, f"the run would need {samples:.3g} samples "
                          f"({steps:.3g} controller steps of {ts:g} s, plant step "
                          f"{min(scenario.plant.dt, ts):g} s, over {duration:g} s), more than "
                          f"the limit of {limit} ({ENV_MAX_SAMPLES}); shorten "
                          "scenario.duration or lengthen controller.horizon.sample_time "
                          f"(in {source})")
