"""Issue 27's acceptance: one alteration, held until past and clear, no bigger than needed.

``vesselmpc experiment seamanship [--set NAME,...]`` runs the campaigns of each set with
the campaign runner (:mod:`vesselmpc.campaign`, resumed in ``--out``) and the shipped
``multi_target`` scenario, then computes here, from the campaign tables (the columns of
:mod:`vesselmpc.evaluation.seamanship_columns`) and the campaign summaries, each
acceptance figure against its threshold (PASS/FAIL per line). The sets:

- ``multi_target``: the shipped scenario: at most ``MAX_ALTERATIONS_MULTI`` (1)
  alteration, 0 domain violations;
- ``dense``: dense traffic (``seamanship_dense``, 6-10 ships from every sector) and
  near misses (``seamanship_near_miss``): median alterations per run at most 1, never
  more than 2, 0 collisions, 0 domain violations (runs with a sample inside a domain);
- ``holding``: the head-on and give-way ships classified from the start
  (:mod:`vesselmpc.evaluation.holding`) on Imazu (``seamanship_imazu``, circle
  domains), on crossings from starboard alone and before a head-on ship
  (``seamanship_holding``) and in dense traffic and near misses: every one gets a
  starboard alteration; for at most ``MAX_NOT_HELD`` (5 %) the alteration is not held;
  at their CPA the heading is never to port of the route's course;
- ``crossing``: crossings from starboard at right angles 150-500 m ahead
  (``seamanship_crossing``), per domain shape: no run the planner left alone (no
  alteration for the target) ends closer than ``LEFT_ALONE_RATIO`` (0.9) times the
  median CPA of the runs it acted on (centre distances, m);
- ``imazu``: Imazu 22, circle domains R = 100 m: route deviation at most 1200 m in
  every run and at most 800 m median, every closest approach at least 150 m, every
  run back on its route at the end (within 50 m);
- ``random_200``: the COLREGs scores of ``random_200`` as its campaign summary gives
  them: mean rule 17 at least 0.85, rules 13-16 at least 0.95 each, 0 collisions.

Runs that did not finish fail every line of their set.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from typing import Any

MAX_ALTERATIONS_MULTI = 1
MEDIAN_ALTERATIONS = 1.0
MAX_ALTERATIONS = 2
MAX_NOT_HELD = 0.05
LEFT_ALONE_RATIO = 0.9
MAX_ROUTE_DEVIATION_M = 1200.0
MEDIAN_ROUTE_DEVIATION_M = 800.0
MIN_CPA_M = 150.0
RULE_17_MIN = 0.85
RULES_13_16_MIN = 0.95

SETS: dict[str, tuple[str, ...]] = {
    "multi_target": (),
    "dense": ("seamanship_dense", "seamanship_near_miss"),
    "holding": ("seamanship_imazu", "seamanship_holding", "seamanship_dense",
                "seamanship_near_miss"),
    "crossing": ("seamanship_crossing",),
    "imazu": ("seamanship_imazu",),
    "random_200": ("random_200",),
}
"""Each set and the shipped campaigns it reads (``multi_target``: the scenario)."""
SCENARIO = "multi_target"


@dataclass
class CampaignTables:
    """One campaign's results: the run and target tables (pandas) and its summary."""

    runs: Any
    targets: Any
    summary: dict[str, Any]

    def ok_runs(self) -> Any:
        return self.runs[self.runs["status"] == "ok"]

    def ok_targets(self) -> Any:
        return self.targets[self.targets["run_id"].isin(set(self.ok_runs()["run_id"]))]

    @property
    def failed(self) -> int:
        return int((self.runs["status"] != "ok").sum())


def line(set_name: str, name: str, value: Any, threshold: str, ok: bool,
         detail: str = "") -> dict[str, Any]:
    """One acceptance line."""
    return {"set": set_name, "line": name, "value": value, "threshold": threshold,
            "pass": bool(ok), "detail": detail}


def _num(value: Any) -> float | None:
    return None if value is None or (isinstance(value, float) and math.isnan(value)) \
        else float(value)


def _finished(set_name: str, tables: Sequence[CampaignTables]) -> list[dict[str, Any]]:
    """A line for runs that did not finish (none: no line)."""
    failed = sum(t.failed for t in tables)
    runs = sum(len(t.runs) for t in tables)
    if runs and not failed:
        return []
    return [line(set_name, "every run finished", failed, "0 failed", False,
                 f"{failed} of {runs} runs failed" if runs else "no runs")]


