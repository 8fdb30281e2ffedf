"""Time histories: states against references, inputs with bounds, bias and its estimate,
solve time with requirement R7, distances to targets with the domain line and the
COLREGs situation of each target. With targets, the heading panel shades own ship's
alteration and return episodes (:mod:`vesselmpc.evaluation.manoeuvres`) and draws the
route's course.

Units on the axes: m, m/s, deg, deg/s, kN, kN·m, ms, s. The own ship is drawn from
the plant's fine grid, references, commands and estimates from the control grid.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np
from matplotlib.axes import Axes
from matplotlib.figure import Figure
from matplotlib.lines import Line2D
from matplotlib.patches import Patch
from matplotlib.text import Annotation

from vesselmpc.sim.recording import SimulationRecord
from vesselmpc.viz import geometry as geo
from vesselmpc.viz import style
from vesselmpc.viz.labels import observer_enabled, run_title
from vesselmpc.viz.placement import LabelGroup, arrange_labels
from vesselmpc.viz.values import finite_float

R7_FRACTION = 0.05
"""Requirement R7: the solve time is at most 5 % of the sample time."""

MINIMUM_RADII = (26.0, 44.0, 62.0, 80.0, 98.0)
"""Rings (points) of the candidate places of the label of a closest approach."""

SITUATION_COLOURS = {  # kept apart from the target colours of :mod:`style`
    "safe": "0.85", "head_on": "#c0392b", "overtaking": "#16a085", "overtaken": "#7f8c8d",
    "crossing_give_way": "#8e44ad", "crossing_stand_on": "#d4ac0d",
}


def _time_axis(ax: Axes) -> None:
    ax.set_xlabel("time [s]")


def _time_panels(height: float, rows: int, cols: int = 1) -> tuple[Figure, Any]:
    """A figure ``height`` inches tall with ``rows`` x ``cols`` panels sharing time."""
    fig = style.new_figure(height)
    return fig, fig.subplots(rows, cols, sharex=True)


def _legend_below(fig: Figure, entries: list[tuple[str, dict[str, Any]]]) -> None:
    """One legend row under the panels: ``(label, line style)`` per entry."""
    fig.legend([Line2D([], [], **line) for _, line in entries], [label for label, _ in entries],
               loc="outside lower center", ncols=len(entries), frameon=False)


@style.styled
def plot_states(record: SimulationRecord, path: Path) -> Path:
    """x, y, psi, course chi, u, v, r and the position error against the reference.

    Heading and course share one 360 deg window (:func:`style.angle_window`: ±180 deg
    unless another breaks the lines less), with a gap at each wrap. The course over
    ground ``chi = psi + atan2(v, u)`` is left blank where the speed over ground is
    below :data:`geometry.COURSE_MIN_SPEED`.
    """
    fig, axes = _time_panels(11.0, 4, 2)
    ft, fx = np.asarray(record.fine_t), np.asarray(record.fine_x)
    t, xr = np.asarray(record.t), np.asarray(record.x_ref)
    panels: list[tuple[str, str, Any, Any]] = [
        ("north x [m]", "north position", fx[:, 0], xr[:, 0]),
        ("east y [m]", "east position", fx[:, 1], xr[:, 1]),
        ("heading psi [deg]", "heading (clockwise from north)", fx[:, 2], xr[:, 2]),
        ("course chi [deg]", f"course over ground chi, blank below {geo.COURSE_MIN_SPEED:g} m/s",
         geo.course(fx), geo.course(xr)),
        ("surge u [m/s]", "surge velocity", fx[:, 3], xr[:, 3]),
        ("sway v [m/s]", "sway velocity (+ to starboard)", fx[:, 4], xr[:, 4]),
        ("yaw rate r [deg/s]", "yaw rate", np.degrees(fx[:, 5]), np.degrees(xr[:, 5])),
    ]
    low = style.angle_window(*[a for p in panels if "[deg]" in p[0] for a in p[2:]])
    marked = _mark_episodes(axes.flat[2], record, low) if record.n_targets else False
    for ax, (label, title, own, ref) in zip(axes.flat, panels, strict=False):
        if "[deg]" in label:
            ax.plot(*style.break_at_wraps(ft, own, low), color=style.OWN)
            ax.plot(*style.break_at_wraps(t, ref, low), ls="--", color=style.REFERENCE)
            ax.set_ylim(low - 5.0, low + 365.0)
            ax.set_yticks(np.arange(low, low + 361.0, 90.0))
        else:
            ax.plot(ft, own, color=style.OWN)
            ax.plot(t, ref, ls="--", color=style.REFERENCE)
        ax.set_ylabel(label)
        ax.set_title(title)
    err = np.hypot(np.asarray(record.x)[:, 0] - xr[:, 0], np.asarray(record.x)[:, 1] - xr[:, 1])
    ax = axes.flat[7]
    ax.semilogy(t, np.maximum(err, 1e-3), color="C3")
    ax.set_ylabel("position error [m]")
    ax.set_title("position error |p - p_ref| (log, floor 1 mm)")
    for ax in axes[-1]:
        _time_axis(ax)
    fig.suptitle(f"{run_title(record)}: states and reference "
                 "(angles in one 360 deg window, a gap at each wrap)")
    entries: list[tuple[str, dict[str, Any]]] = [
        ("own ship (plant, fine grid)", {"color": style.OWN}),
        ("reference (control grid)", {"ls": "--", "color": style.REFERENCE}),
        ("position error", {"color": "C3"})]
    if not marked:
        _legend_below(fig, entries)
        return style.save(fig, path)
    handles: list[Any] = [Line2D([], [], **line) for _, line in entries]
    handles += [Line2D([], [], ls=":", color=ROUTE_COURSE),
                *[Patch(color=c, alpha=EPISODE_ALPHA) for c in EPISODE_COLOURS.values()]]
    names = [label for label, _ in entries] + ["route's course", "alteration (held)",
                                               "return / easing"]
    fig.legend(handles, names, loc="outside lower center", ncols=3, frameon=False)
    return style.save(fig, path)


EPISODE_COLOURS = {"alteration": "#27ae60", "return": "#e67e22"}
"""Shading of the alteration and return episodes on the heading panel."""
EPISODE_ALPHA = 0.22
ROUTE_COURSE = "0.45"
ALTERATION_TEXT = "#1e8449"
SIDE_TEXT = {"starboard": "stbd", "port": "port"}


def _mark_episodes(ax: Axes, record: SimulationRecord, low: float) -> bool:
    """Shade the course alteration and return episodes of
    :mod:`vesselmpc.evaluation.manoeuvres` on the heading panel, label each alteration
    with its side and size, and draw the route's course; True when drawn."""
    from vesselmpc.evaluation.manoeuvres import course_changes, episodes
    from vesselmpc.evaluation.route import route_course

    ft, fx = np.asarray(record.fine_t), np.asarray(record.fine_x)
    course = route_course(record, ft, fx[:, :2])
    ax.plot(*style.break_at_wraps(ft, course, low), ls=":", color=ROUTE_COURSE, lw=1.2)
    row = 0
    for ep in episodes(course_changes(record), float(ft[-1])):
        ax.axvspan(ep["start_s"], ep["end_s"], color=EPISODE_COLOURS[ep["kind"]],
                   alpha=EPISODE_ALPHA, lw=0)
        if ep["kind"] != "alteration":
            continue
        # each alteration starts with a line and its size and side (rows alternate, so
        # alterations in quick succession stay legible)
        ax.axvline(ep["start_s"], color=ALTERATION_TEXT, lw=0.8)
        ax.annotate(f'{ep["size_deg"]:.0f}° {SIDE_TEXT[ep["side"]]}', (ep["start_s"], 1.0),
                    xycoords=("data", "axes fraction"), xytext=(2, -2 - 9 * (row % 2)),
                    textcoords="offset points", va="top", fontsize=7, color=ALTERATION_TEXT)
        row += 1
    return True


