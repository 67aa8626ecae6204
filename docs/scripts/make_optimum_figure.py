"""docs/images/policies-optimal.png and the PPO rows of docs/policies.md's optimum table.

The paired study of every built-in (``study --kinematic --policies
mpc,mpc-aware,aversion,reciprocate,random,always,never,optimal --participants 48
--seed 0``) and, per goal, the study of its learned policy on the same people
(``study --kinematic --conditions GOAL --participants 48 --policies
mpc,learned:DIR --seed 0``: the same 48 people, all in the one condition; the 24 whom
the first study put in that condition are kept). The MPC's cost on them must be the
first study's to the last digit (the same sessions), or the script stops.

    python docs/scripts/make_optimum_figure.py STUDY LEARNED_CONNECTION LEARNED_AWKWARD \
        [--name ppo] [--out docs/images/policies-optimal.png]

Prints, per goal, the learned policy's row of the table (realised cost, gap to the
optimum, how many participants it beat the optimum on, the Wilcoxon p against the
optimum and against the MPC, the paired effect size d_z against the MPC, its eye
contact, switches, staring and final state).
"""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

import numpy as np
from scipy import stats

REPO = Path(__file__).resolve().parents[2]
sys.path.insert(0, str(REPO))

from study.analysis import analyse_policies  # noqa: E402
from study.policy_figure import policies_figure  # noqa: E402


def rows_of(folder: Path) -> list[dict]:
    """A study's rows, each with its policy by name (a learned policy's row holds its spec
    in ``policy``, its name in ``policy_name``), as the study's own analysis has them."""
    rows = [json.loads(p.read_text()) for p in sorted((folder / "participants").glob("*.json"))]
    return [{**r, "policy": r.get("policy_name") or r["policy"]} for r in rows]


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("study", type=Path)
    parser.add_argument("learned", type=Path, nargs=2, metavar="LEARNED_GOAL",
                        help="the learned policy's studies, connection then awkward")
    parser.add_argument("--name", default="ppo", help="the learned policy's name (default: ppo)")
    parser.add_argument("--out", type=Path, default=REPO / "docs/images/policies-optimal.png")
    args = parser.parse_args(argv)
    rows = rows_of(args.study)
    condition = {r["participant"]: r["condition"] for r in rows}
    mpc = {r["participant"]: r["realised_cost"] for r in rows if r["policy"] == "mpc"}
    for goal, folder in zip(("connection", "awkward"), args.learned):
        learned = [r for r in rows_of(folder) if condition[r["participant"]] == goal]
        for r in learned:
            if r["policy"] == "mpc" and r["realised_cost"] != mpc[r["participant"]]:
                raise SystemExit(f"{folder}: {r['participant']}'s MPC cost is not the study's: "
                                 f"not the same sessions")
        rows += [r for r in learned if r["policy"] == args.name]
    design_policies = json.loads((args.study / "summary.json").read_text())["design"]["policies"]
    policies = tuple(p for p in design_policies if p != "optimal") + (args.name, "optimal")
    conditions = ("connection", "awkward")
    summary = {"design": {"policies": list(policies)}, **analyse_policies(rows, conditions, policies)}

    class Design:
        pass
    design = Design()
    design.conditions, design.policies = conditions, policies
    images = policies_figure(rows, summary, design, "48 simulated participants, kinematic, seed 0")
    args.out.write_bytes(images["png"])
    print(f"wrote {args.out}")
    for goal in conditions:
        by = {pol: {r["participant"]: r for r in rows if r["condition"] == goal and r["policy"] == pol}
              for pol in ("mpc", args.name, "optimal")}
        people = sorted(by["optimal"])
        cost = {pol: np.array([by[pol][p]["realised_cost"] for p in people]) for pol in by}
        gap = cost[args.name] - cost["optimal"]
        diff = cost[args.name] - cost["mpc"]
        r = [by[args.name][p] for p in people]
        mean = lambda key: np.mean([x[key] for x in r])   # noqa: E731
        print(f"{goal}: {args.name} {cost[args.name].mean():,.0f}, gap {gap.mean():+,.0f} "
              f"({100 * gap.mean() / cost['optimal'].mean():+.1f} %), below the optimum on "
              f"{int((gap < 0).sum())} of {len(people)} (Wilcoxon p {stats.wilcoxon(gap).pvalue:.2g}); "
              f"against mpc {cost['mpc'].mean():,.0f}: {diff.mean():+,.0f}, lower on "
              f"{int((diff < 0).sum())} of {len(people)}, Wilcoxon p "
              f"{stats.wilcoxon(diff).pvalue:.2g}, d_z {diff.mean() / diff.std(ddof=1):.2f}; "
              f"eye contact {100 * mean('robot_eye_contact_realised'):.0f} %, switches/min "
              f"{mean('switches_per_min'):.1f}, staring {100 * mean('staring'):.0f} %, final "
              f"{mean('final_connection'):.1f}, {mean('final_awkwardness'):.1f}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
