"""One self-contained HTML report over several result directories.

Each directory is what ``vesselmpc run --out DIR`` writes (``summary.json``,
``record.json``/``record.npz``, PNGs). The report holds a metrics table with our
values beside the ones the source publishes (``summary["published"]``), the ratio
NMPC-NDO / NMPC of the integral tracking error when both runs of a scenario are
given, the COLREGs labels per target (``summary["targets"]``), and every figure and
the animation of each run, embedded as base64 data URIs. CSS is inline, nothing is
loaded from elsewhere; the layout works on a phone (tables scroll sideways, images
shrink to the screen) and on a desktop.
"""

from __future__ import annotations

import base64
import html
import json
import os
from dataclasses import dataclass, field
from datetime import UTC, datetime
from pathlib import Path
from typing import Any

from vesselmpc.sim.recording import SimulationRecord
from vesselmpc.viz.cells import cell, fmt, heading
from vesselmpc.viz.labels import observer_in
from vesselmpc.viz.values import finite_float

FIGURE_ORDER = ("trajectory.png", "encounter.png", "distances.png", "states.png",
                "inputs.png", "disturbance.png", "solve_time.png")
ANIMATION = "animation.gif"
SENTENCES = ("first_alteration",)
"""Summary keys of a target whose cells hold a sentence (left-aligned, wrapped)."""
R7_FRACTION = 0.05
R7_NOTE = ("R7 is the source's requirement that one solve of the optimal control problem "
           "takes at most 5 % of the sample time Ts (for Ts = 5 s: 250 ms), leaving the rest "
           "of the step to sensing and actuation; the column compares our largest solve time "
           "of the run with that limit. Solver failures are the steps whose input came from "
           "the fallback instead of a solve.")

CSS = """
:root { --fg: #1d2733; --muted: #5b6773; --line: #d5dbe1; --head: #eef2f6; --accent: #1f77b4; }
* { box-sizing: border-box; }
body { margin: 0; font: 16px/1.5 system-ui, -apple-system, "Segoe UI", Roboto, sans-serif;
       color: var(--fg); background: #fff; }
main { max-width: 1240px; margin: 0 auto; padding: 1rem; }
h1 { font-size: 1.6rem; margin: .5rem 0; }
h2 { font-size: 1.3rem; margin-top: 2.2rem; border-bottom: 2px solid var(--line); }
h3 { font-size: 1.05rem; margin-top: 1.4rem; }
p.meta, .note { color: var(--muted); font-size: .9rem; }
nav ul { padding-left: 1.2rem; }
a { color: var(--accent); }
.table-wrap { overflow-x: auto; -webkit-overflow-scrolling: touch; margin: .6rem 0 1rem;
              border: 1px solid var(--line); border-radius: 6px; }
table { border-collapse: collapse; min-width: 100%; font-size: .88rem; }
th, td { padding: .35rem .5rem; border-bottom: 1px solid var(--line); text-align: right;
         white-space: nowrap; vertical-align: top; }
#metrics th { min-width: 3.5rem; }
.scroll-hint { display: none; color: var(--muted); font-size: .8rem; }
@media (max-width: 1100px) { .scroll-hint { display: block; } }
th { background: var(--head); font-weight: 600; white-space: normal; }
th.left { text-align: left; }
th.group { text-align: center; border-left: 1px solid var(--line); }
td.first, th.first { text-align: left; position: sticky; left: 0; background: #fff; }
#metrics td.first { white-space: normal; min-width: 8rem; }
th.first { background: var(--head); }
td.left { text-align: left; white-space: normal; min-width: 12rem; }
td.src { color: var(--muted); }
td.sep, th.sep { border-left: 1px solid var(--line); }
.ok { color: #1e7b34; font-weight: 600; }
.bad { color: #b02a37; font-weight: 600; }
figure { margin: 1rem 0; }
figure img { display: block; max-width: 100%; height: auto; margin: 0 auto;
             border: 1px solid var(--line); border-radius: 4px; }
figcaption { color: var(--muted); font-size: .85rem; text-align: center; }
details { margin: .6rem 0; }
pre { overflow-x: auto; background: #f6f8fa; padding: .6rem; font-size: .8rem; }
@media (max-width: 640px) {
  body { font-size: 15px; }
  main { padding: .6rem; }
  h1 { font-size: 1.3rem; }
  table { font-size: .8rem; }
}
"""


