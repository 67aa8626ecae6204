"""hri-sim: the simulated world around the controllers (physics, human, recording)."""

import os

__version__ = "0.1.0"

# Offscreen rendering needs a GL backend chosen before MuJoCo is imported: Mesa's
# software EGL runs everywhere, screen or not. The user's own choice wins.
os.environ.setdefault("MUJOCO_GL", "egl")
