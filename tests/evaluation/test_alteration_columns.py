"""The alteration and holding columns of the campaign tables (issue 27): the same
figures as the run summary, stored in the run and target Parquet tables."""

from __future__ import annotations

import math
import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "viz"))

from viz_records import head_on_record

from vesselmpc.campaign import results
from vesselmpc.evaluation.encounter import encounter_metrics
from vesselmpc.evaluation.seamanship_columns import seamanship_columns


def test_alteration_columns_match_the_summary_and_fit_the_tables(tmp_path: Path) -> None:
    record = head_on_record()
    summary = encounter_metrics(record)
    run, targets = seamanship_columns(record)
    for key in ("alterations", "course_alterations", "speed_alterations", "engaged_targets",
                "not_held_targets", "no_starboard_alteration_targets", "port_at_cpa_targets",
                "on_route_at_end"):
        assert run[key] == summary[key], key
    assert run["route_deviation_end_m"] == summary["route_deviation_end_m"]
    # the swerve of 7.5 deg to starboard and back: one alteration, then a return
    assert run["alterations"] == 1 and run["engaged_targets"] == 1
    t1 = targets["T1"]
    item = summary["targets"][0]
    for key in ("alterations", "engaged", "starboard_alteration", "held",
                "port_of_route_at_cpa"):
        assert t1[key] == item[key], key
    assert t1["cpa_heading_deviation_deg"] == item["cpa_heading_deviation_deg"]
    expected = item["given_up_before_cpa_s"]
    assert (math.isnan(t1["given_up_before_cpa_s"]) if expected is None
            else t1["given_up_before_cpa_s"] == expected)
    row = {"run_id": "00000-x", "index": 0, "status": "ok", **run}
    results.write_run(tmp_path, row, [{"run_id": "00000-x", "index": 0, "target_id": "T1",
                                       **t1}])
    runs, tgts = results.read_runs(tmp_path), results.read_targets(tmp_path)
    assert int(runs["alterations"].iloc[0]) == run["alterations"]
    assert bool(runs["on_route_at_end"].iloc[0]) is run["on_route_at_end"]
    assert bool(tgts["engaged"].iloc[0]) is True
    assert tgts["cpa_heading_deviation_deg"].iloc[0] == t1["cpa_heading_deviation_deg"]
