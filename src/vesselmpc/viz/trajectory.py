"""Plan views in NED: east on the horizontal axis, north on the vertical, equal aspect, m.

``trajectory.png`` shows the whole run: reference path, own and target tracks, ship
outlines and domains at regular times and at each target's closest point of approach
(CPA), and the predicted horizon at a few steps. Hulls too small to see at the scale
of the run are magnified (the legend says by how much); domains are always true size.
``encounter.png`` zooms on each target's CPA with everything at true size.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from typing import Any, Literal

import numpy as np
from matplotlib.artist import Artist
from matplotlib.axes import Axes
from matplotlib.figure import Figure
from matplotlib.lines import Line2D
from matplotlib.patches import Patch, Polygon
from matplotlib.text import Annotation

from vesselmpc.sim.recording import SimulationRecord
from vesselmpc.viz import geometry as geo
from vesselmpc.viz import style
from vesselmpc.viz.geodetic_axes import add_latlon_axes
from vesselmpc.viz.labels import run_title
from vesselmpc.viz.placement import LabelGroup, arrange_labels
from vesselmpc.viz.record_chart import draw_record_chart

REGULAR_MARKS = 6
"""Number of regular times at which ships are drawn on the overview."""


@dataclass
class _Legend:
    handles: list[Artist]
    labels: list[str]

    def add(self, handle: Artist, label: str) -> None:
        if label not in self.labels:
            self.handles.append(handle)
            self.labels.append(label)


def _extent(record: SimulationRecord) -> float:
    """Largest side of the box around all tracks, m."""
    parts = [np.asarray(record.fine_x)[:, :2], np.asarray(record.x_ref)[:, :2]]
    parts += [np.asarray(tf)[:, :2] for tf in record.targets_fine]
    pts = np.concatenate([p for p in parts if p.size])
    pts = pts[np.all(np.isfinite(pts), axis=1)]
    if not pts.size:
        return 1.0
    return float(max(np.ptp(pts[:, 0]), np.ptp(pts[:, 1]), 1.0))


def _track_points(record: SimulationRecord) -> np.ndarray:
    """Every plotted position ``(n, 2)`` (north, east m): own, reference, targets."""
    parts = [np.asarray(record.fine_x)[:, :2], np.asarray(record.x_ref)[:, :2]]
    parts += [np.asarray(tf)[:, :2] for tf in record.targets_fine]
    return np.concatenate([p for p in parts if p.size])


def _ship(ax: Axes, north: float, east: float, psi: float, length: float, beam: float,
          scale: float, colour: str, domain: geo.DomainAxes | None, strong: bool,
          fill_domain: bool) -> None:
    """Hull (filled) and domain outline of one ship at one time."""
    alpha = 0.95 if strong else 0.55
    ax.add_patch(Polygon(geo.hull_outline(north, east, psi, length, beam, scale),
                         closed=True, fc=colour, ec="black", lw=0.6, alpha=alpha, zorder=5,
                         gid="hull"))
    if domain is None:
        return
    outline = domain.outline(north, east, psi)
    if fill_domain:
        ax.add_patch(Polygon(outline, closed=True, fc=colour, ec="none",
                             alpha=0.15 if strong else 0.06, zorder=3))
    ax.add_patch(Polygon(outline, closed=True, fc="none", ec=colour,
                         lw=1.2 if strong else 0.7, ls="-" if strong else "--",
                         alpha=0.9 if strong else 0.6, zorder=3))


def _draw_ships_at(ax: Axes, record: SimulationRecord, k: int, scale: float, strong: bool,
                   legend: _Legend, time_label: bool, only: int | None = None) -> None:
    """Own ship and the targets (all, or only target ``only``) at fine sample ``k``."""
    length, beam = geo.own_dimensions(record)
    x = np.asarray(record.fine_x)[k]
    own_draw = geo.own_domain(record)
    _ship(ax, float(x[0]), float(x[1]), float(x[2]), length, beam, scale, style.OWN,
          own_draw, strong, fill_domain=False)
    suffix = "" if scale == 1.0 else f" (hull x{scale:g})"
    legend.add(Patch(fc=style.OWN, ec="black", lw=0.6), f"own ship{suffix}")
    if own_draw is not None:
        legend.add(Line2D([], [], color=style.OWN, lw=1.2),
                   f"own domain R = {own_draw.semi_major:g} m" if own_draw.kind == "circle"
                   else f"own domain {own_draw.semi_major:g} m x {own_draw.semi_minor:g} m")
    if time_label:
        _time_label(ax, float(x[1]), float(x[0]), float(record.fine_t[k]), style.OWN, 1,
                    strong)
    for i, info in enumerate(record.targets):
        if only is not None and i != only:
            continue
        row = np.asarray(record.targets_fine[i])[k]
        colour = style.target_colour(i)
        dom = geo.target_domain(record, i)
        _ship(ax, float(row[0]), float(row[1]), float(row[4]), info.length, info.beam, scale,
              colour, dom, strong, fill_domain=True)
        legend.add(Patch(fc=colour, ec="black", lw=0.6), f"target {info.id}{suffix}")
        if dom is not None:
            text = (f"domain of {info.id}: R = {dom.semi_major:g} m" if dom.kind == "circle"
                    else f"domain of {info.id}: {dom.semi_major:g} m x {dom.semi_minor:g} m")
            legend.add(Patch(fc=colour, alpha=0.25, ec=colour), text)
        if time_label:
            _time_label(ax, float(row[1]), float(row[0]), float(record.fine_t[k]), colour, -1,
                        strong)


def _time_label(ax: Axes, east: float, north: float, time: float, colour: str,
                side: int, strong: bool) -> None:
    """Small time stamp beside a ship, preferably right of it (``side`` 1) or left (-1);
    moved or hidden by :func:`_arrange` so that it overlaps no other label. The stamps
    of ``strong`` ships (at a CPA) are placed first."""
    ax.annotate(f"{time:.0f} s", xy=(east, north), xytext=(8 * side, -11),
                textcoords="offset points", fontsize=8, color=colour, zorder=6,
                ha="left" if side > 0 else "right", annotation_clip=True,
                gid="time cpa" if strong else "time")


def _reference_ship(ax: Axes, record: SimulationRecord, time: float, scale: float,
                    legend: _Legend) -> None:
    """Outline of the virtual reference vessel at ``time`` (interpolated between steps)."""
    if not np.asarray(record.x_ref).size:
        return
    xr = geo.reference_at(record, time)[0]
    length, beam = geo.own_dimensions(record)
    ax.add_patch(Polygon(geo.hull_outline(float(xr[0]), float(xr[1]), float(xr[2]),
                                          length, beam, scale),
                         closed=True, fc="none", ec=style.REFERENCE, lw=0.9, zorder=4.8))
    legend.add(Patch(fc="none", ec=style.REFERENCE, lw=0.9), "reference vessel")


def _tracks(ax: Axes, record: SimulationRecord, legend: _Legend) -> None:
    xr = np.asarray(record.x_ref)
    if xr.size:  # above the tracks (a target may sail along it), dashed so they show
        (line,) = ax.plot(xr[:, 1], xr[:, 0], gid="reference", **style.REFERENCE_LINE)
        legend.add(line, "reference")
    fx = np.asarray(record.fine_x)
    (line,) = ax.plot(fx[:, 1], fx[:, 0], color=style.OWN, lw=1.6, zorder=style.TRACK_Z,
                      gid="track own")
    legend.add(line, "own track")
    ax.plot(fx[0, 1], fx[0, 0], "o", color=style.OWN, ms=5, zorder=6)
    for i, info in enumerate(record.targets):
        tf = np.asarray(record.targets_fine[i])
        colour = style.target_colour(i)
        (line,) = ax.plot(tf[:, 1], tf[:, 0], color=colour, lw=1.3, zorder=style.TRACK_Z,
                          gid=f"track {info.id}")
        legend.add(line, f"track of {info.id}")
        ax.plot(tf[0, 1], tf[0, 0], "o", color=colour, ms=5, zorder=6)
    legend.add(Line2D([], [], ls="none", marker="o", color="0.3", ms=5), "start")


def _horizons(ax: Axes, record: SimulationRecord, steps: list[int], legend: _Legend) -> None:
    """Predicted own trajectory of the NMPC at control ``steps``, labelled with the step time."""
    px = np.asarray(record.predicted_x)
    if px.ndim != 3 or not px.shape[0]:
        return
    for k in steps:
        pred = px[k]
        (line,) = ax.plot(pred[:, 1], pred[:, 0], ls=":", marker=".", ms=3.5, lw=1.2,
                          color=style.PREDICTION, zorder=4.5)
        ax.annotate(f"plan at {record.t[k]:.0f} s", xy=(float(pred[-1, 1]), float(pred[-1, 0])),
                    xytext=(6, 4), textcoords="offset points", fontsize=7.5,
                    color=style.PREDICTION, zorder=6, clip_on=True, gid="plan")
        legend.add(line, "predicted horizon (NMPC plan)")


def horizon_steps(record: SimulationRecord, limit: int = 3) -> list[int]:
    """Control steps whose predicted horizon is drawn on the overview.

    With targets: half a horizon before each CPA (where the avoidance is planned);
    without: the start and two early steps (where the transient is planned).
    """
    k_total = len(record.t)
    if not k_total:
        return []
    horizon = (np.asarray(record.predicted_x).shape[1] - 1) * record.sample_time
    steps: list[int] = []
    if record.targets:
        for idx in geo.cpa_indices(record):
            steps.append(geo.step_at(record, float(record.fine_t[idx]) - 0.5 * horizon))
    else:
        steps = [0, k_total // 12, k_total // 5]
    return sorted(set(steps))[:limit]


def _cpa_marks(ax: Axes, record: SimulationRecord, scale: float, legend: _Legend) -> None:
    """Ships at each target's CPA, the CPA line and its label (placed by :func:`_arrange`)."""
    dist = geo.target_distances(record)
    for i, idx in enumerate(geo.cpa_indices(record)):
        _draw_ships_at(ax, record, idx, scale, True, legend, time_label=False, only=i)
        own = np.asarray(record.fine_x)[idx]
        tgt = np.asarray(record.targets_fine[i])[idx]
        ax.plot([own[1], tgt[1]], [own[0], tgt[0]], color="black", lw=0.9, zorder=6)
        text = f"CPA {record.targets[i].id}: {dist[i, idx]:.0f} m\nat {record.fine_t[idx]:.0f} s"
        ax.annotate(
            text, xy=(0.5 * (own[1] + tgt[1]), 0.5 * (own[0] + tgt[0])), xytext=(12, 12),
            textcoords="offset points", fontsize=8, zorder=7, gid=f"cpa {record.targets[i].id}",
            bbox={"boxstyle": "round,pad=0.25", "fc": "white", "ec": "0.6", "alpha": 0.85},
            arrowprops={"arrowstyle": "-", "color": "0.4", "lw": 0.7})


