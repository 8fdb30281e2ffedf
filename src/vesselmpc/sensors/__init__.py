"""What the ship measures: the ``[sensors]`` section and the simulated sensor suite."""
