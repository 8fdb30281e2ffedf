"""Encounters to run: generated at random, the Imazu cases, trafficgen imports."""