CPA_RADII = (14.0, 34.0, 60.0, 90.0)
"""Rings (points) of the candidate places of a CPA label around the CPA."""
TIME_RADII = (10.0, 18.0, 30.0)
"""Rings (points) of the candidate places of a time stamp or a plan label."""


def _label_groups(ax: Axes) -> tuple[Axes, list[LabelGroup]]:
    """The labels of a plan view in the order they are placed (:mod:`.placement`):
    CPA labels (always shown), time stamps of the ships at a CPA, the other time
    stamps, the plan labels; all of them kept off the hulls where there is room."""
    texts = [t for t in ax.texts if isinstance(t, Annotation)]

    def kind(gid: str) -> list[Annotation]:
        return [t for t in texts if str(t.get_gid()) == gid]

    cpa = [t for t in texts if str(t.get_gid()).startswith("cpa ")]
    hulls = [p for p in ax.patches if p.get_gid() == "hull"]
    return ax, [LabelGroup(cpa, CPA_RADII, required=True, avoid=hulls),
                LabelGroup(kind("time cpa") + kind("time"), TIME_RADII, avoid=hulls),
                LabelGroup(kind("plan"), TIME_RADII, avoid=hulls)]


def _arrange(fig: Figure, axes: list[Axes]) -> None:
    """Place the labels of the plan views ``axes`` of ``fig`` so that none overlaps."""
    arrange_labels(fig, [_label_groups(ax) for ax in axes])


