"""``vesselmpc chart info|export`` on the shipped NOAA cell, and S-57 input errors at
the command line: one ``error:`` line, exit 2, no traceback, before any simulation."""

from __future__ import annotations

import json
import shutil
from pathlib import Path
from typing import Any

import pyogrio
import pytest
import shapely

from cli_checks import error_line
from vesselmpc.charts import ChartConfig, build_chart
from vesselmpc.cli import main
from vesselmpc.paths import chart_dir
from vesselmpc.sim import runner

CELL_DIR = chart_dir() / "enc" / "US4MD81M"
BASE = CELL_DIR / "US4MD81M.000"

SCENARIO = """
[scenario]
name = "enc_errors"
duration = 300.0

[origin]
lat_deg = 38.50
lon_deg = -76.42

[own_ship]
vessel = "abdelaal2018"
initial = {{ lat_deg = {lat0}, lon_deg = -76.400, heading_deg = 328.0, surge = 5.0 }}
domain = {{ radius = 40.0 }}

[reference]
type = "waypoints"
waypoints_deg = [[{lat0}, -76.400], [38.500, -76.420], [{lat2}, -76.440]]
speed = 5.0

[collision]
domain = "circle"

[chart]
files = ["{cell}"]
draught_m = {draught}
"""


def _scenario(tmp_path: Path, *, cell: str = "US4MD81M", draught: float = 6.0,
              lat0: float = 38.475, lat2: float = 38.55) -> Path:
    path = tmp_path / "s.toml"
    path.write_text(SCENARIO.format(cell=cell, draught=draught, lat0=lat0, lat2=lat2))
    return path


@pytest.fixture
def no_simulation(monkeypatch: pytest.MonkeyPatch) -> None:
    """Fail the test if a simulation starts (input errors must come first)."""
    def refuse(*args: Any, **kwargs: Any) -> Any:
        raise AssertionError("the simulation started before the input was checked")

    monkeypatch.setattr(runner, "run_scenario", refuse)


def test_info_json_lists_every_layer_with_gdals_count(
        capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["chart", "info", "US4MD81M", "--draught", "6", "--json"]) == 0
    out = capsys.readouterr().out
    doc = json.loads(out)  # exactly one JSON document
    assert out.count("\n") == 1
    listed = [str(n) for n in pyogrio.list_layers(str(BASE))[:, 0]]
    assert [layer["name"] for layer in doc["layers"]] == listed
    for layer in doc["layers"]:
        assert layer["features"] == pyogrio.read_info(
            str(BASE), layer=layer["name"], force_feature_count=True)["features"]
    assert (doc["edition"], doc["update"], doc["scale"]) == (31, 3, 80000)
    assert doc["updates_applied"] == ["US4MD81M.001", "US4MD81M.002", "US4MD81M.003"]
    b = doc["bounds_deg"]
    assert -76.6 < b["lon_min"] < b["lon_max"] < -76.0
    hazards = doc["hazards"]
    assert hazards["limit_m"] == 7.0 and hazards["features"]["LNDARE"] == 183
    assert 0 < hazards["polygons"] <= 300


def test_info_text(capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["chart", "info", str(BASE), "--draught", "6"]) == 0
    out = capsys.readouterr().out
    assert "compilation scale 1:80000" in out and "edition 31, update 3" in out
    assert "DEPARE      525" in out


