"""``vesselmpc chart info|export CELL``: what an S-57 cell holds, and its hazards.

``info`` lists every layer GDAL reads with its feature count, the cell's coverage
bounds, compilation scale, edition and update, and the hazards at a draught;
``export`` writes those hazards, as the controller sees them, to a GeoJSON chart that
``[chart] files`` reads back.
"""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path
from typing import Any

from vesselmpc.commands._output import add_json_flag, emit_json, write_output
from vesselmpc.errors import ConfigError, VesselMPCError

EXPORT_DIGITS = 9
"""Decimals of the exported lon/lat (1e-9 deg, 0.1 mm): the polygons read back as the
controller saw them."""


def _origin(text: str | None, cell: Any) -> tuple[float, float]:
    """``--origin LAT,LON`` (deg), or the centre of the cell's coverage bounds."""
    if text is None:
        lon0, lat0, lon1, lat1 = cell.bounds_deg
        return round(0.5 * (lat0 + lat1), 6), round(0.5 * (lon0 + lon1), 6)
    try:
        lat, lon = (float(v) for v in text.split(","))
    except ValueError:
        raise ConfigError("--origin", f"expected LAT,LON in deg, got {text!r}") from None
    return lat, lon


def _load(args: argparse.Namespace) -> tuple[Any, Any, Any]:
    """The cell, its chart at the draught, and the frame's origin."""
    from vesselmpc.charts.enc import cell_chart
    from vesselmpc.charts.s57 import is_cell, read_cell
    from vesselmpc.geodesy import LocalFrame
    from vesselmpc.paths import resolve_chart

    for flag, value in (("--draught", args.draught),
                        ("--under-keel-clearance", args.under_keel_clearance)):
        if not value >= 0.0 or value == float("inf"):
            raise ConfigError(flag, f"must be a finite number of m >= 0, got {value!r}")
    try:
        path = resolve_chart(args.file)
    except FileNotFoundError as exc:
        raise ConfigError(args.file, str(exc)) from None
    if not is_cell(path):
        raise ConfigError(str(path), "not an S-57 cell: `vesselmpc chart` reads base cells "
                          "(.000)")
    cell = read_cell(path)
    frame = LocalFrame(*_origin(args.origin, cell))
    chart = cell_chart([cell], frame, args.draught, args.under_keel_clearance)
    return cell, chart, frame


def _info(args: argparse.Namespace) -> dict[str, Any]:
    from vesselmpc.charts.enc import select_hazards
    from vesselmpc.charts.s57 import layer_counts

    cell, chart, frame = _load(args)
    chosen = select_hazards(cell, args.draught, args.under_keel_clearance)
    lon0, lat0, lon1, lat1 = cell.bounds_deg
    return {
        "file": str(cell.path), "name": cell.name, "edition": cell.edition,
        "update": cell.update, "issue_date": cell.issue_date, "scale": cell.scale,
        "updates_applied": [p.name for p in cell.updates],
        "bounds_deg": {"lon_min": lon0, "lat_min": lat0, "lon_max": lon1, "lat_max": lat1},
        "layers": [{"name": n, "features": c} for n, c in layer_counts(cell)],
        "hazards": {
            "draught_m": args.draught, "under_keel_clearance_m": args.under_keel_clearance,
            "limit_m": chosen.limit_m, "features": chosen.counts,
            "polygons": len(chart.obstacles),
            "vertices": sum(len(o.polygon.exterior.coords)
                            + sum(len(h.coords) for h in o.polygon.interiors)
                            for o in chart.obstacles),
            "origin": {"lat_deg": frame.lat0_deg, "lon_deg": frame.lon0_deg},
        },
    }


def _print_info(info: dict[str, Any]) -> None:
    b = info["bounds_deg"]
    updates = ", ".join(info["updates_applied"]) or "none"
    print(f"{info['name']}  {info['file']}")
    print(f"  edition {info['edition']}, update {info['update']} (issued "
          f"{info['issue_date']}), updates applied: {updates}")
    print(f"  compilation scale 1:{info['scale']}")
    print(f"  coverage lon {b['lon_min']:.5f} .. {b['lon_max']:.5f}, "
          f"lat {b['lat_min']:.5f} .. {b['lat_max']:.5f} deg")
    print(f"  layers ({len(info['layers'])}, features as GDAL counts them):")
    for layer in info["layers"]:
        print(f"    {layer['name']:8s} {layer['features']:6d}")
    h = info["hazards"]
    print(f"  hazards at draught {h['draught_m']:g} m + under-keel clearance "
          f"{h['under_keel_clearance_m']:g} m = {h['limit_m']:g} m:")
    for name, count in h["features"].items():
        print(f"    {name:8s} {count:6d}")
    print(f"    -> {h['polygons']} polygons, {h['vertices']} vertices (whole cell; a "
          "scenario keeps its route's corridor)")


def _run_info(args: argparse.Namespace) -> int:
    try:
        info = _info(args)
    except (VesselMPCError, OSError) as exc:
        print(f"error: {exc}", file=sys.stderr)
        return 2
    if args.json:
        emit_json(info)
    else:
        _print_info(info)
    return 0


def _run_export(args: argparse.Namespace) -> int:
    def make() -> tuple[Path, dict[str, Any]]:
        from vesselmpc.charts.geojson import chart_to_geojson

        _, chart, frame = _load(args)
        document = chart_to_geojson(chart, frame, digits=EXPORT_DIGITS)
        out = Path(args.out)
        out.write_text(json.dumps(document), encoding="utf-8")
        return out, {"polygons": len(chart.obstacles)}

    return write_output(make, args.out, args.json)


def _common(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("file", metavar="FILE",
                        help="S-57 base cell (.000; its updates beside it are applied), or "
                        "a shipped cell's name (US4MD81M)")
    parser.add_argument("--draught", type=float, required=True, metavar="T",
                        help="own ship's draught, m")
    parser.add_argument("--under-keel-clearance", type=float, default=1.0, metavar="U",
                        help="depth required under the keel, m (default 1)")
    parser.add_argument("--origin", metavar="LAT,LON",
                        help="origin of the local frame, deg (default: the centre of the "
                        "cell's coverage)")


def register(subparsers: argparse._SubParsersAction[argparse.ArgumentParser]) -> None:
    parser = subparsers.add_parser("chart", help="read an S-57 chart cell: its layers, "
                                   "and its hazards at a draught")
    actions = parser.add_subparsers(dest="action", metavar="ACTION", required=True)
    info = actions.add_parser("info", help="layers, feature counts, bounds, scale, "
                              "edition and update, and the hazards at a draught")
    _common(info)
    add_json_flag(info, "the cell's description")
    info.set_defaults(func=_run_info)
    export = actions.add_parser("export", help="the hazards at a draught as a GeoJSON "
                                "chart that [chart] files reads")
    _common(export)
    export.add_argument("--out", required=True, metavar="FILE.geojson",
                        help="the GeoJSON file to write")
    add_json_flag(export, "the file written")
    export.set_defaults(func=_run_export)
