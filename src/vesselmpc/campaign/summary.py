"""Campaign summary: collision rate, score distributions per encounter type.

Rates are over the runs that finished (``status == "ok"``); failed runs are counted
separately. Mean scores are over the targets a score applies to (see
:mod:`vesselmpc.evaluation.scoring`).
"""

from __future__ import annotations

import math
from typing import Any

from vesselmpc.evaluation.scoring import RULES


def _clean(value: Any) -> Any:
    """NaN -> None, numpy scalars -> Python, recursively (for JSON)."""
    if isinstance(value, dict):
        return {k: _clean(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [_clean(v) for v in value]
    if hasattr(value, "item") and not isinstance(value, (str, bytes)):
        value = value.item()
    if isinstance(value, float) and not math.isfinite(value):
        return None
    return value


def _mean(series: Any) -> float | None:
    values = series.dropna()
    return float(values.mean()) if len(values) else None


def _group(targets: Any) -> dict[str, Any]:
    n = len(targets)
    out: dict[str, Any] = {
        "targets": n,
        "collisions": int(targets["collision"].fillna(False).astype(bool).sum()),
        "domain_violations": int(targets["domain_violation"].fillna(False).astype(bool).sum()),
        "min_distance_median_m": (float(targets["min_distance_m"].median()) if n else None),
    }
    out["collision_rate"] = out["collisions"] / n if n else None
    out["mean_score"] = {r: _mean(targets[f"score_{r}"]) for r in RULES}
    out["score_quartiles"] = {
        r: [float(q) for q in targets[f"score_{r}"].dropna().quantile([0.25, 0.5, 0.75])]
        if targets[f"score_{r}"].notna().any() else None for r in RULES}
    return out


def _variant(runs: Any) -> dict[str, Any]:
    """Run-level figures of one variant: collisions, domain violations (runs with
    one), minimum distance (m, over the targets of a run) smallest, 5th percentile
    and median."""
    ok = runs[runs["status"] == "ok"]
    dist = ok["min_distance_m"].dropna()
    return {
        "runs": len(runs), "finished": len(ok), "failures": len(runs) - len(ok),
        "collisions": int(ok["collision"].fillna(False).astype(bool).sum()),
        "domain_violations": int(ok["domain_violation"].fillna(False).astype(bool).sum()),
        "min_distance_min_m": float(dist.min()) if len(dist) else None,
        "min_distance_p05_m": float(dist.quantile(0.05)) if len(dist) else None,
        "min_distance_median_m": float(dist.median()) if len(dist) else None,
        "fallbacks": int(ok["fallbacks"].fillna(0).sum()),
    }


def _chart(runs: Any) -> dict[str, Any]:
    """Chart figures of finished runs: groundings (hull inside a charted hazard on the
    0.1 s grid), hull-to-hazard clearance (m) smallest, 5th percentile and median, and
    the steps whose plan entered a buffered hazard, the last-resort and boxed-in steps
    (the fail-safe, :attr:`vesselmpc.control.safety.SafeAction.boxed_in_steps`)."""
    clear = runs["min_obstacle_clearance_m"].dropna()
    return {
        "runs": len(runs),
        "groundings": int(runs["grounding"].fillna(False).astype(bool).sum()),
        "min_obstacle_clearance_min_m": float(clear.min()) if len(clear) else None,
        "min_obstacle_clearance_p05_m": float(clear.quantile(0.05)) if len(clear) else None,
        "min_obstacle_clearance_median_m": float(clear.median()) if len(clear) else None,
        "obstacle_escape_steps": int(runs["obstacle_escape_steps"].fillna(0).sum()),
        "last_resort_steps": int(runs["last_resort_steps"].fillna(0).sum()),
        "boxed_in_steps": int(runs["boxed_in_steps"].fillna(0).sum()),
        "boxed_in_runs": int((runs["boxed_in_steps"].fillna(0) > 0).sum()),
    }


def summarize(runs: Any, targets: Any) -> dict[str, Any]:
    """The campaign's figures from the run and target tables (pandas DataFrames)."""
    ok = runs[runs["status"] == "ok"]
    ok_ids = set(ok["run_id"])
    ok_targets = targets[targets["run_id"].isin(ok_ids)]
    collided = ok["collision"].fillna(False).astype(bool)
    avoidable = ok["avoidable"].fillna(False).astype(bool)
    summary: dict[str, Any] = {
        "runs": len(runs),
        "finished": len(ok),
        "failures": len(runs) - len(ok),
        "avoidable": int(runs["avoidable"].fillna(False).astype(bool).sum()),
        "collisions": int(collided.sum()),
        "collisions_avoidable": int((collided & avoidable).sum()),
        "collision_rate": float(collided.mean()) if len(ok) else None,
        "domain_violations": int(ok["domain_violation"].fillna(False).astype(bool).sum()),
        "solver_messages": int(runs["solver_messages"].fillna(0).sum()),
        # failed QP subproblems over the finished runs (each retried by the backend)
        "qp_failures": int(ok["qp_failures"].fillna(0).sum()) if "qp_failures" in ok else 0,
        "mean_score": {r: _mean(ok_targets[f"score_{r}"]) for r in RULES},
        "per_encounter": {str(k): _group(g) for k, g in ok_targets.groupby("encounter")},
        "per_domain": {str(k): _group(g) for k, g in ok_targets.groupby("domain")},
    }
    variants = runs["variant"].dropna()
    if len(variants):
        summary["per_variant"] = {str(name): _variant(runs[runs["variant"] == name])
                                  for name in dict.fromkeys(variants)}
    charted = ok[ok["grounding"].notna()]
    if len(charted):
        summary["chart"] = {**_chart(charted), "per_encounter": {
            str(k): _chart(g) for k, g in charted.groupby("encounter")}}
    failed = runs[runs["status"] != "ok"]
    summary["failed_runs"] = [{"run_id": r, "error": e} for r, e in
                              zip(failed["run_id"], failed["error"], strict=True)][:20]
    return _clean(summary)


def _fmt(value: Any, digits: int = 3) -> str:
    if value is None:
        return "-"
    if isinstance(value, float):
        return f"{value:.{digits}g}"
    return str(value)


def format_summary(summary: dict[str, Any]) -> str:
    """A plain-text (Markdown) table of the summary."""
    lines = [f"runs {summary['runs']} (finished {summary['finished']}, failed "
             f"{summary['failures']}), avoidable by construction {summary['avoidable']}",
             f"collisions {summary['collisions']} (among avoidable: "
             f"{summary['collisions_avoidable']}), collision rate "
             f"{_fmt(summary['collision_rate'])}, domain violations "
             f"{summary['domain_violations']}", ""]
    header = "| encounter | targets | collisions | domain viol. | median min dist (m) | " \
             + " | ".join(RULES) + " |"
    lines += [header, "|" + "---|" * (5 + len(RULES))]
    groups = dict(summary.get("per_encounter", {}))
    groups["all"] = {"targets": sum(g["targets"] for g in groups.values()),
                     "collisions": sum(g["collisions"] for g in groups.values()),
                     "domain_violations": sum(g["domain_violations"] for g in groups.values()),
                     "min_distance_median_m": None, "mean_score": summary["mean_score"]}
    for name, g in groups.items():
        scores = " | ".join(_fmt(g["mean_score"].get(r)) for r in RULES)
        lines.append(f"| {name} | {g['targets']} | {g['collisions']} | "
                     f"{g['domain_violations']} | {_fmt(g['min_distance_median_m'], 4)} | "
                     f"{scores} |")
    if summary.get("per_variant"):
        lines += ["", "| variant | settings | runs | collisions | domain viol. | min dist min "
                  "(m) | p05 (m) | median (m) | fallback steps |", "|" + "---|" * 9]
        for name, v in summary["per_variant"].items():
            settings = ", ".join(f"{k.rsplit('.', 1)[-1]} {_fmt(x)}"
                                 for k, x in v.get("settings", {}).items())
            lines.append(f"| {name} | {settings} | {v['finished']} | {v['collisions']} | "
                         f"{v['domain_violations']} | {_fmt(v['min_distance_min_m'], 4)} | "
                         f"{_fmt(v['min_distance_p05_m'], 4)} | "
                         f"{_fmt(v['min_distance_median_m'], 4)} | {v['fallbacks']} |")
    if summary.get("chart"):
        lines += ["", "| encounter (first target) | runs | groundings | min obstacle clearance "
                  "(m) | p05 (m) | median (m) | escape steps | last-resort steps | boxed-in "
                  "steps (runs) |", "|" + "---|" * 9]
        rows = dict(summary["chart"]["per_encounter"])
        rows["all"] = summary["chart"]
        for name, c in rows.items():
            lines.append(f"| {name} | {c['runs']} | {c['groundings']} | "
                         f"{_fmt(c['min_obstacle_clearance_min_m'], 4)} | "
                         f"{_fmt(c['min_obstacle_clearance_p05_m'], 4)} | "
                         f"{_fmt(c['min_obstacle_clearance_median_m'], 4)} | "
                         f"{c['obstacle_escape_steps']} | {c['last_resort_steps']} | "
                         f"{c['boxed_in_steps']} ({c['boxed_in_runs']}) |")
    if summary.get("failed_runs"):
        lines.append("")
        lines.append("failed runs:")
        lines += [f"  {f['run_id']}: {f['error']}" for f in summary["failed_runs"]]
    return "\n".join(lines)
