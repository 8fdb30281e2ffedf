"""The planning layer above the NMPC (above control).

:mod:`vesselmpc.planning.planner` holds the COLREGs-aware scenario-based planner that
decides the manoeuvre on a long horizon (its parts: the behaviour set, the own-ship
prediction, the costs, the situation labels, the rule-17(c) floors and the choice,
each in a module of its own), :mod:`vesselmpc.planning.reference` the
reference adapter that hands its decision to the NMPC (docs/planning.md), and
:mod:`vesselmpc.planning.slots` writes the collision-avoidance slots of the stage
parameters (targets' predictions, domains, COLREGs side rows) every step.
"""