def _finish(ax: Axes, title: str, adjustable: Literal["box", "datalim"] = "datalim",
            origin: dict[str, Any] | None = None) -> None:
    ax.set_xlabel("east [m]")
    ax.set_ylabel("north [m]")
    ax.set_aspect("equal", adjustable=adjustable)
    ax.set_title(title)
    add_latlon_axes(ax, origin)


def _scale_cap(record: SimulationRecord) -> float | None:
    """Largest hull magnification that keeps a hull within the smallest domain's length
    (its diameter, or major axis)."""
    length, _ = geo.own_dimensions(record)
    sizes = [d.semi_major for d in [geo.own_domain(record)] + [
        geo.target_domain(record, i) for i in range(len(record.targets))] if d is not None]
    return 2.0 * min(sizes) / length if sizes else None


def _transient_window(record: SimulationRecord) -> tuple[float, float] | None:
    """Time span (s) of the initial approach to the reference, or None if there is none."""
    t = np.asarray(record.t, dtype=float)
    x, xr = np.asarray(record.x), np.asarray(record.x_ref)
    if len(t) < 4 or not xr.size:
        return None
    err = np.hypot(x[:, 0] - xr[:, 0], x[:, 1] - xr[:, 1])
    if err[0] < 5.0:
        return None
    settled = np.flatnonzero(err < max(2.0, 0.02 * float(np.max(err))))
    k_end = int(settled[0]) if settled.size else len(t) - 1
    k_end = min(max(k_end + 4, 6), len(t) - 1)
    return float(t[0]), float(t[k_end])


