"""Everything a closed-loop run produced, separate from plotting.

A :class:`SimulationRecord` holds named arrays (never read by column position:
every array has a field, and every column layout is documented here) and is saved
as ``record.npz`` plus ``record.json`` (metadata) in a results directory.

Control grid (one row per NMPC step, ``K`` steps):
    ``t`` (K,), ``x`` (K, 6) measured state, ``x_ref`` (K, 6) reference,
    ``tau`` (K, 2) commanded input (N, N·m), ``b_hat`` (K, 3), ``b_true`` (K, 3)
    true bias, ``solve_time``/``step_time`` (K,) s, ``status``/``iterations`` (K,),
    ``fallback`` (K,) bool, ``bound_violation`` (K,), ``constraint_slack`` (K,) largest
    slack of a hard constraint in the plan (a domain the plan cannot keep),
    ``predicted_x`` (K, N+1, 6),
    ``predicted_u`` (K, N, 2), ``situation`` (K, n_targets) codes of the run's
    COLREGs labels (``situation_history``: the planner's in planned mode, the NMPC's
    in tracking mode; see :func:`label_codes`), ``nmpc_situation`` (K, n_targets) codes
    of the NMPC's own internal classifier (its side constraints; the same as
    ``situation`` in tracking mode),
    ``side_active`` (K, n_targets) bool, ``rescued`` (K,) bool plan from the rescue
    solver, ``last_resort`` (K,) bool safe action applied (fallback plan used up, or
    boxed in), ``boxed_in`` (K,) bool safe action because no safe plan existed,
    ``envelope_violation`` (K,) largest violation of the manoeuvring envelope by the
    measured state (0: inside; see :mod:`vesselmpc.control.envelope`), ``track_age``
    (K, n_targets) s since the message time of the target's last AIS report as the
    controller saw it (0: seen directly, NaN: not heard yet or dropped),
    ``track_reports`` (K, n_targets) reports accepted so far, ``qp_failures`` (K,)
    QP subproblems the QP solver failed in the step (all solver calls, recovered or
    not), ``rescue_timeout`` (K,) bool the rescue spent its budget (SQP iterations)
    with the domains still violated.
Fine grid (the plant's step, ``n`` samples):
    ``fine_t`` (n,), ``fine_x`` (n, 6), ``fine_tau`` (n, 2) delivered input,
    ``fine_w`` (n, 10) environment vector, ``targets_fine`` (n_targets, n, 5) rows
    ``[north, east, v_north, v_east, heading]``.
"""

from __future__ import annotations

import json
from dataclasses import dataclass, field, fields
from pathlib import Path
from typing import Any

import numpy as np

from vesselmpc.colav.colregs import Situation
from vesselmpc.colav.domains import Domain, DomainPair
from vesselmpc.conventions import BoolArray, FloatArray, IntArray
from vesselmpc.json_output import finite
from vesselmpc.planning.slots import SITUATION_CODES

ARRAY_FIELDS = (
    "t", "x", "x_ref", "tau", "b_hat", "b_true", "solve_time", "step_time", "status",
    "iterations", "fallback", "bound_violation", "constraint_slack", "predicted_x",
    "predicted_u", "situation", "side_active", "track_age", "track_reports",
    "fine_t", "fine_x", "fine_tau", "fine_w", "targets_fine",
)
# arrays added later: records written before them load with zeros
OPTIONAL_ARRAY_FIELDS = {"rescued": np.bool_, "last_resort": np.bool_,
                         "envelope_violation": np.float64, "boxed_in": np.bool_,
                         "qp_failures": np.int64, "rescue_timeout": np.bool_}
# (K, n_targets) codes added later: records written before them take ``situation``
_LABEL_ARRAYS = ("nmpc_situation",)


def label_codes(histories: dict[str, list[tuple[float, str]]], target_ids: list[str],
                t: FloatArray) -> IntArray:
    """``(len(t), n_targets)`` codes (:data:`SITUATION_CODES`) of the label each target
    held at each time (s): its last change at or before it; safe (0) before the
    first and for a target without a history."""
    times = np.asarray(t, dtype=float)
    out = np.zeros((times.size, len(target_ids)), dtype=np.int64)
    for j, tid in enumerate(target_ids):
        hist = sorted(histories.get(tid, []))
        if not hist:
            continue
        starts = np.array([float(h[0]) for h in hist])
        codes = np.array([SITUATION_CODES[Situation(h[1])] for h in hist], dtype=np.int64)
        k = np.searchsorted(starts, times + 1e-9, side="right") - 1
        out[:, j] = np.where(k >= 0, codes[np.clip(k, 0, None)], 0)
    return out


@dataclass
class TargetInfo:
    """Static data of one target in a record: hull (m) and domain (None: no collision
    avoidance in the run)."""

    id: str
    length: float
    beam: float
    domain: Domain | None = None

    def as_dict(self) -> dict[str, Any]:
        return {"id": self.id, "length": self.length, "beam": self.beam,
                "domain": None if self.domain is None else self.domain.as_dict()}

    @classmethod
    def from_dict(cls, data: dict[str, Any]) -> TargetInfo:
        dom = data.get("domain")
        return cls(str(data["id"]), float(data["length"]), float(data["beam"]),
                   None if dom is None else Domain.from_dict(dom, f"targets.{data['id']}.domain"))


