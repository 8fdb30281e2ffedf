"""NMEA 0183 for the live runtime: the own ship's sensors in, orders and plans out.

- :mod:`~vesselmpc.nmea.framing`: checksums, rendering (pynmea2), lat/lon fields;
- :mod:`~vesselmpc.nmea.own_ship`: GGA, RMC, VTG, HDT, THS, ROT (and AIVDO) to the
  own ship's measured state, dead-reckoned to the step's time;
- :mod:`~vesselmpc.nmea.reader`: one line in, routed to the own ship or to AIS
  (:class:`vesselmpc.ais.AisFeed`), every line counted;
- :mod:`~vesselmpc.nmea.sensors_out`: the sentences a ship's sensors send (SIL);
- :mod:`~vesselmpc.nmea.orders`: HTC, APB, XTE, RTE/WPL, ALR, TXT and the proprietary
  ``$PVMC`` command and status sentences.
- :mod:`~vesselmpc.nmea.binary`: BBM and ABM, binary messages (the own route) for the
  own AIS transponder, and reading them back (SIL's transponder).

docs/live.md documents every sentence field by field.
"""