def _zoom_limits(ax: Axes, points: np.ndarray, margin: float) -> None:
    lo, hi = points.min(axis=0), points.max(axis=0)
    centre, half = 0.5 * (lo + hi), 0.5 * float(np.max(hi - lo)) + margin
    ax.set_xlim(centre[1] - half, centre[1] + half)
    ax.set_ylim(centre[0] - half, centre[0] + half)


def _plan(ax: Axes, record: SimulationRecord, legend: _Legend, scale: float,
          times: np.ndarray, horizon_at: list[int], cpa: bool) -> None:
    """Tracks, ships at ``times`` (s), CPA marks and predicted horizons on one axes
    (their labels are placed by :func:`_arrange` once the figure is laid out)."""
    _tracks(ax, record, legend)
    for time in times:
        k = geo.fine_at(record, float(time))
        _draw_ships_at(ax, record, k, scale, False, legend, time_label=True)
        if not record.targets:
            _reference_ship(ax, record, float(record.fine_t[k]), scale, legend)
    if cpa:
        _cpa_marks(ax, record, scale, legend)
    _horizons(ax, record, horizon_at, legend)


def plot_trajectory(record: SimulationRecord, path: Path) -> Path:
    """Write :func:`trajectory_figure` to ``path`` (PNG); returns ``path``."""
    return style.save(trajectory_figure(record), path)


def plot_encounters(record: SimulationRecord, path: Path) -> Path | None:
    """Write :func:`encounter_figure` to ``path`` (PNG); None (nothing written) without
    targets."""
    fig = encounter_figure(record)
    return None if fig is None else style.save(fig, path)


@style.styled
def trajectory_figure(record: SimulationRecord) -> Figure:
    """Overview plan view of the whole run (module docstring).

    Runs without targets get a second panel zoomed on the initial approach to the
    reference, with the hulls of own ship and reference vessel.
    """
    window = None if record.targets else _transient_window(record)
    fig = style.new_figure(6.9 if window else 8.8)
    legend = _Legend([], [])
    length, _ = geo.own_dimensions(record)
    scale = geo.hull_scale(_extent(record), length, cap=_scale_cap(record))
    ft = np.asarray(record.fine_t, dtype=float)
    times = np.linspace(ft[0], ft[-1], REGULAR_MARKS)
    kind = {"circle": ", circular domains", "ellipse": ", elliptical domains"}.get(
        record.domain or "", "")
    ax = fig.add_subplot(1, 2 if window else 1, 1)
    land = draw_record_chart(ax, record.scenario, _track_points(record))
    for handle in land:
        legend.add(handle, str(handle.get_label()))
    _plan(ax, record, legend, scale, times,
                       [] if window else horizon_steps(record), cpa=True)
    if not land:
        ax.margins(0.07)
    _finish(ax, f"trajectory in NED (north up, east right){kind}",
            origin=record.scenario.get("origin"))
    if window is not None:
        zoom = fig.add_subplot(1, 2, 2)
        sel = (ft >= window[0]) & (ft <= window[1])
        k_sel = (np.asarray(record.t) >= window[0]) & (np.asarray(record.t) <= window[1])
        pts = np.concatenate([np.asarray(record.fine_x)[sel, :2],
                              np.asarray(record.x_ref)[k_sel, :2]])
        extent = float(np.max(np.ptp(pts, axis=0)))
        zscale = geo.hull_scale(extent, length, fraction=0.04)
        _plan(zoom, record, legend, zscale, np.linspace(window[0], window[1], 5),
              [0, geo.step_at(record, 0.5 * (window[0] + window[1]))], cpa=False)
        _zoom_limits(zoom, pts, 0.08 * extent + 2.0 * length * zscale)
        _finish(zoom, f"approach to the reference, {window[0]:.0f}-{window[1]:.0f} s",
                adjustable="box")
    fig.suptitle(f"{run_title(record)}: plan view")
    fig.legend(legend.handles, legend.labels, loc="outside lower center", ncols=4,
               frameon=False)
    _arrange(fig, fig.axes)
    return fig


