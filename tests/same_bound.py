"""Check that a setting's bound is one definition: code and scenario file refuse alike."""

from __future__ import annotations

from collections.abc import Callable

import pytest

from vesselmpc.errors import ConfigError
from vesselmpc.paths import resolve_scenario
from vesselmpc.scenario.loader import load_scenario


def refused_alike(build: Callable[[], object], field: str, value: float,
                  scenario: str = "headon_circle") -> None:
    """``build()`` (the runtime object made in code with ``value``) and the loader with
    ``--set field=value`` both raise :class:`ConfigError`, naming ``field`` and the
    option, with the same problem (the code's adds the value)."""
    with pytest.raises(ConfigError) as in_code:
        build()
    assert in_code.value.field == field
    with pytest.raises(ConfigError) as in_file:
        load_scenario(resolve_scenario(scenario), overrides=[f"{field}={value!r}"])
    assert in_file.value.field == f"--set {field}={value!r}"
    assert in_code.value.problem == f"{in_file.value.problem.split(' (in ')[0]}, got {value!r}"
