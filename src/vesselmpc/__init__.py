"""vesselmpc: nonlinear model predictive control for surface vessels.

Trajectory tracking with disturbance counteraction (NMPC + nonlinear disturbance
observer) and collision avoidance with ship domains and COLREGs, after
Abdelaal (2018), "Nonlinear Model Predictive Control for Trajectory Tracking and
Collision Avoidance of Surface Vessels", University of Oldenburg.

Units are SI and angles radians everywhere inside the package; the frame is NED
with heading measured clockwise from north (see :mod:`vesselmpc.conventions`).

The public API is the names in ``__all__`` and their documented attributes
(docs/api.md); they follow semantic versioning. They are imported on first use, so
that ``import vesselmpc`` stays light.
"""

from __future__ import annotations

import importlib
from typing import TYPE_CHECKING, Any

__version__ = "0.1.0"

# name -> the module that defines it
_PUBLIC = {
    "load_scenario": "vesselmpc.api",
    "run": "vesselmpc.api",
    "RunResult": "vesselmpc.api",
    "Scenario": "vesselmpc.scenario.schema",
    "Controller": "vesselmpc.sim.ship_controller",
    "StepResult": "vesselmpc.sim.step_result",
    "StepStatus": "vesselmpc.sim.step_result",
    "Plan": "vesselmpc.sim.step_result",
    "Counts": "vesselmpc.sim.step_result",
    "Plant": "vesselmpc.sim.world",
    "TargetTrack": "vesselmpc.colav.track",
    "Domain": "vesselmpc.colav.domains",
    "ConfigError": "vesselmpc.errors",
    "VesselMPCError": "vesselmpc.errors",
}

__all__ = [
    "ConfigError", "Controller", "Counts", "Domain", "Plan", "Plant", "RunResult",
    "Scenario", "StepResult", "StepStatus", "TargetTrack", "VesselMPCError",
    "__version__", "load_scenario", "run",
]

if TYPE_CHECKING:
    from vesselmpc.api import RunResult, load_scenario, run
    from vesselmpc.colav.domains import Domain
    from vesselmpc.colav.track import TargetTrack
    from vesselmpc.errors import ConfigError, VesselMPCError
    from vesselmpc.scenario.schema import Scenario
    from vesselmpc.sim.ship_controller import Controller
    from vesselmpc.sim.step_result import Counts, Plan, StepResult, StepStatus
    from vesselmpc.sim.world import Plant


def __getattr__(name: str) -> Any:
    """The public names, imported on first use."""
    module = _PUBLIC.get(name)
    if module is None:
        raise AttributeError(f"module 'vesselmpc' has no attribute {name!r}")
    value = getattr(importlib.import_module(module), name)
    globals()[name] = value
    return value


def __dir__() -> list[str]:
    return sorted({*globals(), *__all__})