@dataclass
class RunData:
    """What the report knows about one result directory."""

    directory: Path
    label: str
    summary: dict[str, Any]
    meta: dict[str, Any]
    images: list[Path] = field(default_factory=list)
    animation: Path | None = None
    record: SimulationRecord | None = None

    @property
    def scenario_name(self) -> str:
        return str(self.summary.get("scenario") or self.meta.get("name") or self.label)

    @property
    def observer(self) -> bool | None:
        """Whether the disturbance observer was on (None: not recorded)."""
        return observer_in(self.meta.get("scenario"))

    @property
    def published(self) -> dict[str, Any]:
        pub = self.summary.get("published")
        if not isinstance(pub, dict):
            pub = _dict(_dict(self.meta.get("scenario")).get("published"))
        return {k: v for k, v in pub.items() if v not in (None, "")}

    @property
    def sample_time(self) -> float | None:
        return finite_float(self.meta.get("sample_time"))


def _dict(value: Any) -> dict[str, Any]:
    return value if isinstance(value, dict) else {}


def _read_json(path: Path) -> dict[str, Any]:
    try:
        data = json.loads(path.read_text())
    except (OSError, ValueError):
        return {}
    return data if isinstance(data, dict) else {}


def load_run(directory: str | Path, render_missing: bool = True,
             animation_frames: int = 80) -> RunData:
    """Read one result directory; draw its figures/animation if missing and possible
    (the animation with at most ``animation_frames`` frames).

    Raises:
        FileNotFoundError: the directory holds neither ``summary.json`` nor a record.
    """
    d = Path(directory)
    has_record = (d / "record.json").is_file() and (d / "record.npz").is_file()
    if not (d / "summary.json").is_file() and not has_record:
        raise FileNotFoundError(f"{d}: no summary.json or record (not a results directory)")
    summary = _read_json(d / "summary.json")
    meta = _read_json(d / "record.json")
    meta.pop("summary", None)
    run = RunData(directory=d, label=d.name or str(d), summary=summary, meta=meta)
    if has_record and (render_missing or not summary):
        run.record = SimulationRecord.load(d)
    if not summary and run.record is not None:
        from vesselmpc.evaluation.summary import run_summary

        run.summary = run_summary(run.record)
    if render_missing and run.record is not None:
        if not any((d / name).is_file() for name in FIGURE_ORDER):
            from vesselmpc.viz.figures import plot_all

            plot_all(run.record, d)
        if not (d / ANIMATION).is_file():
            from vesselmpc.viz.animation import animate

            animate(run.record, d / ANIMATION, max_frames=animation_frames)
    known = [d / name for name in FIGURE_ORDER if (d / name).is_file()]
    others = sorted(p for p in d.glob("*.png") if p.name not in FIGURE_ORDER)
    run.images = known + others
    run.animation = d / ANIMATION if (d / ANIMATION).is_file() else None
    return run


# -- values ----------------------------------------------------------------------------
def min_distance(run: RunData) -> float | None:
    """Our minimum centre distance to any target, m (summary, else the record)."""
    value = finite_float(run.summary.get("min_distance_m"))
    if value is not None:
        return value
    targets = run.summary.get("targets")
    if isinstance(targets, list):
        values = [finite_float(_dict(t).get("min_distance_m")) for t in targets]
        found = [v for v in values if v is not None]
        if found:
            return min(found)
    if run.record is not None and run.record.targets:
        from vesselmpc.viz.geometry import target_distances

        return float(target_distances(run.record).min())
    return None


