"""Ship-domain geometry benchmark: ``vesselmpc bench --suite geometry [--json] [--repeats N]``.

Times the vectorised domain tests over one batch of pairs (15000 by default, the
size of a fine-grid check of a long run): the exact ellipse test of Theorem B.1 in
closed form and by its characteristic roots, the signed clearance between two
96 m x 13.5 m ellipses, and the circle clearance (one hypot per pair). Prints median,
p99 and max per call in ms, and each median as a ratio to the baseline measured in
the same run, the closed-form exact test. The former timed unit tests asked for < 0.5 s
(closed form), < 2 s (roots) and < 10 s (clearance) per 15000 pairs.
"""

from __future__ import annotations

import argparse
import time
from collections.abc import Callable
from typing import Any

import numpy as np

from vesselmpc.colav.ellipse import EllipticDisk, exact_separate
from vesselmpc.colav.geometry import circle_clearance, ellipse_clearance
from vesselmpc.evaluation.tracking import timing_stats
from vesselmpc.json_output import dumps


def pairs(n: int, seed: int = 8) -> tuple[EllipticDisk, EllipticDisk]:
    """Own ship at the origin, targets within 400 m, any headings (Table 7.2 domains)."""
    rng = np.random.default_rng(seed)
    d, ang = rng.uniform(0.0, 400.0, n), rng.uniform(-np.pi, np.pi, n)
    own = EllipticDisk(np.zeros(n), np.zeros(n), rng.uniform(-np.pi, np.pi, n), 96.0, 13.5)
    tgt = EllipticDisk(d * np.cos(ang), d * np.sin(ang), rng.uniform(-np.pi, np.pi, n),
                       96.0, 13.5)
    return own, tgt


def _time(call: Callable[[], Any], repeats: int) -> dict[str, float]:
    call()  # warm-up (imports, caches)
    seconds = []
    for _ in range(repeats):
        start = time.perf_counter()
        call()
        seconds.append(time.perf_counter() - start)
    return timing_stats(np.array(seconds))


def run_geometry_benchmark(n: int = 15000, repeats: int = 20) -> dict[str, Any]:
    own, tgt = pairs(n)
    centres_own = np.zeros((3, n))
    centres_tgt = np.stack([tgt.north, tgt.east, tgt.psi])
    cases: dict[str, Callable[[], Any]] = {
        "circle_clearance": lambda: circle_clearance(centres_own, centres_tgt, 100.0),
        "exact_separate closed (base)": lambda: exact_separate(own, tgt),
        "exact_separate roots": lambda: exact_separate(own, tgt, method="roots"),
        "ellipse_clearance": lambda: ellipse_clearance(own, tgt),
    }
    figures = {name: _time(call, repeats) for name, call in cases.items()}
    base = figures["exact_separate closed (base)"]["median"]
    return {"pairs": n, "repeats": repeats, "per_call_ms": figures,
            "ratio_to_baseline": {name: f["median"] / base for name, f in figures.items()}}


def format_result(result: dict[str, Any]) -> str:
    lines = [f"domain geometry, {result['pairs']} pairs per call, {result['repeats']} calls",
             f"{'call':30s} {'median ms':>10s} {'p99 ms':>10s} {'max ms':>10s} {'x base':>8s}"]
    for name, f in result["per_call_ms"].items():
        lines.append(f"{name:30s} {f['median']:10.2f} {f['p99']:10.2f} {f['max']:10.2f} "
                     f"{result['ratio_to_baseline'][name]:8.1f}")
    return "\n".join(lines)



def add_arguments(parser: argparse.ArgumentParser) -> None:
    """``--pairs`` and ``--repeats``; ``--json`` is shared with the other suites."""
    parser.add_argument("--pairs", type=int, default=15000,
                        help="geometry suite: ship pairs per call")
    parser.add_argument("--repeats", type=int, default=20, help="geometry suite: timed calls")


def main_from_args(args: argparse.Namespace) -> int:
    result = run_geometry_benchmark(args.pairs, args.repeats)
    print(dumps(result) if args.json else format_result(result))
    return 0