def test_export_reads_back_as_the_controller_saw_it(
        tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    out = tmp_path / "hazards.geojson"
    assert main(["chart", "export", "US4MD81M", "--draught", "6", "--origin",
                 "38.5,-76.42", "--out", str(out)]) == 0
    assert capsys.readouterr().out.strip() == str(out)
    cell_cfg = ChartConfig(files=("US4MD81M",), draught_m=6.0, origin_lat_deg=38.5,
                           origin_lon_deg=-76.42)
    back_cfg = cell_cfg.model_copy(update={"files": (str(out),)})
    original = build_chart(cell_cfg, source="s.toml")
    back = build_chart(back_cfg, source="s.toml")
    assert [(o.name, o.kind, o.depth_m) for o in back.obstacles] == \
        [(o.name, o.kind, o.depth_m) for o in original.obstacles]
    for a, b in zip(original.obstacles, back.obstacles, strict=True):
        assert shapely.hausdorff_distance(a.polygon, b.polygon) < 1e-3
    assert back.extent is not None and original.extent is not None
    assert abs(back.extent.area - original.extent.area) < 1e-6 * original.extent.area
    assert len(back.hazards(6.0, 1.0)) == len(original.hazards(6.0, 1.0))


def test_chart_errors(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["chart", "info", "fjord_approach", "--draught", "6"]) == 2
    assert "not an S-57 cell" in error_line(capsys)
    assert main(["chart", "info", "US4MD81M", "--draught", "-1"]) == 2
    assert "--draught" in error_line(capsys)
    assert main(["chart", "export", "US4MD81M", "--draught", "6", "--out",
                 str(tmp_path / "nowhere" / "h.geojson")]) == 2
    assert error_line(capsys).startswith("error: --out: cannot write")


def _run_refused(path: Path, capsys: pytest.CaptureFixture[str]) -> str:
    assert main(["run", str(path)]) == 2
    return error_line(capsys)


@pytest.mark.usefixtures("no_simulation")
def test_a_binary_file_that_is_not_geojson(tmp_path: Path,
                                           capsys: pytest.CaptureFixture[str]) -> None:
    binary = tmp_path / "chart.geojson"
    binary.write_bytes(b"\x00\x90\xff" * 100)
    line = _run_refused(_scenario(tmp_path, cell=str(binary)), capsys)
    assert str(binary) in line and "not a GeoJSON file: not UTF-8 text" in line


@pytest.mark.usefixtures("no_simulation")
def test_a_truncated_cell(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    cell = tmp_path / "US4MD81M.000"
    cell.write_bytes(BASE.read_bytes()[:1_000_000])
    line = _run_refused(_scenario(tmp_path, cell=str(cell)), capsys)
    assert str(cell) in line and "truncated S-57 cell" in line


@pytest.mark.usefixtures("no_simulation")
def test_a_missing_update(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    for suffix in (".000", ".001", ".003"):
        shutil.copy(CELL_DIR / f"US4MD81M{suffix}", tmp_path / f"US4MD81M{suffix}")
    line = _run_refused(_scenario(tmp_path, cell=str(tmp_path / "US4MD81M.000")), capsys)
    assert "update US4MD81M.002 is missing while US4MD81M.003 is present" in line


@pytest.mark.usefixtures("no_simulation")
def test_a_route_the_cell_does_not_cover(tmp_path: Path,
                                         capsys: pytest.CaptureFixture[str]) -> None:
    # 38.35 N lies south of the cell's coverage (M_COVR ends at 38.367 N)
    line = _run_refused(_scenario(tmp_path, lat2=38.35), capsys)
    assert line.startswith("error: reference.waypoints: waypoint 3 [-16650.5, -1748.3] "
                           "(38.35000 N, 76.44000 W)")
    assert "outside the coverage of US4MD81M.000 (M_COVR with CATCOV = 1)" in line


@pytest.mark.usefixtures("no_simulation")
def test_a_draught_with_no_water_at_the_start(tmp_path: Path,
                                              capsys: pytest.CaptureFixture[str]) -> None:
    line = _run_refused(_scenario(tmp_path, draught=40.0), capsys)
    assert line.startswith("error: own_ship.initial: no navigable water at the start")
    assert "[-2775.0, 1745.3] (charted there: DEPARE DRVAL1 10.9 m)" in line
    assert "chart.draught_m 40 m + under_keel_clearance_m 1 m = 41 m" in line


@pytest.mark.usefixtures("no_simulation")
def test_a_leg_that_leaves_the_coverage(tmp_path: Path,
                                        capsys: pytest.CaptureFixture[str]) -> None:
    # both ends covered; the coverage's south edge steps from 38.367 N (west of
    # 76.4825 W) to 38.4 N (east of it), and the leg cuts that corner
    path = _scenario(tmp_path)
    text = path.read_text().replace(
        "[[38.475, -76.400], [38.500, -76.420], [38.55, -76.440]]",
        "[[38.475, -76.400], [38.390, -76.500], [38.410, -76.400]]")
    path.write_text(text)
    line = _run_refused(path, capsys)
    assert line.startswith("error: reference.waypoints: route leg 2 (waypoint 2 -> 3) "
                           "leaves the coverage of US4MD81M.000 (M_COVR with CATCOV = 1)")


@pytest.mark.usefixtures("no_simulation")
def test_a_target_outside_the_coverage(tmp_path: Path,
                                       capsys: pytest.CaptureFixture[str]) -> None:
    path = _scenario(tmp_path)
    path.write_text(path.read_text().replace("[chart]", """[[targets]]
id = "T1"
lat_deg = 38.30
lon_deg = -76.45
course_deg = 0.0
speed = 4.0

[chart]"""))
    line = _run_refused(path, capsys)
    assert line.startswith("error: targets.0: the start [")
    assert "(38.30000 N, 76.45000 W) lies outside the coverage" in line