def _bound(limits: dict[str, Any], key: str) -> float | None:
    return finite_float(limits.get(key))


@style.styled
def plot_inputs(record: SimulationRecord, path: Path) -> Path:
    """tau_u (kN) and tau_r (kN·m), commanded and delivered, with the input bounds."""
    fig, axes = _time_panels(6.6, 2)
    t, tau = np.asarray(record.t), np.asarray(record.tau)
    ft, ftau = np.asarray(record.fine_t), np.asarray(record.fine_tau)
    names = [("tau_u", "surge force tau_u [kN]"), ("tau_r", "yaw moment tau_r [kN·m]")]
    for j, (ax, (key, label)) in enumerate(zip(axes, names, strict=True)):
        ax.step(t, tau[:, j] / 1e3, where="post", color=style.OWN, lw=1.2)
        if ftau.ndim == 2 and len(ftau) == len(ft):
            ax.plot(ft, ftau[:, j] / 1e3, color="C2", lw=0.9, alpha=0.8)
        for side in ("min", "max"):
            bound = _bound(record.limits, f"{key}_{side}")
            if bound is not None:
                ax.axhline(bound / 1e3, color=style.BOUND, ls="--", lw=1.0)
        ax.set_ylabel(label)
        ax.set_title(label.split(" [")[0])
    _time_axis(axes[-1])
    fig.suptitle(f"{run_title(record)}: control inputs and bounds")
    _legend_below(fig, [("commanded (held over each step)", {"color": style.OWN}),
                        ("delivered to the plant", {"color": "C2"}),
                        ("input bounds", {"color": style.BOUND, "ls": "--"})])
    return style.save(fig, path)


