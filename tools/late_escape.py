"""Classify domain entries after a target's manoeuvre: avoidable, or forced?

    vesselmpc run SCENARIO --out DIR --no-plots     # one run of a campaign, with its record
    python tools/late_escape.py DIR [--delay 10]

For every target of the run that manoeuvres (``[[targets.manoeuvres]]``), from own
ship's recorded state ``delay`` s after the manoeuvre starts, the kinematic escape
candidates of the avoidability test (:func:`vesselmpc.encounters.avoidability.late_escape`)
are run against the TRUE recorded tracks of all targets (manoeuvres included). Prints,
per manoeuvring target, the closest distance the run had, the best escape and its
margin to the domain contact: an entry with an escape of margin >= the test's
clearance margin (10 m) was avoidable by a lawful action after the manoeuvre; one
without is forced by the target and is reported as such (docs/campaigns.md).
"""

from __future__ import annotations

import argparse
from pathlib import Path

import numpy as np

from vesselmpc.encounters.avoidability import late_escape
from vesselmpc.encounters.settings import AvoidabilityConfig
from vesselmpc.models.library import get_vessel
from vesselmpc.sim.recording import SimulationRecord


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("record", type=Path, help="a `vesselmpc run --out` directory")
    parser.add_argument("--delay", type=float, default=0.0,
                        help="s after the manoeuvre's start from which own ship may act")
    parser.add_argument("--vessel", default="abdelaal2018", help="own ship's library vessel")
    args = parser.parse_args()
    rec = SimulationRecord.load(args.record)
    spec = get_vessel(args.vessel)
    cfg = AvoidabilityConfig()
    own, t = rec.fine_x, rec.fine_t
    poses = [rec.targets_fine[i][:, [0, 1, 4]] for i in range(rec.n_targets)]
    scenario_targets = rec.scenario.get("targets", [])
    for i, info in enumerate(rec.targets):
        pair = rec.domain_pair(i)
        drawn = scenario_targets[i] if i < len(scenario_targets) else {}
        manoeuvres = drawn.get("manoeuvres") or []
        if pair is None or not manoeuvres:
            continue
        dist = np.hypot(*(poses[i][:, :2] - own[:, :2]).T)
        for m in manoeuvres:
            t0 = float(m["t_s"]) + args.delay
            k = int(np.searchsorted(t, t0))
            if k >= t.size:
                continue
            res = late_escape(t[k:] - t[k], own[k], [p[k:] for p in poses], pair, spec, cfg)
            print(f"{info.id}: manoeuvre at {m['t_s']:.1f} s (turn {m['course_change_deg']:+.1f}"
                  f" deg, speed x{m['speed_factor']:.2f}); run's closest {dist.min():.1f} m "
                  f"at {t[int(np.argmin(dist))]:.1f} s; from {t0:.1f} s best escape "
                  f"'{res.escape}' margin {res.clearance:.1f} m -> "
                  f"{'avoidable' if res.avoidable else 'FORCED by the target'}")


if __name__ == "__main__":
    main()
