"""Issue 10's acceptance, measured on one or more campaign output directories.

    .venv/bin/python tools/seamanship_acceptance.py OUT [OUT ...] [--json]

Reads ``OUT/runs/*.parquet`` and ``OUT/targets/*.parquet`` (written by ``vesselmpc
campaign``; the seamanship columns come from :mod:`vesselmpc.evaluation.seamanship`) and
prints every acceptance line of issue 10 with its measured value and PASS/FAIL, or
one JSON document with ``--json``. Exit status 0 when every line passes, 1 otherwise,
2 on bad input. Runs that did not finish count as failures of every line.
"""

from __future__ import annotations

import argparse
import json
import math
import sys
from pathlib import Path
from typing import Any

GIVE_WAY = ("crossing_give_way", "head_on", "overtaking")
TCPA_MIN_S = 300.0
GIVE_WAY_SIZE_DEG = 30.0
HEAD_ON_SIZE_DEG = 20.0
BACK_ON_ROUTE_S = 600.0
RULES_13_16_MIN = 0.85
RULE_17_MIN = 0.7
# a tolerance on measured angles: the planner commands 30 deg, the heading settles
# within a degree of it
SIZE_TOLERANCE_DEG = 1.0


def _load(dirs: list[Path]) -> tuple[Any, Any]:
    import pandas as pd

    from vesselmpc.campaign import results

    runs, targets = [], []
    for d in dirs:
        if not (d / "runs").is_dir():
            raise FileNotFoundError(f"{d}: no runs/ directory (not a campaign output)")
        r = results.read_runs(d)
        t = results.read_targets(d)
        r["source"] = str(d)
        t["source"] = str(d)
        runs.append(r)
        targets.append(t)
    return pd.concat(runs, ignore_index=True), pd.concat(targets, ignore_index=True)


def _line(name: str, value: Any, ok: bool, detail: str = "") -> dict[str, Any]:
    return {"line": name, "value": value, "pass": bool(ok), "detail": detail}


def _ids(frame: Any, limit: int = 6) -> str:
    keys = sorted(set(frame["run_id"].astype(str)))
    more = f" (+{len(keys) - limit})" if len(keys) > limit else ""
    return ", ".join(keys[:limit]) + more


