"""Training a gaze policy with Stable-Baselines3 on the Gymnasium environment.

The agent is a stock one (``MlpPolicy``, the algorithm's default hyperparameters, on
the CPU) on ``hri_sim/EyeContact-v1`` with the normalised observation (so no
VecNormalize is needed), ``envs`` copies in one process: kinematic, as one numpy
batch (hri_sim.envs.batch, through hri_sim.learning.vector.BatchVecEnv: the same
sessions, observations and rewards as separate environments, to the bit); with
physics, DummyVecEnv (a step is cheaper than a process hop). PPO collects min(2048, steps / envs, rounded up to
64) steps per environment a rollout, so a run of a few thousand steps is a whole rollout; at 2048
(any run of 8192 steps or more with 4 environments) it is SB3's default.

Every episode is one session; with a population each episode draws its person from
it (``draw_person``, its own stream of the seed), otherwise every episode meets the
one person given. The episode's return times the reward's scale (80^2) is minus the
session's realised cost, so the learning curve is in the same units as every
policy's realised cost.

Reproducible: the seed fixes the network's initialisation, the agent's sampling and
every episode's session (Stable-Baselines3's ``set_random_seed`` seeds Python,
NumPy and PyTorch; the environments are seeded from it), and PyTorch runs on one
thread, so the same seed gives the same model on the same machine and versions
(PyTorch promises no more: other CPUs or versions may round differently).
"""

from __future__ import annotations

import math
import platform
import time
from dataclasses import asdict, dataclass, field
from importlib import metadata
from pathlib import Path
from typing import Callable

import numpy as np

from controllers.errors import InvalidInput
from controllers.policies.observation import KINDS, OBSERVATION_VERSION
from hri_sim.infra.errors import SetupError
from hri_sim.participants.markov import HumanTraits
from hri_sim.policies.learned import ALGORITHMS, FORMAT, INSTALL, MODEL_FILE, NAME

#: PPO's default rollout length per environment (Stable-Baselines3).
PPO_ROLLOUT = 2048


@dataclass(frozen=True)
class TrainingPlan:
    """What to train: the algorithm, the task (goal, session length, body, observation),
    the person or population, the budget and the seed."""

    algorithm: str = "ppo"
    goal: str = "connection"
    steps: int = 300_000
    seed: int = 0
    kinematic: bool = True
    seconds: float = 90.0
    observation: str = "normalised"
    envs: int = 4
    human: HumanTraits = field(default_factory=HumanTraits)
    population: str | None = None          # its name, when each episode draws a person
    name: str | None = None                # default: the algorithm
    checkpoints: int = 10                  # how many checkpoints over the run

    def __post_init__(self) -> None:
        if self.algorithm not in ALGORITHMS:
            raise InvalidInput(f"algorithm: expected one of {', '.join(ALGORITHMS)}, "
                               f"got {self.algorithm!r}")
        if self.observation not in KINDS:
            raise InvalidInput(f"observation: expected one of {', '.join(KINDS)}, "
                               f"got {self.observation!r}")
        if not 1 <= self.envs <= 64:
            raise InvalidInput(f"envs: expected 1..64, got {self.envs}")
        if not 1 <= self.steps <= 10**9:
            raise InvalidInput(f"steps: expected 1..10^9, got {self.steps}")
        if self.name is not None and not NAME.fullmatch(self.name):
            raise InvalidInput(f"name: expected letters, digits, _ . - (up to 64), "
                               f"got {self.name!r}")

    @property
    def policy_name(self) -> str:
        return self.name or self.algorithm

    def describe(self) -> dict:
        out = asdict(self)
        out["human"] = asdict(self.human)
        return out


def require_learning() -> None:
    """A SetupError in one line, saying how to install it, without Stable-Baselines3."""
    try:
        import stable_baselines3  # noqa: F401
        import torch  # noqa: F401
    except ImportError as exc:
        raise SetupError(f"train: needs Stable-Baselines3 and PyTorch ({exc.name} is not "
                         f"installed): {INSTALL}") from None


def make_env(plan: TrainingPlan, index: int, draw_person: Callable | None):
    """One training environment (seeded later through the vector environment)."""
    import gymnasium
    from hri_sim.envs.gym import EyeContactGymEnv
    env = EyeContactGymEnv(goal=plan.goal, seconds=plan.seconds, kinematic=plan.kinematic,
                           observation=plan.observation, human=plan.human, seed=plan.seed)
    if draw_person is None:
        return env

    class People(gymnasium.Wrapper):
        """Each episode meets a person drawn from the population (its own stream)."""

        def __init__(self, inner):
            super().__init__(inner)
            self._rng = np.random.default_rng([plan.seed, index, 1])

        def reset(self, *, seed=None, options=None):
            return self.env.reset(seed=seed, options={**(options or {}),
                                                      "human": draw_person(self._rng)})

    return People(env)


def make_batch_env(plan: TrainingPlan, draw_person: Callable | None):
    """The plan's ``envs`` kinematic environments as one batch (hri_sim.envs.batch): the
    sessions of ``make_env``'s, environment i drawing its people from the same stream."""
    from hri_sim.envs.batch import EyeContactBatchEnv
    draw = None
    if draw_person is not None:
        rngs = [np.random.default_rng([plan.seed, i, 1]) for i in range(plan.envs)]

        def draw(i: int):
            return draw_person(rngs[i])
    return EyeContactBatchEnv(plan.envs, observation=plan.observation, draw_person=draw,
                              goal=plan.goal, seconds=plan.seconds, human=plan.human,
                              seed=plan.seed)


