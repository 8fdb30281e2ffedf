"""Campaign figures: score histograms and minimum distance against the drawn DCPA.

==========================  ===================================================
file                        content
==========================  ===================================================
score_histograms.png        one histogram per score (range, rules 13-17),
                            stacked by encounter type
min_distance_vs_dcpa.png    minimum distance (fine grid) against the DCPA drawn
                            (no-action CPA), per encounter, circle/ellipse markers
link_sweep.png              AIS link sweeps (variants setting
                            ``target_link.latency``): smallest and median minimum
                            distance, and runs with a domain violation, against
                            latency, per dropout, compensation on/off
==========================  ===================================================
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.figure import Figure
from matplotlib.ticker import MaxNLocator

RULE_TITLES = {"range": "range (safety)", "rule13": "rule 13 (overtaking)",
               "rule14": "rule 14 (head-on)", "rule15": "rule 15 (crossing)",
               "rule16": "rule 16 (give-way)", "rule17": "rule 17 (stand-on)"}
ENCOUNTER_ORDER = ["head_on", "overtaking", "overtaken", "crossing_give_way",
                   "crossing_stand_on"]


def _figure(width: float, height: float) -> Figure:
    """A constrained-layout figure on its own Agg canvas (no pyplot, no global backend)."""
    fig = Figure(figsize=(width, height), dpi=90, layout="constrained")
    FigureCanvasAgg(fig)
    return fig


def _encounters(targets: Any) -> list[str]:
    present = [str(e) for e in targets["encounter"].dropna().unique()]
    return [e for e in ENCOUNTER_ORDER if e in present] + sorted(
        e for e in present if e not in ENCOUNTER_ORDER)


def plot_score_histograms(targets: Any, path: Path) -> Path:
    """Histograms of each score over the targets it applies to, stacked by encounter."""
    kinds = _encounters(targets)
    fig = _figure(12, 6.5)
    axes = fig.subplots(2, 3)
    bins = [i / 20 for i in range(21)]
    for ax, (rule, title) in zip(axes.ravel(), RULE_TITLES.items(), strict=True):
        col = f"score_{rule}"
        data = [targets.loc[targets["encounter"] == k, col].dropna().to_numpy() for k in kinds]
        used = [(k, d) for k, d in zip(kinds, data, strict=True) if len(d)]
        if used:
            ax.hist([d for _, d in used], bins=bins, stacked=True,
                    label=[k for k, _ in used])
        else:
            ax.text(0.5, 0.5, "not applicable", ha="center", va="center",
                    transform=ax.transAxes)
        ax.set_title(title)
        ax.set_xlim(0, 1)
        ax.set_xlabel("score [-]")
        ax.set_ylabel("targets")
    handles, labels = [], []
    for ax in axes.ravel():
        h, lab = ax.get_legend_handles_labels()
        for hh, ll in zip(h, lab, strict=True):
            if ll not in labels:
                handles.append(hh)
                labels.append(ll)
    if handles:
        fig.legend(handles, labels, loc="outside lower center", ncols=len(labels))
    fig.savefig(path)
    return path


def plot_min_distance_vs_dcpa(targets: Any, path: Path, separation: float | None = None
                              ) -> Path:
    """Minimum distance on the fine grid [m] against the drawn (no-action) DCPA [m]."""
    fig = _figure(8, 6)
    ax = fig.subplots()
    markers = {"circle": "o", "ellipse": "^"}
    for kind in _encounters(targets):
        sel = targets[targets["encounter"] == kind]
        for dom, marker in markers.items():
            part = sel[sel["domain"] == dom]
            if len(part):
                ax.scatter(part["dcpa_drawn_m"], part["min_distance_m"], marker=marker, s=22,
                           label=f"{kind} ({dom})", alpha=0.8)
    hi = float(max(targets["dcpa_drawn_m"].max(), 1.0)) if len(targets) else 1.0
    ax.plot([0, hi], [0, hi], color="0.5", lw=0.8, ls=":", label="no action (min = DCPA)")
    if separation is not None:
        ax.axhline(separation, color="red", lw=1.0, ls="--",
                   label=f"circle separation R = {separation:g} m")
    ax.set_xlabel("DCPA drawn (without action) [m]")
    ax.set_ylabel("minimum distance [m]")
    ax.set_ylim(bottom=0)
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8)
    fig.savefig(path)
    return path


def plot_campaign(runs: Any, targets: Any, directory: str | Path,
                  separation: float | None = None) -> list[Path]:
    """Write the campaign figures into ``directory``; returns the files.

    ``runs``/``targets`` are the results tables (pandas); only finished runs are drawn.
    """
    out = Path(directory)
    out.mkdir(parents=True, exist_ok=True)
    ok = set(runs.loc[runs["status"] == "ok", "run_id"])
    tg = targets[targets["run_id"].isin(ok)]
    if not len(tg):
        return []
    return [plot_score_histograms(tg, out / "score_histograms.png"),
            plot_min_distance_vs_dcpa(tg, out / "min_distance_vs_dcpa.png", separation)]


def plot_campaign_comparison(targets: dict[str, Any], path: Path,
                             separation: float | None = None) -> Path:
    """Two campaigns of the same scenarios side by side (e.g. robust tightening on and
    off): per domain type, the sorted per-target minimum distance [m] (the lower tail
    is what matters) with the domain-violating targets marked."""
    fig = _figure(12, 5)
    axes = fig.subplots(1, 2)
    for ax, dom in zip(axes, ("circle", "ellipse"), strict=True):
        for label, table in targets.items():
            part = table[table["domain"] == dom].sort_values("min_distance_m")
            if not len(part):
                continue
            rank = [(i + 0.5) / len(part) for i in range(len(part))]
            ax.step(rank, part["min_distance_m"], where="mid",
                    label=f"{label} ({int(part['domain_violation'].sum())} in a domain)")
            bad = [r for r, v in zip(rank, part["domain_violation"], strict=True) if v]
            ax.scatter(bad, part.loc[part["domain_violation"], "min_distance_m"], s=18,
                       marker="x", color="red")
        if dom == "circle" and separation is not None:
            ax.axhline(separation, color="red", lw=1.0, ls="--",
                       label=f"R = {separation:g} m")
        ax.set_title(f"{dom} domains (x: target whose domain was entered)", fontsize=10)
        ax.set_xlabel("fraction of targets, sorted by minimum distance")
        ax.set_xlim(0, 1)
        ax.set_ylabel("minimum centre distance (fine grid) [m]")
        ax.set_ylim(0, 400)
        ax.grid(alpha=0.3)
        ax.legend(fontsize=8)
    fig.savefig(path)
    return path


LATENCY = "target_link.latency"
DROPOUT = "target_link.dropout"
COMPENSATE = "target_link.compensate"
ENABLED = "target_link.enabled"


def plot_link_sweep(per_variant: dict[str, Any], path: Path) -> Path | None:
    """Minimum distance and domain violations against link latency (s), one line per
    dropout and compensation; variants without the link (``enabled = false``) as a
    horizontal reference. None when no variant sets ``target_link.latency``."""
    lines: dict[tuple[float, bool], list[tuple[float, dict[str, Any]]]] = {}
    direct = []
    for v in per_variant.values():
        settings = v.get("settings", {})
        if settings.get(ENABLED) is False:
            direct.append(v)
            continue
        if LATENCY not in settings:
            continue
        key = (float(settings.get(DROPOUT, 0.0)), bool(settings.get(COMPENSATE, True)))
        lines.setdefault(key, []).append((float(settings[LATENCY]), v))
    if not lines:
        return None
    fig = _figure(11.0, 4.2)
    ax_d, ax_v = fig.subplots(1, 2)
    colours = {0.0: "tab:blue", 0.3: "tab:orange", 0.6: "tab:red"}
    for (dropout, compensate), points in sorted(lines.items()):
        points.sort(key=lambda p: p[0])
        x = [p[0] for p in points]
        colour = colours.get(round(dropout, 2), "tab:grey")
        style = "-" if compensate else "--"
        label = f"dropout {dropout:.0%}, compensation {'on' if compensate else 'off'}"
        ax_d.plot(x, [p[1]["min_distance_min_m"] for p in points], style, color=colour,
                  marker="o", label=label)
        ax_d.plot(x, [p[1]["min_distance_median_m"] for p in points], style, color=colour,
                  marker=".", alpha=0.4)
        ax_v.plot(x, [p[1]["domain_violations"] for p in points], style, color=colour,
                  marker="o", label=label)
    for v in direct:
        ax_d.axhline(v["min_distance_min_m"], color="k", lw=0.8, label="direct targets")
    ax_d.set_xlabel("link latency [s]")
    ax_d.set_ylabel("minimum distance [m]: smallest (o), median (.)")
    ax_d.set_title("closest approach over the runs")
    ax_v.set_xlabel("link latency [s]")
    ax_v.set_ylabel("runs with a domain violation")
    ax_v.set_title("domain violations")
    for ax in (ax_d, ax_v):
        ax.grid(alpha=0.3)
    # counts: whole numbers from 0, with room for 1 when every variant has none
    ax_v.set_ylim(bottom=0.0, top=max(1.0, ax_v.get_ylim()[1]))
    ax_v.yaxis.set_major_locator(MaxNLocator(integer=True))
    ax_d.legend(fontsize=7, loc="best")
    fig.savefig(path)
    return path