def max_solve_ms(run: RunData) -> float | None:
    return finite_float(_dict(run.summary.get("solve_time_ms")).get("max"))


def published_integral_error(run: RunData) -> float | None:
    """The source's integral error for this run's controller (with/without observer)."""
    pub = run.published
    if run.observer is False and "integral_tracking_error_without_observer" in pub:
        return finite_float(pub["integral_tracking_error_without_observer"])
    return finite_float(pub.get("integral_tracking_error"))


def _ratio(a: float | None, b: float | None) -> float | None:
    if a is None or b is None or b == 0.0:
        return None
    return a / b


# -- html pieces -----------------------------------------------------------------------
def _e(text: Any) -> str:
    return html.escape(str(text))


def _breakable(name: str) -> str:
    """``name`` escaped, with line-break opportunities after its underscores (long run
    names wrap in a narrow column instead of widening the table)."""
    return _e(name).replace("_", "_<wbr>")


def _data_uri(path: Path, mime: str) -> str:
    return f"data:{mime};base64," + base64.b64encode(path.read_bytes()).decode("ascii")


def _anchor(index: int) -> str:
    return f"run-{index + 1}"


def _metrics_table(runs: list[RunData]) -> str:
    head1 = ('<tr><th class="first" rowspan="2">run</th><th rowspan="2">observer</th>'
             '<th rowspan="2">steps</th>'
             '<th class="group" colspan="2">integral tracking error</th>'
             '<th class="group" colspan="2">steady-state position error [m]</th>'
             '<th class="group" colspan="2">min distance [m]</th>'
             '<th class="group" colspan="2">max solve time [ms]</th>'
             '<th class="group" rowspan="2"><abbr title="the source\'s requirement R7: one '
             'solve takes at most 5 % of the sample time Ts">R7</abbr>: max solve '
             '&le; 5 % Ts</th>'
             '<th rowspan="2">solver<br>failures</th></tr>')
    head2 = ('<tr><th class="sep">ours</th><th>source</th>'
             '<th class="sep">ours</th><th>source</th>'
             '<th class="sep">ours</th><th>source</th>'
             '<th class="sep">ours</th><th>source</th></tr>')
    rows = []
    for i, run in enumerate(runs):
        pub = run.published
        ite = finite_float(run.summary.get("integral_tracking_error"))
        ite_pub = published_integral_error(run)
        solve = max_solve_ms(run)
        ts = run.sample_time
        if solve is not None and ts is not None:
            limit = R7_FRACTION * ts * 1e3
            ok = solve <= limit
            r7 = (f'<span class="{"ok" if ok else "bad"}">{"yes" if ok else "no"}</span><br>'
                  f'<span class="note">limit {fmt(limit)} ms</span>')
        else:
            r7 = "–"
        obs = {True: "NDO", False: "off", None: "–"}[run.observer]
        # The source's bound (requirement R1) is for the NMPC-NDO only.
        ss_pub = (None if run.observer is False
                  else finite_float(pub.get("steady_state_position_error_m")))
        rows.append(
            f'<tr><td class="first"><a href="#{_anchor(i)}">{_breakable(run.label)}</a></td>'
            f'<td>{_e(obs)}</td><td>{fmt(run.summary.get("steps"))}</td>'
            f'<td class="sep">{fmt(ite)}</td><td class="src">{fmt(ite_pub)}</td>'
            f'<td class="sep">{fmt(run.summary.get("steady_state_position_error_m"))}</td>'
            f'<td class="src">{"&lt; " + fmt(ss_pub) if ss_pub is not None else "–"}</td>'
            f'<td class="sep">{fmt(min_distance(run))}</td>'
            f'<td class="src">{fmt(pub.get("min_distance_m"))}</td>'
            f'<td class="sep">{fmt(solve)}</td>'
            f'<td class="src">{fmt(pub.get("max_solve_time_ms"))}</td><td class="sep">{r7}</td>'
            f'<td>{fmt(run.summary.get("solver_failures"))}</td></tr>')
    return ('<p class="scroll-hint">The table scrolls sideways.</p>'
            f'<div class="table-wrap"><table id="metrics"><thead>{head1}{head2}</thead>'
            f'<tbody>{"".join(rows)}</tbody></table></div>'
            f'<p class="note" id="r7">{R7_NOTE}</p>')


