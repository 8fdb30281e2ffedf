"""Actuator lag, hull mismatch and sensor noise against the NMPC-NDO (issue 12).

Closed-loop runs through :func:`vesselmpc.sim.runner.run_scenario` (what the controller
sees: measured states and commanded inputs), on the straight and circle references of
section 6.3 (virtual vessel at 5 m/s, ``tau_r = 0`` / 10 kN·m), sweeping the plant's
first-order actuator lag. Plants:

- ``nominal``: the controller's own diagonal model, lag only;
- ``mismatch+`` / ``mismatch-``: :func:`vesselmpc.models.mismatch.mismatched_hull`
  (masses x1.15 / 0.85 / 1.15 on m11 / m22 / m33, or x0.85 / 1.15 / 0.85; sway-yaw
  inertia coupling 5 %, quadratic damping 20 % of the linear at 5 m/s, 1 m/s,
  0.05 rad/s) in a 0.3 m/s current, plus the lag.

Controllers (``modes``); "declared" means ``[own_ship.actuator]`` equal to the plant's
lag:

- ``off``: plain NMPC, no actuator model;
- ``command``: NMPC-NDO, the NDO fed the commanded input (no actuator model);
- ``estimate``: NMPC-NDO, the NDO fed the delivered force estimated by the declared
  actuator model, the prediction without lag (``actuator_in_prediction = false``);
- ``off-model``: plain NMPC predicting through the declared lag;
- ``model``: NMPC-NDO with both: NDO fed the estimate, prediction through the lag.

Figure of merit: the steady-state position error, the mean over the last
``steady_window`` s, and, to tell a bias from a limit cycle, its standard deviation
and the total variation of the inputs over that window.
"""

from __future__ import annotations

import json
import math
from collections.abc import Callable, Sequence
from dataclasses import asdict, dataclass, field
from typing import Any

import numpy as np

from vesselmpc.control.backends import DEFAULT_BACKEND
from vesselmpc.conventions import wrap_angle
from vesselmpc.models import get_vessel
from vesselmpc.models.mismatch import Mismatch, full_config, mismatched_hull
from vesselmpc.scenario.schema import Scenario
from vesselmpc.sim.recording import SimulationRecord
from vesselmpc.sim.runner import run_scenario

LAGS = (0.0, 0.5, 1.0, 2.0, 3.0, 4.0)
REFERENCES = ("straight", "circle")
PLANTS = ("nominal", "mismatch+", "mismatch-")
MASS_SCALES = {"mismatch+": (1.15, 0.85, 1.15), "mismatch-": (0.85, 1.15, 0.85)}
MODES = ("off", "command", "estimate", "off-model", "model")
OBSERVER_MODES = ("command", "estimate", "model")
CURRENT_SPEED = 0.3  # m/s
CURRENT_TOWARDS_DEG = 120.0
TAU_R_REF = {"straight": 0.0, "circle": 10e3}  # N·m, section 6.3
U_RANGE = 360e3  # N, tau_u from -120 to 240 kN (abdelaal2018)
R_RANGE = 800e3  # N·m, tau_r from -400 to 400 kN·m


@dataclass(frozen=True)
class Case:
    """One closed-loop run of the sweep."""

    reference: str
    plant: str
    lag: float
    mode: str
    gnss_std: float = 0.0
    heading_std_deg: float = 0.0
    gain: float = 0.1


@dataclass
class CaseResult:
    """Figures of one run (m, N, N·m, over the steady window)."""

    case: Case
    steady_error_m: float
    steady_error_std_m: float
    max_error_m: float
    tv_tau_u: float  # total variation of the commanded surge force, N
    tv_tau_r: float  # total variation of the commanded yaw moment, N·m
    b_hat_mean: list[float]
    failures: int
    time: list[float] = field(default_factory=list, repr=False)
    error: list[float] = field(default_factory=list, repr=False)

    def to_dict(self) -> dict[str, Any]:
        out = asdict(self)
        out.pop("time")
        out.pop("error")
        return out


