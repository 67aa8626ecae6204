"""The ``hri-sim`` subcommands: one module each, with ``add_parser(subparsers)`` and
``run(args)``; shared flags in ``flags``, the viewer flags in ``viewer_options``, the
command line's own error in ``errors``.

``COMMANDS`` names every subcommand, its one line of help and its module. The command
line (hri_sim.cli) imports a command's module only when that command runs or shows
its help, so ``hri-sim --help`` stays light and a command module imports what it
needs at its top. A new command is one module and one entry here.

This layer may import any part of hri_sim and ``study``.
"""

from __future__ import annotations

from dataclasses import dataclass


@dataclass(frozen=True)
class Command:
    name: str
    help: str
    module: str


COMMANDS: dict[str, Command] = {c.name: c for c in (
    Command("replay", "replay original session logs and report agreement",
            "hri_sim.commands.replay"),
    Command("mpc", "solve the eye-contact MPC for JSON lines on stdin", "hri_sim.commands.mpc"),
    Command("session", "run one simulated participant session", "hri_sim.commands.session"),
    Command("inspect", "recompute a recording's statistics from the file",
            "hri_sim.commands.inspect"),
    Command("export", "a recording's camera frames as an MP4 clip and a contact sheet",
            "hri_sim.commands.export"),
    Command("study", "run a simulated participant study", "hri_sim.commands.study"),
    Command("power", "plan a study's size: power against N, by simulation",
            "hri_sim.commands.power"),
    Command("assist", "Scenario I: the assistive robot's MPC and its world",
            "hri_sim.commands.assist"),
    Command("bench", "benchmarks", "hri_sim.commands.bench"),
    Command("fit-participants", "fit the person's gaze in session logs, and a population",
            "hri_sim.commands.fit_participants"),
    Command("validate", "check simulated sessions against the original logs",
            "hri_sim.commands.validate"),
    Command("robot", "drive a real robot head (Reachy Mini) with the same policy",
            "hri_sim.commands.robot"),
    Command("train", "train a gaze policy (Stable-Baselines3) on the environment",
            "hri_sim.commands.train"),
)}


def command_parser(sub, name: str, doc: str, **options):
    """The subparser of command ``name``: its help from COMMANDS, its description the
    command module's docstring after its first ``"``name``: "``."""
    description = doc.split("``: ", 1)[1] if "``: " in doc else doc
    return sub.add_parser(name, help=COMMANDS[name].help, description=description, **options)