def comparisons(runs: list[RunData]) -> list[dict[str, Any]]:
    """NMPC-NDO vs NMPC integral-error ratios, ours and the source's, per scenario."""
    by_name: dict[str, list[RunData]] = {}
    for run in runs:
        by_name.setdefault(run.scenario_name, []).append(run)
    out = []
    for name, group in by_name.items():
        with_obs = [r for r in group if r.observer is True]
        without = [r for r in group if r.observer is False]
        if not with_obs or not without:
            continue
        a, b = with_obs[0], without[0]
        pub = a.published or b.published
        out.append({
            "scenario": name, "with": a.label, "without": b.label,
            "ours": _ratio(finite_float(a.summary.get("integral_tracking_error")),
                           finite_float(b.summary.get("integral_tracking_error"))),
            "source": _ratio(finite_float(pub.get("integral_tracking_error")),
                             finite_float(pub.get("integral_tracking_error_without_observer"))),
        })
    return out


def _comparison_table(runs: list[RunData]) -> str:
    rows = comparisons(runs)
    if not rows:
        return ('<p class="note">No NMPC-NDO / NMPC pair of the same scenario among these runs '
                '(run one with <code>--set controller.observer.enabled=false</code> to compare '
                'the integral errors).</p>')
    body = "".join(
        f'<tr><td class="first">{_e(r["scenario"])}</td><td class="left">{_e(r["with"])} / '
        f'{_e(r["without"])}</td><td>{fmt(r["ours"])}</td><td class="src">{fmt(r["source"])}'
        f'</td></tr>' for r in rows)
    return ('<div class="table-wrap"><table id="ratios"><thead><tr><th class="first">scenario'
            '</th><th class="left">runs (NDO / plain)</th><th>ratio ours</th>'
            '<th>ratio source</th></tr>'
            f'</thead><tbody>{body}</tbody></table></div>')


_LEFT = ' class="left"'


def _targets_table(run: RunData) -> str:
    targets = run.summary.get("targets")
    if not isinstance(targets, list) or not targets:
        return ""
    known = ("id", "labels", "passing_side", "min_distance_m", "t_cpa_s")
    extra = sorted({k for t in targets for k in _dict(t) if k not in known})
    head = ('<tr><th class="first">target</th><th class="left">COLREGs labels (time)</th>'
            '<th>passing side</th><th>min distance [m]</th><th>t CPA [s]</th>'
            + "".join(f"<th{_LEFT if k in SENTENCES else ''}>{_e(heading(k))}</th>"
                      for k in extra) + "</tr>")
    rows = []
    for item in targets:
        t = _dict(item)
        rows.append(
            f'<tr><td class="first">{_e(t.get("id", "?"))}</td>'
            f'<td class="left">{cell("labels", t.get("labels"))}</td>'
            f'<td>{cell("passing_side", t.get("passing_side"))}</td>'
            f'<td>{fmt(t.get("min_distance_m"))}</td>'
            f'<td>{fmt(t.get("t_cpa_s"))}</td>'
            + "".join(f"<td{_LEFT if k in SENTENCES else ''}>{cell(k, t.get(k))}</td>"
                      for k in extra) + "</tr>")
    return (f'<h3>COLREGs and closest approach per target</h3><div class="table-wrap">'
            f'<table class="targets"><thead>{head}</thead><tbody>{"".join(rows)}</tbody>'
            f'</table></div>')


