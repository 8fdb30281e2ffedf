"""The campaign's Parquet datasets: one row per run, one row per (run, target).

``OUT/runs/<run_id>.parquet`` and ``OUT/targets/<run_id>.parquet`` are written as
each run finishes, to a hidden temporary file first and then renamed atomically
(:func:`os.replace`), the target rows before the run row: a run counts as finished
once its run file exists, and a crash or Ctrl-C loses no finished run. Readers skip
files starting with ``.`` (pyarrow's default), so half-written files are never read.
The column layouts are fixed by :data:`RUN_SCHEMA` and :data:`TARGET_SCHEMA`.
"""

from __future__ import annotations

import os
from collections.abc import Iterable, Sequence
from pathlib import Path
from typing import Any

from vesselmpc.evaluation.scoring import PENALTIES, RULES

RUN_FIELDS: list[tuple[str, str]] = [
    ("run_id", "string"), ("index", "int64"), ("campaign", "string"), ("name", "string"),
    ("encounter", "string"), ("encounters", "string"), ("n_targets", "int64"),
    ("domain", "string"), ("avoidable", "bool"), ("spawn_ok", "bool"), ("escape", "string"),
    ("status", "string"), ("error", "string"), ("traceback", "string"),
    ("duration_s", "float64"), ("steps", "int64"), ("wall_time_s", "float64"),
    ("worker", "string"), ("backend", "string"), ("collision", "bool"),
    ("domain_violation", "bool"), ("min_distance_m", "float64"),
    ("collision_time_s", "float64"),
    *[(f"score_{r}", "float64") for r in RULES],
    ("cross_track_max_m", "float64"), ("cross_track_rms_m", "float64"),
    ("time_lost_s", "float64"), ("effort_surge", "float64"), ("effort_yaw", "float64"),
    ("fallbacks", "int64"), ("max_solve_time_ms", "float64"), ("solver_messages", "int64"),
    *[(name, "int64") for name in ("solver_failures", "rescued_steps", "fallback_steps",
                                   "last_resort_steps", "qp_failures", "qp_failure_steps",
                                   "speed_excursion_steps",
                                   "rate_of_turn_excursion_steps", "port_turns_17c",
                                   "crossings_ahead", "domain_violation_samples")],
    ("min_clearance_m", "float64"), ("surge_min", "float64"), ("surge_max", "float64"),
    ("max_rate_of_turn_deg_s", "float64"), ("max_route_deviation_m", "float64"),
    ("back_on_route", "bool"), ("back_on_route_after_last_cpa_s", "float64"),
    ("last_cpa_s", "float64"),
    ("first_alteration_side", "string"), ("first_alteration_t_s", "float64"),
    *[(name, "int64") for name in ("alterations", "course_alterations", "speed_alterations",
                                   "engaged_targets", "not_held_targets",
                                   "no_starboard_alteration_targets",
                                   "port_at_cpa_targets")],
    ("route_deviation_end_m", "float64"), ("on_route_at_end", "bool"),
    ("variant", "string"), ("encounter_index", "int64"),
    ("grounding", "bool"), ("min_obstacle_clearance_m", "float64"),
    ("nearest_obstacle", "string"), ("obstacle_escape_steps", "int64"),
    ("boxed_in_steps", "int64"),
]
"""Columns of the run table (name, Arrow type)."""