@style.styled
def plot_disturbance(record: SimulationRecord, path: Path) -> Path:
    """True bias b and the observer's estimate b_hat (earth frame), kN and kN·m."""
    fig, axes = _time_panels(8.0, 3)
    t = np.asarray(record.t)
    b, bh = np.asarray(record.b_true), np.asarray(record.b_hat)
    labels = ["b1 (north) [kN]", "b2 (east) [kN]", "b3 (yaw) [kN·m]"]
    for j, (ax, label) in enumerate(zip(axes, labels, strict=True)):
        if b.size:
            ax.plot(t, b[:, j] / 1e3, color=style.REFERENCE, lw=1.6)
        if bh.size:
            ax.plot(t, bh[:, j] / 1e3, color=style.OWN, ls="--", lw=1.4)
        ax.set_ylabel(label)
        ax.set_title(label.split(" [")[0])
    _time_axis(axes[-1])
    enabled = observer_enabled(record)
    note = "" if enabled is not False else " (observer disabled: b_hat = 0)"
    fig.suptitle(f"{run_title(record)}: disturbance b and estimate b_hat, earth frame{note}")
    _legend_below(fig, [("true bias b", {"color": style.REFERENCE, "lw": 1.6}),
                        ("estimate b_hat (observer)", {"color": style.OWN, "ls": "--"})])
    return style.save(fig, path)


@style.styled
def plot_solve_time(record: SimulationRecord, path: Path) -> Path:
    """Solve time per step (ms, log scale) with the R7 line at 5 % of the sample time."""
    fig = style.new_figure(4.8)
    ax = fig.add_subplot()
    t = np.asarray(record.t)
    solve = np.asarray(record.solve_time, dtype=float) * 1e3
    step = np.asarray(record.step_time, dtype=float) * 1e3
    floor = 1e-3
    handles: list[Any] = []
    labels: list[str] = []
    if step.size:
        (h,) = ax.plot(t, np.maximum(step, floor), color="0.55", lw=0.8)
        handles.append(h)
        labels.append("controller step (solve + setup + observer)")
    (h,) = ax.plot(t, np.maximum(solve, floor), ".", ms=3.5, color=style.OWN)
    handles.append(h)
    labels.append("solver (OCP solve)")
    r7 = R7_FRACTION * record.sample_time * 1e3
    h = ax.axhline(r7, color=style.BOUND, ls="--", lw=1.2)
    handles.append(h)
    labels.append(f"R7: 5 % of Ts = {r7:g} ms")
    published = record.scenario.get("published", {}) if isinstance(record.scenario, dict) else {}
    pub = _bound(published if isinstance(published, dict) else {}, "max_solve_time_ms")
    if pub is not None:
        h = ax.axhline(pub, color="C2", ls=":", lw=1.2)
        handles.append(h)
        labels.append(f"published worst case {pub:g} ms (other hardware)")
    fallback = np.asarray(record.fallback, dtype=bool)
    if fallback.any():
        (h,) = ax.plot(t[fallback], np.maximum(solve[fallback], floor), "x", color="C3", ms=6)
        handles.append(h)
        labels.append(f"fallback steps ({int(fallback.sum())})")
    ax.set_yscale("log")
    ax.set_ylabel("time per step [ms]")
    _time_axis(ax)
    finite = solve[np.isfinite(solve)]
    stats = (f"median {np.median(finite):.3g} ms, max {np.max(finite):.3g} ms"
             if finite.size else "no solves")
    ax.set_title(f"{run_title(record)}: solve time per step ({stats})")
    fig.legend(handles, labels, loc="outside lower center", ncols=2, frameon=False)
    return style.save(fig, path)


def _situation_names(record: SimulationRecord) -> list[str]:
    return list(record.situation_labels)