def scenario_for(case: Case, duration: float, backend: str) -> Scenario:
    """The scenario of ``case`` (a dict validated by the scenario schema)."""
    spec = get_vessel("abdelaal2018")
    vessels: dict[str, Any] = {}
    plant: dict[str, Any] = {"actuator": {"time_constant_u": case.lag,
                                          "time_constant_r": case.lag}}
    environment: dict[str, Any] = {}
    if case.plant in MASS_SCALES:
        full = mismatched_hull(spec.diagonal(), Mismatch(mass_scale=MASS_SCALES[case.plant]))
        limits = spec.limits
        vessels["mismatched"] = {
            "length": spec.geometry.length, "beam": spec.geometry.beam,
            "full": full_config(full),
            "limits": {"tau_u_min": limits.tau_u_min, "tau_u_max": limits.tau_u_max,
                       "tau_r_min": limits.tau_r_min, "tau_r_max": limits.tau_r_max},
            "source": "vesselmpc.models.mismatch.mismatched_hull(abdelaal2018)"}
        plant["vessel"] = "mismatched"
        environment["current"] = {"speed": CURRENT_SPEED, "towards_deg": CURRENT_TOWARDS_DEG}
    own: dict[str, Any] = {"vessel": "abdelaal2018",
                           "initial": {"north": -20.0, "east": -20.0, "heading_deg": 45.0,
                                       "surge": 5.0}}
    if case.mode in ("estimate", "off-model", "model"):
        own["actuator"] = {"time_constant_u": case.lag, "time_constant_r": case.lag}
        own["actuator_in_prediction"] = case.mode != "estimate"
    data: dict[str, Any] = {
        "scenario": {"name": f"lag_{case.reference}_{case.plant}_{case.lag:g}_{case.mode}",
                     "duration": duration},
        "vessels": vessels, "own_ship": own, "plant": plant, "environment": environment,
        "reference": {"type": "virtual_vessel",
                      "initial": {"north": 0.0, "east": 0.0, "heading_deg": 45.0,
                                  "surge": 5.0},
                      "tau_u": 120e3, "tau_r": TAU_R_REF[case.reference]},
        "controller": {"backend": backend,
                       "horizon": {"steps": 40, "sample_time": 5.0, "substeps": 4},
                       # the study is of the source's controller: no manoeuvring
                       # envelope (its input-rate bounds would damp the limit cycle)
                       "envelope": {"enabled": False},
                       "observer": {"enabled": case.mode in OBSERVER_MODES,
                                    "gain": [case.gain] * 3}},
        "sensors": {"gnss_std": case.gnss_std, "heading_std_deg": case.heading_std_deg},
    }
    return Scenario.model_validate(data)


def evaluate(case: Case, record: SimulationRecord, steady_window: float) -> CaseResult:
    """The figures of merit of one record."""
    err = record.x - record.x_ref
    err[:, 2] = wrap_angle(err[:, 2])
    pos = np.hypot(err[:, 0], err[:, 1])
    tail = record.t >= record.t[-1] + record.sample_time - steady_window - 1e-9
    tau = record.tau[tail]
    return CaseResult(
        case=case, steady_error_m=float(np.mean(pos[tail])),
        steady_error_std_m=float(np.std(pos[tail])), max_error_m=float(np.max(pos)),
        tv_tau_u=float(np.sum(np.abs(np.diff(tau[:, 0])))),
        tv_tau_r=float(np.sum(np.abs(np.diff(tau[:, 1])))),
        b_hat_mean=[float(v) for v in np.mean(record.b_hat[tail], axis=0)],
        failures=int(np.sum(record.fallback)), time=record.t.tolist(), error=pos.tolist())


def run_case(case: Case, duration: float = 900.0, steady_window: float = 300.0,
             backend: str = DEFAULT_BACKEND) -> CaseResult:
    return evaluate(case, run_scenario(scenario_for(case, duration, backend)), steady_window)


