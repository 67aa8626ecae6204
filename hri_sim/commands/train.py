"""``hri-sim train``: trains a gaze policy with Stable-Baselines3 on the Gymnasium
environment; writes DIR/model.zip, DIR/policy.json (what it was trained on),
DIR/curve.csv and DIR/learning_curve.png and .svg, and DIR/checkpoints/. Use it as
``--policy learned:DIR``. Needs the optional extra: pip install 'hri-sim[learn]'."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np

from hri_sim.commands import command_parser, flags
from hri_sim.infra.atomic import write_json
from hri_sim.infra.figure_files import write_figure
from hri_sim.infra.outputs import check_folder, staged_run
from hri_sim.infra.progress import progress_bar, tell
from hri_sim.learning.curve import learning_curve_figure
from hri_sim.learning.training import TrainingPlan, require_learning, train
from hri_sim.participants.markov import HumanTraits
from hri_sim.policies.learned import ALGORITHMS, POLICY_FILE
from study.design import draw_rates
from study.population import load_population


def add_parser(sub) -> None:
    p = command_parser(sub, "train", __doc__)
    p.add_argument("--algo", choices=tuple(ALGORITHMS), default="ppo",
                   help="the Stable-Baselines3 algorithm, stock MlpPolicy (default: %(default)s)")
    flags.add(p, "goal", "kinematic", "human-rate", "human-away-rate", "human-back-rate")
    p.add_argument("--population", default=None, metavar="paper|FILE",
                   help="each episode meets a person drawn from this population (the paper's, "
                        "or a population.json from fit-participants) instead of the one "
                        "person of the --human-* flags")
    p.add_argument("--seconds", type=flags.positive_float, default=90.0,
                   help="the session (episode) length (default: %(default)s)")
    p.add_argument("--steps", type=flags.int_in(1, 10**9), default=300_000,
                   help="environment steps to train (default: %(default)s)")
    p.add_argument("--envs", type=flags.int_in(1, 64), default=4,
                   help="environments stepped together (default: %(default)s)")
    p.add_argument("--observation", choices=("normalised", "raw"), default="normalised",
                   help="the observation the policy sees (default: %(default)s)")
    p.add_argument("--name", default=None,
                   help="what reports call the policy (default: the algorithm)")
    flags.add(p, "seed", "overwrite", "json",
              seed={"help": "the one seed of the run: network, sampling, sessions "
                            "(default: %(default)s)"},
              json={"help": "print policy.json's content as one JSON object"})
    p.add_argument("--out", type=Path, default=None,
                   help="output folder (default: logs/train-ALGO-GOAL-SEED)")
    p.set_defaults(run=run)


def run(args) -> int:
    require_learning()                         # one line saying how to install it
    population = load_population(args.population) if args.population else None
    plan = TrainingPlan(algorithm=args.algo, goal=args.goal, steps=args.steps, seed=args.seed,
                        kinematic=args.kinematic, seconds=args.seconds,
                        observation=args.observation, envs=args.envs,
                        human=flags.human_traits(args),
                        population=population.name if population else None, name=args.name)
    draw = None
    if population is not None:
        def draw(rng: np.random.Generator) -> HumanTraits:
            away, back = draw_rates(population, rng, 1)
            return HumanTraits(look_away_rate=float(away[0]), look_back_rate=float(back[0]))
    out = args.out or Path("logs") / f"train-{args.algo}-{args.goal}-{args.seed}"
    config = {"train": plan.describe()}
    check_folder(out, "train", config, args.overwrite)       # before any work
    with staged_run(out, "train", config, args.overwrite) as staging:
        with progress_bar(plan.steps, "step", "train") as bar:
            described = train(plan, staging, draw,
                              on_progress=lambda done, total: bar.update(done - bar.n))
        from hri_sim.learning.training import read_curve
        curve = read_curve(staging / "curve.csv")
        write_figure(staging, "learning_curve", learning_curve_figure(
            curve, f"{plan.policy_name} ({plan.algorithm}), {plan.goal} goal"))
        write_json(staging / POLICY_FILE, described)
    if args.json:
        print(json.dumps(described, allow_nan=False))
    else:
        final = described["final_realised_cost"]
        print(f"{plan.policy_name}: {plan.steps} steps, {described['episodes']} sessions, "
              f"final realised cost {final:.0f}" if final is not None else
              f"{plan.policy_name}: {plan.steps} steps, no session finished")
    tell("train", f"wrote {out}/model.zip, policy.json, curve.csv, learning_curve.png, .svg, "
                  f"checkpoints/ (use it as --policy learned:{out})")
    return 0
