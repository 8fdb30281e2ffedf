"""Issue 27's acceptance figures (``vesselmpc experiment seamanship``) on small tables."""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

import pandas as pd
import pytest

from cli_checks import error_line
from vesselmpc.cli import main
from vesselmpc.experiments import seamanship as study


def tables(runs: list[dict[str, Any]], targets: list[dict[str, Any]] | None = None,
           summary: dict[str, Any] | None = None) -> study.CampaignTables:
    run_rows = [{"status": "ok", "name": r["run_id"], **r} for r in runs]
    return study.CampaignTables(pd.DataFrame(run_rows), pd.DataFrame(targets or []),
                                summary or {})


def by_line(lines: list[dict[str, Any]]) -> dict[str, dict[str, Any]]:
    return {x["line"]: x for x in lines}


def test_multi_target_counts_alterations_and_violations() -> None:
    ok = by_line(study.multi_target_lines({"alterations": 1, "domain_violations": 0}))
    assert ok["alterations"]["pass"] and ok["domain violations (samples)"]["pass"]
    bad = by_line(study.multi_target_lines({"alterations": 3, "domain_violations": 2}))
    assert not bad["alterations"]["pass"] and bad["alterations"]["value"] == 3
    assert not bad["domain violations (samples)"]["pass"]


def _dense_run(i: int, alterations: int, collision: bool = False,
               violation: bool = False) -> dict[str, Any]:
    return {"run_id": f"r{i}", "alterations": alterations, "collision": collision,
            "domain_violation": violation}


def test_dense_median_and_max_alterations_over_both_campaigns() -> None:
    dense = tables([_dense_run(0, 1), _dense_run(1, 2), _dense_run(2, 0)])
    near = tables([_dense_run(3, 1), _dense_run(4, 1)])
    lines = by_line(study.dense_lines([dense, near]))
    assert lines["median alterations per run"]["value"] == 1.0
    assert lines["median alterations per run"]["pass"]
    assert lines["max alterations per run"]["value"] == 2
    assert lines["max alterations per run"]["pass"]
    assert lines["collisions (runs)"]["pass"] and lines["domain violations (runs)"]["pass"]
    worse = by_line(study.dense_lines([tables([_dense_run(0, 2), _dense_run(1, 3, True, True)])]))
    assert worse["median alterations per run"]["value"] == 2.5
    assert not worse["median alterations per run"]["pass"]
    assert not worse["max alterations per run"]["pass"]
    assert "r1" in worse["max alterations per run"]["detail"]
    assert worse["collisions (runs)"]["value"] == 1
    assert not worse["domain violations (runs)"]["pass"]


def test_a_failed_run_fails_its_set() -> None:
    t = tables([_dense_run(0, 1), {"run_id": "r9", "status": "failed"}])
    lines = study.dense_lines([t])
    assert lines[0]["line"] == "every run finished" and not lines[0]["pass"]


def _ship(run: str, engaged: bool, starboard: bool | None, held: bool | None,
          port: bool | None, given_up: float | None = None) -> dict[str, Any]:
    return {"run_id": run, "engaged": engaged, "starboard_alteration": starboard,
            "held": held, "port_of_route_at_cpa": port, "given_up_before_cpa_s": given_up}


def test_holding_counts_only_engaged_ships() -> None:
    imazu = tables([{"run_id": "a"}, {"run_id": "b"}], [
        _ship("a", True, True, True, False),
        _ship("a", True, True, False, True, 300.0),
        _ship("b", False, None, None, None),  # a stand-on ship: not counted
    ])
    sweep = tables([{"run_id": "c"}], [_ship("c", True, False, None, False),
                                       _ship("c", True, True, False, False, 100.0)])
    lines = by_line(study.holding_lines({"imazu": imazu, "sweep": sweep}))
    no_stbd = lines["engaged ships without a starboard alteration"]
    assert no_stbd["value"] == 1 and not no_stbd["pass"]
    assert "sweep: 1 of 2" in no_stbd["detail"]
    share = lines["share of engaged ships whose alteration is not held"]
    assert share["value"] == pytest.approx(2 / 4) and not share["pass"]
    assert "median 200 s" in share["detail"]
    port = lines["engaged ships with the heading to port of the route at CPA"]
    assert port["value"] == 1 and not port["pass"]
    good = tables([{"run_id": "a"}], [_ship("a", True, True, True, False)] * 20)
    assert all(x["pass"] for x in study.holding_lines({"good": good}))