@dataclass
class LagSweepResult:
    """All runs of a sweep."""

    results: list[CaseResult]
    duration: float
    steady_window: float

    def lookup(self, **match: Any) -> list[CaseResult]:
        return [r for r in self.results
                if all(getattr(r.case, k) == v for k, v in match.items())]

    def format_table(self) -> str:
        """Steady-state position error (m) per plant, reference and lag, one column per mode."""
        lines = [f"steady-state position error, mean (std) over the last {self.steady_window:g} s"
                 f" of {self.duration:g} s, m"]
        modes = [m for m in MODES if self.lookup(mode=m, gnss_std=0.0)]
        lines.append("| plant | reference | lag s | " + " | ".join(modes) + " |")
        lines.append("|---|---|---:|" + "---:|" * len(modes))
        keys = sorted({(r.case.plant, r.case.reference, r.case.lag) for r in self.results
                       if r.case.gnss_std == 0.0 and r.case.heading_std_deg == 0.0},
                      key=lambda k: (PLANTS.index(k[0]), REFERENCES.index(k[1]), k[2]))
        for plant, ref, lag in keys:
            cells = []
            for mode in modes:
                found = self.lookup(plant=plant, reference=ref, lag=lag, mode=mode,
                                    gnss_std=0.0, heading_std_deg=0.0)
                cells.append("-" if not found else
                             f"{found[0].steady_error_m:.2f} ({found[0].steady_error_std_m:.2f})")
            lines.append(f"| {plant} | {ref} | {lag:g} | " + " | ".join(cells) + " |")
        noisy = [r for r in self.results if r.case.gnss_std > 0.0 or r.case.heading_std_deg > 0]
        if noisy:
            lines.append("")
            lines.append("sensor noise: steady error (m) and mean input change per step over "
                         "the window, |d tau_u| kN and |d tau_r| kN·m (in brackets: the same "
                         "noise-free run; % of the input range)")
            lines.append("| plant | reference | lag s | mode | GNSS m | heading deg | error m |"
                         " noise-free m | d tau_u | d tau_r |")
            lines.append("|---|---|---:|---|---:|---:|---:|---:|---:|---:|")
            for r in noisy:
                c = r.case
                base = self.lookup(plant=c.plant, reference=c.reference, lag=c.lag,
                                   mode=c.mode, gnss_std=0.0, heading_std_deg=0.0)
                steps = max(1, round(self.steady_window / 5.0))
                du, dr = r.tv_tau_u / steps, r.tv_tau_r / steps
                bu = br = float("nan")
                clean = "-"
                if base:
                    bu, br = base[0].tv_tau_u / steps, base[0].tv_tau_r / steps
                    clean = f"{base[0].steady_error_m:.2f}"
                lines.append(
                    f"| {c.plant} | {c.reference} | {c.lag:g} | {c.mode} | {c.gnss_std:g} | "
                    f"{c.heading_std_deg:g} | {r.steady_error_m:.2f} | {clean} | "
                    f"{du / 1e3:.1f} ({bu / 1e3:.1f}; {100 * du / U_RANGE:.0f} %) | "
                    f"{dr / 1e3:.1f} ({br / 1e3:.1f}; {100 * dr / R_RANGE:.0f} %) |")
        return "\n".join(lines)

    def to_dict(self) -> dict[str, Any]:
        return {"duration": self.duration, "steady_window": self.steady_window,
                "runs": [r.to_dict() for r in self.results]}

    def to_json(self) -> str:
        return json.dumps(self.to_dict(), allow_nan=False)


def sweep_cases(lags: Sequence[float] = LAGS, references: Sequence[str] = REFERENCES,
                plants: Sequence[str] = PLANTS, modes: Sequence[str] = MODES,
                noise: tuple[float, float] | None = (2.0, 0.5),
                gain: float = 0.1) -> list[Case]:
    """The runs of the sweep; with ``noise = (gnss m, heading deg)`` also the noisy runs at
    the largest lag on each plant and reference with the observer modes."""
    cases = [Case(ref, plant, float(lag), mode, gain=gain) for plant in plants
             for ref in references for lag in lags for mode in modes]
    if noise is not None:
        noisy_modes = [m for m in ("model", "off-model") if m in modes]
        cases += [Case(ref, plant, float(max(lags)), mode, noise[0], noise[1], gain=gain)
                  for plant in plants for ref in references for mode in noisy_modes]
    return cases


