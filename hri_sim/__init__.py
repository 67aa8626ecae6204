"""hri-sim: the simulated world around the controllers (physics, human, recording)."""

__version__ = "0.1.0"
