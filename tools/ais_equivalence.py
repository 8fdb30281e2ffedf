"""Direct targets vs targets through the AIS link at 0 s latency, on the shipped
scenarios with targets: minimum distance and passing side per target (docs/ais.md).

    .venv/bin/python tools/ais_equivalence.py [--mode planned|source|file] [NAME ...]
    .venv/bin/python tools/ais_equivalence.py --campaign results/ais_equivalence

``--mode file`` (default) runs each scenario as shipped; ``planned`` / ``source``
override ``collision.mode`` (``source`` also switches the manoeuvring envelope off,
the source's setting). ``--campaign DIR`` instead pairs the runs of a finished
campaign with the variants ``direct`` and ``ais`` (``campaigns/ais_equivalence.toml``)
by encounter and target. Prints one Markdown row per target and, for a campaign, a
count of the targets within 2 m and on the same side.
"""

from __future__ import annotations

import argparse
from pathlib import Path
from typing import Any

import pandas as pd

from vesselmpc.evaluation.summary import run_summary
from vesselmpc.paths import resolve_scenario, scenario_dir
from vesselmpc.scenario.loader import load_scenario
from vesselmpc.sim.runner import run_scenario

MODES = {"file": [], "planned": ["collision.mode=planned"],
         "source": ["collision.mode=source", "controller.envelope.enabled=false"]}


def _with_targets() -> list[str]:
    return sorted(p.stem for p in scenario_dir().glob("*.toml") if "[[targets]]" in p.read_text())


def _summary(name: str, overrides: list[str]) -> dict[str, Any]:
    return run_summary(run_scenario(load_scenario(resolve_scenario(name), overrides)))


def _campaign(out: Path) -> None:
    """The paired per-target table of a finished ``direct`` / ``ais`` campaign."""
    files = {part: sorted((out / part).glob("*.parquet")) for part in ("runs", "targets")}
    if not files["runs"] or not files["targets"]:
        raise SystemExit(f"error: {out}: no campaign results (runs/*.parquet, "
                         "targets/*.parquet); run `vesselmpc campaign ais_equivalence "
                         f"--out {out}` first")
    runs = pd.concat(pd.read_parquet(f) for f in files["runs"])
    targets = pd.concat(pd.read_parquet(f) for f in files["targets"])
    rows = targets.merge(runs[["run_id", "variant", "encounter_index", "n_targets"]], on="run_id")
    keys = ["encounter_index", "target_id"]
    cols = ["min_distance_m", "passing_side", "collision", "domain_violation", "situation",
            "domain", "n_targets"]
    pair = rows[rows.variant == "direct"][keys + cols].merge(
        rows[rows.variant == "ais"][keys + cols[:4]], on=keys, how="outer",
        suffixes=("", "_ais")).set_index(keys)
    if pair.empty or pair["min_distance_m_ais"].isna().all():
        raise SystemExit(f"error: {out}: no runs of both variants 'direct' and 'ais'")
    print("| encounter | target | situation | domain | direct min dist | through AIS | "
          "difference | sides (direct / AIS) | collision / violation (AIS) |")
    print("|---|---|---|---|---|---|---|---|---|")
    pair["diff"] = pair["min_distance_m_ais"] - pair["min_distance_m"]
    for (enc, tid), r in pair.sort_index().iterrows():
        print(f"| {enc} | {tid} | {r.situation} | {r.domain} | {r.min_distance_m:.2f} m | "
              f"{r.min_distance_m_ais:.2f} m | {r['diff']:+.2f} m | {r.passing_side} / "
              f"{r.passing_side_ais} | {r.collision_ais} / {r.domain_violation_ais} |")
    close = int((pair["diff"].abs() < 2.0).sum())
    sides = int((pair.passing_side == pair.passing_side_ais).sum())
    worst = pair["diff"].abs().idxmax()
    print(f"\n{len(pair)} targets in {pair.index.get_level_values(0).nunique()} encounters: "
          f"{close} within 2 m, {sides} on the same side, largest difference "
          f"{pair['diff'][worst]:+.2f} m (encounter {worst[0]}, {worst[1]}); through AIS "
          f"{int(pair.collision_ais.sum())} collisions, "
          f"{int(pair.domain_violation_ais.sum())} targets with a domain violation")


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("names", nargs="*")
    parser.add_argument("--mode", choices=sorted(MODES), default="file")
    parser.add_argument("--campaign", type=Path, metavar="DIR",
                        help="pair the runs of a finished ais_equivalence campaign")
    args = parser.parse_args()
    if args.campaign is not None:
        _campaign(args.campaign)
        return
    print("| scenario | mode | target | direct min dist | through AIS | difference | sides "
          "(direct / AIS) | collision / violations (AIS) |")
    print("|---|---|---|---|---|---|---|---|")
    for name in args.names or _with_targets():
        base = MODES[args.mode]
        direct = _summary(name, base)
        ais = _summary(name, [*base, "target_link.enabled=true"])
        mode = load_scenario(resolve_scenario(name), base).collision
        for a, b in zip(direct["targets"], ais["targets"], strict=True):
            d1, d2 = a["min_distance_m"], b["min_distance_m"]
            print(f"| {name} | {mode.mode if mode else '-'} | {a['id']} | {d1:.2f} m | "
                  f"{d2:.2f} m | {d2 - d1:+.2f} m | {a['passing_side']} / "
                  f"{b['passing_side']} | {b['collision']} / {b['domain_violations']} |",
                  flush=True)


if __name__ == "__main__":
    main()
