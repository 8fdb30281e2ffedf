"""Scenario section ``[controller]``: the NMPC's backend, horizon, weights, input
bounds, observer, safe action and manoeuvring envelope."""

from __future__ import annotations

from typing import Annotated, Literal

from pydantic import Field

from vesselmpc.control.backends import DEFAULT_BACKEND, BackendName
from vesselmpc.control.envelope import Envelope
from vesselmpc.control.ocp import Horizon, InputScaling, TrackingWeights
from vesselmpc.control.safety import SafeAction
from vesselmpc.control.schedule import SolveSchedule
from vesselmpc.scenario.fields import Vector3
from vesselmpc.validation import Finite, NonNegative, Positive, Strict

_WEIGHTS = TrackingWeights()


class WeightsConfig(Strict):
    """Diagonal cost weights: ``state`` on [x, y, psi/chi, u, v, r], ``inputs`` on scaled inputs.

    Builds :class:`~vesselmpc.control.ocp.TrackingWeights` (its defaults: Table 6.1).
    """

    state: Annotated[list[NonNegative], Field(min_length=6, max_length=6)] = list(
        _WEIGHTS.state)
    inputs: Annotated[list[NonNegative], Field(min_length=2, max_length=2)] = list(
        _WEIGHTS.inputs)
    terminal: Annotated[list[NonNegative], Field(min_length=6, max_length=6)] | None = None

    def build(self) -> TrackingWeights:
        return TrackingWeights(tuple(self.state), tuple(self.inputs),
                               None if self.terminal is None else tuple(self.terminal))


class LimitsConfig(Strict):
    """Input bounds (N, N·m); omitted values come from the vessel's defaults."""

    tau_u_min: Finite | None = None
    tau_u_max: Finite | None = None
    tau_r_min: Finite | None = None
    tau_r_max: Finite | None = None


class ObserverConfig(Strict):
    """The disturbance observer (NMPC-NDO). ``gain`` is the diagonal of K_w (1/s).

    ``continuous``: (5.9) integrated on measurements every ``measurement_interval`` s;
    ``discrete``: the Gauss-Legendre version updated once per controller sample.
    """

    enabled: bool = True
    type: Literal["continuous", "discrete"] = "continuous"
    gain: Vector3 = [0.1, 0.1, 0.1]
    measurement_interval: Positive = 0.5


class ControllerConfig(SolveSchedule):
    """The NMPC: backend, horizon, weights, bounds, observer and course-angle cost, and
    the solver calls per step (:class:`~vesselmpc.control.schedule.SolveSchedule`).

    ``backend`` is one of the registered solver backends (``acados``, ``ipopt``);
    ``safe_action`` is what the controller does once a run of failed solves has used up
    the previous plan; ``envelope`` is the manoeuvring envelope in the OCP (on by
    default; ``enabled = false`` is the source's unconstrained setting, which the
    shipped source scenarios select). ``qp_tolerance`` is the QP solver's tolerance in
    the real-time iteration (acados/HPIPM; ignored by IPOPT, which has no QP; None:
    HPIPM's own). 1e-4 cuts the interior-point iterations per QP from 13 to 8 with
    ten targets, but it is not the default: any explicit tolerance, 1e-6 too, let
    ``random_200`` run 63 reach 10.7 m/s (docs/benchmarks.md).
    """

    backend: BackendName = DEFAULT_BACKEND
    qp_tolerance: Annotated[float, Field(gt=0.0, le=1.0)] | None = None
    horizon: Horizon = Horizon()
    weights: WeightsConfig = WeightsConfig()
    scaling: InputScaling = InputScaling()
    limits: LimitsConfig = LimitsConfig()
    observer: ObserverConfig = ObserverConfig()
    course_cost: bool = True
    rescue: bool = True
    safe_action: SafeAction = SafeAction()
    envelope: Envelope = Envelope()