TARGET_FIELDS: list[tuple[str, str]] = [
    ("run_id", "string"), ("index", "int64"), ("target_id", "string"),
    ("encounter", "string"), ("domain", "string"), ("avoidable", "bool"),
    ("bearing_deg", "float64"), ("speed_ratio", "float64"), ("tcpa_drawn_s", "float64"),
    ("dcpa_drawn_m", "float64"), ("dcpa_fraction", "float64"), ("side", "int64"),
    ("initial_range_m", "float64"), ("initial_aspect_deg", "float64"),
    ("course_deg", "float64"), ("speed", "float64"),
    ("min_distance_m", "float64"), ("time_cpa_s", "float64"), ("collision", "bool"),
    ("collision_time_s", "float64"), ("domain_violation", "bool"),
    ("violation_duration_s", "float64"), ("entered", "bool"), ("entry_time_s", "float64"),
    ("situation", "string"), ("passing_side", "string"),
    ("course_change_starboard_deg", "float64"), ("course_change_port_deg", "float64"),
    ("speed_increase", "float64"), ("speed_reduction", "float64"),
    *[(f"score_{r}", "float64") for r in RULES],
    *[(f"p_{p}", "float64") for p in PENALTIES],
    ("label", "string"), ("first_alteration_t_s", "float64"),
    ("first_alteration_range_m", "float64"), ("first_alteration_tcpa_s", "float64"),
    ("first_alteration_side", "string"), ("first_alteration_size_deg", "float64"),
    ("port_turn_17c", "bool"), ("crossed_ahead_m", "float64"),
    ("min_clearance_m", "float64"), ("domain_violation_samples", "int64"),
    ("alterations", "int64"), ("engaged", "bool"), ("starboard_alteration", "bool"),
    ("held", "bool"), ("given_up_before_cpa_s", "float64"),
    ("cpa_heading_deviation_deg", "float64"), ("port_of_route_at_cpa", "bool"),
]
"""Columns of the per-target table (name, Arrow type)."""

TIMING_COLUMNS = ("wall_time_s", "worker", "max_solve_time_ms", "backend")
"""Run columns that depend on the machine, not on the scenario."""


def _schema(fields: Sequence[tuple[str, str]]) -> Any:
    import pyarrow as pa

    types = {"string": pa.string(), "int64": pa.int64(), "float64": pa.float64(),
             "bool": pa.bool_()}
    return pa.schema([(name, types[kind]) for name, kind in fields])


def run_schema() -> Any:
    return _schema(RUN_FIELDS)


def target_schema() -> Any:
    return _schema(TARGET_FIELDS)


def _write(rows: Iterable[dict[str, Any]], schema: Any, directory: Path, stem: str) -> Path:
    import pyarrow as pa
    import pyarrow.parquet as pq

    directory.mkdir(parents=True, exist_ok=True)
    names = set(schema.names)
    table = pa.Table.from_pylist([{k: v for k, v in r.items() if k in names} for r in rows],
                                 schema=schema)
    final = directory / f"{stem}.parquet"
    tmp = directory / f".{stem}.{os.getpid()}.tmp"
    pq.write_table(table, tmp)
    os.replace(tmp, final)
    return final


def write_run(out_dir: str | Path, run_row: dict[str, Any],
              target_rows: Sequence[dict[str, Any]]) -> Path:
    """Write one run's target rows, then its run row (atomically); returns the run file."""
    out = Path(out_dir)
    stem = str(run_row["run_id"])
    _write(target_rows, target_schema(), out / "targets", stem)
    return _write([run_row], run_schema(), out / "runs", stem)


def _read(directory: Path, schema: Any) -> Any:
    import pyarrow.parquet as pq

    if not directory.is_dir() or not any(directory.glob("*.parquet")):
        return schema.empty_table().to_pandas()
    return pq.read_table(directory, schema=schema).to_pandas()


def read_runs(out_dir: str | Path) -> Any:
    """The run table as a pandas DataFrame (empty with the columns when none)."""
    return _read(Path(out_dir) / "runs", run_schema())


def read_targets(out_dir: str | Path) -> Any:
    """The per-target table as a pandas DataFrame."""
    return _read(Path(out_dir) / "targets", target_schema())


def finished_runs(out_dir: str | Path) -> dict[str, str]:
    """``run_id -> status`` of every run with a run file."""
    runs = read_runs(out_dir)
    return dict(zip(runs["run_id"].astype(str), runs["status"].astype(str), strict=True))