@dataclass
class SimulationRecord:
    """Recorded data of one run (see the module docstring for the array layouts)."""

    name: str
    backend: str
    scenario: dict[str, Any]
    t: FloatArray
    x: FloatArray
    x_ref: FloatArray
    tau: FloatArray
    b_hat: FloatArray
    b_true: FloatArray
    solve_time: FloatArray
    step_time: FloatArray
    status: IntArray
    iterations: IntArray
    fallback: BoolArray
    bound_violation: FloatArray
    constraint_slack: FloatArray
    predicted_x: FloatArray
    predicted_u: FloatArray
    situation: IntArray
    side_active: BoolArray
    fine_t: FloatArray
    fine_x: FloatArray
    fine_tau: FloatArray
    fine_w: FloatArray
    targets_fine: FloatArray
    sample_time: float
    limits: dict[str, float]
    own: dict[str, Any]  # vessel, plant, length, beam (m), domain (Domain.as_dict or None)
    targets: list[TargetInfo] = field(default_factory=list)
    situation_labels: list[str] = field(default_factory=list)
    situation_history: dict[str, list[tuple[float, str]]] = field(default_factory=dict)
    domain: str | None = None
    safety_distance: float = 0.0
    summary: dict[str, Any] = field(default_factory=dict)
    planner: dict[str, Any] = field(default_factory=dict)
    chart: dict[str, Any] = field(default_factory=dict)  # obstacle-slot counters (charts)
    track_age: FloatArray = field(default_factory=lambda: np.zeros((0, 0)))
    track_reports: IntArray = field(
        default_factory=lambda: np.zeros((0, 0), dtype=np.int64))
    ais: dict[str, int] | None = None
    """The AIS link's counts (:meth:`vesselmpc.ais.link.AisLink.summary`), None without."""
    intent: dict[str, Any] | None = None
    """The intent exchange (:meth:`vesselmpc.sim.intent.IntentExchange.record`), None
    without ``[intent]``."""
    rescued: BoolArray = field(default_factory=lambda: np.zeros(0, dtype=bool))
    last_resort: BoolArray = field(default_factory=lambda: np.zeros(0, dtype=bool))
    boxed_in: BoolArray = field(default_factory=lambda: np.zeros(0, dtype=bool))
    envelope_violation: FloatArray = field(default_factory=lambda: np.zeros(0))
    qp_failures: IntArray = field(default_factory=lambda: np.zeros(0, dtype=np.int64))
    rescue_timeout: BoolArray = field(default_factory=lambda: np.zeros(0, dtype=bool))
    nmpc_situation: IntArray = field(default_factory=lambda: np.zeros((0, 0), dtype=np.int64))

    def __post_init__(self) -> None:
        k = len(self.t)
        for name, dtype in OPTIONAL_ARRAY_FIELDS.items():
            if len(getattr(self, name)) != k:
                setattr(self, name, np.zeros(k, dtype=dtype))
        if np.shape(self.nmpc_situation) != np.shape(self.situation):
            # records written before it: the only codes they hold
            self.nmpc_situation = np.array(self.situation, dtype=np.int64)

    def save(self, directory: str | Path) -> Path:
        """Write ``record.npz`` and ``record.json`` into ``directory`` (created)."""
        out = Path(directory)
        out.mkdir(parents=True, exist_ok=True)
        arrays = {name: getattr(self, name)
                  for name in (*ARRAY_FIELDS, *OPTIONAL_ARRAY_FIELDS, *_LABEL_ARRAYS)}
        tmp = out / "record.tmp.npz"
        np.savez_compressed(tmp, **arrays)
        tmp.replace(out / "record.npz")
        meta = {f.name: getattr(self, f.name) for f in fields(self)
                if f.name not in (*ARRAY_FIELDS, *OPTIONAL_ARRAY_FIELDS, *_LABEL_ARRAYS)}
        meta["targets"] = [t.as_dict() for t in self.targets]
        (out / "record.json").write_text(json.dumps(finite(meta), indent=1, allow_nan=False,
                                                    default=_json_default))
        return out

    @classmethod
    def load(cls, directory: str | Path) -> SimulationRecord:
        """Read a record written by :meth:`save`."""
        src = Path(directory)
        meta = json.loads((src / "record.json").read_text())
        shape = meta.get("domain")
        own = meta.get("own", {})
        own["domain"] = _legacy_domain(own.get("domain"), shape)
        meta["targets"] = [TargetInfo.from_dict({**t, "domain": _legacy_domain(t.get("domain"),
                                                                               shape)})
                           for t in meta.get("targets", [])]
        with np.load(src / "record.npz") as data:
            # records written before the AIS link carry no track ages
            arrays = {name: data[name] for name in ARRAY_FIELDS if name in data.files}
            arrays.update({name: data[name] for name in (*OPTIONAL_ARRAY_FIELDS, *_LABEL_ARRAYS)
                           if name in data.files})
        return cls(**meta, **arrays)

    @property
    def n_targets(self) -> int:
        return len(self.targets)

    @property
    def own_domain(self) -> Domain | None:
        """Own ship's domain (None: no collision avoidance in the run)."""
        dom = self.own.get("domain")
        return None if dom is None else Domain.from_dict(dom, "own.domain")

    def domain_pair(self, i: int) -> DomainPair | None:
        """Own ship's and target ``i``'s domains with the run's safety distance."""
        own, target = self.own_domain, self.targets[i].domain
        if own is None or target is None:
            return None
        return DomainPair(own, target, self.safety_distance)


def _legacy_domain(domain: dict[str, Any] | None, shape: str | None) -> dict[str, Any] | None:
    """Records written before domains carried their shape: the run's shape, or None
    when the run had no collision avoidance."""
    if domain is None or "shape" in domain:
        return domain
    if shape is None:
        return None
    return {**domain, "shape": shape}


def _json_default(value: object) -> object:
    if isinstance(value, np.generic):
        return value.item()
    if isinstance(value, np.ndarray):
        return value.tolist()
    raise TypeError(f"not JSON serialisable: {type(value)}")
