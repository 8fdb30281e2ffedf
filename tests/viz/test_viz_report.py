"""The HTML report: one self-contained file with the metrics beside the source's."""

from __future__ import annotations

import json
import re
from pathlib import Path

from PIL import Image
from viz_records import crossing_ellipse_record, head_on_record, tracking_record, write_run

from vesselmpc.viz.cells import alteration_text
from vesselmpc.viz.report import comparisons, load_run, write_report


def _runs(base: Path) -> list[Path]:
    pub = {"integral_tracking_error": 7.35e5, "integral_tracking_error_without_observer": 3.27e6,
           "steady_state_position_error_m": 0.4, "note": "compare ratios"}
    ndo = tracking_record()
    ndo.scenario["published"] = pub
    write_run(ndo, base / "ndo", {"integral_tracking_error": 1000.0,
                                  "steady_state_position_error_m": 0.01}, observer=True)
    for name in ("trajectory.png", "animation.gif"):  # already drawn: not drawn again
        Image.new("RGB", (40, 30), "white").save(base / "ndo" / name)
    plain = base / "plain"  # a summary-only directory (no record, no plots)
    plain.mkdir()
    (plain / "summary.json").write_text(json.dumps({
        "scenario": "synthetic_tracking", "backend": "acados", "steps": 80,
        "integral_tracking_error": 4000.0, "published": pub}))
    (plain / "record.json").write_text(json.dumps({
        "name": "synthetic_tracking", "sample_time": 5.0,
        "scenario": {"controller": {"observer": {"enabled": False}}}}))
    write_run(head_on_record(), base / "head_on")
    return [base / "ndo", plain, base / "head_on"]


def test_report_is_one_self_contained_file(tmp_path: Path) -> None:
    dirs = _runs(tmp_path)
    out = write_report(dirs, tmp_path / "report.html", animation_frames=6)
    assert sorted(p.name for p in tmp_path.iterdir() if p.is_file()) == ["report.html"]
    page = out.read_text()
    refs = re.findall(r'(?:src|href)\s*=\s*["\']([^"\']*)', page)
    assert refs, "the page has images and links"
    assert all(r.startswith(("data:", "#")) for r in refs), [r[:40] for r in refs]
    assert "<link" not in page and "@import" not in page and "url(" not in page
    assert 'name="viewport"' in page and "overflow-x: auto" in page and "max-width: 100%" in page
    # metrics table with our values beside the published ones
    table = page[page.index('id="metrics"'):page.index("</table>", page.index('id="metrics"'))]
    assert "7.35e+05" in table and "3.27e+06" in table  # the plain run gets the no-NDO value
    assert "1000" in table and "4000" in table
    assert "102" in table and "15" in table  # head-on: published min distance, solve time
    assert '<td class="src">&lt; 0.4</td>' in table
    # R7 is explained where it is used, and long run names can wrap (the table fits
    # 1280 px; checked by eye with headless Chromium)
    note = page[page.index('id="r7"'):]
    assert note.index("5 % of the sample time Ts") < note.index("</p>")
    assert "<abbr title=" in table and "_<wbr>" in table
    # NMPC-NDO vs NMPC ratio, ours (0.25) and the source's (0.2248)
    ratios = page[page.index('id="ratios"'):]
    assert "0.25" in ratios and "0.2248" in ratios
    # COLREGs labels per target
    assert "head_on from 60 s" in page and "port" in page
    # figures and animation were rendered into the run directories and embedded
    assert (dirs[2] / "animation.gif").is_file() and (dirs[2] / "trajectory.png").is_file()
    assert page.count("data:image/png;base64,") == 7 + 1
    assert page.count("data:image/gif;base64,") == 2
    with Image.open(dirs[0] / "trajectory.png") as im:
        assert im.size == (40, 30)


def test_comparison_pairs_runs_of_one_scenario(tmp_path: Path) -> None:
    write_run(crossing_ellipse_record(), tmp_path / "a", observer=True)
    run = load_run(tmp_path / "a", render_missing=False)
    assert run.images == [] and run.animation is None
    assert comparisons([run]) == []
    assert run.observer is True


def test_first_alteration_reads_as_a_sentence() -> None:
    full = {"t_s": 412.0, "range_m": 2140.0, "tcpa_s": 380.4, "side": "starboard",
            "size_deg": 32.2}
    assert alteration_text(full) == "starboard 32° at 412 s, 2.1 km, TCPA 380 s"
    assert alteration_text({**full, "range_m": 850.0}) == (
        "starboard 32° at 412 s, 850 m, TCPA 380 s")
    # fields may be missing or None (older summaries, other measures)
    assert alteration_text({"side": "port", "size_deg": 37.0, "t_s": None}) == "port 37°"
    assert alteration_text({"t_s": 60.0, "tcpa_s": None}) == "at 60 s"
    assert alteration_text(None) == "none"
    assert alteration_text({}) == "–"
    # fields added later are shown by name, with their unit
    assert alteration_text({**full, "heading_change_deg": 30.5}) == (
        "starboard 32° at 412 s, 2.1 km, TCPA 380 s, heading change 30.5 deg")


def test_no_table_cell_shows_raw_json(tmp_path: Path) -> None:
    record = head_on_record()
    record.summary["targets"][0].update({
        "first_alteration": {"t_s": 300.0, "range_m": 4465.1, "tcpa_s": 400.0,
                             "side": "starboard", "size_deg": 30.17},
        "collision": False, "crossed_ahead_m": None, "port_turn_17c": True,
        "flags": ["late", "small"], "window_s": [120.0, 480.0],
        "rule_scores": {"rule_14": 1.0, "rule_8_m": 0.25}})
    write_run(record, tmp_path / "run")
    page = write_report([tmp_path / "run"], tmp_path / "report.html",
                        render_missing=False).read_text()
    body = re.sub(r"<pre>.*?</pre>", "", page, flags=re.S)  # "all summary values" is JSON
    cells = [re.sub(r"<[^>]+>", "", c)  # the text of each cell, without its markup
             for c in re.findall(r"<td[^>]*>(.*?)</td>", body, flags=re.S)]
    assert cells
    raw = [c for c in cells if re.search(r"[{}\[\]\"]|&quot;|\b(True|False|None|null)\b", c)]
    assert raw == []
    text = " | ".join(cells)
    assert "starboard 30° at 300 s, 4.5 km, TCPA 400 s" in text
    assert "late, small" in text and "120, 480" in text
    assert "rule 14 1; rule 8 0.25 m" in text
    assert "no" in cells and "yes" in cells  # booleans in words
