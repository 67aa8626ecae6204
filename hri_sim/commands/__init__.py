"""One module per ``hri-sim`` subcommand, each with ``add_parser(subparsers)``."""

from hri_sim.commands import bench, mpc, replay, session, study

COMMANDS = (replay, mpc, session, study, bench)
