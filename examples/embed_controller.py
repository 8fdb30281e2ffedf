"""Embed the vesselmpc controller step in your own control loop (public API only).

The loop below is yours: replace the stand-in ship (``vesselmpc.Plant``) with your
navigation system and actuators, and the target below with your AIS or radar tracks.
vesselmpc provides the whole collision-avoidance controller: the disturbance
observer, the COLREGs planner, the NMPC with its solver and checks, built from one
configuration with the defaults every scenario file gets (docs/api.md).

Run: ``python examples/embed_controller.py``
"""

from __future__ import annotations

import math

import numpy as np

import vesselmpc

# 1. The configuration: a scenario, here as a dict (a TOML file or the name of a
#    shipped scenario work too). SI units; degrees only in fields named *_deg.
#    No [[targets]]: the tracks come with each step, and the COLREGs planner takes
#    up every new id (collision.max_targets: how many the NMPC keeps at once).
config = vesselmpc.load_scenario({
    "scenario": {"name": "embedded", "duration": 700.0},
    "own_ship": {"vessel": "abdelaal2018", "domain": {"radius": 40.0},
                 "initial": {"north": 0.0, "east": -30.0, "heading_deg": 0.0,
                             "surge": 5.0}},
    "reference": {"type": "waypoints", "speed": 5.0,
                  "waypoints": [[0.0, 0.0], [3000.0, 0.0], [3000.0, 3000.0]]},
    # unknown to the controller: the observer estimates it (the stand-in ship has it)
    "environment": {"bias": {"type": "constant", "value": [8e3, -5e3, 2e3]}},
    "collision": {"domain": "circle", "safety_distance": 20.0},
})

# 2. The controller (the solver is generated once, then cached on disk) and, for this
#    example only, a stand-in ship: the configuration's plant and environment.
controller = vesselmpc.Controller(config)
ship = vesselmpc.Plant(config)

# 3. Your loop, every controller.sample_time (5 s).
situation = "safe"
for k in range(int(config.scenario.duration / controller.sample_time)):
    t = controller.sample_time * k
    x = ship.state  # measured [north, east, heading, u, v, r]: m, rad, m/s, rad/s
    # the head-on target as AIS reports it at t (its domain: a 40 m circle)
    target = vesselmpc.TargetTrack("T1", position=[2500.0 - 4.0 * t, 0.0],
                                   velocity=[-4.0, 0.0], heading=math.pi,
                                   domain=vesselmpc.Domain.circle(40.0))
    result = controller.step(t, x, [target])  # observer, planner, NMPC, checks
    if result.status is not vesselmpc.StepStatus.OK:
        print(f"t = {t:5.0f} s: {result.status.value}: {result.message}")
    segment = ship.advance(result.command)  # [tau_u N, tau_r N·m], within bounds
    # between two steps, the position fixes at 2 Hz feed the observer
    controller.measure(segment.t[5::5], segment.x[5::5])
    decision = result.plan.decision
    if decision is not None and decision.situations["T1"] != situation:
        situation = decision.situations["T1"]
        print(f"t = {t:5.0f} s: T1 now {situation}; the planner: {decision.reason}")
    if k % 20 == 0:
        b_hat = np.round(result.disturbance / 1e3, 2)
        d = np.hypot(*(x[:2] - target.position))
        print(f"t = {t:5.0f} s  pos = ({x[0]:7.1f}, {x[1]:7.1f}) m  command = "
              f"({result.command[0] / 1e3:6.1f} kN, {result.command[1] / 1e3:6.1f} kN·m)  "
              f"b_hat = {b_hat} kN  range to T1 {d:6.0f} m  T1 {situation}")

counts = controller.counts()
print(f"{counts.steps} steps, {counts.failures} failed solves, "
      f"{counts.solver_messages} solver messages (kept in controller.solver_output)")
