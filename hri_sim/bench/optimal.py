"""``hri-sim bench optimal``: the optimum's computation (the dynamic programme of
controllers.policies.optimal), CPU time per session length and per population.

Timed here, never in tests; CPU time (this process), median of several runs.
"""

from __future__ import annotations

import time

import numpy as np

from hri_sim.bench.machine import describe_machine


def run(runs: int = 3, participants: int = 24, out=print) -> dict:
    from controllers.eye_contact import model_for
    from controllers.policies.optimal import Grid, PersonChain, solve
    from study.design import StudyDesign, participants as draw
    out(f"machine: {describe_machine()}")
    result = {}
    for goal in ("connection", "awkward"):
        model = model_for(goal)
        p = 0.2 * model.dt
        cpus = []
        for _ in range(runs):
            c0 = time.process_time()
            tables = solve(model, PersonChain.ignoring_robot(p, p), 270, Grid())
            cpus.append(time.process_time() - c0)
        out(f"{goal}: one 90 s session (270 steps, grid {Grid().connection:g}): CPU median "
            f"{np.median(cpus):.2f} s (runs {', '.join(f'{c:.2f}' for c in cpus)}), tables "
            f"{tables.remainder.nbytes / 2**20:.0f} MiB")
        design = StudyDesign(participants=participants, conditions=(goal,), seed=0,
                             kinematic=True)
        c0 = time.process_time()
        for person in draw(design):
            steps = int(np.ceil(person.seconds / model.dt - 1e-9))
            solve(model, PersonChain.ignoring_robot(person.look_away_rate * model.dt,
                                                    person.look_back_rate * model.dt), steps)
        total = time.process_time() - c0
        out(f"{goal}: the paper's population, {participants} participants (60-90 s, seed 0): "
            f"CPU {total:.1f} s in all")
        result[goal] = {"session_cpu_s": float(np.median(cpus)), "population_cpu_s": total}
    return result
