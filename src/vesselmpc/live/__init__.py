"""The controller on a wall clock on a ship's network (``vesselmpc live``) and software
in the loop (``vesselmpc sil``); docs/live.md.

- :mod:`~vesselmpc.live.planner_process`: the COLREGs planner in its own process;
- :mod:`~vesselmpc.live.sockets`: UDP and TCP endpoints, bounded line input, the
  sentence log;
- :mod:`~vesselmpc.live.clock`: the live clock on the GNSS time;
- :mod:`~vesselmpc.live.runtime`: the step loop, faults, alarms and status;
- :mod:`~vesselmpc.live.sil`: the scenario's plant and traffic over sockets, with
  ``vesselmpc live`` as a child process, and the run's record.
"""