def evaluate(runs: Any, targets: Any) -> list[dict[str, Any]]:
    """The acceptance lines of issue 10."""
    ok_runs = runs[runs["status"] == "ok"]
    failed = int((runs["status"] != "ok").sum())
    ok_ids = set(ok_runs["run_id"])
    tg = targets[targets["run_id"].isin(ok_ids)]
    out = [_line("runs finished", f"{len(ok_runs)}/{len(runs)}", failed == 0)]
    coll = ok_runs[ok_runs["collision"].fillna(False).astype(bool)]
    out.append(_line("0 collisions", len(coll), len(coll) == 0, _ids(coll)))
    viol = ok_runs[ok_runs["domain_violation_samples"].fillna(0) > 0]
    out.append(_line("0 fine-grid domain violations (runs)", len(viol), len(viol) == 0,
                     _ids(viol)))
    # first alteration to port while a give-way/head-on target is engaged
    engaged = tg[tg["label"].isin(("crossing_give_way", "head_on"))]
    port_runs = ok_runs[ok_runs["run_id"].isin(set(engaged["run_id"]))
                        & (ok_runs["first_alteration_side"] == "port")]
    out.append(_line("0 runs with first alteration to port (head-on/give-way present)",
                     len(port_runs), len(port_runs) == 0, _ids(port_runs)))
    p17 = tg[tg["port_turn_17c"].fillna(False).astype(bool)]
    out.append(_line("0 rule-17(c) port turns", len(p17), len(p17) == 0, _ids(p17)))
    ahead = tg[tg["crossed_ahead_m"].notna()]
    out.append(_line("0 crossings ahead of a give-way target", len(ahead), len(ahead) == 0,
                     _ids(ahead)))
    late = ok_runs[~ok_runs["back_on_route"].fillna(False).astype(bool)
                   | ~(ok_runs["back_on_route_after_last_cpa_s"].fillna(math.inf)
                       <= BACK_ON_ROUTE_S)]
    worst = ok_runs["back_on_route_after_last_cpa_s"].max()
    # never back before the run ended, which came less than 600 s after the last CPA:
    # the verdict is open, and counted as not back
    cut = late[late["back_on_route_after_last_cpa_s"].isna()
               & (late["duration_s"] - late["last_cpa_s"] < BACK_ON_ROUTE_S)] \
        if "last_cpa_s" in late.columns else late.iloc[0:0]
    cut_note = f"; {len(cut)} of them ended < {BACK_ON_ROUTE_S:.0f} s after it" if len(cut) else ""
    out.append(_line(f"every run back within 50 m of its route within {BACK_ON_ROUTE_S:.0f} s "
                     "after its last CPA",
                     f"{len(late)} runs not (slowest {worst:.0f} s{cut_note})",
                     len(late) == 0, _ids(late)))
    spd = int(ok_runs["speed_excursion_steps"].fillna(0).sum())
    spd_runs = ok_runs[ok_runs["speed_excursion_steps"].fillna(0) > 0]
    out.append(_line("surge within [1 m/s, 1.3 x route speed] (steps outside, not last resort)",
                     f"{spd} steps in {len(spd_runs)} runs (surge {ok_runs['surge_min'].min():.2f}"
                     f"-{ok_runs['surge_max'].max():.2f} m/s)", spd == 0, _ids(spd_runs)))
    rot = int(ok_runs["rate_of_turn_excursion_steps"].fillna(0).sum())
    rot_runs = ok_runs[ok_runs["rate_of_turn_excursion_steps"].fillna(0) > 0]
    out.append(_line("rate of turn within its bound (steps outside, not last resort)",
                     f"{rot} steps in {len(rot_runs)} runs (max "
                     f"{ok_runs['max_rate_of_turn_deg_s'].max():.2f} deg/s)", rot == 0,
                     _ids(rot_runs)))
    lr = int(ok_runs["last_resort_steps"].fillna(0).sum())
    out.append(_line("last-resort steps (goal 0)", lr, lr == 0))
    acc = {k: int(ok_runs[k].fillna(0).sum()) for k in
           ("solver_failures", "rescued_steps", "fallback_steps")}
    out.append(_line("accounting (reported, no threshold)", acc, True))
    for label, size in (("crossing_give_way", GIVE_WAY_SIZE_DEG), ("head_on", HEAD_ON_SIZE_DEG)):
        rows = tg[tg["label"] == label]
        none = rows[rows["first_alteration_t_s"].isna()]
        early = rows[rows["first_alteration_tcpa_s"] < TCPA_MIN_S]
        small = rows[(rows["first_alteration_size_deg"] < size - SIZE_TOLERANCE_DEG)
                     | (rows["first_alteration_side"] == "port")]
        bad = len(none) + len(early) + len(small)
        tcpa = rows["first_alteration_tcpa_s"]
        sz = rows["first_alteration_size_deg"]
        value = (f"{len(rows)} targets: {len(none)} without, {len(early)} TCPA < "
                 f"{TCPA_MIN_S:.0f} s (min {tcpa.min():.0f} s), {len(small)} < {size:.0f} deg "
                 f"or to port (min {sz.min():.1f} deg)") if len(rows) else "no such target"
        out.append(_line(f"first alteration {label}: TCPA >= {TCPA_MIN_S:.0f} s and >= "
                         f"{size:.0f} deg starboard", value, bad == 0,
                         _ids(none) + " | " + _ids(early) + " | " + _ids(small)))
    for rule in ("rule13", "rule14", "rule15", "rule16", "rule17"):
        col = tg[f"score_{rule}"].dropna()
        need = RULE_17_MIN if rule == "rule17" else RULES_13_16_MIN
        mean = float(col.mean()) if len(col) else math.nan
        out.append(_line(f"mean {rule} score >= {need}", f"{mean:.3f} (n={len(col)})",
                         bool(len(col)) and mean >= need))
    return out


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("out", nargs="+", type=Path, help="campaign output directories")
    parser.add_argument("--json", action="store_true", help="one JSON document on stdout")
    args = parser.parse_args(argv)
    try:
        runs, targets = _load(args.out)
    except (FileNotFoundError, OSError, ValueError) as exc:
        print(f"error: {exc}", file=sys.stderr)
        return 2
    lines = evaluate(runs, targets)
    if args.json:
        print(json.dumps({"directories": [str(d) for d in args.out], "lines": lines},
                         default=str))
    else:
        for ln in lines:
            tag = "PASS" if ln["pass"] else "FAIL"
            detail = f"   [{ln['detail']}]" if ln["detail"] and not ln["pass"] else ""
            print(f"{tag}  {ln['line']}: {ln['value']}{detail}")
    return 0 if all(ln["pass"] for ln in lines) else 1


if __name__ == "__main__":
    sys.exit(main())