def multi_target_lines(summary: Mapping[str, Any]) -> list[dict[str, Any]]:
    """The ``multi_target`` set from the scenario's run summary."""
    alterations = int(summary.get("alterations", 0))
    violations = int(summary.get("domain_violations", 0))
    return [line("multi_target", "alterations", alterations, f"<= {MAX_ALTERATIONS_MULTI}",
                 alterations <= MAX_ALTERATIONS_MULTI,
                 f"course {summary.get('course_alterations')}, speed "
                 f"{summary.get('speed_alterations')}"),
            line("multi_target", "domain violations (samples)", violations, "0",
                 violations == 0)]


def dense_lines(tables: Sequence[CampaignTables]) -> list[dict[str, Any]]:
    """The ``dense`` set: alterations per run, collisions, domain violations."""
    import pandas as pd

    runs = pd.concat([t.ok_runs() for t in tables], ignore_index=True)
    out = _finished("dense", tables)
    n = len(runs)
    alt = runs["alterations"].astype(float)
    median = float(alt.median()) if n else math.nan
    worst = int(alt.max()) if n else 0
    counts = ", ".join(f"{k}: {v}" for k, v in sorted(alt.astype(int).value_counts().items()))
    collisions = int(runs["collision"].fillna(False).astype(bool).sum())
    violations = int(runs["domain_violation"].fillna(False).astype(bool).sum())
    out += [line("dense", "median alterations per run", median, f"<= {MEDIAN_ALTERATIONS:g}",
                 n > 0 and median <= MEDIAN_ALTERATIONS, f"{n} runs; runs per count {counts}"),
            line("dense", "max alterations per run", worst, f"<= {MAX_ALTERATIONS}",
                 n > 0 and worst <= MAX_ALTERATIONS,
                 _worst(runs, "alterations", MAX_ALTERATIONS)),
            line("dense", "collisions (runs)", collisions, "0", collisions == 0),
            line("dense", "domain violations (runs)", violations, "0", violations == 0,
                 _ids(runs[runs["domain_violation"].fillna(False).astype(bool)]))]
    return out


def _ids(frame: Any, limit: int = 5) -> str:
    keys = [str(k) for k in frame.get("name", frame.get("run_id", []))]
    more = f" (+{len(keys) - limit})" if len(keys) > limit else ""
    return ", ".join(keys[:limit]) + more


def _worst(runs: Any, column: str, limit: float) -> str:
    over = runs[runs[column].astype(float) > limit]
    return f"over: {_ids(over)}" if len(over) else ""


def holding_lines(tables: Mapping[str, CampaignTables]) -> list[dict[str, Any]]:
    """The ``holding`` set over every campaign given, with a detail per campaign."""
    import pandas as pd

    per = {name: t.ok_targets() for name, t in tables.items()}
    engaged = {name: frame[frame["engaged"].fillna(False).astype(bool)]
               for name, frame in per.items()}
    every = pd.concat(list(engaged.values()), ignore_index=True)
    n = len(every)
    out = _finished("holding", list(tables.values()))

    def count(frame: Any, column: str, value: bool) -> int:
        return int((frame[column].astype("boolean") == value).fillna(False).sum())

    def detail(column: str, value: bool) -> str:
        return "; ".join(f"{name}: {count(f, column, value)} of {len(f)}"
                         for name, f in engaged.items())

    no_stbd = count(every, "starboard_alteration", False)
    not_held = count(every, "held", False)
    port = count(every, "port_of_route_at_cpa", True)
    not_held_rows = every["held"].astype("boolean").eq(False).fillna(False).astype(bool)
    given_up = every.loc[not_held_rows, "given_up_before_cpa_s"].dropna()
    share = not_held / n if n else math.nan
    median_txt = (f"; given up a median {float(given_up.median()):.0f} s before the CPA"
                  if len(given_up) else "")
    out += [line("holding", "engaged ships without a starboard alteration", no_stbd, "0",
                 n > 0 and no_stbd == 0, f"{n} engaged; " + detail("starboard_alteration",
                                                                   False)),
            line("holding", "share of engaged ships whose alteration is not held", share,
                 f"<= {MAX_NOT_HELD:g}", n > 0 and share <= MAX_NOT_HELD,
                 f"{not_held} of {n}{median_txt}; " + detail("held", False)),
            line("holding", "engaged ships with the heading to port of the route at CPA",
                 port, "0", port == 0, detail("port_of_route_at_cpa", True))]
    return out