@style.styled
def encounter_figure(record: SimulationRecord) -> Figure | None:
    """True-size zoom on each target's CPA (up to four panels); None without targets."""
    cpas = geo.cpa_indices(record)[:4]
    if not cpas:
        return None
    cols = 1 if len(cpas) == 1 else 2
    rows = int(np.ceil(len(cpas) / cols))
    panel = 6.4 if cols == 1 else 4.4
    fig = style.new_figure(rows * panel + 2.0)
    legend = _Legend([], [])
    dist = geo.target_distances(record)
    fx = np.asarray(record.fine_x)
    length, _ = geo.own_dimensions(record)
    horizon = (np.asarray(record.predicted_x).shape[1] - 1) * record.sample_time
    for i, idx in enumerate(cpas):
        ax = fig.add_subplot(rows, cols, i + 1)
        tgt_track = np.asarray(record.targets_fine[i])
        dom = geo.target_domain(record, i)
        size = max(dom.semi_major if dom else 0.0, 4.0 * length)
        half = max(2.6 * size, 1.3 * float(dist[i, idx]))
        centre = 0.5 * (fx[idx, :2] + tgt_track[idx, :2])
        speed = max(float(np.hypot(fx[idx, 3], fx[idx, 4])),
                    float(np.hypot(tgt_track[idx, 2], tgt_track[idx, 3])), 0.1)
        dt = 0.45 * half / speed
        t_cpa = float(record.fine_t[idx])
        times = np.array([t_cpa + step * dt for step in (-2, -1, 1, 2)])
        times = times[(times >= record.fine_t[0]) & (times <= record.fine_t[-1])]
        _plan(ax, record, legend, 1.0, times,
              sorted({geo.step_at(record, t_cpa - 0.25 * horizon), geo.step_at(record, t_cpa)}),
              cpa=False)
        _draw_ships_at(ax, record, idx, 1.0, True, legend, time_label=True)
        ax.plot([fx[idx, 1], tgt_track[idx, 1]], [fx[idx, 0], tgt_track[idx, 0]],
                color="black", lw=0.9, zorder=6)
        ax.set_xlim(centre[1] - half, centre[1] + half)
        ax.set_ylim(centre[0] - half, centre[0] + half)
        _finish(ax, f"CPA with {record.targets[i].id}: {dist[i, idx]:.1f} m "
                    f"at t = {t_cpa:.0f} s", adjustable="box",
                origin=record.scenario.get("origin"))
    fig.suptitle(f"{run_title(record)}: closest approaches (true size, ships every {dt:.0f} s)"
                 if len(cpas) == 1 else f"{run_title(record)}: closest approaches (true size)")
    if rows * cols > len(cpas):  # an empty cell: the legend goes there
        spare = fig.add_subplot(rows, cols, len(cpas) + 1)
        spare.axis("off")
        spare.legend(legend.handles, legend.labels, loc="center", ncols=1, frameon=False)
    else:
        fig.legend(legend.handles, legend.labels, loc="outside lower center", ncols=3,
                   frameon=False)
    _arrange(fig, [ax for ax in fig.axes if ax.axison])
    return fig