def run_lag_sweep(cases: Sequence[Case], duration: float = 900.0, steady_window: float = 300.0,
                  backend: str = DEFAULT_BACKEND,
                  progress: Callable[[int, int, Case], None] | None = None) -> LagSweepResult:
    """Run ``cases`` one after the other."""
    if not math.isfinite(duration) or duration <= steady_window:
        from vesselmpc.errors import ConfigError
        raise ConfigError("duration", f"must exceed the steady window {steady_window:g} s")
    results = []
    for i, case in enumerate(cases):
        results.append(run_case(case, duration, steady_window, backend))
        if progress is not None:
            progress(i + 1, len(cases), case)
    return LagSweepResult(results, duration, steady_window)


def acceptance(result: LagSweepResult, bound: float = 0.5,
               noisy_bound: float = 3.0) -> dict[str, Any]:
    """The issue-12 checks on a sweep: the worst steady error of the full controller
    (``model``) on the mismatched plants, whether the observer ever made the error larger
    than the plain NMPC with the same prediction (``off-model``) or without actuator model
    (``off``), and the worst noisy steady error."""
    clean = [r for r in result.results if r.case.gnss_std == 0.0
             and r.case.heading_std_deg == 0.0]
    full = [r for r in clean if r.case.mode == "model" and r.case.plant != "nominal"]
    worse: list[dict[str, Any]] = []
    for r in (r for r in clean if r.case.mode == "model"):
        for base_mode in ("off", "off-model"):
            base = result.lookup(plant=r.case.plant, reference=r.case.reference,
                                 lag=r.case.lag, mode=base_mode, gnss_std=0.0,
                                 heading_std_deg=0.0)
            # 1 cm of tolerance: both at zero error differ by numerical noise
            if base and r.steady_error_m > base[0].steady_error_m + 0.01:
                worse.append({"plant": r.case.plant, "reference": r.case.reference,
                              "lag": r.case.lag, "against": base_mode,
                              "observer_m": r.steady_error_m,
                              "plain_m": base[0].steady_error_m})
    noisy = [r for r in result.results if r.case.mode == "model"
             and (r.case.gnss_std > 0.0 or r.case.heading_std_deg > 0.0)]
    worst = max((r.steady_error_m for r in full), default=None)
    worst_noisy = max((r.steady_error_m for r in noisy), default=None)
    return {"worst_mismatch_error_m": worst, "bound_m": bound,
            "meets_bound": worst is not None and worst < bound,
            "observer_worse_than_plain": worse,
            "worst_noisy_error_m": worst_noisy, "noisy_bound_m": noisy_bound,
            "meets_noisy_bound": worst_noisy is not None and worst_noisy < noisy_bound,
            "failures": sum(r.failures for r in result.results)}


def format_acceptance(checks: dict[str, Any]) -> str:
    worst = checks["worst_mismatch_error_m"]
    lines = ["acceptance (issue 12):",
             "  worst steady error, full controller (model) on mismatched plants: "
             + ("no such runs" if worst is None else
                f"{worst:.3f} m (bound {checks['bound_m']:g} m): "
                f"{'met' if checks['meets_bound'] else 'NOT met'}"),
             f"  runs where the observer made the error larger than the plain NMPC: "
             f"{len(checks['observer_worse_than_plain'])}"]
    for w in checks["observer_worse_than_plain"]:
        lines.append(f"    {w['plant']} {w['reference']} lag {w['lag']:g} s: "
                     f"{w['observer_m']:.2f} m vs {w['against']} {w['plain_m']:.2f} m")
    if checks["worst_noisy_error_m"] is not None:
        lines.append(f"  worst steady error with sensor noise (model): "
                     f"{checks['worst_noisy_error_m']:.2f} m (bound "
                     f"{checks['noisy_bound_m']:g} m): "
                     f"{'met' if checks['meets_noisy_bound'] else 'NOT met'}")
    lines.append(f"  solver failures (fallback steps) in all runs: {checks['failures']}")
    return "\n".join(lines)


def mechanism_records(lag: float = 3.0, plant: str = "nominal", reference: str = "straight",
                      modes: Sequence[str] = ("off", "command", "model"),
                      duration: float = 900.0, backend: str = DEFAULT_BACKEND
                      ) -> dict[str, SimulationRecord]:
    """The records behind the mechanism figure: one run per mode at one lag."""
    return {mode: run_scenario(scenario_for(Case(reference, plant, lag, mode), duration,
                                            backend)) for mode in modes}