def crossing_lines(tables: CampaignTables) -> list[dict[str, Any]]:
    """The ``crossing`` set, per domain shape: the ships left alone against the ships
    acted on."""
    targets = tables.ok_targets()
    out = _finished("crossing", [tables])
    for domain, frame in targets.groupby("domain", sort=True):
        acted = frame[frame["alterations"] > 0]
        alone = frame[frame["alterations"] == 0]
        if not len(acted):
            out.append(line("crossing", f"{domain}: closest left alone / median acted on",
                            None, f">= {LEFT_ALONE_RATIO:g}", False,
                            f"the planner acted on none of {len(frame)} runs"))
            continue
        median = float(acted["min_distance_m"].median())
        closest = float(alone["min_distance_m"].min()) if len(alone) else math.inf
        ratio = closest / median if median > 0 else math.inf
        out.append(line("crossing", f"{domain}: closest left alone / median acted on",
                        None if math.isinf(ratio) else ratio, f">= {LEFT_ALONE_RATIO:g}",
                        ratio >= LEFT_ALONE_RATIO,
                        f"acted on {len(acted)} (median CPA {median:.0f} m), left alone "
                        f"{len(alone)}" + (f" (closest {closest:.0f} m)" if len(alone) else "")))
    return out


def imazu_lines(tables: CampaignTables) -> list[dict[str, Any]]:
    """The ``imazu`` set: route deviation, closest approach, back on the route."""
    runs = tables.ok_runs()
    n = len(runs)
    out = _finished("imazu", [tables])
    dev = runs["max_route_deviation_m"].astype(float)
    worst, median = (float(dev.max()), float(dev.median())) if n else (math.nan, math.nan)
    cpa = float(runs["min_distance_m"].min()) if n else math.nan
    off = runs[~runs["on_route_at_end"].fillna(False).astype(bool)]
    out += [line("imazu", "max route deviation (m)", worst, f"<= {MAX_ROUTE_DEVIATION_M:g}",
                 n > 0 and worst <= MAX_ROUTE_DEVIATION_M,
                 _worst(runs, "max_route_deviation_m", MAX_ROUTE_DEVIATION_M)),
            line("imazu", "median route deviation (m)", median,
                 f"<= {MEDIAN_ROUTE_DEVIATION_M:g}", n > 0 and median <= MEDIAN_ROUTE_DEVIATION_M,
                 f"{n} runs"),
            line("imazu", "smallest closest approach (m)", cpa, f">= {MIN_CPA_M:g}",
                 n > 0 and cpa >= MIN_CPA_M,
                 f"below: {_ids(runs[runs['min_distance_m'] < MIN_CPA_M])}"
                 if n and cpa < MIN_CPA_M else ""),
            line("imazu", "runs not back on the route at the end", len(off), "0",
                 n > 0 and len(off) == 0, _ids(off))]
    return out


def random_200_lines(tables: CampaignTables) -> list[dict[str, Any]]:
    """The ``random_200`` set from its campaign summary (the existing scoring)."""
    s = tables.summary
    scores = s.get("mean_score", {})
    out = _finished("random_200", [tables])
    finished = int(s.get("finished", 0))
    r17 = _num(scores.get("rule17"))
    out.append(line("random_200", "mean rule-17 score", r17, f">= {RULE_17_MIN:g}",
                    r17 is not None and r17 >= RULE_17_MIN, f"{finished} runs"))
    for rule in ("rule13", "rule14", "rule15", "rule16"):
        value = _num(scores.get(rule))
        out.append(line("random_200", f"mean {rule.replace('rule', 'rule-')} score", value,
                        f">= {RULES_13_16_MIN:g}",
                        value is None or value >= RULES_13_16_MIN,
                        "" if value is not None else "no target this rule applies to"))
    collisions = int(s.get("collisions", 0))
    out.append(line("random_200", "collisions", collisions, "0", collisions == 0))
    return out


def set_lines(name: str, tables: Mapping[str, CampaignTables],
              scenario_summary: Mapping[str, Any] | None = None) -> list[dict[str, Any]]:
    """The acceptance lines of set ``name`` (see the module docstring)."""
    if name == "multi_target":
        return multi_target_lines(scenario_summary or {})
    chosen = [tables[c] for c in SETS[name]]
    if name == "dense":
        return dense_lines(chosen)
    if name == "holding":
        return holding_lines({c: tables[c] for c in SETS[name]})
    figure = {"crossing": crossing_lines, "imazu": imazu_lines,
              "random_200": random_200_lines}[name]
    return figure(chosen[0])


def _value(value: Any) -> str:
    if value is None:
        return "-"
    if isinstance(value, float):
        return f"{value:.3g}" if abs(value) < 10 else f"{value:.0f}"
    return str(value)


def format_lines(lines: Sequence[Mapping[str, Any]]) -> str:
    """The lines as text: ``PASS|FAIL  set  line  value  (threshold)  detail``."""
    width = max((len(str(x["line"])) for x in lines), default=10)
    out = []
    for x in lines:
        status = "PASS" if x["pass"] else "FAIL"
        detail = f"  {x['detail']}" if x["detail"] else ""
        out.append(f"{status}  {x['set']:<12} {x['line']:<{width}}  {_value(x['value']):>7} "
                   f"({x['threshold']}){detail}")
    return "\n".join(out)
