"""RTZ routes (IEC 61174): the own ship's route from an ECDIS, and the planned route
written back (:mod:`vesselmpc.rtz.route`, :mod:`vesselmpc.rtz.planned`)."""
