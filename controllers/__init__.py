"""Pure control for hri-sim: interaction models, MPC, and joint control.

Nothing here touches MuJoCo, files or the command line, so every controller can
be used and tested without a simulator.
"""