def test_crossing_compares_the_ships_left_alone_with_those_acted_on() -> None:
    rows = [{"run_id": f"c{i}", "domain": "circle", "alterations": a, "min_distance_m": d}
            for i, (a, d) in enumerate([(1, 500.0), (1, 490.0), (1, 480.0), (0, 283.0),
                                        (0, 354.0)])]
    rows += [{"run_id": "e0", "domain": "ellipse", "alterations": 1, "min_distance_m": 450.0},
             {"run_id": "e1", "domain": "ellipse", "alterations": 0, "min_distance_m": 420.0}]
    t = tables([{"run_id": r["run_id"]} for r in rows], rows)
    lines = by_line(study.crossing_lines(t))
    circle = lines["circle: closest left alone / median acted on"]
    assert circle["value"] == pytest.approx(283.0 / 490.0) and not circle["pass"]
    ellipse = lines["ellipse: closest left alone / median acted on"]
    assert ellipse["value"] == pytest.approx(420.0 / 450.0) and ellipse["pass"]


def test_imazu_route_deviation_closest_approach_and_return() -> None:
    runs = [{"run_id": f"i{k}", "max_route_deviation_m": dev, "min_distance_m": cpa,
             "on_route_at_end": back}
            for k, (dev, cpa, back) in enumerate([(400.0, 300.0, True), (700.0, 160.0, True),
                                                  (1300.0, 140.0, False)])]
    lines = by_line(study.imazu_lines(tables(runs)))
    assert lines["max route deviation (m)"]["value"] == 1300.0
    assert not lines["max route deviation (m)"]["pass"]
    assert lines["median route deviation (m)"]["pass"]
    assert not lines["smallest closest approach (m)"]["pass"]
    assert "i2" in lines["smallest closest approach (m)"]["detail"]
    assert lines["runs not back on the route at the end"]["value"] == 1


def test_random_200_reads_the_campaign_summary_scores() -> None:
    summary = {"finished": 20, "collisions": 0, "mean_score": {
        "rule13": 0.96, "rule14": 0.95, "rule15": 0.97, "rule16": 0.94, "rule17": 0.72}}
    lines = by_line(study.random_200_lines(tables([{"run_id": "r"}], summary=summary)))
    assert not lines["mean rule-17 score"]["pass"]
    assert lines["mean rule-14 score"]["pass"] and not lines["mean rule-16 score"]["pass"]
    assert lines["collisions"]["pass"]
    text = study.format_lines(list(lines.values()))
    assert "FAIL  random_200   mean rule-17 score" in text and "(>= 0.85)" in text


def test_bad_arguments_are_one_error_line(capsys: pytest.CaptureFixture[str],
                                          tmp_path: Path) -> None:
    assert main(["experiment", "seamanship", "--limit", "-1", "--set", "imazu",
                 "--out", str(tmp_path)]) == 2
    assert "--limit" in error_line(capsys)
    with pytest.raises(SystemExit) as exc:
        main(["experiment", "seamanship", "--set", "imazu,nope"])
    assert exc.value.code == 2
    assert "nope" in capsys.readouterr().err


@pytest.mark.slow
def test_one_run_of_the_crossing_set_end_to_end(capsys: pytest.CaptureFixture[str],
                                                tmp_path: Path) -> None:
    assert main(["experiment", "seamanship", "--set", "crossing", "--limit", "1",
                 "--workers", "0", "--json", "--out", str(tmp_path)]) == 0
    data = json.loads(capsys.readouterr().out)
    assert data["campaigns"]["seamanship_crossing"]["executed"] == 1
    assert data["campaigns"]["seamanship_crossing"]["planned"] == 16
    (row,) = data["lines"]  # the circle case only: one line
    assert row["set"] == "crossing" and row["line"].startswith("circle:")
    # the one run (150 m ahead) is acted on: nothing left alone to compare
    assert row["pass"] is True and "acted on 1" in row["detail"]
    # a second call resumes: nothing runs again
    assert main(["experiment", "seamanship", "--set", "crossing", "--limit", "0",
                 "--workers", "0", "--json", "--out", str(tmp_path)]) == 0
    again = json.loads(capsys.readouterr().out)
    assert again["campaigns"]["seamanship_crossing"]["executed"] == 0
    assert again["lines"] == data["lines"]