def make_vec_env(plan: TrainingPlan, draw_person: Callable | None, batched: bool | None = None):
    """Stable-Baselines3's vector of the plan's environments: kinematic, the numpy batch
    (hri_sim.learning.vector.BatchVecEnv: the same numbers as DummyVecEnv's, several
    times faster); with physics, or ``batched=False``, ``envs`` EyeContact-v1 in one
    process (DummyVecEnv; a step is cheaper than a process hop)."""
    from stable_baselines3.common.vec_env import DummyVecEnv
    if batched is None:
        batched = plan.kinematic
    if batched:
        if not plan.kinematic:
            raise InvalidInput("the batched environment is kinematic only")
        from hri_sim.learning.vector import BatchVecEnv
        return BatchVecEnv(make_batch_env(plan, draw_person))
    return DummyVecEnv([lambda i=i: make_env(plan, i, draw_person) for i in range(plan.envs)])


def versions() -> dict:
    """The versions of what trained the model."""
    out = {"python": platform.python_version()}
    for package in ("hri-sim", "stable-baselines3", "torch", "gymnasium", "numpy"):
        try:
            out[package] = metadata.version(package)
        except metadata.PackageNotFoundError:
            out[package] = None
    return out


def train(plan: TrainingPlan, folder: Path, draw_person: Callable | None = None,
          on_progress: Callable[[int, int], None] | None = None,
          batched: bool | None = None) -> dict:
    """Train, writing ``folder``/model.zip, checkpoints/, curve.csv; returns policy.json's
    content (written by the caller with the figure). ``on_progress(done, total)`` after
    every rollout or update; ``batched``: make_vec_env's (default: kinematic, batched)."""
    require_learning()
    import stable_baselines3
    import torch
    from stable_baselines3.common.callbacks import BaseCallback, CallbackList, CheckpointCallback
    from stable_baselines3.common.utils import set_random_seed
    from stable_baselines3.common.vec_env import VecMonitor

    torch.set_num_threads(1)
    set_random_seed(plan.seed)
    venv = VecMonitor(make_vec_env(plan, draw_person, batched))
    venv.seed(plan.seed)
    reward_scale = venv.get_attr("reward_scale")[0]
    options = {}
    if plan.algorithm == "ppo":
        # Whole mini-batches of 64 (SB3's default batch size) in a rollout.
        options["n_steps"] = int(min(PPO_ROLLOUT, 64 * math.ceil(plan.steps / plan.envs / 64)))
    cls = getattr(stable_baselines3, ALGORITHMS[plan.algorithm])
    model = cls("MlpPolicy", venv, seed=plan.seed, device="cpu", verbose=0, **options)
    curve: list[tuple[int, float, float, float]] = []
    t0, w0 = time.process_time(), time.perf_counter()

    class Curve(BaseCallback):
        """Each finished episode's realised cost, at the step count it ended, with the
        CPU and wall time trained so far (for bench train; never read by a test)."""

        def _on_step(self) -> bool:
            for info in self.locals.get("infos", ()):
                if "episode" in info:
                    curve.append((self.num_timesteps, -float(info["episode"]["r"]) * reward_scale,
                                  time.process_time() - t0, time.perf_counter() - w0))
            if on_progress is not None:
                on_progress(min(self.num_timesteps, plan.steps), plan.steps)
            return True

    every = max(1, plan.steps // max(1, plan.checkpoints) // plan.envs)
    checkpoints = CheckpointCallback(save_freq=every, save_path=str(folder / "checkpoints"),
                                     name_prefix="model")
    model.learn(total_timesteps=plan.steps, callback=CallbackList([Curve(), checkpoints]))
    cpu_s = time.process_time() - t0
    model.save(str(folder / MODEL_FILE))
    venv.close()
    write_curve(folder / "curve.csv", curve)
    final = final_cost(curve)
    return {"format": FORMAT, "name": plan.policy_name, "algorithm": plan.algorithm,
            "goal": plan.goal, "observation": plan.observation,
            "observation_version": OBSERVATION_VERSION, "kinematic": plan.kinematic,
            "seconds": plan.seconds, "steps": plan.steps, "seed": plan.seed,
            "envs": plan.envs, "hyperparameters": "Stable-Baselines3 defaults"
            + (f", n_steps {options['n_steps']}" if options else ""),
            "participant": None if plan.population else asdict(plan.human),
            "population": plan.population, "model": MODEL_FILE,
            "episodes": len(curve), "final_realised_cost": final, "train_cpu_s": cpu_s,
            "versions": versions()}


def final_cost(curve: list[tuple], share: float = 0.1) -> float | None:
    """The mean realised cost of the last ``share`` of the episodes (None: none ended)."""
    if not curve:
        return None
    costs = np.array([row[1] for row in curve])
    return float(costs[-max(1, int(len(costs) * share)):].mean())


def write_curve(path: Path, curve: list[tuple]) -> None:
    """curve.csv: per finished session the steps trained, its realised cost, and the CPU
    and wall seconds of training so far."""
    from hri_sim.infra.atomic import write_text
    write_text(path, "steps,realised_cost,cpu_s,wall_s\n" + "".join(
        f"{s},{c:.6g},{cpu:.3f},{wall:.3f}\n" for s, c, cpu, wall in curve))


def read_curve(path: Path) -> list[tuple[int, float, float, float]]:
    lines = Path(path).read_text(encoding="utf-8").splitlines()[1:]
    return [(int(a), float(b), float(c), float(d))
            for a, b, c, d in (line.split(",") for line in lines if line)]


__all__ = ["TrainingPlan", "final_cost", "make_batch_env", "make_env", "make_vec_env", "read_curve", "require_learning", "train",
           "versions"]
