"""The figure of ``vesselmpc bench --suite scale``: controller step time over targets.

One panel per domain shape: median, p99 and max of the controller step (ms, log axis;
wall time, and the median and p99 of its CPU time) against the number of targets, the
solver call's p99, the p99 of the step plus the planner of its sample, the
least-squares line of the median and issue 13's bounds (p99 and max at 10 and 30
targets), with the tracking step median of the same run as a reference line.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np

from vesselmpc.benchmarks.scale import STEP_BOUNDS_MS
from vesselmpc.viz.style import new_figure, save, styled


@styled
def plot_scale(result: dict[str, Any], path: str | Path) -> Path:
    """Draw ``result`` (:func:`vesselmpc.benchmarks.scale.run_scale_benchmark`) to ``path``."""
    domains = list(dict.fromkeys(fig["domain"] for fig in result["runs"].values()))
    fig = new_figure(3.6)
    axes = fig.subplots(1, len(domains), sharey=True, squeeze=False)[0]
    base = result["tracking_baseline_ms"]["median"]
    for ax, domain in zip(axes, domains, strict=True):
        runs = sorted((f for f in result["runs"].values() if f["domain"] == domain),
                      key=lambda f: f["targets"])
        n = np.array([f["targets"] for f in runs], dtype=float)
        for key, style, label in (("median", "o-", "step median"), ("p99", "s--", "step p99"),
                                  ("max", "^:", "step max")):
            ax.plot(n, [f["controller_step_ms"][key] for f in runs], style, label=label)
        for key, style in (("median", "o-"), ("p99", "s--")):
            ax.plot(n, [f["controller_step_cpu_ms"][key] for f in runs], style, color="C3",
                    alpha=0.6, label=f"step CPU {key}")
        ax.plot(n, [f["solve_time_ms"]["p99"] for f in runs], "x-", color="0.5",
                label="solver call p99")
        if all("step_with_planner_ms" in f for f in runs):
            ax.plot(n, [f["step_with_planner_ms"]["p99"] for f in runs], "d-.", color="C4",
                    label="p99 with the planner")
        for i, (targets, (p99, peak)) in enumerate(sorted(STEP_BOUNDS_MS.items())):
            ax.plot([targets, targets], [p99, peak], "_", color="k", ms=14, mew=2,
                    label="issue 13 bounds (p99, max)" if i == 0 else None)
        g = result["growth"][domain]
        ax.plot(n, g["intercept_ms"] + g["ms_per_target"] * n, "-", color="C0", alpha=0.4,
                label=f"median fit: {g['ms_per_target']:.2f} ms/target")
        ax.axhline(base, color="0.3", lw=0.8, label="tracking step median")
        ax.set_yscale("log")
        ax.set_xlabel("targets")
        ax.set_title(f"{domain} domains")
        ax.set_ylim(top=3000.0)  # room for the legend above the bounds
        ax.legend(fontsize="x-small", loc="upper left", ncol=3)
    axes[0].set_ylabel("controller step, ms")
    return save(fig, Path(path))
