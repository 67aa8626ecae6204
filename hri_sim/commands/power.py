"""``hri-sim power``: how many participants a study needs, by simulation: the power of a
test against N, from replicate studies of simulated participants."""

from __future__ import annotations

import json
from pathlib import Path

from controllers.eye_contact import model_for
from hri_sim.commands import command_parser, flags
from hri_sim.infra.outputs import exclusive
from hri_sim.infra.progress import stdout_kept_for_the_result, tell
from hri_sim.policies.registry import BUILTINS, check_buildable
from study.population import load_population
from study.power_outputs import write_outputs
from study.power_plan import (DEFAULT_SIZES, DESIGNS, MEASURES, POOL_PER_LARGEST_N, TESTS,
                              PowerPlan, parse_arms, parse_sizes)
from study.power_runner import prepare_output, run_power
from study.runner import default_workers


def add_parser(sub) -> None:
    p = command_parser(sub, "power", __doc__)
    p.add_argument("--compare", default="mpc", metavar="P1,P2,...",
                   help=f"the policies compared, each POLICY or NAME=POLICY (a=mpc,b=mpc "
                        f"compares the MPC with itself): built-ins {', '.join(BUILTINS)}, or "
                        f"package.module:factory (default: %(default)s)")
    flags.add(p, "conditions",
              conditions={"help": "the goals compared (every policy in every one): "
                                  "comma-separated (default: %(default)s)"})
    p.add_argument("--design", choices=DESIGNS, default="between",
                   help="between: N participants per arm, each in one; within: N "
                        "participants, each in every arm (default: %(default)s)")
    p.add_argument("--measure", default="robot_eye_contact_realised", metavar="NAME",
                   help=f"the session's number tested: {', '.join(MEASURES)} (default: "
                        f"%(default)s)")
    p.add_argument("--test", choices=tuple(TESTS), default=None,
                   help="welch, mann-whitney (between); paired-t, wilcoxon, mixed (within: "
                        "a linear mixed model, several arms) (default: welch between, "
                        "paired-t within)")
    p.add_argument("--n", default=",".join(map(str, DEFAULT_SIZES)), metavar="N1,N2,...",
                   help="the study sizes: participants per arm (between) or in all (within) "
                        "(default: %(default)s)")
    p.add_argument("--replicates", type=int, default=1000,
                   help="simulated studies per N (default: %(default)s)")
    p.add_argument("--alpha", type=float, default=0.05,
                   help="the test's level, 0 < alpha < 1 (default: %(default)s)")
    p.add_argument("--pool", type=int, default=None, metavar="SESSIONS",
                   help=f"simulated sessions per arm the replicate studies draw from "
                        f"(participants, within), at least 2 x the largest N (default: "
                        f"{POOL_PER_LARGEST_N} x the largest N)")
    flags.add(p, "population", "seconds-range", "kinematic", "seed", "workers", "engine",
              "ray-address",
              kinematic={"help": "sessions without physics (the paper's MPC then runs many "
                                 "sessions in lockstep)"},
              seed={"help": "the analysis's one seed (default: %(default)s)"})
    flags.add(p, "out", "overwrite", "json",
              out={"help": "output folder (default: logs/power-SEED)"},
              overwrite={"help": "replace the results of a different run in --out"},
              json={"help": "print power.json's content as one JSON object instead of the "
                            "lines"})
    p.add_argument("--quiet", action="store_true", help="no progress bar")
    p.set_defaults(run=run)


def plan_from(args) -> PowerPlan:
    """The analysis the flags describe, checked (one line for anything wrong)."""
    return PowerPlan(arms=parse_arms(args.compare, args.conditions), design=args.design,
                     measure=args.measure, test=args.test, sizes=parse_sizes(args.n),
                     replicates=args.replicates, alpha=args.alpha,
                     population=load_population(args.population), pool=args.pool,
                     seconds=args.seconds, kinematic=args.kinematic, seed=args.seed)


def run(args) -> int:
    """The analysis, its files written, its result on stdout; what the policies (user
    code) print goes to stderr."""
    with stdout_kept_for_the_result() as print_result:
        plan = plan_from(args)
        for arm in plan.arms:               # a failing factory: before any output
            check_buildable(arm.policy, model_for(arm.condition))
        if not plan.kinematic:
            from hri_sim.physics.world import load_model
            load_model(None)
        if plan.test == "mixed":
            from study.mixed_model import check_installed
            check_installed()
        flags.check_engine(args)
        out = args.out or Path("logs") / f"power-{args.seed}"
        with exclusive(out):
            out = prepare_output(out, plan, args.overwrite)
            values, results = run_power(plan, out, workers=args.workers or default_workers(),
                                        engine=args.engine, progress=not args.quiet,
                                        ray_address=args.ray_address)
            document = write_outputs(plan, values, results, out)
        _print_result(document, args.json, print_result)
        tell("power", f"wrote {out}/power.json, power.png, power.svg, report.md")
    return 0


def _print_result(document: dict, as_json: bool, print_result) -> None:
    if as_json:
        print_result(json.dumps(document, allow_nan=False))
        return
    plan = document["plan"]
    per = "per arm" if plan["design"] == "between" else "participants"
    print_result(f"{plan['measure']}, {document['contrast']}, {plan['test']}, {plan['design']}, "
                 f"alpha {plan['alpha']:g}, {plan['replicates']} replicate studies per N")
    for s in document["sizes"]:
        print_result(f"N = {s['n']:>5} {per}   power {s['power']:.3f}   95 % interval "
                     f"{s['ci'][0]:.3f}-{s['ci'][1]:.3f}")
    for target, n in document["n_for_power"].items():
        reached = f"N = {n} {per}" if n is not None else \
            f"not reached up to N = {plan['sizes'][-1]}"
        print_result(f"{100 * float(target):g} % power: {reached}")