def _situation_panel(ax: Axes, record: SimulationRecord) -> None:
    """One row per target: the COLREGs label over time, side constraint underneath."""
    names = _situation_names(record)
    sit = np.asarray(record.situation)
    side = np.asarray(record.side_active, dtype=bool)
    t = np.asarray(record.t, dtype=float)
    edges = np.append(t, t[-1] + record.sample_time) if t.size else t
    used: dict[str, str] = {}
    for i in range(len(record.targets)):
        row = len(record.targets) - 1 - i
        codes = sit[:, i] if sit.ndim == 2 and sit.shape[1] > i else np.zeros(len(t), int)
        start = 0
        for k in range(1, len(t) + 1):
            if k == len(t) or codes[k] != codes[start]:
                code = int(codes[start])
                name = names[code] if 0 <= code < len(names) else f"code {code}"
                colour = SITUATION_COLOURS.get(name, "#34495e")
                used.setdefault(name, colour)
                ax.broken_barh([(edges[start], edges[k] - edges[start])], (row + 0.3, 0.6),
                               facecolors=colour)
                start = k
        if side.ndim == 2 and side.shape[1] > i and side[:, i].any():
            on = side[:, i]
            spans = _runs(on)
            ax.broken_barh([(edges[a], edges[b] - edges[a]) for a, b in spans],
                           (row + 0.05, 0.18), facecolors="black")
            used.setdefault("side constraint on", "black")
    ax.set_yticks([len(record.targets) - 1 - i + 0.5 for i in range(len(record.targets))])
    ax.set_yticklabels([info.id for info in record.targets])
    ax.set_ylim(0.0, len(record.targets))
    ax.set_ylabel("target")
    ax.grid(False)
    ax.set_title("COLREGs situation per target (black bar: side constraint active)")
    ax.legend([Patch(fc=c) for c in used.values()], list(used), loc="upper left",
              bbox_to_anchor=(1.01, 1.0), fontsize=8, frameon=False)


def _runs(mask: np.ndarray) -> list[tuple[int, int]]:
    """``[(start, stop)]`` index ranges where ``mask`` is true."""
    padded = np.concatenate([[False], mask.astype(bool), [False]])
    change = np.flatnonzero(np.diff(padded.astype(int)))
    return [(int(a), int(b)) for a, b in zip(change[::2], change[1::2], strict=True)]


@style.styled
def plot_distances(record: SimulationRecord, path: Path) -> Path | None:
    """Centre distance to each target on the fine grid with its domain line; None
    without targets. Circles: the safety radius R; ellipses: the contact distance
    (:mod:`vesselmpc.viz.geometry`), below which the domains overlap."""
    if not record.targets:
        return None
    has_labels = bool(_situation_names(record))
    fig = style.new_figure(9.0 if has_labels else 7.0)
    ratios = [1.0, 1.0, 0.32 + 0.12 * len(record.targets)] if has_labels else [1.0, 1.0]
    axes = fig.subplots(len(ratios), 1, sharex=True, gridspec_kw={"height_ratios": ratios})
    ft = np.asarray(record.fine_t)
    dist = geo.target_distances(record)
    lines = [geo.domain_line(record, i) for i in range(len(record.targets))]
    ceiling = 0.0
    minima: list[Annotation] = []
    for i, info in enumerate(record.targets):
        colour = style.target_colour(i)
        line = lines[i]
        idx = int(np.nanargmin(dist[i]))
        for ax in axes[:2]:
            ax.plot(ft, dist[i], color=colour, lw=1.5, label=f"distance to {info.id}")
            if line is not None:
                ax.plot(line.t, line.value, color=colour, ls="--", lw=1.1,
                        label=f"{info.id}: {line.label}")
                inside = dist[i] < line.value
                if inside.any():
                    ax.fill_between(ft, 0.0, dist[i], where=inside, color="C3", alpha=0.25,
                                    label=f"{info.id}: inside the domain")
            ax.plot(ft[idx], dist[i, idx], "v", color=colour, ms=7)
        minima.append(axes[1].annotate(
            f"min {dist[i, idx]:.1f} m at {ft[idx]:.0f} s", xy=(ft[idx], dist[i, idx]),
            xytext=(12, 22), textcoords="offset points", fontsize=8, color=colour, zorder=6,
            bbox={"boxstyle": "round,pad=0.2", "fc": "white", "ec": colour, "alpha": 0.9},
            arrowprops={"arrowstyle": "-", "color": colour, "lw": 0.7}))
        size = float(np.nanmax(line.value)) if line is not None else 0.0
        ceiling = max(ceiling, 4.0 * size, 2.5 * float(dist[i, idx]))
    axes[0].set_ylim(bottom=0.0)
    axes[0].set_ylabel("centre distance [m]")
    axes[0].set_title("distance to each target (plant fine grid)")
    axes[1].set_ylim(0.0, ceiling if ceiling > 0 else None)
    axes[1].set_ylabel("centre distance [m]")
    axes[1].set_title("close range: the domain line and the closest approach")
    handles, labels = axes[1].get_legend_handles_labels()
    unique = dict(zip(labels, handles, strict=True))
    axes[1].legend(list(unique.values()), list(unique), loc="upper left",
                   bbox_to_anchor=(1.01, 1.0), fontsize=8, frameon=False)
    if has_labels:
        _situation_panel(axes[2], record)
    _time_axis(axes[-1])
    fig.suptitle(f"{run_title(record)}: distances to targets"
                 + ({"circle": " (circular domains)", "ellipse": " (elliptical domains)"}
                    .get(record.domain or "", "")))
    arrange_labels(fig, [(axes[1], [LabelGroup(minima, MINIMUM_RADII, required=True)])])
    return style.save(fig, path)
