"""The public entry points behind :mod:`vesselmpc` (docs/api.md): load a scenario, run
it and read its summary. The controller and the plant are :mod:`vesselmpc.sim`'s.
"""

from __future__ import annotations

import copy
from collections.abc import Iterable, Mapping
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from vesselmpc.encounters.traffic_situation import (
    is_traffic_situation_file,
    load_traffic_situation,
)
from vesselmpc.evaluation.summary import run_summary
from vesselmpc.json_output import finite
from vesselmpc.paths import resolve_scenario
from vesselmpc.scenario import loader
from vesselmpc.scenario.schema import Scenario
from vesselmpc.sim.recording import SimulationRecord
from vesselmpc.sim.runner import Progress, run_scenario
from vesselmpc.solver_output import capture_solver_output

Source = Scenario | Mapping[str, Any] | str | Path


def load_scenario(source: Source, overrides: Iterable[str] = ()) -> Scenario:
    """A validated scenario (the controller's configuration too) from ``source``.

    Args:
        source: the name of a shipped scenario (``"headon_circle"``), a path to a
            scenario TOML file (or a ``TrafficSituation`` JSON file), a mapping with
            the TOML's tables, or a :class:`Scenario` (returned with the overrides
            applied).
        overrides: ``key.path=value`` assignments, as ``vesselmpc run --set``.

    Raises:
        vesselmpc.ConfigError: a bad field, named by its path (``--set ...`` when an
            override set it).
        FileNotFoundError: no such file or shipped scenario.
    """
    assignments = list(overrides)
    if isinstance(source, Scenario):
        if not assignments:
            return source
        source = source.model_dump(mode="json", exclude_unset=True)
    if isinstance(source, Mapping):
        return loader.validate_with_overrides(copy.deepcopy(dict(source)), assignments,
                                              "<scenario>")
    path = resolve_scenario(str(source))
    if is_traffic_situation_file(path):
        return load_traffic_situation(path, overrides=assignments)
    return loader.load_scenario(path, assignments)


@dataclass(frozen=True)
class RunResult:
    """One closed-loop run.

    Attributes:
        record: everything recorded (:class:`vesselmpc.sim.recording.SimulationRecord`;
            ``record.save(directory)`` writes ``record.npz`` and ``record.json``).
        summary: the figures of ``vesselmpc run --json`` (the same keys and values).
        solver_output: what the solvers printed during the run (never on stdout).
    """

    record: SimulationRecord
    summary: dict[str, Any]
    solver_output: str


def run(source: Source, overrides: Iterable[str] = (), backend: str | None = None,
        progress: Progress | None = None) -> RunResult:
    """Simulate a scenario in closed loop, as ``vesselmpc run`` does.

    Args:
        source: as for :func:`load_scenario`.
        overrides: ``key.path=value`` assignments.
        backend: solver backend name (default: the scenario's ``controller.backend``).
        progress: called as ``progress(step, total)`` after every step.
    """
    scenario = load_scenario(source, overrides)
    with capture_solver_output() as printed:  # acados prints to file descriptor 1
        record = run_scenario(scenario, backend=backend, progress=progress)
    summary = finite(run_summary(record))
    summary["solver_messages"] = printed.messages
    record.summary = summary
    return RunResult(record=record, summary=summary, solver_output=printed.text)
