"""How policies decide on the same person: docs/policies.md's "why the MPC loses".

Re-runs, kinematic, the sessions of a study's participants (their traits, length and
seed, from STUDY/participants/*-mpc.json) under each policy given, and prints per
policy: its realised cost, the share of steps it decides as the first policy (the
MPC) does, how often it looks, how often it looks while the person looks and while
they look away, its mean look and look-away runs, switches a minute, staring, mutual
gaze and the final state; per participant with ``--each``, and the means over them.

    python docs/scripts/policy_decisions.py STUDY GOAL mpc,learned:DIR,optimal \
        [--participants P001,P002] [--each]
"""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

import numpy as np

REPO = Path(__file__).resolve().parents[2]
sys.path.insert(0, str(REPO))

from hri_sim.participants.markov import HumanTraits  # noqa: E402
from hri_sim.session import SessionConfig, run_session  # noqa: E402


def runs(gaze: np.ndarray) -> list[int]:
    """The lengths, in steps, of the runs of 1 in a 0/1 sequence."""
    edges = np.diff(np.r_[0, gaze.astype(int), 0])
    return list(np.flatnonzero(edges == -1) - np.flatnonzero(edges == 1))


def measures(session, reference) -> dict:
    s = session.signals
    g, h, dt = np.asarray(s.robot_gaze), np.asarray(s.human_gaze), s.dt
    looks, aways = runs(g), runs(1 - g)
    return {"cost": session.summary()["realised_cost"],
            "same_as_first": float(np.mean(g == np.asarray(reference.signals.robot_gaze))),
            "looks": float(g.mean()),
            "looks_while_looked_at": float(g[h == 1].mean()) if (h == 1).any() else np.nan,
            "looks_while_away": float(g[h == 0].mean()) if (h == 0).any() else np.nan,
            "look_run_s": float(np.mean(looks)) * dt if looks else 0.0,
            "away_run_s": float(np.mean(aways)) * dt if aways else 0.0,
            "switches_per_min": float(np.asarray(s.u)[:, 4].sum() / (len(g) * dt / 60)),
            "staring": float(np.asarray(s.u)[:, 3].mean()),
            "mutual_gaze": float(np.mean(g * h)),
            "final_x": tuple(round(float(v), 1) for v in s.x[-1])}


def line(name: str, m: dict) -> str:
    return (f"  {name[:24]:24s} cost {m['cost']:>10,.0f}  as first {100 * m['same_as_first']:5.1f} %  "
            f"looks {100 * m['looks']:3.0f} % (while looked at {100 * m['looks_while_looked_at']:3.0f} %, "
            f"while away {100 * m['looks_while_away']:3.0f} %)  runs: look {m['look_run_s']:.1f} s, "
            f"away {m['away_run_s']:.1f} s  switches {m['switches_per_min']:.1f}/min  staring "
            f"{100 * m['staring']:.0f} %  mutual {100 * m['mutual_gaze']:.0f} %  final {m['final_x']}")


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("study", type=Path)
    parser.add_argument("goal", choices=("connection", "awkward"))
    parser.add_argument("policies", help="comma-separated policy specs, the first the reference")
    parser.add_argument("--participants", default=None, help="ids (default: all of the goal)")
    parser.add_argument("--each", action="store_true", help="print every participant")
    args = parser.parse_args(argv)
    specs = args.policies.split(",")
    rows = [json.loads(p.read_text()) for p in sorted((args.study / "participants").glob("*-mpc.json"))]
    rows = [r for r in rows if r["condition"] == args.goal]
    if args.participants:
        wanted = args.participants.split(",")
        rows = [r for r in rows if r["participant"] in wanted]
    table = {spec: [] for spec in specs}
    for r in rows:
        sessions = {}
        for spec in specs:
            config = SessionConfig(goal=args.goal, seconds=r["seconds"], seed=r["seed"], kinematic=True,
                                   human=HumanTraits(look_away_rate=r["human_look_away_rate"],
                                                     look_back_rate=r["human_look_back_rate"]),
                                   policy=spec)
            sessions[spec] = run_session(config)
        first = sessions[specs[0]]
        if args.each:
            print(f"{r['participant']} {args.goal} {r['seconds']} s, rates "
                  f"{r['human_look_away_rate']:.3f} away / {r['human_look_back_rate']:.3f} back per s")
        for spec, session in sessions.items():
            m = measures(session, first)
            table[spec].append(m)
            if args.each:
                print(line(spec, m))
    print(f"means over {len(rows)} participants ({args.goal}):")
    for spec, ms in table.items():
        mean = {k: (tuple(float(v) for v in np.mean([m[k] for m in ms], axis=0).round(1))
                    if k == "final_x"
                    else float(np.nanmean([m[k] for m in ms]))) for k in ms[0]}
        print(line(spec, mean))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
