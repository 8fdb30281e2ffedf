"""The suites that came from the former ``bench/`` scripts: one JSON document each, with
the baseline of the same run (figures are not asserted: speed is the benchmark's job)."""

from __future__ import annotations

import json

import pytest

from vesselmpc.cli import main


def test_geometry_suite_reports_each_call_against_its_baseline(
        capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["bench", "--suite", "geometry", "--pairs", "200", "--repeats", "3",
                 "--json"]) == 0
    result = json.loads(capsys.readouterr().out)
    assert result["pairs"] == 200 and result["repeats"] == 3
    assert result["ratio_to_baseline"]["exact_separate closed (base)"] == 1.0
    assert set(result["per_call_ms"]) == set(result["ratio_to_baseline"])
    for figures in result["per_call_ms"].values():
        assert figures["median"] <= figures["p99"] <= figures["max"]


@pytest.mark.slow  # builds 10,000 islands
def test_slots_suite_keeps_the_far_islands_out_of_the_fill(
        capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["bench", "--suite", "slots", "--steps", "6", "--json"]) == 0
    result = json.loads(capsys.readouterr().out)
    assert result["setup"]["reach_m"] == 500.0 and result["setup"]["steps"] == 6
    cases = result["results"]
    assert cases["0 islands"]["mean_active_slots"] == 0.0
    assert cases["0 islands"]["median_ratio_to_0"] == 1.0
    # the spatial index: 10,000 islands outside the area fill no more slots than none
    assert cases["100 islands + 10000 outside"]["mean_active_slots"] == \
        cases["100 islands"]["mean_active_slots"]
    assert cases["fjord_approach route"]["mean_active_slots"] > 0.0


@pytest.mark.slow  # two closed-loop runs and five reads of the NOAA cell
@pytest.mark.acados
def test_charts_suite_runs_the_real_cell_beside_open_sea(
        capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["bench", "--suite", "charts", "--cell-only", "--duration", "100",
                 "--json"]) == 0
    result = json.loads(capsys.readouterr().out)
    runs = result["runs"]
    assert list(runs) == ["enc_chesapeake_crossing, open sea",
                          "enc_chesapeake_crossing, US4MD81M"]
    sea, cell = runs.values()
    assert sea["steps"] == cell["steps"] == 20
    assert sea["grounding"] is None and cell["grounding"] is False
    assert sea["ratio"]["controller_step_cpu_ms_p99"] == 1.0
    for case in runs.values():
        stats = case["controller_step_cpu_ms"]
        assert stats["median"] <= stats["p99"] <= stats["max"]
    load = result["load"]
    assert load["cell"] == "US4MD81M.000" and load["loads"] == 5
    assert load["polygons"] >= 1
    assert load["read_ms"]["median"] <= load["read_ms"]["max"]
