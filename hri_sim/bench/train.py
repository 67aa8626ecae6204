"""``hri-sim bench train``: a PPO run on the kinematic environment (how long until its
return is within 2 % of its final one), and the environment's own steps per second,
separate environments and the numpy batch (hri_sim.envs.batch).

Timed here, never in tests. CPU time is reported beside the wall time: on a shared
machine the wall time grows with the other jobs, the CPU time does not.
"""

from __future__ import annotations

import tempfile
import time
from pathlib import Path

import numpy as np

from hri_sim.bench.machine import describe_machine
from hri_sim.learning.curve import running_mean
from hri_sim.learning.training import TrainingPlan, read_curve, require_learning, train

#: "Within 2 % of its final return": the running mean of the realised cost first within
#: 2 % of the final one (the mean of the last tenth of the sessions).
WITHIN = 0.02


def env_steps_per_second(steps: int, envs: int, kinematic: bool = True,
                         batched: bool = False) -> tuple[float, float]:
    """(steps/s by wall, by CPU) of ``envs`` environments stepped together in one process
    with random actions, through Stable-Baselines3's vector interface, as training steps
    them: ``envs`` EyeContact-v1 (DummyVecEnv) or, ``batched``, one numpy batch of them
    (hri_sim.learning.vector.BatchVecEnv)."""
    from hri_sim.learning.training import make_vec_env
    plan = TrainingPlan(kinematic=kinematic, envs=envs)
    venv = make_vec_env(plan, None, batched=batched)
    venv.seed(0)
    venv.reset()
    actions = np.random.default_rng(0).integers(0, 2, (steps // envs + 1, envs))
    t0, c0 = time.perf_counter(), time.process_time()
    for a in actions:
        venv.step(a)
    wall, cpu = time.perf_counter() - t0, time.process_time() - c0
    venv.close()
    n = len(actions) * envs
    return n / wall, n / cpu


def time_to_final(curve: list[tuple]) -> dict:
    """When the running mean of the realised cost first came within WITHIN of the final."""
    cost = np.array([row[1] for row in curve])
    final = float(cost[-max(1, len(cost) // 10):].mean())
    mean = running_mean(cost)
    k = int(np.flatnonzero(np.abs(mean - final) <= WITHIN * abs(final))[0])
    steps, _, cpu, wall = curve[k]
    return {"final_realised_cost": final, "steps": steps, "cpu_s": cpu, "wall_s": wall}


def run(steps: int = 300_000, seed: int = 0, goal: str = "connection", env_steps: int = 20_000,
        out=print) -> dict:
    require_learning()
    out(f"machine: {describe_machine()}")
    for envs, batched in ((1, False), (4, False), (4, True), (16, True), (64, True)):
        wall, cpu = env_steps_per_second(env_steps, envs, batched=batched)
        kind = "one numpy batch" if batched else "separate environments"
        out(f"env (kinematic, {envs}, {kind}): {wall:,.0f} steps/s wall, "
            f"{cpu:,.0f} steps/s CPU")
    wall, cpu = env_steps_per_second(max(600, env_steps // 20), 1, kinematic=False)
    out(f"env (physics, 1): {wall:,.0f} steps/s wall, {cpu:,.0f} steps/s CPU")
    plan = TrainingPlan(algorithm="ppo", goal=goal, steps=steps, seed=seed, kinematic=True)
    with tempfile.TemporaryDirectory(prefix="hri-sim-bench-train-") as tmp:
        t0, c0 = time.perf_counter(), time.process_time()
        train(plan, Path(tmp))
        wall, cpu = time.perf_counter() - t0, time.process_time() - c0
        curve = read_curve(Path(tmp) / "curve.csv")
    reached = time_to_final(curve)
    out(f"ppo {goal}, {steps} steps, 4 kinematic envs (one batch), seed {seed}: wall {wall:.0f} s, "
        f"CPU {cpu:.0f} s, {steps / wall:,.0f} steps/s; final realised cost "
        f"{reached['final_realised_cost']:.0f}; within {100 * WITHIN:g} % of it after "
        f"{reached['steps']} steps, {reached['wall_s']:.0f} s wall, {reached['cpu_s']:.0f} s CPU")
    return {"wall_s": wall, "cpu_s": cpu, "reached": reached}