def _run_section(index: int, run: RunData) -> str:
    scen = _dict(_dict(run.meta.get("scenario")).get("scenario"))
    desc = scen.get("description") or ""
    source = scen.get("source") or ""
    obs = {True: "NMPC-NDO (observer on)", False: "NMPC (observer off)", None: ""}[run.observer]
    meta = " · ".join(_e(x) for x in (run.scenario_name, run.summary.get("backend", ""), obs,
                                      source) if x)
    parts = [f'<section id="{_anchor(index)}"><h2>{_e(run.label)}</h2>',
             f'<p class="meta">{meta}</p>']
    if desc:
        parts.append(f"<p>{_e(desc)}</p>")
    note = run.published.get("note")
    if note:
        parts.append(f'<p class="note">Source note: {_e(note)}</p>')
    parts.append(_targets_table(run))
    if run.animation is not None:
        parts.append(f'<figure><img src="{_data_uri(run.animation, "image/gif")}" '
                     f'alt="animation of {_e(run.label)}"><figcaption>animation '
                     f'({_e(run.animation.name)})</figcaption></figure>')
    for image in run.images:
        parts.append(f'<figure><img loading="lazy" src="{_data_uri(image, "image/png")}" '
                     f'alt="{_e(image.stem)} of {_e(run.label)}"><figcaption>{_e(image.name)}'
                     f'</figcaption></figure>')
    parts.append("<details><summary>all summary values</summary><pre>"
                 + _e(json.dumps(run.summary, indent=1)) + "</pre></details></section>")
    return "\n".join(parts)


def render_html(runs: list[RunData], title: str = "vesselmpc results") -> str:
    """The report as one HTML string."""
    stamp = datetime.now(UTC).strftime("%Y-%m-%d %H:%M UTC")
    toc = "".join(f'<li><a href="#{_anchor(i)}">{_e(r.label)}</a> '
                  f'<span class="note">({_e(r.scenario_name)})</span></li>'
                  for i, r in enumerate(runs))
    return "\n".join([
        "<!DOCTYPE html>", '<html lang="en"><head><meta charset="utf-8">',
        '<meta name="viewport" content="width=device-width, initial-scale=1">',
        f"<title>{_e(title)}</title><style>{CSS}</style></head><body><main>",
        f"<h1>{_e(title)}</h1>",
        f'<p class="meta">{len(runs)} run(s), generated {stamp}. Source: Abdelaal (2018), '
        "Nonlinear MPC for trajectory tracking and collision avoidance of surface vessels.</p>",
        "<h2>Metrics: ours beside the published values</h2>",
        '<p class="note">"source" is the value the dissertation publishes for the scenario; '
        "the source does not define the integration window of its integral index, so compare "
        "the NMPC-NDO / NMPC ratio below rather than absolute values. Its solve times were "
        "measured on other hardware (generated C code, 3.3 GHz i5). Distances are centre to "
        "centre on the plant's fine time grid.</p>",
        _metrics_table(runs),
        "<h3>Integral tracking error, NMPC-NDO / NMPC</h3>", _comparison_table(runs),
        f"<nav><h3>Runs</h3><ul>{toc}</ul></nav>",
        *[_run_section(i, r) for i, r in enumerate(runs)],
        "</main></body></html>",
    ])


def write_report(run_dirs: list[str | Path] | list[Path] | list[str], out_html: str | Path,
                 render_missing: bool = True, title: str = "vesselmpc results",
                 animation_frames: int = 80) -> Path:
    """Write ONE self-contained HTML file summarising the runs in ``run_dirs``.

    Args:
        run_dirs: result directories (``vesselmpc run --out``), in report order.
        out_html: the file to write (parent created).
        render_missing: draw the figures and the animation of a run that has a record
            but no PNGs / no ``animation.gif`` yet (written into its directory).
        title: heading of the page.
        animation_frames: frame limit of animations drawn here (size of the page).
    """
    runs = [load_run(d, render_missing=render_missing, animation_frames=animation_frames)
            for d in run_dirs]
    out = Path(out_html)
    out.parent.mkdir(parents=True, exist_ok=True)
    tmp = out.with_name(out.name + ".tmp")
    tmp.write_text(render_html(runs, title), encoding="utf-8")
    os.replace(tmp, out)
    return out
